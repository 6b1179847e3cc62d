# SPDX-License-Identifier: MIT
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# the HTML report of `canyon compare` / `canyon report` (report/, the tool's own: not installed)
add_subdirectory(report)
if(NOT TARGET canyon::io_compressed)
  message(FATAL_ERROR "the canyon tool reads .gz and .xz inputs: it needs zlib and liblzma "
                      "(Debian: zlib1g-dev liblzma-dev), or configure with -DCANYON_BUILD_EXAMPLES=OFF")
endif()
add_executable(canyon_tool canyon_tool.cpp)
set_target_properties(canyon_tool PROPERTIES OUTPUT_NAME canyon)
# `canyon --version` prints the project version
target_compile_definitions(canyon_tool PRIVATE CANYON_VERSION="${PROJECT_VERSION}")
target_link_libraries(canyon_tool PRIVATE canyon::canyon canyon::io_compressed canyon_pipeline canyon_report canyon_dev_flags CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS canyon_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(NOT CANYON_BUILD_EXAMPLE_PROGRAMS)
  return()
endif()
# Small programs a user can copy, each on the component it needs; ctest runs them (on bundled data).
function(canyon_example name component)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE canyon::${component} canyon_dev_flags)
  if(CANYON_BUILD_TESTS)
    add_test(NAME example_${name} COMMAND ${name} ${ARGN})
  endif()
endfunction()
canyon_example(custom_factor engine)
canyon_example(incremental_stream factors)
# a GNSS graph by hand with only the headers it uses (its compile cost: docs/benchmarks.md)
canyon_example(gnss_graph factors)
# the simulated campus walk: docs/results.md gives FGO-PDR-CV-SMM a horizontal RMSE of 3.18 m on it
canyon_example(fgo_from_gnss_logger canyon "${CANYON_DATA_DIR}/sim/campus/gnss_log.txt"
  "${CANYON_DATA_DIR}/nagoya-septentrio-static/base.nav" "${CANYON_DATA_DIR}/sim/campus/truth.csv" 3.5)
