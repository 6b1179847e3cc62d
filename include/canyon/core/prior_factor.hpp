// SPDX-License-Identifier: MIT
#pragma once
/// \file prior_factor.hpp
/// Generic factors on vector-space variables: a prior (e = x − μ) here and a between factor
/// (e = (x_j − x_i) − z) in core/between_factor.hpp, included here for the code that finds both
/// in this header. They are the engine's own building blocks and test fixtures.

#include <canyon/core/between_factor.hpp>
#include <canyon/core/factor.hpp>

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

}  // namespace canyon
