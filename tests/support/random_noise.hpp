// SPDX-License-Identifier: MIT
/// @file random_noise.hpp
/// Noise vectors for the tests, drawn in a fixed order.
#pragma once

#include <Eigen/Core>

namespace canyon::test {

/// Three draws of `n` scaled by sx, sy, sz (none for a zero), drawn in x, y, z order: the order in
/// which a constructor's arguments are evaluated is unspecified (gcc and clang differ), and the
/// tests' noise must not depend on the compiler.
template <class Rng, class Dist>
Eigen::Vector3d in_order(Rng& rng, Dist& n, double sx, double sy, double sz) {
  const double x = sx * n(rng);
  const double y = sy * n(rng);
  const double z = sz != 0.0 ? sz * n(rng) : 0.0;
  return Eigen::Vector3d(x, y, z);
}

}  // namespace canyon::test
