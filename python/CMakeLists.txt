# SPDX-License-Identifier: MIT
# The Python module `canyon` (pybind11): the package python/canyon/ with its compiled part _canyon,
# built from the same headers as the C++ library. The module is split into translation units that
# compile in parallel: readers, methods (calling the pipeline canyon_pipeline compiles once for the
# tool, the tests and this module), graph (engine and factors), smoothers.
if(NOT TARGET canyon::canyon OR NOT TARGET canyon::io_compressed OR NOT TARGET canyon::methods_json)
  message(FATAL_ERROR "CANYON_BUILD_PYTHON needs CHOLMOD, Threads, zlib, liblzma and nlohmann-json "
                      "(the module reads every input like the canyon tool)")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
set(CANYON_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}" CACHE INTERNAL "the interpreter the module is built for")

pybind11_add_module(canyon_python MODULE NO_EXTRAS  # NO_EXTRAS: no LTO (a serial link of every unit)
  src/module.cpp src/readers.cpp src/methods.cpp src/tools.cpp src/graph.cpp src/smoothers.cpp)
# The package in the build tree (python/canyon beside _canyon), so PYTHONPATH=<build>/python works
set(CANYON_PYTHON_PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/canyon" CACHE INTERNAL "")
set_target_properties(canyon_python PROPERTIES OUTPUT_NAME _canyon
                      LIBRARY_OUTPUT_DIRECTORY "${CANYON_PYTHON_PACKAGE_DIR}")
target_include_directories(canyon_python PRIVATE src)
target_link_libraries(canyon_python PRIVATE canyon::canyon canyon::io_compressed canyon::methods_json canyon_pipeline canyon_dev_flags)
set(_canyon_py_files __init__.py)
foreach(_f ${_canyon_py_files})
  configure_file(canyon/${_f} "${CANYON_PYTHON_PACKAGE_DIR}/${_f}" COPYONLY)
endforeach()

# site-packages under the install prefix: lib/pythonX.Y/dist-packages on Debian (whose interpreter
# searches /usr/local/lib/pythonX.Y/dist-packages), lib/pythonX.Y/site-packages elsewhere.
if(Python3_SITEARCH MATCHES "dist-packages")
  set(_site dist-packages)
else()
  set(_site site-packages)
endif()
set(CANYON_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_site}"
    CACHE STRING "Where `cmake --install` puts the Python package canyon (relative: under the install prefix)")
install(TARGETS canyon_python LIBRARY DESTINATION "${CANYON_PYTHON_INSTALL_DIR}/canyon" COMPONENT python)
foreach(_f ${_canyon_py_files})
  install(FILES canyon/${_f} DESTINATION "${CANYON_PYTHON_INSTALL_DIR}/canyon" COMPONENT python)
endforeach()
