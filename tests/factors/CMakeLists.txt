# SPDX-License-Identifier: MIT
# factor_jacobian_test.cpp comes last in the unity unit: its using-directives then reach no other file.
canyon_add_test(factors_test factors_test.cpp pdr_calibration_test.cpp tdcp_factor_test.cpp factor_jacobian_test.cpp)
# The typed suite scans the library's headers for factor classes it does not list.
target_compile_definitions(factors_test PRIVATE CANYON_INCLUDE_DIR="${PROJECT_SOURCE_DIR}/include")
