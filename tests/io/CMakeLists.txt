# SPDX-License-Identifier: MIT
# Tests of canyon::io readers. Some bundled data are kept .xz to stay small; they are decompressed
# once at configure time into the build tree (CANYON_IO_XZ_DIR) with the system's xz.
set(CANYON_IO_XZ_DIR "${CANYON_TEST_XZ_DIR}")
canyon_decompress_data(_io_have_xz "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz" "nagoya-septentrio-static/rover.obs.xz"
                       "smartloc-berlin/Berlin_Potsdamer_Platz_Input.txt.xz")

# One executable for the readers and writers of io/ (CSV, RINEX obs and nav, SP3, GnssLogger, GSDC,
# robustness).
canyon_add_test(io_test csv_test.cpp rinex_obs_test.cpp android_gnss_logger_test.cpp gsdc_test.cpp robustness_test.cpp
                rinex_obs_cut_test.cpp smartloc_integrity_test.cpp android_integrity_test.cpp imu_csv_test.cpp
                reader_parts_test.cpp rinex_nav_test.cpp sp3_test.cpp)
target_compile_definitions(io_test PRIVATE CANYON_IO_XZ_DIR="${CANYON_IO_XZ_DIR}" CANYON_IO_HAVE_XZ=${_io_have_xz})
