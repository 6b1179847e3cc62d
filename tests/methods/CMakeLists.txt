# SPDX-License-Identifier: MIT
# EKF-PDR baseline (include/canyon/methods/ekf_pdr.hpp) on synthetic inputs; the streaming options;
# the method configuration and its JSON file; the integrity checks and the .pos quality flag.
canyon_add_test(ekf_test ekf_test.cpp streaming_options_test.cpp config_test.cpp integrity_test.cpp)
# The paper profile's factor set per method, on the bundled simulated campus walk.
canyon_add_test(paper_profile_test paper_profile_test.cpp)
target_link_libraries(paper_profile_test PRIVATE canyon_test_pipeline)
# The PDR calibration in the graph on a simulated walk with a wrong stride length (the whole chain).
canyon_add_test(pdr_calibration_sim_test pdr_calibration_sim_test.cpp)
target_link_libraries(pdr_calibration_sim_test PRIVATE canyon_test_pipeline)
# The receiver's own clock steering in the clock model, on a real phone log that steers.
canyon_add_test(clock_steering_test clock_steering_test.cpp)
target_link_libraries(clock_steering_test PRIVATE canyon_test_pipeline)
# The evaluation against truth (ENU errors, percentiles, vertical statistics, covariance consistency),
# the a-posteriori variance factor and the time-correlation inflation of the covariances.
canyon_add_test(evaluation_test evaluation_test.cpp covariance_test.cpp)
