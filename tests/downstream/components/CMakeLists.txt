# SPDX-License-Identifier: MIT
# A downstream project that takes only the Eigen-only components (gnss, pdr, io), the way a user
# who wants canyon's models or readers does: find_package(canyon COMPONENTS ...) from an install
# prefix, or add_subdirectory(<canyon source>) when CANYON_SOURCE_DIR is given. CHOLMOD, Threads
# and nlohmann-json are made unfindable, so the configure fails if any of these components needs
# them, and the build fails if any of their headers includes cholmod.h (its folder is on no include
# path, and the consumers #error if CHOLMOD's macros appear). CANYON_BAD_COMPONENT=<name> asks for
# a component canyon does not have, to check that find_package refuses it by name.
cmake_minimum_required(VERSION 3.16)
project(canyon_downstream_components LANGUAGES CXX)
set(CMAKE_DISABLE_FIND_PACKAGE_CHOLMOD ON)
set(CMAKE_DISABLE_FIND_PACKAGE_Threads ON)
set(CMAKE_DISABLE_FIND_PACKAGE_nlohmann_json ON)
include(${CMAKE_CURRENT_LIST_DIR}/../use_canyon.cmake)
use_canyon(COMPONENTS gnss io ${CANYON_BAD_COMPONENT})
foreach(t CHOLMOD::CHOLMOD Threads::Threads canyon::engine canyon::canyon)
  if(TARGET ${t})
    message(FATAL_ERROR "components gnss and io brought ${t}")
  endif()
endforeach()

# Every header of the component's folders, in one generated header per consumer, so a header
# added to gnss/, pdr/ or io/ is checked without being listed: gnss/ with canyon::gnss alone, and
# gnss/, pdr/ and io/ with canyon::io alone.
function(canyon_headers_of out)
  set(text "// every header of canyon/{${ARGN}}\n")
  foreach(folder IN LISTS ARGN)
    file(GLOB_RECURSE headers RELATIVE "${canyon_include_dir}" "${canyon_include_dir}/canyon/${folder}/*.hpp")
    if(NOT headers)
      message(FATAL_ERROR "no headers under ${canyon_include_dir}/canyon/${folder}")
    endif()
    foreach(h IN LISTS headers)
      string(APPEND text "#include <${h}>\n")
    endforeach()
  endforeach()
  file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/${out}" CONTENT "${text}")
endfunction()
canyon_headers_of(gnss_headers.hpp gnss)
canyon_headers_of(io_headers.hpp gnss pdr io)

add_executable(canyon_downstream_gnss gnss_only.cpp)
target_link_libraries(canyon_downstream_gnss PRIVATE canyon::gnss)
add_executable(canyon_downstream_io io_only.cpp)
target_link_libraries(canyon_downstream_io PRIVATE canyon::io)
foreach(t canyon_downstream_gnss canyon_downstream_io)
  target_include_directories(${t} PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
endforeach()
