# SPDX-License-Identifier: MIT
# EKF-PDR baseline (include/canyon/methods/ekf_pdr.hpp) on synthetic inputs; the streaming options;
# the method configuration and its JSON file; the integrity checks and the .pos quality flag; the
# TDCP factors of a method on a hand-built input.
canyon_add_test(ekf_test ekf_test.cpp streaming_options_test.cpp config_test.cpp integrity_test.cpp tdcp_factors_test.cpp)
# its FGO and streaming runs of the PDR calibration call canyon_pipeline (tests/support/compiled_pipeline.hpp)
target_link_libraries(ekf_test PRIVATE canyon_pipeline)
# The whole-method tests on bundled recordings, one executable (one unity unit: the methods are
# compiled once for all of them, canyon_pipeline): the paper profile's factor set per method on
# the simulated campus walk; the PDR calibration in the graph on a simulated walk with a wrong stride
# length; the receiver's own clock steering on a real phone log that steers; Residuals::records
# (epoch and satellite of every residual) of each kind of method.
canyon_add_test(methods_pipeline_test paper_profile_test.cpp pdr_calibration_sim_test.cpp clock_steering_test.cpp
                residual_records_test.cpp)
target_link_libraries(methods_pipeline_test PRIVATE canyon_pipeline)
# The track writers for other tools (methods/track_export.hpp): .pos read back, KML/GPX segments, NMEA.
canyon_add_test(track_export_test track_export_test.cpp)
# The evaluation against truth (ENU errors, percentiles, vertical statistics, covariance consistency),
# the a-posteriori variance factor and the time-correlation inflation of the covariances.
canyon_add_test(evaluation_test evaluation_test.cpp covariance_test.cpp)
