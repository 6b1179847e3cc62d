# SPDX-License-Identifier: MIT
canyon_add_test(linear_test block_cholesky_test.cpp)
