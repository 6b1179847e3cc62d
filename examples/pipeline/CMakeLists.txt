# SPDX-License-Identifier: MIT
# canyon_pipeline: the whole-method entry points (compiled_pipeline.hpp) compiled once for the tool,
# the tests and the Python module, each of which would otherwise compile every method again. Not
# installed: a user's program includes the library headers. Position-independent, so that a shared
# module (the Python one) can link it.
add_library(canyon_pipeline STATIC compiled_pipeline.cpp)
target_link_libraries(canyon_pipeline PUBLIC canyon::canyon PRIVATE canyon_dev_flags)
target_include_directories(canyon_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)  # <pipeline/compiled_pipeline.hpp>
set_target_properties(canyon_pipeline PROPERTIES POSITION_INDEPENDENT_CODE ON)
