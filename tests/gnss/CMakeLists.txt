# SPDX-License-Identifier: MIT
# One executable for the GNSS layer (time, satellites, frames, ephemerides, atmosphere,
# pseudorange and range models): the ctest names are the GoogleTest names, e.g. Ephemeris.*.
canyon_add_test(gnss_test time_test.cpp satellite_test.cpp frames_test.cpp ephemeris_test.cpp atmosphere_test.cpp
                pseudorange_model_test.cpp range_model_test.cpp carrier_continuity_test.cpp)
# The carrier-continuity test reads the Pixel 5 drive (decompressed at configure time, tests/CMakeLists.txt).
canyon_decompress_data(_gnss_have_xz "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz")
if(_gnss_have_xz)
  target_compile_definitions(gnss_test PRIVATE CANYON_GNSS_PIXEL5_OBS="${CANYON_TEST_XZ_DIR}/Pixel5_GnssLog.21o")
endif()
