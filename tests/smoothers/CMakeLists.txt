# SPDX-License-Identifier: MIT
canyon_add_test(smoother_test elimination_tree_test.cpp incremental_smoother_test.cpp fixed_lag_smoother_test.cpp)
