# SPDX-License-Identifier: MIT
canyon_add_test(core_test values_test.cpp noise_kernel_test.cpp factor_graph_test.cpp huge_page_allocator_test.cpp
                block_pool_test.cpp key_registry_test.cpp dynamic_factor_test.cpp
                ${PROJECT_SOURCE_DIR}/benchmarks/alloc_counter.cpp)
# The counting allocator replaces the global operator new/delete; compiled in the tests' unity unit,
# GCC would see those replacements inlined against the library's new-expressions and warn
# (-Wmismatched-new-delete). It stays a translation unit of its own.
set_source_files_properties(${PROJECT_SOURCE_DIR}/benchmarks/alloc_counter.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
