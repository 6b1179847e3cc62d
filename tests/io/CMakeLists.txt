# SPDX-License-Identifier: MIT
canyon_add_test(io_csv_test csv_test.cpp)
