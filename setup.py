# SPDX-License-Identifier: MIT
"""Builds the compiled part of the Python package canyon (canyon._canyon) with CMake: configure the
source tree with only the module (CANYON_BUILD_PYTHON=ON, tests, examples and benchmarks off) for
the interpreter running the build, build the target canyon_python, and put the module into the
package. The metadata is in pyproject.toml."""
import os
import pathlib
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        out = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve().parent
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        "-DCANYON_BUILD_PYTHON=ON", "-DCANYON_BUILD_TESTS=OFF", "-DCANYON_BUILD_EXAMPLES=OFF",
                        "-DCANYON_BUILD_BENCHMARKS=OFF", f"-DPython3_EXECUTABLE={sys.executable}"], check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "canyon_python", "-j", jobs], check=True)
        built = next((build / "python" / "canyon").glob("_canyon*.so"))
        out.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(built), str(out / built.name))


# build-pip/ for setuptools' files, not build/ (the README's CMake build) nor python/ (the package)
(ROOT / "build-pip").mkdir(exist_ok=True)
setup(ext_modules=[Extension("canyon._canyon", sources=[])], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": "build-pip"}, "egg_info": {"egg_base": "build-pip"}})
