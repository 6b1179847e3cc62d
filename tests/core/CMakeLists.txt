# SPDX-License-Identifier: MIT
canyon_add_test(core_test values_test.cpp noise_kernel_test.cpp factor_graph_test.cpp)
canyon_add_test(solver_test solver_test.cpp marginals_test.cpp dynamic_factor_test.cpp solver_safety_test.cpp
                block_cholesky_test.cpp
                ${PROJECT_SOURCE_DIR}/benchmarks/alloc_counter.cpp)
