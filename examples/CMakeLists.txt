# SPDX-License-Identifier: MIT
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# the HTML report of `canyon compare` / `canyon report` (report/, the tool's own: not installed)
add_subdirectory(report)
add_executable(canyon_tool canyon_tool.cpp)
set_target_properties(canyon_tool PROPERTIES OUTPUT_NAME canyon)
# `canyon --version` prints the project version
target_compile_definitions(canyon_tool PRIVATE CANYON_VERSION="${PROJECT_VERSION}")
target_link_libraries(canyon_tool PRIVATE canyon::canyon canyon_report canyon_dev_flags CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS canyon_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
