# SPDX-License-Identifier: MIT
# A tiny project that uses canyon the way users do: find_package(canyon) from an install prefix,
# or add_subdirectory(<canyon source>) when CANYON_SOURCE_DIR is given.
cmake_minimum_required(VERSION 3.16)
project(canyon_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(CANYON_SOURCE_DIR)
  set(CANYON_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(CANYON_BUILD_EXAMPLES OFF CACHE BOOL "" FORCE)
  set(CANYON_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
  add_subdirectory(${CANYON_SOURCE_DIR} canyon)
else()
  find_package(canyon 0.1 REQUIRED)
endif()
add_executable(canyon_downstream main.cpp)
target_link_libraries(canyon_downstream PRIVATE canyon::canyon)
