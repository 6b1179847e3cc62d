// SPDX-License-Identifier: MIT
/// \file key_registry_test.cpp
/// The variable-kind registry of core/key.hpp: kinds registered from several threads while another
/// thread names keys (the race key_to_string had with kind_index), and indices that depend on the
/// kind's name, not on which kind was used first.

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <canyon/core/key.hpp>
#include <canyon/factors/variables.hpp>

namespace {
using namespace canyon;

constexpr const char* kStressNames[] = {"StressA", "StressB", "StressC", "StressD", "StressE", "StressF",
                                        "StressG", "StressH", "StressI", "StressJ", "StressK", "StressL",
                                        "StressM", "StressN", "StressO", "StressP", "StressQ", "StressR",
                                        "StressS", "StressT", "StressU", "StressV", "StressW", "StressX"};
constexpr int kStressKinds = static_cast<int>(sizeof kStressNames / sizeof kStressNames[0]);

/// A family of variable kinds for the test, each with its own name.
template <int N>
struct StressKind {
  static constexpr int dim = 1 + N % 3;
  using Vector = Eigen::Matrix<double, 1 + N % 3, 1>;
  static constexpr const char* name() { return kStressNames[N]; }
};

template <int... N>
std::vector<RawKey> register_all(std::integer_sequence<int, N...>) {
  return {Key<StressKind<N>>(static_cast<std::uint64_t>(N)).raw()...};
}

TEST(KeyRegistry, RegisteringFromThreadsWhileNamingKeysIsSafe) {
  std::atomic<bool> stop{false}, reading{false};
  // names every kind index over and over: unregistered ones read "Unknown", registered ones their
  // name. The writers start once the reader is in its loop, so the two overlap on a loaded machine
  // too, and the reader finishes the pass it is in after the writers are done.
  std::thread reader([&] {
    do {
      reading.store(true);
      for (int k = 0; k < 255; ++k) {
        const std::string s = key_to_string((static_cast<RawKey>(k) << 56) | 7u);
        if (s.empty() || s.back() != ')') ADD_FAILURE() << s;
      }
    } while (!stop.load());
  });
  while (!reading.load()) std::this_thread::yield();
  std::vector<std::thread> writers;
  std::vector<std::vector<RawKey>> keys(4);
  for (int w = 0; w < 4; ++w)
    writers.emplace_back([&, w] { keys[w] = register_all(std::make_integer_sequence<int, kStressKinds>{}); });
  for (auto& t : writers) t.join();
  stop.store(true);
  reader.join();
  // every thread saw the same index for a kind, and different kinds have different indices
  for (int w = 1; w < 4; ++w) EXPECT_EQ(keys[w], keys[0]);
  std::set<std::uint8_t> kinds;
  for (RawKey k : keys[0]) kinds.insert(raw_key_kind(k));
  EXPECT_EQ(kinds.size(), static_cast<std::size_t>(kStressKinds));
  for (int n = 0; n < kStressKinds; ++n)
    EXPECT_EQ(key_to_string(keys[0][static_cast<std::size_t>(n)]), std::string(kStressNames[n]) + "(" + std::to_string(n) + ")");
}

TEST(KeyRegistry, IndexComesFromTheNameNotTheOrderOfFirstUse) {
  // the GNSS kinds have distinct hashes, so each sits at its hashed index whichever was used first
  const std::uint8_t p = detail::kind_hash("Position"), v = detail::kind_hash("Velocity"),
                     b = detail::kind_hash("ClockBias"), d = detail::kind_hash("ClockDrift");
  ASSERT_EQ((std::set<std::uint8_t>{p, v, b, d}).size(), 4u);
  EXPECT_EQ(raw_key_kind(Key<ClockDrift>(1).raw()), d);
  EXPECT_EQ(raw_key_kind(Key<Velocity>(1).raw()), v);
  EXPECT_EQ(raw_key_kind(Key<Position>(1).raw()), p);
  EXPECT_EQ(raw_key_kind(Key<ClockBias>(1).raw()), b);
  EXPECT_EQ(Key<Position>(17).to_string(), "Position(17)");
  EXPECT_EQ(key_to_string((RawKey{254} << 56) | 3u).find("(3)") != std::string::npos, true);
  static_assert(detail::kind_hash("Position") < detail::kMaxKinds);
}

}  // namespace
