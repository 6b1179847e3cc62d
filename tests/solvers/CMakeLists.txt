# SPDX-License-Identifier: MIT
canyon_add_test(solver_test solver_test.cpp marginals_test.cpp solver_safety_test.cpp)
