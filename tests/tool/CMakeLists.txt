# SPDX-License-Identifier: MIT
# End-to-end tests of the canyon tool on the bundled data (simulated scenarios and the GSDC Pixel 5
# drive; the Pixel 5 RINEX is decompressed at configure time, tests/CMakeLists.txt).
# Safe output files, unreadable inputs, control characters in messages (library level).
canyon_add_test(output_file_test output_file_test.cpp)
# gzip/xz text by content (canyon::io_compressed), when zlib and liblzma were found
if(TARGET canyon::io_compressed)
  canyon_add_test(compressed_text_test compressed_text_test.cpp)
  target_link_libraries(compressed_text_test PRIVATE canyon::io_compressed)
endif()
if(TARGET canyon_tool)
  canyon_decompress_data(_tool_have_xz "gsdc2021-pixel5/Pixel5_GnssLog.21o.xz")
  set(_pixel5 "${CANYON_TEST_XZ_DIR}/Pixel5_GnssLog.21o")
  foreach(_case paper_findings_dense_urban paper_findings_campus pixel5_real_drive pixel5_tdcp run_outputs pdr_calibration
                bad_input compare_no_truth)
    add_test(NAME tool.${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tool_test.sh ${_case} $<TARGET_FILE:canyon_tool> ${CANYON_DATA_DIR}
                     ${_pixel5} ${CMAKE_CURRENT_BINARY_DIR}/out_${_case})
    set_tests_properties(tool.${_case} PROPERTIES TIMEOUT 600 COST 50)
  endforeach()
  # canyon run --stream (incremental and fixed-lag smoothers)
  foreach(_case dense_urban_incremental dense_urban_fixed_lag pixel5_incremental bad_input)
    add_test(NAME tool.stream_${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream_test.sh ${_case} $<TARGET_FILE:canyon_tool> ${CANYON_DATA_DIR}
                     ${_pixel5} ${CMAKE_CURRENT_BINARY_DIR}/out_stream_${_case})
    set_tests_properties(tool.stream_${_case} PROPERTIES TIMEOUT 600 COST 50)
  endforeach()
  # data safety: inputs never overwritten, outputs checked first, devices/FIFOs/links, names, messages
  foreach(_case overwrite_inputs special_outputs output_options method_names simulate_args messages stream_lag)
    add_test(NAME tool.safety_${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/safety_test.sh ${_case} $<TARGET_FILE:canyon_tool> ${CANYON_DATA_DIR}
                     ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out_safety_${_case})
    set_tests_properties(tool.safety_${_case} PROPERTIES TIMEOUT 300)
  endforeach()
  # inputs: gzip/xz by content, refused compressions, --gsdc, the time window, --out/--format/--method,
  # systems without ephemerides named
  foreach(_case compressed compressed_errors gsdc time_window out_options ephemeris_coverage)
    add_test(NAME tool.inputs_${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/inputs_test.sh ${_case} $<TARGET_FILE:canyon_tool> ${CANYON_DATA_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/out_inputs_${_case})
    set_tests_properties(tool.inputs_${_case} PROPERTIES TIMEOUT 600 COST 20)
  endforeach()
  # track formats read back by independent programs: RTKLIB pos2kml, gpsbabel (KML, GPX, NMEA), xmllint;
  # exit 77 (skipped) where one is not installed
  foreach(_case pos2kml kml gpx nmea segments)
    add_test(NAME tool.track_formats_${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track_formats_test.sh ${_case} $<TARGET_FILE:canyon_tool>
                     ${CANYON_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out_track_formats_${_case} ${_pixel5})
    set_tests_properties(tool.track_formats_${_case} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  endforeach()
  # canyon pdr and canyon simulate --replay-imu; compare on the bundled replay scenarios (data/sim/replay-*)
  canyon_add_test(pdr_tool_test pdr_tool_test.cpp)
  target_compile_definitions(pdr_tool_test PRIVATE CANYON_TOOL_PATH="$<TARGET_FILE:canyon_tool>")
  add_dependencies(pdr_tool_test canyon_tool)
  foreach(_case pdr_output pdr_errors replay_regenerates replay_compare_dense_urban replay_compare_campus replay_inputs
                replay_errors)
    add_test(NAME tool.${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.sh ${_case} $<TARGET_FILE:canyon_tool> ${CANYON_DATA_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/out_${_case})
    set_tests_properties(tool.${_case} PROPERTIES TIMEOUT 600 COST 20)
  endforeach()
  # ctest -j2 starts the costliest tests first; without this a fresh build (no cost data yet) could
  # start the longest test, the Pixel 5 streaming run, last and leave one core idle while it runs.
  set_tests_properties(tool.stream_pixel5_incremental PROPERTIES COST 500)
  # Under the sanitizers the Pixel 5 streaming run skips its batch-LM comparison (--check-batch, 500 LM
  # iterations over 1985 epochs: about three quarters of the test, 80 s under ASan), which the normal
  # build checks; the streaming path itself still runs sanitized.
  if(CANYON_SANITIZE)
    set_tests_properties(tool.stream_pixel5_incremental PROPERTIES ENVIRONMENT CANYON_SANITIZED=1)
  endif()
endif()
