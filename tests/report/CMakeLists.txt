# SPDX-License-Identifier: MIT
# Tests of the tool's HTML report (examples/report, the page of `canyon compare`); the browser part
# needs Debian's `chromium` (scripts/install-deps.sh) and is skipped without it. The report is built
# with the tool, so these tests need CANYON_BUILD_EXAMPLES.
if(TARGET canyon_report AND TARGET canyon_tool)
  find_package(nlohmann_json 3 REQUIRED)
  canyon_add_test(report_test report_test.cpp)
  target_link_libraries(report_test PRIVATE canyon_report nlohmann_json::nlohmann_json)
  # one test runs `canyon compare` on the bundled campus scenario
  target_compile_definitions(report_test PRIVATE CANYON_TOOL_PATH="$<TARGET_FILE:canyon_tool>")
  add_dependencies(report_test canyon_tool)
  # one test compares the page with the asset files
  target_compile_definitions(report_test PRIVATE CANYON_REPORT_ASSET_DIR="${PROJECT_SOURCE_DIR}/examples/report/assets")
endif()
