# SPDX-License-Identifier: MIT
# smartLoc Berlin Potsdamer Platz (data/smartloc-berlin): the reader's tests on hand-written text and on
# the bundled drive, and the end-to-end check of the canyon tool on the drive (berlin_tool_test.sh:
# FGO and FGO-CV beat WLS in horizontal RMSE and MAX, bounds in docs/results.md).
canyon_decompress_data(_berlin_have_xz "smartloc-berlin/Berlin_Potsdamer_Platz_Input.txt.xz"
                       "smartloc-berlin/Berlin_Potsdamer_Platz_GT.txt.xz")
canyon_add_test(berlin_smartloc_test smartloc_test.cpp)
target_link_libraries(berlin_smartloc_test PRIVATE canyon_pipeline)
target_compile_definitions(berlin_smartloc_test PRIVATE CANYON_BERLIN_XZ_DIR="${CANYON_TEST_XZ_DIR}"
                           CANYON_BERLIN_HAVE_XZ=${_berlin_have_xz})
if(TARGET canyon_tool AND _berlin_have_xz)
  add_test(NAME berlin.tool_compare
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/berlin_tool_test.sh $<TARGET_FILE:canyon_tool>
                   ${CANYON_TEST_XZ_DIR}/Berlin_Potsdamer_Platz_Input.txt ${CANYON_TEST_XZ_DIR}/Berlin_Potsdamer_Platz_GT.txt
                   ${CMAKE_CURRENT_BINARY_DIR}/out)
  set_tests_properties(berlin.tool_compare PROPERTIES TIMEOUT 300)
endif()
