# SPDX-License-Identifier: MIT
canyon_add_test(factors_test factors_test.cpp pdr_calibration_test.cpp)
