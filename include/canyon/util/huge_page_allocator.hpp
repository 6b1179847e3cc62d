// SPDX-License-Identifier: MIT
#pragma once
// An allocator for the large arrays that grow for the life of a stream (the factor stores of a
// FactorGraph held by an incremental smoother): blocks of 2 MiB and more are mapped on their own,
// 2 MiB aligned, and advised as transparent huge pages (Linux madvise(MADV_HUGEPAGE)), so that the
// kernel backs them with 2 MiB pages where it can. Smaller blocks, other systems, builds under
// AddressSanitizer (which must see every block) and builds with CANYON_NO_HUGE_PAGES defined use plain
// operator new.
//
// Why: a growing std::vector touches fresh memory page by page, and each first touch of a 4 KiB page
// is a page fault. On the 2-core VM this library is developed on a fault costs about 5 µs (perf
// stat: 94 000 faults and ~0.5 s of a 2.3 s run of 20 000 smoother updates); the factor stores'
// growth was half of the faults of an update, and the huge-page mapping removes almost all of them
// (docs/smoothers.md, "Page faults"). With transparent huge pages set to "never" the advice is
// ignored and the behaviour is that of 4 KiB pages.
//
// The price: the first touch of a huge page zeroes 2 MiB at once, from a fraction of a millisecond
// to a few (the most on a virtual machine's never-touched memory), in whichever update touches it. Mappings made inside a PrefaultScope are touched when they are made
// (IncrementalSmoother::reserve), so that cost moves out of the stream.

#include <cstddef>
#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

// CANYON_MEMORY_SANITIZED: built with AddressSanitizer or MemorySanitizer (gcc or clang), which must
// see every block allocated (also used by util/block_pool.hpp).
#if defined(__SANITIZE_ADDRESS__)
#define CANYON_MEMORY_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define CANYON_MEMORY_SANITIZED 1
#endif
#endif

#if defined(CANYON_NO_HUGE_PAGES) || defined(CANYON_MEMORY_SANITIZED)  // CANYON_NO_HUGE_PAGES: the user's switch
#define CANYON_HUGE_PAGES_OFF 1
#endif

namespace canyon {

namespace detail {
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

/// Whether mappings made now are touched at once (PrefaultScope), per thread.
inline bool& prefault_mappings() noexcept {
  thread_local bool on = false;
  return on;
}

/// Writes one byte of every 4 KiB page of [p, p + len), so each page (each huge page, where the
/// kernel gives one) is faulted in now.
inline void touch_pages(void* p, std::size_t len) noexcept {
  volatile char* c = static_cast<char*>(p);
  for (std::size_t o = 0; o < len; o += 4096) c[o] = 0;
}

#if defined(__linux__) && !defined(CANYON_HUGE_PAGES_OFF)
inline constexpr bool kHugePagesAvailable = true;
/// Bytes actually mapped for a request of `bytes` (a multiple of the huge-page size).
inline std::size_t huge_mapping_size(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

inline void* huge_map(std::size_t bytes) {
  const std::size_t len = huge_mapping_size(bytes);
  // Map one huge page more than needed and trim both ends to a 2 MiB-aligned range: the kernel only
  // uses a huge page for an aligned 2 MiB range.
  void* raw = ::mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto base = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (base + kHugePage - 1) & ~(kHugePage - 1);
  if (aligned > base) ::munmap(raw, aligned - base);
  const std::uintptr_t end = base + len + kHugePage;
  if (end > aligned + len) ::munmap(reinterpret_cast<void*>(aligned + len), end - (aligned + len));
  void* p = reinterpret_cast<void*>(aligned);
#if defined(MADV_HUGEPAGE)
  ::madvise(p, len, MADV_HUGEPAGE);  // advice only: without THP the mapping works with 4 KiB pages
#endif
  if (prefault_mappings()) touch_pages(p, len);
  return p;
}
inline void huge_unmap(void* p, std::size_t bytes) { ::munmap(p, huge_mapping_size(bytes)); }
#else
inline constexpr bool kHugePagesAvailable = false;
inline void* huge_map(std::size_t) { throw std::bad_alloc(); }
inline void huge_unmap(void*, std::size_t) {}
#endif
/// While one lives, the huge-page mappings this thread makes (HugePageAllocator, BlockPool slabs)
/// are faulted in as they are made. Scopes nest.
class PrefaultScope {
 public:
  PrefaultScope() noexcept : was_(prefault_mappings()) { prefault_mappings() = true; }
  ~PrefaultScope() { prefault_mappings() = was_; }
  PrefaultScope(const PrefaultScope&) = delete;
  PrefaultScope& operator=(const PrefaultScope&) = delete;

 private:
  bool was_;
};
}  // namespace detail

/// std::allocator-compatible and stateless (all instances are equal). Blocks of at least
/// `kHugePageThreshold` bytes are huge-page mappings; the rest comes from operator new.
template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePageThreshold = detail::kHugePage;

  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  static bool mapped(std::size_t n) noexcept { return detail::kHugePagesAvailable && n * sizeof(T) >= kHugePageThreshold; }

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    if (mapped(n)) return static_cast<T*>(detail::huge_map(n * sizeof(T)));
    if constexpr (alignof(T) > __STDCPP_DEFAULT_NEW_ALIGNMENT__)
      return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(alignof(T))));
    else
      return static_cast<T*>(::operator new(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (mapped(n)) {
      detail::huge_unmap(p, n * sizeof(T));
      return;
    }
    if constexpr (alignof(T) > __STDCPP_DEFAULT_NEW_ALIGNMENT__)
      ::operator delete(p, std::align_val_t(alignof(T)));
    else
      ::operator delete(p);
  }
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator&) noexcept { return true; }
  friend bool operator!=(const HugePageAllocator&, const HugePageAllocator&) noexcept { return false; }
};

}  // namespace canyon
