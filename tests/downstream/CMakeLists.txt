# SPDX-License-Identifier: MIT
# A tiny project that uses canyon the way users do: find_package(canyon) from an install prefix,
# or add_subdirectory(<canyon source>) when CANYON_SOURCE_DIR is given.
cmake_minimum_required(VERSION 3.16)
project(canyon_downstream LANGUAGES CXX)
include(${CMAKE_CURRENT_LIST_DIR}/use_canyon.cmake)
use_canyon()
add_executable(canyon_downstream main.cpp)
target_link_libraries(canyon_downstream PRIVATE canyon::canyon)
