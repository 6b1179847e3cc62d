# SPDX-License-Identifier: MIT
# End-to-end tests of the canyon tool on the bundled data (simulated scenarios and the GSDC Pixel 5
# drive; the Pixel 5 RINEX is decompressed at configure time by tests/io).
if(TARGET canyon_tool)
  set(_pixel5 "${CMAKE_BINARY_DIR}/tests/io/data/Pixel5_GnssLog.21o")
  foreach(_case paper_findings_dense_urban paper_findings_campus pixel5_real_drive run_outputs bad_input)
    add_test(NAME tool.${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tool_test.sh ${_case} $<TARGET_FILE:canyon_tool> ${CANYON_DATA_DIR}
                     ${_pixel5} ${CMAKE_CURRENT_BINARY_DIR}/out_${_case})
    set_tests_properties(tool.${_case} PROPERTIES TIMEOUT 600)
  endforeach()
endif()
