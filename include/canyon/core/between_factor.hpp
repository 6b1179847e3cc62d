// SPDX-License-Identifier: MIT
#pragma once
/// \file between_factor.hpp
/// canyon::BetweenFactor: a measured difference between two variables of one vector-space kind,
///
///     e(x_i, x_j) = (x_j − x_i) − z,   ∂e/∂x_i = −I,   ∂e/∂x_j = I,
///
/// with z the measured difference (same kind and unit as the variables). Like every fixed-size
/// factor it takes a noise model (whitening W, cost ½‖W e‖²) and an optional robust kernel.
/// Relative measurements of the paper are this factor on a named kind: the PDR displacement of
/// eq. (13) is BetweenFactor<Position> (factors/motion_factors.hpp, PdrFactor), the clock-drift
/// random walk is BetweenFactor<ClockDrift>.
///
/// A domain type may derive from BetweenFactor<V> to give the factor its own name (so that a graph
/// keeps its factors apart from other between factors of the same kind) and its own accessors.
/// It adds no state and no evaluate_error: the factor's maths is this class's alone.

#include <Eigen/Core>

#include <canyon/core/factor.hpp>

namespace canyon {

/// e = (x_j − x_i) − z on two variables of kind V.
template <class V>
class BetweenFactor : public Factor<BetweenFactor<V>, V::dim, V, V> {
  using Base = Factor<BetweenFactor<V>, V::dim, V, V>;

 public:
  using typename Base::Residual;
  using Jac = typename Base::template Jacobian<0>;
  using Measurement = typename V::Vector;

  /// `from` = x_i, `to` = x_j, `measured` = z. Throws canyon::Error when z is not finite or the
  /// two keys are the same.
  BetweenFactor(Key<V> from, Key<V> to, const Measurement& measured, const typename Base::Noise& noise,
                RobustKernel kernel = {})
      : BetweenFactor(from, to, measured, noise, kernel, "between-factor measurement") {}

  Residual evaluate_error(const typename V::Vector& x_i, const typename V::Vector& x_j, Jac* H_i,
                          Jac* H_j) const {
    if (H_i) *H_i = -Jac::Identity();
    if (H_j) H_j->setIdentity();
    return (x_j - x_i) - measured_;
  }

  /// z, the measured difference x_j − x_i.
  const Measurement& measured() const noexcept { return measured_; }

 protected:
  /// For derived domain types: `what` names the measurement in the error thrown when it is not
  /// finite ("PDR displacement is not finite").
  BetweenFactor(Key<V> from, Key<V> to, const Measurement& measured, const typename Base::Noise& noise,
                RobustKernel kernel, const char* what)
      : Base(from, to, noise, kernel), measured_(measured) {
    Base::require_finite(measured, what);
  }

 private:
  Measurement measured_;
};

}  // namespace canyon
