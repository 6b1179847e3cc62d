# SPDX-License-Identifier: MIT
# One executable for the PDR pipeline (components, synthetic walks, the real walk, IMU readers).
canyon_add_test(pdr_test components_test.cpp synthetic_test.cpp walk_test.cpp readers_test.cpp imu_plausibility_test.cpp
                attitude_test.cpp heading_real_test.cpp)
