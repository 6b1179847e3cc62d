# SPDX-License-Identifier: MIT
# One executable for the GNSS layer (time, satellites, frames, ephemerides, atmosphere,
# pseudorange and range models): the ctest names are the GoogleTest names, e.g. Ephemeris.*.
canyon_add_test(gnss_test time_test.cpp satellite_test.cpp frames_test.cpp ephemeris_test.cpp atmosphere_test.cpp
                pseudorange_model_test.cpp range_model_test.cpp)
