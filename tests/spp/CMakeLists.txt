# SPDX-License-Identifier: MIT
# Tests of canyon::gnss single-point positioning (include/canyon/gnss/spp.hpp) on the bundled static
# datasets and the GSDC 2021 Pixel 5 drive, plus spp_compare, the tool compare_rnx2rtkp.sh uses to put
# canyon's SPP side by side with RTKLIB's rnx2rtkp. The .xz observation files are decompressed once at
# configure time into the build tree (CANYON_SPP_XZ_DIR) with the system's xz.
set(CANYON_SPP_XZ_DIR "${CANYON_TEST_XZ_DIR}")
canyon_decompress_data(_spp_have_xz "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz" "nagoya-septentrio-static/rover.obs.xz")

canyon_add_test(spp_test spp_test.cpp dual_frequency_test.cpp weighting_test.cpp)
target_compile_definitions(spp_test PRIVATE CANYON_SPP_XZ_DIR="${CANYON_SPP_XZ_DIR}" CANYON_SPP_HAVE_XZ=${_spp_have_xz})

# Not a test: prints canyon's (and optionally rnx2rtkp's) statistics for one dataset.
add_executable(spp_compare spp_compare.cpp)
target_link_libraries(spp_compare PRIVATE canyon::canyon canyon_dev_flags canyon_test_flags)
target_include_directories(spp_compare PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(spp_compare PRIVATE CANYON_DATA_DIR="${CANYON_DATA_DIR}" CANYON_SPP_XZ_DIR="${CANYON_SPP_XZ_DIR}")
