# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.16)
project(canyon VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Smartphone pedestrian positioning in urban canyons: GNSS/PDR factor-graph optimisation")

# canyon is header-only; these options only decide which programs are built around the headers.
set(_canyon_top OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(_canyon_top ON)
endif()
option(CANYON_BUILD_TESTS "Build canyon's tests" ${_canyon_top})
option(CANYON_BUILD_EXAMPLES "Build the canyon tool and examples" ${_canyon_top})
option(CANYON_BUILD_EXAMPLE_PROGRAMS "With CANYON_BUILD_EXAMPLES: also the example programs beside the tool" ON)
option(CANYON_BUILD_BENCHMARKS "Build canyon_bench (needs Google Benchmark)" ${_canyon_top})
option(CANYON_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(CANYON_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CANYON_BUILD_FUZZERS "Build the libFuzzer targets of the readers (clang only; tests/fuzz)" OFF)
option(CANYON_BUILD_PYTHON "Build the Python module canyon (pybind11; python/)" OFF)
if(CANYON_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CANYON_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

include(GNUInstallDirs)  # before the targets: their install interface uses CMAKE_INSTALL_INCLUDEDIR
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(canyonComponents)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CHOLMOD)   # the engine's sparse Cholesky; without it only the Eigen-only components exist
find_package(Threads)   # the assembly's worker thread
find_package(nlohmann_json 3 QUIET)  # only for methods/method_config_json.hpp (canyon::methods_json)
find_package(ZLIB QUIET)     # only for io_compressed/ (canyon::io_compressed: .gz and .xz inputs)
find_package(LibLZMA QUIET)

# The library in components a user can take one at a time (cmake/canyonComponents.cmake); each is
# an INTERFACE target canyon::<name> over the same include/ tree, bringing the components and
# packages its headers need and nothing else.
canyon_component(gnss PACKAGES "Eigen3 3.3 NO_MODULE" LINK Eigen3::Eigen)
canyon_component(pdr COMPONENTS gnss)
canyon_component(io COMPONENTS gnss pdr)
canyon_component(sim COMPONENTS gnss pdr io)
if(ZLIB_FOUND AND LibLZMA_FOUND)
  canyon_component(io_compressed COMPONENTS io PACKAGES ZLIB LibLZMA LINK ZLIB::ZLIB LibLZMA::LibLZMA)
endif()
if(CHOLMOD_FOUND AND Threads_FOUND)
  canyon_component(engine PACKAGES "Eigen3 3.3 NO_MODULE" CHOLMOD Threads
                   LINK Eigen3::Eigen CHOLMOD::CHOLMOD Threads::Threads)
  canyon_component(factors COMPONENTS engine gnss)
  canyon_component(methods COMPONENTS engine gnss pdr io factors)
  if(nlohmann_json_FOUND)
    canyon_component(methods_json COMPONENTS methods PACKAGES "nlohmann_json 3" LINK nlohmann_json::nlohmann_json)
  endif()
  # The aggregate: every component but the optional JSON configuration (include canyon/canyon.hpp).
  canyon_component(canyon COMPONENTS gnss pdr io sim engine factors methods)
else()
  message(STATUS "canyon: CHOLMOD or Threads not found: only the gnss, pdr, io and sim components are built")
  if(CANYON_BUILD_TESTS OR CANYON_BUILD_EXAMPLES OR CANYON_BUILD_BENCHMARKS OR CANYON_BUILD_FUZZERS)
    message(FATAL_ERROR "canyon's tests, examples, benchmarks and fuzzers need CHOLMOD (SuiteSparse) and Threads; "
                        "install them or configure with -DCANYON_BUILD_TESTS=OFF -DCANYON_BUILD_EXAMPLES=OFF "
                        "-DCANYON_BUILD_BENCHMARKS=OFF")
  endif()
endif()

# Flags for canyon's own programs (never forced on users of the INTERFACE targets).
add_library(canyon_dev_flags INTERFACE)
target_compile_options(canyon_dev_flags INTERFACE -Wall -Wextra -Wpedantic)
if(CANYON_WARNINGS_AS_ERRORS)
  target_compile_options(canyon_dev_flags INTERFACE -Werror)
endif()
if(CANYON_SANITIZE)
  target_compile_options(canyon_dev_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(canyon_dev_flags INTERFACE -fsanitize=address,undefined)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND _canyon_top)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CANYON_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

if(CANYON_BUILD_TESTS)
  enable_testing()  # before examples: ctest runs them too
endif()
# the methods compiled once for the tool, the tests and the Python module (examples/pipeline)
if((CANYON_BUILD_EXAMPLES OR CANYON_BUILD_TESTS OR CANYON_BUILD_PYTHON) AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/examples/pipeline/CMakeLists.txt")
  add_subdirectory(examples/pipeline)
endif()
# examples first: the tool's end-to-end tests (tests/tool) refer to its target
if(CANYON_BUILD_EXAMPLES AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt")
  add_subdirectory(examples)
endif()
if(CANYON_BUILD_PYTHON)  # before tests: tests/python refers to the module's target
  add_subdirectory(python)
endif()
if(CANYON_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(CANYON_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt")
  add_subdirectory(benchmarks)
endif()

# ---- installation: headers, one export per component and a relocatable package config ----
include(CMakePackageConfigHelpers)
install(DIRECTORY include/canyon DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
canyon_install_components(DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/canyon)
configure_package_config_file(cmake/canyonConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/canyonConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/canyon)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/canyonConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/canyonConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/canyonConfigVersion.cmake"
              cmake/FindCHOLMOD.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/canyon)
