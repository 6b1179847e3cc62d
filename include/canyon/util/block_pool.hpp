// SPDX-License-Identifier: MIT
#pragma once
/// \file block_pool.hpp
/// canyon::BlockPool and canyon::PoolAllocator: a single-threaded pool of small blocks for the many
/// short arrays a streaming smoother keeps per variable and per elimination node (a node's dense
/// blocks of H and L, its index lists, a variable's factor list), so that adding an epoch neither
/// calls malloc for each of them nor touches fresh 4 KiB pages one by one.
///
/// Blocks are rounded up to one of 84 size classes (multiples of 16 bytes up to 1 KiB — a node's
/// 9 × 9 block of doubles is 648 bytes — then four classes per power of two up to 32 KiB: at most
/// 15 bytes of slack up to 1 KiB and 25 % above) and carved from
/// 2 MiB slabs; a freed block goes onto its class's free list and is the next one handed out for
/// that class. So a fixed-lag smoother, which frees the blocks of the nodes it marginalises, runs on
/// the same memory forever, and a growing one takes a fresh page about once every 700 epochs
/// instead of once or twice per epoch. Slabs are huge-page mappings where util/huge_page_allocator.hpp
/// maps them (Linux), operator new elsewhere; blocks above 32 KiB go to operator new directly.
///
/// Memory is returned to the system only when the pool is destroyed. Under AddressSanitizer (and
/// with CANYON_NO_BLOCK_POOL defined) every block comes from operator new, so the sanitizer sees
/// each one. Not thread-safe: one pool belongs to one smoother.

#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <vector>

#include <canyon/util/huge_page_allocator.hpp>

#if defined(CANYON_NO_BLOCK_POOL) || defined(CANYON_MEMORY_SANITIZED)
#define CANYON_BLOCK_POOL_OFF 1
#endif

namespace canyon {

class BlockPool {
 public:
#if defined(CANYON_BLOCK_POOL_OFF)
  static constexpr bool kPooling = false;
#else
  static constexpr bool kPooling = true;
#endif
  static constexpr std::size_t kAlignment = 16;
  static constexpr std::size_t kLargestPooled = std::size_t{32} << 10;
  static constexpr int kClasses = 84;
  static constexpr std::size_t kSlabBytes = detail::kHugePage;

  BlockPool() = default;
  BlockPool(const BlockPool&) = delete;
  BlockPool& operator=(const BlockPool&) = delete;
  ~BlockPool() {
    for (void* s : slabs_) release_slab(s);
  }

  /// A block of at least `bytes` bytes, aligned to 16.
  void* allocate(std::size_t bytes) {
    if (!kPooling || bytes > kLargestPooled) return ::operator new(bytes);
    const int c = size_class(bytes);
    if (FreeBlock* b = free_[c]) {
      free_[c] = b->next;
      return b;
    }
    const std::size_t size = class_size(c);
    if (static_cast<std::size_t>(end_ - cur_) < size) new_slab();
    void* p = cur_;
    cur_ += size;
    return p;
  }

  /// Gives back a block from allocate(bytes), with the same `bytes`.
  void deallocate(void* p, std::size_t bytes) noexcept {
    if (!kPooling || bytes > kLargestPooled) {
      ::operator delete(p);
      return;
    }
    FreeBlock* b = static_cast<FreeBlock*>(p);
    const int c = size_class(bytes);
    b->next = free_[c];
    free_[c] = b;
  }

  /// Bytes held in slabs (handed out, free, not yet carved or set aside by reserve()).
  std::size_t slab_bytes() const noexcept { return slabs_.size() * kSlabBytes; }
  /// Bytes used up from the slabs so far: handed out, on a free list, or left at the end of a slab
  /// too short for the block that followed.
  std::size_t carved_bytes() const noexcept {
    const std::size_t in_use = slabs_.size() - spare_.size();
    return in_use == 0 ? 0 : (in_use - 1) * kSlabBytes + static_cast<std::size_t>(cur_ - (end_ - kSlabBytes));
  }
  /// Maps slabs now until `bytes` more can be carved without mapping one (none under
  /// CANYON_BLOCK_POOL_OFF); with a detail::PrefaultScope alive they are faulted in now too.
  void reserve(std::size_t bytes) {
    if (!kPooling) return;
    const std::size_t room = static_cast<std::size_t>(end_ - cur_) + spare_.size() * kSlabBytes;
    if (room >= bytes) return;
    const std::size_t more = (bytes - room + kSlabBytes - 1) / kSlabBytes;
    slabs_.reserve(slabs_.size() + more);  // before mapping: no leak if this throws
    spare_.reserve(spare_.size() + more);
    for (std::size_t i = 0; i < more; ++i) {
      void* s = map_slab();
      slabs_.push_back(s);
      spare_.push_back(s);
    }
  }

  /// The size class of a request of 1 ≤ bytes ≤ kLargestPooled.
  static constexpr int size_class(std::size_t bytes) noexcept {
    if (bytes <= 1024) return bytes == 0 ? 0 : static_cast<int>((bytes - 1) / 16);
    int e = 10;  // 2^e < bytes ≤ 2^(e+1)
    while ((std::size_t{2} << e) < bytes) ++e;
    const std::size_t step = std::size_t{1} << (e - 2);
    const int sub = static_cast<int>((bytes - 1 - (std::size_t{1} << e)) / step);
    return 64 + (e - 10) * 4 + sub;
  }
  /// The block size of class c: the largest request it serves.
  static constexpr std::size_t class_size(int c) noexcept {
    if (c < 64) return static_cast<std::size_t>(c + 1) * 16;
    const int e = 10 + (c - 64) / 4, sub = (c - 64) % 4;
    return (std::size_t{1} << e) + static_cast<std::size_t>(sub + 1) * (std::size_t{1} << (e - 2));
  }

 private:
  struct FreeBlock {
    FreeBlock* next;
  };

  void new_slab() {
    void* s;
    if (!spare_.empty()) {
      s = spare_.back();  // mapped by reserve()
      spare_.pop_back();
    } else {
      slabs_.reserve(slabs_.size() + 1);  // before mapping: no leak if this throws
      s = map_slab();
      slabs_.push_back(s);
    }
    cur_ = static_cast<char*>(s);
    end_ = cur_ + kSlabBytes;
  }
  static void* map_slab() {
    if (detail::kHugePagesAvailable) return detail::huge_map(kSlabBytes);
    void* s = ::operator new(kSlabBytes);
    if (detail::prefault_mappings()) detail::touch_pages(s, kSlabBytes);
    return s;
  }
  static void release_slab(void* s) noexcept {
    if (detail::kHugePagesAvailable)
      detail::huge_unmap(s, kSlabBytes);
    else
      ::operator delete(s);
  }

  std::array<FreeBlock*, kClasses> free_{};
  char* cur_ = nullptr;
  char* end_ = nullptr;
  std::vector<void*> slabs_;
  std::vector<void*> spare_;  ///< slabs mapped by reserve(), not carved yet (also in slabs_)
};

static_assert(BlockPool::size_class(BlockPool::kLargestPooled) == BlockPool::kClasses - 1);
static_assert(BlockPool::class_size(BlockPool::kClasses - 1) == BlockPool::kLargestPooled);

/// A std::allocator-compatible handle on a BlockPool; a default-constructed one (no pool) uses
/// operator new. The pool travels with a container's storage on move, copy-assignment and swap, so
/// a block always returns to the pool it came from.
template <class T>
struct PoolAllocator {
  using value_type = T;
  using propagate_on_container_copy_assignment = std::true_type;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  static_assert(alignof(T) <= BlockPool::kAlignment, "PoolAllocator: over-aligned type");

  BlockPool* pool = nullptr;

  PoolAllocator() noexcept = default;
  explicit PoolAllocator(BlockPool* p) noexcept : pool(p) {}
  template <class U>
  PoolAllocator(const PoolAllocator<U>& o) noexcept : pool(o.pool) {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(pool ? pool->allocate(n * sizeof(T)) : ::operator new(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (pool)
      pool->deallocate(p, n * sizeof(T));
    else
      ::operator delete(p);
  }
  template <class U>
  friend bool operator==(const PoolAllocator& a, const PoolAllocator<U>& b) noexcept {
    return a.pool == b.pool;
  }
  template <class U>
  friend bool operator!=(const PoolAllocator& a, const PoolAllocator<U>& b) noexcept {
    return a.pool != b.pool;
  }
};

/// A std::vector whose storage comes from a BlockPool.
template <class T>
using PoolVector = std::vector<T, PoolAllocator<T>>;

}  // namespace canyon
