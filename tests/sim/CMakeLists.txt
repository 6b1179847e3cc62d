# SPDX-License-Identifier: MIT
canyon_add_test(sim_test sim_test.cpp)
