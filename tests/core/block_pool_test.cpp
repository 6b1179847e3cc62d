// SPDX-License-Identifier: MIT
// util/block_pool.hpp: the pool behind the incremental smoother's per-node and per-variable arrays.
// Size classes cover every request with bounded slack; freed blocks are handed out again; blocks do
// not overlap and keep their contents; containers carry their pool through moves and swaps.

#include <canyon/util/block_pool.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

namespace {

using canyon::BlockPool;
using canyon::PoolAllocator;
using canyon::PoolVector;

std::uintptr_t block_address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

// Every request size maps to the smallest class that holds it, with less than 16 bytes of slack up
// to 1 KiB and at most a quarter of the request above (four classes per power of two).
TEST(BlockPool, SizeClassesAreTightAndOrdered) {
  for (std::size_t b = 1; b <= BlockPool::kLargestPooled; ++b) {
    const int c = BlockPool::size_class(b);
    ASSERT_GE(c, 0) << b;
    ASSERT_LT(c, BlockPool::kClasses) << b;
    ASSERT_GE(BlockPool::class_size(c), b) << b;
    if (c > 0) {
      ASSERT_LT(BlockPool::class_size(c - 1), b) << b;  // the smallest class that fits
    }
    ASSERT_EQ(BlockPool::class_size(c) % BlockPool::kAlignment, 0u) << b;
    if (b <= 1024) {
      ASSERT_LT(BlockPool::class_size(c) - b, 16u) << b;
    } else {
      ASSERT_LE(static_cast<double>(BlockPool::class_size(c)), 1.25 * static_cast<double>(b)) << b;
    }
  }
  for (int c = 1; c < BlockPool::kClasses; ++c) EXPECT_GT(BlockPool::class_size(c), BlockPool::class_size(c - 1));
}

// Many live blocks of random sizes: aligned, disjoint, and each keeps what was written into it while
// others are freed and allocated around it.
TEST(BlockPool, BlocksAreAlignedDisjointAndKeepTheirContents) {
  BlockPool pool;
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> size(1, 3000);
  struct Live {
    unsigned char* p;
    std::size_t n;
    unsigned char fill;
  };
  std::vector<Live> live;
  for (int step = 0; step < 20000; ++step) {
    if (!live.empty() && rng() % 3 == 0) {  // free a random one after checking it
      const std::size_t i = rng() % live.size();
      const Live l = live[i];
      for (std::size_t k = 0; k < l.n; ++k) ASSERT_EQ(l.p[k], l.fill) << "step " << step;
      pool.deallocate(l.p, l.n);
      live[i] = live.back();
      live.pop_back();
    } else {
      const std::size_t n = size(rng);
      auto* p = static_cast<unsigned char*>(pool.allocate(n));
      ASSERT_EQ(block_address(p) % BlockPool::kAlignment, 0u);
      const auto fill = static_cast<unsigned char>(step);
      std::memset(p, fill, n);
      live.push_back({p, n, fill});
    }
  }
  std::sort(live.begin(), live.end(), [](const Live& a, const Live& b) { return block_address(a.p) < block_address(b.p); });
  for (std::size_t i = 1; i < live.size(); ++i)
    EXPECT_LE(block_address(live[i - 1].p) + live[i - 1].n, block_address(live[i].p));
  for (const Live& l : live) {
    for (std::size_t k = 0; k < l.n; ++k) ASSERT_EQ(l.p[k], l.fill);
    pool.deallocate(l.p, l.n);
  }
}

// A freed block is the next one of its class (what lets a fixed-lag smoother run on the same memory
// forever), and a steady alloc/free pattern takes no new slab.
TEST(BlockPool, FreedBlocksAreReused) {
  if (!BlockPool::kPooling) GTEST_SKIP() << "pooling is off in this build (sanitizer or CANYON_NO_BLOCK_POOL)";
  BlockPool pool;
  void* a = pool.allocate(648);  // a 9 × 9 block of doubles
  pool.deallocate(a, 648);
  EXPECT_EQ(pool.allocate(650), a);  // same class (640 < n ≤ 656)
  pool.deallocate(a, 650);
  std::vector<void*> blocks;
  for (int i = 0; i < 1000; ++i) blocks.push_back(pool.allocate(100 + i));
  const std::size_t held = pool.slab_bytes();
  for (int round = 0; round < 100; ++round) {
    for (int i = 0; i < 1000; ++i) pool.deallocate(blocks[i], 100 + i);
    for (int i = 0; i < 1000; ++i) blocks[i] = pool.allocate(100 + i);
  }
  EXPECT_EQ(pool.slab_bytes(), held);
  for (int i = 0; i < 1000; ++i) pool.deallocate(blocks[i], 100 + i);
}

// Requests above the largest class go to operator new and come back intact.
TEST(BlockPool, LargeBlocksBypassThePool) {
  BlockPool pool;
  const std::size_t n = BlockPool::kLargestPooled + 1;
  auto* p = static_cast<unsigned char*>(pool.allocate(n));
  std::memset(p, 7, n);
  EXPECT_EQ(p[n - 1], 7);
  EXPECT_EQ(pool.slab_bytes(), 0u);
  pool.deallocate(p, n);
}

// The pool travels with a vector's storage: after move-assignment, swap and copy, each vector frees
// into the pool its block came from (a mix-up would corrupt a free list, which the reuse check sees).
TEST(BlockPool, ContainersCarryTheirPool) {
  BlockPool p1, p2;
  PoolVector<double> a{PoolAllocator<double>(&p1)}, b{PoolAllocator<double>(&p2)};
  a.assign(50, 1.0);
  b.assign(70, 2.0);
  std::swap(a, b);
  EXPECT_EQ(a.get_allocator().pool, &p2);
  EXPECT_EQ(b.get_allocator().pool, &p1);
  PoolVector<double> c{PoolAllocator<double>(&p1)};
  c = std::move(a);  // c now holds p2's block
  EXPECT_EQ(c.get_allocator().pool, &p2);
  PoolVector<double> d = c;  // a copy allocates from the same pool
  EXPECT_EQ(d.get_allocator().pool, &p2);
  EXPECT_EQ(std::accumulate(d.begin(), d.end(), 0.0), 140.0);
  PoolVector<double> e;  // no pool: operator new
  e.assign(10, 3.0);
  e = b;                 // copy-assignment takes the source's pool
  EXPECT_EQ(e.get_allocator().pool, &p1);
  EXPECT_EQ(std::accumulate(e.begin(), e.end(), 0.0), 50.0);
}

}  // namespace

// reserve(bytes) maps the slabs up front: carving that many bytes afterwards maps no slab, and the
// blocks carved are counted (carved_bytes, with the tail of a slab too short for the next block)
// whether they come from a reserved slab or not.
TEST(BlockPool, ReservedSlabsServeTheRequestsThatFollow) {
  if (!BlockPool::kPooling) GTEST_SKIP() << "pooling is off in this build (sanitizer or CANYON_NO_BLOCK_POOL)";
  BlockPool pool;
  EXPECT_EQ(pool.carved_bytes(), 0u);
  pool.allocate(648);  // class 656
  EXPECT_EQ(pool.carved_bytes(), 656u);
  const std::size_t want = 3 * BlockPool::kSlabBytes + 1000;
  pool.reserve(want);
  const std::size_t slabs = pool.slab_bytes();
  EXPECT_GE(slabs, 656 + want);
  EXPECT_LT(slabs, 656 + want + 2 * BlockPool::kSlabBytes);  // no more than the request needs
  std::size_t carved = 0;
  while (carved + 1024 <= want) {
    pool.allocate(1024);
    carved += 1024;
  }
  EXPECT_EQ(pool.slab_bytes(), slabs);  // no slab mapped while the reservation lasts
  EXPECT_GE(pool.carved_bytes(), 656 + carved);
  EXPECT_LT(pool.carved_bytes(), 656 + carved + 4 * 1024);  // at most a block's tail per slab
  pool.reserve(0);  // nothing more is needed: no-op
  EXPECT_EQ(pool.slab_bytes(), slabs);
  while (pool.slab_bytes() == slabs) pool.allocate(1024);  // past it a slab is mapped as before
  EXPECT_EQ(pool.slab_bytes(), slabs + BlockPool::kSlabBytes);
}
