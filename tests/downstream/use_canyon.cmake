# SPDX-License-Identifier: MIT
# What the downstream consumers share: canyon by add_subdirectory(<canyon source>) when
# CANYON_SOURCE_DIR is given (tests, examples and benchmarks off), else find_package(canyon 0.1)
# with the arguments given (e.g. COMPONENTS gnss io). Sets canyon_include_dir.
macro(use_canyon)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(CANYON_SOURCE_DIR)
    set(CANYON_BUILD_TESTS OFF CACHE BOOL "" FORCE)
    set(CANYON_BUILD_EXAMPLES OFF CACHE BOOL "" FORCE)
    set(CANYON_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
    add_subdirectory(${CANYON_SOURCE_DIR} canyon)
    set(canyon_include_dir "${CANYON_SOURCE_DIR}/include")
  else()
    find_package(canyon 0.1 REQUIRED ${ARGN})
    get_target_property(canyon_include_dir canyon::gnss INTERFACE_INCLUDE_DIRECTORIES)
  endif()
endmacro()
