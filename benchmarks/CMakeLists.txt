# SPDX-License-Identifier: MIT
find_package(benchmark REQUIRED)
find_package(Ceres QUIET)

add_executable(canyon_bench solver_bench.cpp ceres_bench.cpp gnss_graph_bench.cpp smoother_gnss_bench.cpp gnss_bench.cpp smoother_bench.cpp alloc_counter.cpp)
# the smoother benchmarks share the streaming problem of the smoother tests
target_include_directories(canyon_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(canyon_bench PRIVATE CANYON_DATA_DIR="${CANYON_DATA_DIR}")
target_link_libraries(canyon_bench PRIVATE canyon::canyon canyon_dev_flags benchmark::benchmark)
if(Ceres_FOUND)
  message(STATUS "canyon_bench: Ceres ${Ceres_VERSION} found, ceres_solve/* benchmarks enabled")
  target_link_libraries(canyon_bench PRIVATE Ceres::ceres)
  target_compile_definitions(canyon_bench PRIVATE CANYON_HAVE_CERES)
else()
  message(STATUS "canyon_bench: Ceres not found, ceres_solve/* benchmarks disabled")
endif()
