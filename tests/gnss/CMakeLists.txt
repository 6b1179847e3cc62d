# SPDX-License-Identifier: MIT
canyon_add_test(gnss_time_test time_test.cpp)
canyon_add_test(gnss_satellite_test satellite_test.cpp)
canyon_add_test(gnss_frames_test frames_test.cpp)
canyon_add_test(gnss_ephemeris_test ephemeris_test.cpp)
canyon_add_test(gnss_atmosphere_test atmosphere_test.cpp)
canyon_add_test(gnss_rinex_nav_test rinex_nav_test.cpp)
canyon_add_test(gnss_sp3_test sp3_test.cpp)
