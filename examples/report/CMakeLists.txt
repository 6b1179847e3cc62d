# SPDX-License-Identifier: MIT
# canyon_report: the HTML report of `canyon compare` / `canyon report DIR`, part of the tool (not
# installed with the library). Each asset in assets/ becomes a header in the build tree,
# report_assets/<name>_<ext>.hpp (embed_asset.cmake), regenerated whenever the asset changes.
set(_asset_headers "")
function(canyon_embed_report_asset asset symbol)
  string(REPLACE "." "_" _stem "${asset}")
  set(_header "${CMAKE_CURRENT_BINARY_DIR}/report_assets/${_stem}.hpp")
  add_custom_command(
    OUTPUT "${_header}"
    COMMAND "${CMAKE_COMMAND}" "-DASSET=${CMAKE_CURRENT_SOURCE_DIR}/assets/${asset}" "-DHEADER=${_header}"
            "-DSYMBOL=${symbol}" -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.cmake"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/assets/${asset}" "${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.cmake"
    COMMENT "Embedding report asset ${asset}"
    VERBATIM)
  set(_asset_headers ${_asset_headers} "${_header}" PARENT_SCOPE)
endfunction()
canyon_embed_report_asset(report.html kReportHtml)
canyon_embed_report_asset(report.css kReportCss)
canyon_embed_report_asset(report.js kReportJs)
canyon_embed_report_asset(report_panels.js kReportPanelsJs)

add_library(canyon_report STATIC read.cpp read_extra.cpp render.cpp page_data.cpp calibration_chart.cpp text.cpp ${_asset_headers})
# "report/report.hpp" from examples/, "report_assets/..." from the build tree
target_include_directories(canyon_report PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/.." PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(canyon_report PUBLIC canyon::canyon PRIVATE canyon_dev_flags nlohmann_json::nlohmann_json)
