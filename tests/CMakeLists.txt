# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# canyon_add_test(<name> <sources...>): one GoogleTest executable, its tests registered with ctest.
# Tests find bundled data through CANYON_DATA_DIR and shared test helpers under tests/support.
function(canyon_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE canyon::canyon canyon_dev_flags GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE CANYON_DATA_DIR="${CANYON_DATA_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# One folder per layer; each folder's CMakeLists.txt adds its tests.
foreach(area core linear solvers smoothers gnss io pdr factors spp sim methods tool report)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()
