# SPDX-License-Identifier: MIT
# EKF-PDR baseline (include/canyon/methods/ekf_pdr.hpp) on synthetic inputs; the streaming options.
canyon_add_test(ekf_test ekf_test.cpp streaming_options_test.cpp)
