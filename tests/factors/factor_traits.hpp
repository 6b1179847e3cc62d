// SPDX-License-Identifier: MIT
#pragma once
/// \file factor_traits.hpp
/// What the typed Jacobian suite (factor_jacobian_test.cpp) needs of each factor type F, given by
/// a specialisation of FactorTraits<F>:
///
///     static constexpr const char* name;   // the class name in its header (the header scan matches it)
///     static std::string label();          // a test-name-safe label, unique per type
///     static F make(Rng&, RobustKernel);   // an F with random measurements and noise
///     static std::vector<Eigen::VectorXd> point(Rng&);   // a random linearisation point, F's order
///     static JacobianCheck check();        // central-difference step and tolerances
///
/// (TraitsDefaults gives label() = name and check() = local_check()).
///
/// Measurements and points are drawn around one nominal receiver state so that whitened residuals
/// are of order 1-10: the robust kernels are then exercised on both sides of their thresholds.
/// Draws come from the generator's raw output (std distributions differ between standard
/// libraries) in a fixed order (one draw per statement, or a braced list, which is evaluated left
/// to right), so a seed gives the same numbers with every compiler.

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <canyon/core/autodiff_factor.hpp>
#include <canyon/core/between_factor.hpp>
#include <canyon/core/linear_prior_factor.hpp>
#include <canyon/core/prior_factor.hpp>
#include <canyon/factors.hpp>

#include "factor_testing.hpp"

namespace canyon::testing {

using Rng = std::mt19937;
using Scalar1 = Eigen::Matrix<double, 1, 1>;

/// Uniform in (a, b).
inline double uniform(Rng& rng, double a, double b) {
  const double u = (static_cast<double>(rng()) + 0.5) / 4294967296.0;
  return a + (b - a) * u;
}
template <int N>
Eigen::Matrix<double, N, 1> uniform_vector(Rng& rng, double a, double b) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = uniform(rng, a, b);
  return v;
}
inline Eigen::VectorXd uniform_vector(Rng& rng, int n, double a, double b) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(rng, a, b);
  return v;
}

/// An isotropic, diagonal or full noise model (one in three each; R = 1 has no full one) with
/// standard deviations in [lo, hi] and, for the full one, correlations from a random SPD matrix.
template <int R>
NoiseModel<R> random_noise(Rng& rng, double lo, double hi) {
  const std::uint32_t kind = rng() % 3;
  if (kind == 0) return NoiseModel<R>::isotropic(uniform(rng, lo, hi));
  const Eigen::Matrix<double, R, 1> sigma = uniform_vector<R>(rng, lo, hi);
  if (kind == 1 || R == 1) return NoiseModel<R>::diagonal(sigma);
  Eigen::Matrix<double, R, R> a;
  for (int c = 0; c < R; ++c)
    for (int r = 0; r < R; ++r) a(r, c) = uniform(rng, -1.0, 1.0);
  Eigen::Matrix<double, R, R> s = a * a.transpose() + Eigen::Matrix<double, R, R>::Identity();
  const Eigen::Matrix<double, R, 1> d = s.diagonal().cwiseSqrt().cwiseInverse();
  s = (d.asDiagonal() * s * d.asDiagonal()).eval();  // correlation matrix
  return NoiseModel<R>::covariance(sigma.asDiagonal() * s * sigma.asDiagonal());
}

/// The nominal receiver (Hong Kong, ECEF m) around which positions are drawn.
inline const Eigen::Vector3d& nominal_receiver() {
  static const Eigen::Vector3d rx(-2418000.0, 5385000.0, 2405000.0);
  return rx;
}
/// A satellite in the receiver's sky: orbit radius 26 560 km, within ~50° of the local vertical.
inline Eigen::Vector3d random_satellite(Rng& rng) {
  const Eigen::Vector3d up = nominal_receiver().normalized();
  const Eigen::Vector3d tilt = uniform_vector<3>(rng, -0.6, 0.6);
  return (up + tilt).normalized() * 2.656e7;
}

/// Per variable kind: its nominal value (Position: the nominal receiver; the other kinds: each
/// component), the spread of a random value around it and of a random step between two values (a
/// displacement, a clock change, ...).
struct VariableScale {
  double nominal, spread, step;
};
template <class V>
constexpr VariableScale variable_scale() {
  if constexpr (std::is_same_v<V, Position>) return {0.0, 20.0, 2.0};
  else if constexpr (std::is_same_v<V, Velocity>) return {0.0, 3.0, 0.5};
  else if constexpr (std::is_same_v<V, ClockBias>) return {1.0e4, 50.0, 5.0};
  else if constexpr (std::is_same_v<V, ClockDrift>) return {-20.0, 2.0, 0.2};
  else if constexpr (std::is_same_v<V, StrideScale>) return {1.0, 0.3, 0.05};
  else {
    static_assert(std::is_same_v<V, HeadingOffset>, "variable_scale: no scale for this variable kind");
    return {0.0, 3.1, 0.3};  // the whole circle, −π..π
  }
}
template <class V>
typename V::Vector nominal_value() {
  if constexpr (std::is_same_v<V, Position>) return nominal_receiver();
  else return V::Vector::Constant(variable_scale<V>().nominal);
}

template <class V>
typename V::Vector random_value(Rng& rng) {
  constexpr double spread = variable_scale<V>().spread;
  return nominal_value<V>() + uniform_vector<V::dim>(rng, -spread, spread);
}
template <class V>
typename V::Vector random_step(Rng& rng) {
  constexpr double step = variable_scale<V>().step;
  return uniform_vector<V::dim>(rng, -step, step);
}
/// One random value of each kind, in order (a braced list is evaluated left to right).
template <class... V>
std::vector<Eigen::VectorXd> random_values(Rng& rng) {
  return {Eigen::VectorXd(random_value<V>(rng))...};
}
/// Consecutive states: for each kind a random x₀ and x₁ = x₀ + a random step, as (x₀, x₁) pairs
/// in the order of the kinds.
template <class... V>
std::vector<Eigen::VectorXd> consecutive_values(Rng& rng) {
  std::vector<Eigen::VectorXd> x;
  auto append = [&](auto tag) {
    using K = typename decltype(tag)::type;
    const Eigen::VectorXd x0 = random_value<K>(rng);
    x.push_back(x0);
    x.push_back(x0 + random_step<K>(rng));
  };
  (append(std::common_type<V>{}), ...);
  return x;
}

/// A pseudorange to a random satellite: ρ = ‖p^s − p_nominal‖ + the nominal clock bias + U(±10) m,
/// σ in [1, 10] m (drawn in that order: satellite, σ, offset).
struct RangeDraw {
  Eigen::Vector3d sat_m;
  double sigma_m, rho_m;
};
inline RangeDraw random_range(Rng& rng) {
  RangeDraw d;
  d.sat_m = random_satellite(rng);
  d.sigma_m = uniform(rng, 1.0, 10.0);
  const double offset_m = uniform(rng, -10.0, 10.0);
  d.rho_m = (d.sat_m - nominal_receiver()).norm() + nominal_value<ClockBias>()[0] + offset_m;
  return d;
}

// Central-difference tolerances. The step of component k is h = max(min_step, step_scale·|x_k|):
// about 6 m on ECEF coordinates (6e6 m), min_step on the small ones. The error of a central
// difference is the truncation h²/6·|f'''| plus the rounding ε·|f|/h (ε = 1.1e-16, |f| the size of
// the numbers the residual is computed from), divided by σ after whitening.

/// Factors linear in every variable but one scalar (CalibratedPdrFactor's heading offset ψ,
/// f''' ≤ s·|d| ≈ 4 m): truncation 4·(1e-5)²/6 = 7e-11 m, rounding of the ~5 m residual
/// 5·ε/1e-5 = 6e-11 m; ECEF differences p₁ − p₀ are exact (Sterbenz), and with h = 6 m the rounding
/// of 6e6 m coordinates is ulp(6e6)/6 m = 2e-10 m. Every error is ≤ 2e-10 in the residual's unit,
/// ≤ 2e-9 over the smallest σ drawn (0.1 m for positions, 0.005 for the stride scale): abs_tol
/// 1e-7 is 50 times that.
inline JacobianCheck local_check() { return {1e-6, 1e-7, 1e-7, 1e-5}; }
/// Range factors: the residual is formed at |f| ≈ 2.6e7 m (ulp 3.7e-9 m), so every step is at least
/// 1 m (min_step) and 6 m on ECEF coordinates; they are linear in the clock terms and the range's
/// third derivative is 3/r² ≈ 5e-15 m⁻², so truncation is 36·5e-15/6 = 3e-14 m. Rounding: the
/// clock bias enters one addition at 2.2e7 m (½ulp = 1.9e-9 m per evaluation, 1.9e-9 m for the
/// 1 m step); the range ‖p^s − p‖ carries ~1e-8 m, 1e-9 m over the 12 m of a 6 m step. Over
/// σ ≥ 1 m: ≤ 2e-9, and abs_tol 1e-8 still sees the Sagnac part of ∂e/∂p (ω_E/c·|p^s| = 5e-6).
inline JacobianCheck range_check() { return {1e-6, 1e-8, 1e-8, 1.0}; }
/// The Doppler factor: the residual is formed at |f| ≈ 4e3 m/s (ulp 9e-13), its position
/// derivative is ~|v^s|/r ≈ 2e-4 and its Earth-rotation part ω_E/c·|v^s| ≈ 7e-10 s⁻¹, which this
/// check must see: rounding 4·9e-13/12 = 3e-13 m/s per m for the 6 m step, truncation
/// |v^s|/r³·h² ≈ 2e-16; over σ ≥ 0.05 m/s: 6e-12, so abs_tol 1e-10 leaves the Earth-rotation
/// term (≥ 1.4e-9 whitened for σ ≤ 0.5) an order of magnitude above the tolerance.
inline JacobianCheck doppler_check() { return {1e-6, 1e-10, 1e-8, 1.0}; }

/// Undefined: a factor type listed for the suite without traits does not compile.
template <class F>
struct FactorTraits;

/// What most traits share: the label is the class name, the check is local_check().
template <class Traits>
struct TraitsDefaults {
  static std::string label() { return Traits::name; }
  static JacobianCheck check() { return local_check(); }
};

// ---- the paper's factors (factors/*.hpp) ---------------------------------------------------------

template <>
struct FactorTraits<PseudorangeFactor> : TraitsDefaults<FactorTraits<PseudorangeFactor>> {
  static constexpr const char* name = "PseudorangeFactor";
  /// Half the draws without the Sagnac term (a satellite position already rotated).
  static PseudorangeFactor make(Rng& rng, RobustKernel kernel) {
    const RangeDraw d = random_range(rng);
    const bool sagnac = rng() % 2 == 0;
    return PseudorangeFactor(position_key(0), clock_bias_key(0, 0), d.rho_m, d.sat_m, d.sigma_m, kernel, sagnac);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return random_values<Position, ClockBias>(rng); }
  static JacobianCheck check() { return range_check(); }
};

template <>
struct FactorTraits<DopplerFactor> : TraitsDefaults<FactorTraits<DopplerFactor>> {
  static constexpr const char* name = "DopplerFactor";
  static DopplerFactor make(Rng& rng, RobustKernel kernel) {
    const Eigen::Vector3d sat = random_satellite(rng);
    const Eigen::Vector3d sat_vel = uniform_vector<3>(rng, -3000.0, 3000.0);
    const double sigma = uniform(rng, 0.05, 0.5);
    const double offset = uniform(rng, -1.0, 1.0);
    const Eigen::Vector3d los = (sat - nominal_receiver()).normalized();
    const double rate = los.dot(sat_vel) + nominal_value<ClockDrift>()[0] + offset;
    return DopplerFactor(position_key(0), velocity_key(0), clock_drift_key(0), rate, sat, sat_vel, sigma, kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return random_values<Position, Velocity, ClockDrift>(rng); }
  static JacobianCheck check() { return doppler_check(); }
};

template <>
struct FactorTraits<DopplerVelocityFactor> : TraitsDefaults<FactorTraits<DopplerVelocityFactor>> {
  static constexpr const char* name = "DopplerVelocityFactor";
  static DopplerVelocityFactor make(Rng& rng, RobustKernel kernel) {
    const double dt = uniform(rng, 0.5, 2.0);
    const Eigen::Vector3d v = random_step<Position>(rng) / dt;
    return DopplerVelocityFactor(position_key(0), position_key(1), v, dt, random_noise<3>(rng, 0.1, 1.0), kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return consecutive_values<Position>(rng); }
};

/// Between factors on kind V and the types derived from them (PdrFactor): a random step as the
/// measurement, a point whose two values differ by another random step.
template <class V, class F, class Traits>
struct BetweenTraits : TraitsDefaults<Traits> {
  static F make(Rng& rng, RobustKernel kernel) {
    const typename V::Vector z = random_step<V>(rng);
    const auto noise = random_noise<V::dim>(rng, 0.1 * variable_scale<V>().step, variable_scale<V>().step);
    return F(Key<V>(0), Key<V>(1), z, noise, kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return consecutive_values<V>(rng); }
};

template <>
struct FactorTraits<PdrFactor> : BetweenTraits<Position, PdrFactor, FactorTraits<PdrFactor>> {
  static constexpr const char* name = "PdrFactor";
};

template <>
struct FactorTraits<CalibratedPdrFactor> : TraitsDefaults<FactorTraits<CalibratedPdrFactor>> {
  static constexpr const char* name = "CalibratedPdrFactor";
  /// A random ENU displacement and a random rotation standing in for Rᵀ at the reference position.
  static CalibratedPdrFactor make(Rng& rng, RobustKernel kernel) {
    const Eigen::Vector3d d_enu = random_step<Position>(rng);
    const Eigen::Vector4d q = uniform_vector<4>(rng, -1.0, 1.0);
    const Eigen::Matrix3d enu_to_ecef = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    return CalibratedPdrFactor(position_key(0), position_key(1), stride_scale_key(0), heading_offset_key(0), d_enu,
                               enu_to_ecef, random_noise<3>(rng, 0.2, 2.0), kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) {
    std::vector<Eigen::VectorXd> x = consecutive_values<Position>(rng);
    for (Eigen::VectorXd& v : random_values<StrideScale, HeadingOffset>(rng)) x.push_back(std::move(v));
    return x;
  }
};

template <>
struct FactorTraits<ConstantVelocityFactor> : TraitsDefaults<FactorTraits<ConstantVelocityFactor>> {
  static constexpr const char* name = "ConstantVelocityFactor";
  static ConstantVelocityFactor make(Rng& rng, RobustKernel kernel) {
    const double dt = uniform(rng, 0.5, 2.0);
    return ConstantVelocityFactor(position_key(0), position_key(1), velocity_key(0), velocity_key(1), dt,
                                  random_noise<3>(rng, 0.1, 1.0), kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return consecutive_values<Position, Velocity>(rng); }
};

template <>
struct FactorTraits<SmoothnessFactor> : TraitsDefaults<FactorTraits<SmoothnessFactor>> {
  static constexpr const char* name = "SmoothnessFactor";
  static SmoothnessFactor make(Rng& rng, RobustKernel kernel) {
    const double dt = uniform(rng, 0.5, 2.0);
    return SmoothnessFactor(velocity_key(0), velocity_key(1), dt, random_noise<3>(rng, 0.1, 1.0), kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return consecutive_values<Velocity>(rng); }
};

template <>
struct FactorTraits<ClockBiasFactor> : TraitsDefaults<FactorTraits<ClockBiasFactor>> {
  static constexpr const char* name = "ClockBiasFactor";
  static ClockBiasFactor make(Rng& rng, RobustKernel kernel) {
    const double dt = uniform(rng, 0.5, 2.0);
    const double sigma = uniform(rng, 0.5, 5.0);
    return ClockBiasFactor(clock_bias_key(0, 0), clock_bias_key(1, 0), clock_drift_key(0), clock_drift_key(1), dt,
                           sigma, kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return consecutive_values<ClockBias, ClockDrift>(rng); }
};

/// Two satellites positions 1 s apart (3.9 km/s along the orbit), a phase change equal to the
/// range change at the nominal receiver plus the nominal clock step and U(±0.5) m; σ in [0.02, 0.2] m.
template <>
struct FactorTraits<TdcpFactor> : TraitsDefaults<FactorTraits<TdcpFactor>> {
  static constexpr const char* name = "TdcpFactor";
  static TdcpFactor make(Rng& rng, RobustKernel kernel) {
    const Eigen::Vector3d sat0 = random_satellite(rng);
    const Eigen::Vector3d sat1 = sat0 + uniform_vector<3>(rng, -2250.0, 2250.0);
    const double sigma = uniform(rng, 0.02, 0.2);
    const double offset = uniform(rng, -0.5, 0.5);
    const double clock = uniform(rng, -1.0, 1.0);
    const double dphi = (sat1 - nominal_receiver()).norm() - (sat0 - nominal_receiver()).norm() + offset - clock;
    return TdcpFactor(position_key(0), position_key(1), clock_bias_key(0, 0), clock_bias_key(1, 0), dphi, clock, sat0,
                      sat1, gnss::System::GPS, sigma, kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) {
    std::vector<Eigen::VectorXd> x = consecutive_values<Position>(rng);
    for (Eigen::VectorXd& v : consecutive_values<ClockBias>(rng)) x.push_back(std::move(v));
    return x;
  }
  /// The range model's check (range_check): two ranges of 2.6e7 m formed and subtracted; over
  /// σ ≥ 0.02 m the rounding (≤ 4e-9 m) whitens to ≤ 2e-7, so the tolerance is 50 × range_check's.
  static JacobianCheck check() { return {1e-6, 5e-7, 1e-8, 1.0}; }
};

// ---- core's factors (core/*.hpp) -----------------------------------------------------------------

template <class V>
struct FactorTraits<BetweenFactor<V>> : BetweenTraits<V, BetweenFactor<V>, FactorTraits<BetweenFactor<V>>> {
  static constexpr const char* name = "BetweenFactor";
  static std::string label() { return std::string(name) + "_" + V::name(); }
};

template <class V>
struct FactorTraits<PriorFactor<V>> : TraitsDefaults<FactorTraits<PriorFactor<V>>> {
  static constexpr const char* name = "PriorFactor";
  static std::string label() { return std::string(name) + "_" + V::name(); }
  static PriorFactor<V> make(Rng& rng, RobustKernel kernel) {
    const typename V::Vector mean = random_value<V>(rng);
    const auto noise = random_noise<V::dim>(rng, 0.1 * variable_scale<V>().spread, variable_scale<V>().spread);
    return PriorFactor<V>(Key<V>(0), mean, noise, kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return random_values<V>(rng); }
};

/// LinearPriorFactor on (Position, ClockBias, Velocity), the kinds a fixed-lag smoother's
/// marginal keeps: a random 5 × 7 or 7 × 7 square-root information (rank-deficient or full).
template <>
struct FactorTraits<LinearPriorFactor> : TraitsDefaults<FactorTraits<LinearPriorFactor>> {
  static constexpr const char* name = "LinearPriorFactor";
  static LinearPriorFactor make(Rng& rng, RobustKernel kernel) {
    KeyList keys;
    keys.add(position_key(0)).add(clock_bias_key(0, 0)).add(velocity_key(0));
    const int rows = rng() % 2 == 0 ? 5 : 7;
    Eigen::MatrixXd r(rows, 7);
    for (int c = 0; c < 7; ++c)
      for (int i = 0; i < rows; ++i) r(i, c) = uniform(rng, -0.2, 0.2);
    Eigen::VectorXd mean(7);
    mean << random_value<Position>(rng), random_value<ClockBias>(rng), random_value<Velocity>(rng);
    return LinearPriorFactor(keys, r, mean, kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return random_values<Position, ClockBias, Velocity>(rng); }
};

/// AutoDiffFactor is a base for users' factors: the suite checks it through this one, the
/// pseudorange model without the Earth-rotation term written once with dual numbers.
class AutoDiffRangeFactor final : public AutoDiffFactor<AutoDiffRangeFactor, 1, Position, ClockBias> {
 public:
  AutoDiffRangeFactor(Key<Position> p, Key<ClockBias> b, double rho_m, const Eigen::Vector3d& sat, double sigma_m,
                      RobustKernel kernel)
      : AutoDiffFactor(p, b, NoiseModel<1>::isotropic(sigma_m), kernel), rho_(rho_m), sat_(sat) {}
  template <class T>
  Eigen::Matrix<T, 1, 1> error(const Eigen::Matrix<T, 3, 1>& p, const Eigen::Matrix<T, 1, 1>& b) const {
    const Eigen::Matrix<T, 3, 1> d = sat_.cast<T>() - p;
    return Eigen::Matrix<T, 1, 1>(d.norm() + b[0] - T(rho_));
  }

 private:
  double rho_;
  Eigen::Vector3d sat_;
};

template <>
struct FactorTraits<AutoDiffRangeFactor> : TraitsDefaults<FactorTraits<AutoDiffRangeFactor>> {
  static constexpr const char* name = "AutoDiffFactor";
  static std::string label() { return "AutoDiffFactor_Range"; }
  static AutoDiffRangeFactor make(Rng& rng, RobustKernel kernel) {
    const RangeDraw d = random_range(rng);
    return AutoDiffRangeFactor(position_key(0), clock_bias_key(0, 0), d.rho_m, d.sat_m, d.sigma_m, kernel);
  }
  static std::vector<Eigen::VectorXd> point(Rng& rng) { return random_values<Position, ClockBias>(rng); }
  static JacobianCheck check() { return range_check(); }
};

// ---- every type the suite checks -----------------------------------------------------------------

/// The GNSS range model and the SPP gradient (gnss/range_model.hpp, gnss/spp.hpp) are functions,
/// not factors: they join the suite here, each through a small adapter type that has the factor
/// interface (linearize / whitened_error / cost) and a FactorTraits specialisation.
using RangeModelSubjects = FactorTypeList<>;

/// Core's factors as the paper's methods instantiate them, plus the prior and the autodiff base.
using CoreFactorTypes =
    FactorTypeList<PriorFactor<Position>, PriorFactor<ClockBias>, BetweenFactor<Position>, BetweenFactor<ClockDrift>,
                   BetweenFactor<StrideScale>, BetweenFactor<HeadingOffset>, LinearPriorFactor, AutoDiffRangeFactor>;

template <class... Lists>
struct ConcatTypeLists;
template <class... A>
struct ConcatTypeLists<FactorTypeList<A...>> {
  using type = FactorTypeList<A...>;
};
template <class... A, class... B, class... Rest>
struct ConcatTypeLists<FactorTypeList<A...>, FactorTypeList<B...>, Rest...>
    : ConcatTypeLists<FactorTypeList<A..., B...>, Rest...> {};

/// The suite's subjects: every paper factor (factors.hpp's list), core's, and the range model.
using TestedFactorTypes = typename ConcatTypeLists<PaperFactorTypes, CoreFactorTypes, RangeModelSubjects>::type;

/// The header names of the tested types (for the scan of include/canyon).
template <class... Fs>
std::vector<std::string> tested_names(FactorTypeList<Fs...>) {
  return {FactorTraits<Fs>::name...};
}

}  // namespace canyon::testing
