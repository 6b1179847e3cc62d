// SPDX-License-Identifier: MIT
// util/huge_page_allocator.hpp: the allocator behind FactorGraph's factor stores and the incremental
// smoother's growing arrays. Large blocks are separate 2 MiB-aligned mappings (where available),
// small ones come from operator new; contents survive growth; a graph built with it solves as before
// (the solver and smoother tests exercise that on every store).

#include <canyon/util/huge_page_allocator.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace {

using canyon::HugePageAllocator;

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

TEST(HugePageAllocator, LargeBlocksAreAlignedMappingsSmallOnesAreNot) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  HugePageAllocator<double> a;
  const std::size_t n_large = 3 * kHuge / sizeof(double) + 5;  // 6 MiB and a bit
  double* big = a.allocate(n_large);
  ASSERT_NE(big, nullptr);
  if (canyon::detail::kHugePagesAvailable) {
    EXPECT_TRUE(HugePageAllocator<double>::mapped(n_large));
    EXPECT_EQ(address(big) % kHuge, 0u);  // trimmed to a huge-page boundary
  }
  for (std::size_t i = 0; i < n_large; ++i) big[i] = static_cast<double>(i);  // every byte is writable
  EXPECT_EQ(big[n_large - 1], static_cast<double>(n_large - 1));
  a.deallocate(big, n_large);

  const std::size_t n_small = 100;
  EXPECT_FALSE(HugePageAllocator<double>::mapped(n_small));
  double* small = a.allocate(n_small);
  small[0] = 1.0, small[n_small - 1] = 2.0;
  a.deallocate(small, n_small);
}

// A vector that grows across the threshold keeps its contents (the block moves from operator new to
// a mapping, and between mappings).
TEST(HugePageAllocator, VectorGrowthAcrossTheThresholdKeepsContents) {
  std::vector<std::uint64_t, HugePageAllocator<std::uint64_t>> v;
  const std::size_t n = (std::size_t{5} << 20) / sizeof(std::uint64_t);  // 5 MiB of elements
  for (std::size_t i = 0; i < n; ++i) v.push_back(i * 2654435761u);
  bool same = true;
  for (std::size_t i = 0; i < n; ++i) same &= v[i] == i * 2654435761u;
  EXPECT_TRUE(same);
  v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n / 2));  // the smoother erases from the front
  EXPECT_EQ(v.front(), (n / 2) * 2654435761u);
  v.shrink_to_fit();  // back below the threshold: operator new again
  EXPECT_EQ(v.size(), n - n / 2);
  EXPECT_EQ(v.back(), (n - 1) * 2654435761u);
}

#if defined(__linux__)
/// Pages of [p, p + bytes) resident in memory (mincore).
std::size_t resident_pages(const void* p, std::size_t bytes) {
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  std::vector<unsigned char> in((bytes + page - 1) / page);
  if (mincore(const_cast<void*>(p), bytes, in.data()) != 0) return static_cast<std::size_t>(-1);
  std::size_t n = 0;
  for (unsigned char c : in) n += c & 1;
  return n;
}

// A mapping made inside a PrefaultScope is resident when allocate() returns (what
// IncrementalSmoother::reserve relies on to keep page faults out of the updates); one made outside
// is not, until touched. Scopes nest and restore the previous state.
TEST(HugePageAllocator, PrefaultScopeFaultsMappingsInAtOnce) {
  if (!canyon::detail::kHugePagesAvailable) GTEST_SKIP() << "no huge-page mappings in this build";
  HugePageAllocator<char> a;
  const std::size_t bytes = std::size_t{8} << 20;
  const std::size_t pages = bytes / static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  char* lazy = a.allocate(bytes);
  EXPECT_EQ(resident_pages(lazy, bytes), 0u);
  EXPECT_FALSE(canyon::detail::prefault_mappings());
  char* eager = nullptr;
  {
    const canyon::detail::PrefaultScope outer;
    {
      const canyon::detail::PrefaultScope inner;
    }
    EXPECT_TRUE(canyon::detail::prefault_mappings());
    eager = a.allocate(bytes);
  }
  EXPECT_FALSE(canyon::detail::prefault_mappings());
  EXPECT_EQ(resident_pages(eager, bytes), pages);
  EXPECT_EQ(eager[0], 0);
  EXPECT_EQ(eager[bytes - 1], 0);  // still zero: touching wrote nothing visible
  a.deallocate(eager, bytes);
  a.deallocate(lazy, bytes);
}
#endif

// Over-aligned types keep their alignment on both paths.
TEST(HugePageAllocator, OverAlignedTypes) {
  struct alignas(64) Line {
    double x[8];
  };
  HugePageAllocator<Line> a;
  for (std::size_t n : {std::size_t{3}, (std::size_t{3} << 20) / sizeof(Line)}) {
    Line* p = a.allocate(n);
    EXPECT_EQ(address(p) % 64, 0u) << n;
    p[n - 1].x[7] = 1.0;
    a.deallocate(p, n);
  }
}

// The advice reaches the kernel: on Linux with transparent huge pages in "madvise" or "always" mode,
// a touched 4 MiB mapping is backed (at least partly) by huge pages, as /proc/self/smaps reports.
// Where THP is off or unavailable the test has nothing to check and says so.
TEST(HugePageAllocator, KernelBacksTouchedMappingWithHugePages) {
  if (!canyon::detail::kHugePagesAvailable) GTEST_SKIP() << "no huge-page mappings on this build";
  std::ifstream mode_file("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(mode_file, mode);
  if (mode.find("[never]") != std::string::npos || mode.empty()) GTEST_SKIP() << "transparent huge pages: " << mode;
  HugePageAllocator<char> a;
  const std::size_t n = std::size_t{4} << 20;
  char* p = a.allocate(n);
  for (std::size_t i = 0; i < n; i += 4096) p[i] = 1;
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool in_mapping = false;
  long anon_huge_kb = -1;
  while (std::getline(smaps, line)) {
    const auto dash = line.find('-');
    if (dash != std::string::npos && dash < 17 && line.find(' ') > dash) {
      const std::uintptr_t lo = std::stoull(line.substr(0, dash), nullptr, 16);
      in_mapping = lo == address(p);
    } else if (in_mapping && line.rfind("AnonHugePages:", 0) == 0) {
      anon_huge_kb = std::stol(line.substr(14));
      break;
    }
  }
  a.deallocate(p, n);
  ASSERT_GE(anon_huge_kb, 0) << "mapping not found in /proc/self/smaps";
  // The kernel may lack free huge pages at this moment (fragmentation); the advice must still be
  // honoured when it can be, which is the normal case on an idle test machine.
  EXPECT_GT(anon_huge_kb, 0) << "no huge page behind an advised, touched 4 MiB mapping (THP mode: " << mode << ")";
}

}  // namespace
