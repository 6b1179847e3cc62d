# SPDX-License-Identifier: MIT
# Degenerate inputs (docs/reliability.md, "Degenerate inputs"): through the library API, and end to
# end through `canyon run` when the tool is built.
canyon_add_test(degenerate_test degenerate_test.cpp)
target_link_libraries(degenerate_test PRIVATE canyon_pipeline)
# The Pixel 5 drive (decompressed at configure time, tests/CMakeLists.txt) for the time-shift case.
canyon_decompress_data(_degenerate_have_xz "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz")
if(_degenerate_have_xz)
  target_compile_definitions(degenerate_test PRIVATE CANYON_PIXEL5_OBS="${CANYON_TEST_XZ_DIR}/Pixel5_GnssLog.21o")
endif()
if(TARGET canyon_tool)
  foreach(_case few_satellites clock_reset gaps_duplicates_order cut_and_absurd nav_coverage imu_clock integrity_config
          time_shift imu_plausibility reader_integrity)
    add_test(NAME degenerate.tool.${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/degenerate_tool.sh ${_case} $<TARGET_FILE:canyon_tool>
                     ${CANYON_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out_${_case} ${CANYON_TEST_XZ_DIR}/Pixel5_GnssLog.21o)
    set_tests_properties(degenerate.tool.${_case} PROPERTIES TIMEOUT 300)
  endforeach()
endif()
