// SPDX-License-Identifier: MIT
#pragma once
// Counts heap allocations made through operator new and through SuiteSparse (CHOLMOD allocates
// with SuiteSparse_config.malloc_func), so benchmarks can show that an iteration allocates nothing.

#include <atomic>
#include <cstddef>
#include <cstdlib>

namespace canyon::bench {
inline std::atomic<long>& allocation_count() {
  static std::atomic<long> n{0};
  return n;
}
void install_suitesparse_counter();
}  // namespace canyon::bench
