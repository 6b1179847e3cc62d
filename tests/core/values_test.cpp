// SPDX-License-Identifier: MIT
#include <cstdint>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "test_problems.hpp"

using namespace canyon;
using namespace canyon::test;

// Typed keys: a factor slot of one kind does not accept a key of another kind.
static_assert(std::is_constructible_v<PriorFactor<Point2>, Key<Point2>, Eigen::Vector2d, NoiseModel<2>>);
static_assert(!std::is_constructible_v<PriorFactor<Point2>, Key<Point3>, Eigen::Vector2d, NoiseModel<2>>);
static_assert(!std::is_constructible_v<BetweenFactor<Point2>, Key<Point2>, Key<Scalar>, Eigen::Vector2d, NoiseModel<2>>);
static_assert(!std::is_convertible_v<Key<Point2>, Key<Point3>>);

TEST(Values, InsertGetUpdateErase) {
  Values v;
  v.insert(Key<Point2>(1), Eigen::Vector2d(1, 2));
  v.insert(Key<Point3>(1), Eigen::Vector3d(3, 4, 5));  // same id, other kind: a different variable
  v.insert(Key<Scalar>(7), Eigen::Matrix<double, 1, 1>(9));
  EXPECT_EQ(v.size(), 3u);
  EXPECT_EQ(v.dim(), 6u);
  EXPECT_EQ(v.get(Key<Point2>(1)), Eigen::Vector2d(1, 2));
  EXPECT_EQ(v.get(Key<Point3>(1)), Eigen::Vector3d(3, 4, 5));
  v.update(Key<Point2>(1), Eigen::Vector2d(-1, -2));
  EXPECT_EQ(v.get(Key<Point2>(1)), Eigen::Vector2d(-1, -2));
  v.erase(Key<Point3>(1));
  EXPECT_FALSE(v.exists(Key<Point3>(1)));
  EXPECT_EQ(v.size(), 2u);
  EXPECT_EQ(v.dim(), 3u);
  // The freed storage is reused by a variable of the same dimension.
  const auto before = v.buffer_size();
  v.insert(Key<Point3>(2), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(v.buffer_size(), before);
  EXPECT_EQ(v.get(Key<Point3>(2)), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(v.get(Key<Point2>(1)), Eigen::Vector2d(-1, -2));
}

TEST(Values, StorageIsContiguous) {
  Values v;
  for (int i = 0; i < 100; ++i) v.insert(Key<Point3>(i), Eigen::Vector3d(i, i + 0.5, -i));
  // All values in one buffer, in insertion order.
  for (int i = 0; i < 100; ++i) EXPECT_EQ(v.data()[3 * i + 1], i + 0.5);
  for (int i = 0; i < 100; i += 2) v.erase(Key<Point3>(i));
  v.compact();
  EXPECT_EQ(v.buffer_size(), 150u);
  for (int i = 1; i < 100; i += 2) EXPECT_EQ(v.get(Key<Point3>(i)), Eigen::Vector3d(i, i + 0.5, -i));
}

TEST(Values, ErrorsNameTheKey) {
  Values v;
  v.insert(Key<Point2>(5), Eigen::Vector2d(0, 0));
  try {
    v.insert(Key<Point2>(5), Eigen::Vector2d(1, 1));
    FAIL() << "a duplicate insert must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(5) was added twice"), std::string::npos) << e.what();
  }
  try {
    (void)v.get(Key<Point2>(6));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(6)"), std::string::npos) << e.what();
  }
  try {
    v.insert(Key<Point3>(1), Eigen::Vector3d(0, NAN, 0));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point3(1) is not finite (component 1)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(v.erase(Key<Point3>(9)), Error);
}

// Typed iteration: only the variables of the asked kind, in slot order, with their values; an
// erased variable disappears and the one reusing its slot appears in its place.
TEST(Values, ForEachVisitsTheVariablesOfOneKind) {
  Values v;
  v.insert(Key<Point2>(4), Eigen::Vector2d(1, 2));
  v.insert(Key<Point3>(4), Eigen::Vector3d(3, 4, 5));
  v.insert(Key<Point2>(9), Eigen::Vector2d(6, 7));
  v.insert(Key<Point2>(2), Eigen::Vector2d(8, 9));
  std::vector<std::uint64_t> ids;
  double sum = 0.0;
  v.for_each<Point2>([&](Key<Point2> k, const auto& x) {
    ids.push_back(k.id);
    sum += x.sum();
  });
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{4, 9, 2}));
  EXPECT_DOUBLE_EQ(sum, 1 + 2 + 6 + 7 + 8 + 9);
  EXPECT_EQ(v.count<Point3>(), 1u);
  EXPECT_EQ(v.count<Scalar>(), 0u);

  v.erase(Key<Point2>(9));
  v.insert(Key<Point2>(11), Eigen::Vector2d(0, 0));
  const auto keys = v.keys<Point2>();
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0].id, 4u);
  EXPECT_EQ(keys[1].id, 11u);  // the freed slot of 9
  EXPECT_EQ(keys[2].id, 2u);
}
