# SPDX-License-Identifier: MIT
# One executable for the PDR pipeline (components, synthetic walks, the real walk, IMU readers,
# attitude filter and headings, stationarity and gait rules, step counts on the Oxford step-counter
# recordings).
canyon_decompress_data(_pdr_have_oxford
  "oxford-step-counter/user1_hand_1506421989895.csv.xz" "oxford-step-counter/user2_hand_1506421987098.csv.xz"
  "oxford-step-counter/user1_frontpocket_1506422223341.csv.xz" "oxford-step-counter/user2_frontpocket_1506422217391.csv.xz"
  "oxford-step-counter/user1_backpocket_1506422470497.csv.xz" "oxford-step-counter/user2_backpocket_1506422483834.csv.xz")
canyon_add_test(pdr_test components_test.cpp synthetic_test.cpp walk_test.cpp readers_test.cpp imu_plausibility_test.cpp
                attitude_test.cpp heading_real_test.cpp stationarity_test.cpp steps_real_test.cpp)
target_compile_definitions(pdr_test PRIVATE CANYON_PDR_XZ_DIR="${CANYON_TEST_XZ_DIR}" CANYON_PDR_HAVE_OXFORD=${_pdr_have_oxford})
