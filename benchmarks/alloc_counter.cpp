// SPDX-License-Identifier: MIT
#include "alloc_counter.hpp"

#include <new>

#include <SuiteSparse_config.h>

void* operator new(std::size_t n) {
  canyon::bench::allocation_count().fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  canyon::bench::allocation_count().fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {
void* counting_malloc(std::size_t n) {
  canyon::bench::allocation_count().fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n);
}
void* counting_calloc(std::size_t n, std::size_t s) {
  canyon::bench::allocation_count().fetch_add(1, std::memory_order_relaxed);
  return std::calloc(n, s);
}
void* counting_realloc(void* p, std::size_t n) {
  canyon::bench::allocation_count().fetch_add(1, std::memory_order_relaxed);
  return std::realloc(p, n);
}
}  // namespace

void canyon::bench::install_suitesparse_counter() {
  SuiteSparse_config.malloc_func = counting_malloc;
  SuiteSparse_config.calloc_func = counting_calloc;
  SuiteSparse_config.realloc_func = counting_realloc;
  SuiteSparse_config.free_func = std::free;
}
