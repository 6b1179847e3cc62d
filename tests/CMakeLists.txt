# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# canyon_add_test(<name> <sources...>): one GoogleTest executable, its tests registered with ctest.
# Tests find bundled data through CANYON_DATA_DIR and shared test helpers under tests/support.
# The sources of one executable are compiled as one translation unit (a unity build): canyon is
# header-only, so every test file that runs the optimizer, a reader or a method compiles that code
# again; one unit per executable compiles it once. Measured with clang 14, -O1 -g1, ASan +
# UBSan, CPU seconds of the compiler): core_test 73.6 s as 3 units -> 40.0 s as one, smoother_test
# 168.9 s as 2 units -> 70.8 s as one. Test files must therefore not define the same helper twice.
# Test code is compiled at -O2 where the build type asks for -O3 (Release): the same code paths and
# results (no -ffast-math), 22 % less compile time (tests/support/compiled_pipeline.cpp with gcc 12:
# 77.5 s against 99.9 s), which CI's budget needs. The tool and the benchmarks keep the build type's
# flags; the sanitizer build (-O1) is left as it is.
add_library(canyon_test_flags INTERFACE)
if(CMAKE_CXX_FLAGS_RELEASE MATCHES "-O3")
  target_compile_options(canyon_test_flags INTERFACE $<$<CONFIG:Release>:-O2>)
endif()

function(canyon_add_test name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(${name} PRIVATE canyon::canyon canyon_dev_flags canyon_test_flags GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE CANYON_DATA_DIR="${CANYON_DATA_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# The whole-method entry points (methods::run_method, prepare_input, run_streaming) compiled once for
# the executables that run them: canyon_pipeline (examples/pipeline, shared with the tool), called
# through tests/support/compiled_pipeline.hpp.

# Bundled data kept .xz to stay small are decompressed once, at configure time, into one folder of
# the build tree that every test shares (CANYON_TEST_XZ_DIR). canyon_decompress_data(<have_var>
# <files relative to data/...>) sets <have_var> to 1 when all of them are there.
find_program(CANYON_XZ xz)
set(CANYON_TEST_XZ_DIR "${CMAKE_CURRENT_BINARY_DIR}/data")
file(MAKE_DIRECTORY "${CANYON_TEST_XZ_DIR}")
function(canyon_decompress_data have_var)
  set(_have 1)
  foreach(_f ${ARGN})
    string(REGEX REPLACE "\\.xz$" "" _plain "${_f}")
    get_filename_component(_plain_name "${_plain}" NAME)
    set(_out "${CANYON_TEST_XZ_DIR}/${_plain_name}")
    if(CANYON_XZ AND NOT EXISTS "${_out}")
      execute_process(COMMAND "${CANYON_XZ}" -dc "${CANYON_DATA_DIR}/${_f}" OUTPUT_FILE "${_out}" RESULT_VARIABLE _rc)
      if(NOT _rc EQUAL 0)
        file(REMOVE "${_out}")
        message(WARNING "canyon tests: could not decompress ${_f}")
      endif()
    endif()
    if(NOT EXISTS "${_out}")
      set(_have 0)
    endif()
  endforeach()
  set(${have_var} ${_have} PARENT_SCOPE)
endfunction()

# One folder per layer; each folder's CMakeLists.txt adds its tests.
foreach(area core linear solvers smoothers gnss io pdr factors spp sim methods tool report fuzz degenerate berlin python)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()

# The size limits of include/ (no header over 500 lines, no function over 100) hold, or the
# exception is listed with its reason in scripts/size-exceptions.txt.
add_test(NAME repo.sizes COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/sizes.sh")
