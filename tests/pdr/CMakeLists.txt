# SPDX-License-Identifier: MIT
canyon_add_test(pdr_components_test components_test.cpp)
canyon_add_test(pdr_synthetic_test synthetic_test.cpp)
canyon_add_test(pdr_walk_test walk_test.cpp)
canyon_add_test(pdr_readers_test readers_test.cpp)
