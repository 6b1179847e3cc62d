// SPDX-License-Identifier: MIT
#pragma once
/// \file random.hpp
/// The simulator's random numbers: reproducible bit for bit on every platform and standard library
/// (std::normal_distribution is not: its algorithm is implementation-defined). mt19937_64 (fully
/// specified by the standard) drives our own uniform and Box-Muller normal; independent streams
/// come from splitmix64 of (seed, stream id), so a change in one part of a scenario (e.g. the IMU
/// rate) does not reshuffle the noise of another (e.g. the pseudoranges).

#include <cmath>
#include <cstdint>
#include <random>

namespace canyon::sim {

/// splitmix64 step (Steele, Lea & Flood 2014): a good 64-bit mixer for seeding.
inline std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Deterministic random stream.
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) : g_(splitmix64(splitmix64(seed) ^ (stream * 0x2545F4914F6CDD1Dull))) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>(g_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double a, double b) noexcept { return a + (b - a) * uniform(); }
  /// Standard normal (Box-Muller, both values used).
  double normal() noexcept {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * 3.14159265358979323846 * u2);
    have_spare_ = true;
    return r * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  double normal(double sigma) noexcept { return sigma * normal(); }

 private:
  std::mt19937_64 g_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

/// First-order Gauss-Markov process x' = -x / tau + w, stationary standard deviation `sigma`,
/// advanced exactly over dt (x_k+1 = a x_k + sqrt(1 - a^2) sigma n, a = exp(-dt / tau)).
struct GaussMarkov {
  double value = 0.0;
  bool started = false;
  double step(Rng& rng, double sigma, double tau_s, double dt_s) noexcept {
    if (!started) {
      value = rng.normal(1.0);
      started = true;
      return value * sigma;
    }
    const double a = std::exp(-dt_s / tau_s);
    value = a * value + std::sqrt(1.0 - a * a) * rng.normal();
    return value * sigma;  // unit process scaled: sigma may change with C/N0 and elevation
  }
};

}  // namespace canyon::sim
