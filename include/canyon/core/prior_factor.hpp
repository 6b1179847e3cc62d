// SPDX-License-Identifier: MIT
#pragma once
/// \file prior_factor.hpp
/// Generic factors on vector-space variables: a prior (e = x − μ) and a between factor
/// (e = (x₂ − x₁) − Δ). They are the engine's own building blocks and test fixtures.

#include "canyon/core/factor.hpp"

namespace canyon {

/// e = x − μ.
template <class V>
class PriorFactor final : public Factor<PriorFactor<V>, V::dim, V> {
  using Base = Factor<PriorFactor<V>, V::dim, V>;

 public:
  using typename Base::Residual;
  using Jac = typename Base::template Jacobian<0>;

  PriorFactor(Key<V> key, const typename V::Vector& mean, const typename Base::Noise& noise,
              RobustKernel kernel = {})
      : Base(key, noise, kernel), mean_(mean) {
    Base::require_finite(mean, "prior mean");
  }
  Residual evaluate_error(const typename V::Vector& x, Jac* H) const {
    if (H) H->setIdentity();
    return x - mean_;
  }
  const typename V::Vector& mean() const { return mean_; }

 private:
  typename V::Vector mean_;
};

/// e = (x₂ − x₁) − Δ.
template <class V>
class BetweenFactor final : public Factor<BetweenFactor<V>, V::dim, V, V> {
  using Base = Factor<BetweenFactor<V>, V::dim, V, V>;

 public:
  using typename Base::Residual;
  using Jac = typename Base::template Jacobian<0>;

  BetweenFactor(Key<V> k1, Key<V> k2, const typename V::Vector& delta, const typename Base::Noise& noise,
                RobustKernel kernel = {})
      : Base(k1, k2, noise, kernel), delta_(delta) {
    Base::require_finite(delta, "between-factor measurement");
  }
  Residual evaluate_error(const typename V::Vector& x1, const typename V::Vector& x2, Jac* H1, Jac* H2) const {
    if (H1) *H1 = -Jac::Identity();
    if (H2) H2->setIdentity();
    return (x2 - x1) - delta_;
  }

 private:
  typename V::Vector delta_;
};

}  // namespace canyon
