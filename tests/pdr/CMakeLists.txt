# SPDX-License-Identifier: MIT
canyon_add_test(pdr_components_test components_test.cpp)
canyon_add_test(pdr_synthetic_test synthetic_test.cpp)
canyon_add_test(pdr_walk_test walk_test.cpp)
canyon_add_test(pdr_readers_test readers_test.cpp)
add_executable(pdr_walk_explore walk_explore.cpp)
target_link_libraries(pdr_walk_explore PRIVATE canyon::canyon)
target_compile_definitions(pdr_walk_explore PRIVATE CANYON_DATA_DIR="${CANYON_DATA_DIR}")
