// SPDX-License-Identifier: MIT
#pragma once
/// \file autodiff_factor.hpp
/// Factors whose Jacobians come from forward-mode automatic differentiation (Eigen's
/// AutoDiffScalar), for prototyping a model before deriving its Jacobians by hand.
///
///     struct Range : canyon::AutoDiffFactor<Range, 1, Position2> {
///       using AutoDiffFactor::AutoDiffFactor;
///       Eigen::Vector2d beacon;
///       template <class T>
///       Eigen::Matrix<T, 1, 1> error(const Eigen::Matrix<T, 2, 1>& p) const {
///         return Eigen::Matrix<T, 1, 1>((p - beacon.cast<T>()).norm() - T(measured)); }
///     };
///
/// The derived type implements one templated `error(x...)`; the base evaluates it with dual
/// numbers of the total dimension (all fixed size: no allocation). Analytic factors are faster;
/// tests can compare the two with the shared Jacobian harness.

#include <array>
#include <tuple>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <canyon/core/factor.hpp>

namespace canyon {

template <class Derived, int R, class... Vars>
class AutoDiffFactor : public Factor<AutoDiffFactor<Derived, R, Vars...>, R, Vars...> {
  using Base = Factor<AutoDiffFactor<Derived, R, Vars...>, R, Vars...>;
  static constexpr int kTotal = (Vars::dim + ...);
  using Gradient = Eigen::Matrix<double, kTotal, 1>;
  using Dual = Eigen::AutoDiffScalar<Gradient>;

 public:
  using typename Base::Residual;
  using Base::Base;

  template <class... Args>
  Residual evaluate_error(const typename Vars::Vector&... x, Args*... H) const {
    static_assert(sizeof...(Args) == sizeof...(Vars));
    const Derived& self = static_cast<const Derived&>(*this);
    if ((!H && ...)) return self.error(x...);
    // Seed: variable i's component k is independent direction offset_i + k.
    auto seeded = seed(std::index_sequence_for<Vars...>{}, x...);
    const Eigen::Matrix<Dual, R, 1> e = std::apply([&](const auto&... xd) { return self.error(xd...); }, seeded);
    Residual value;
    for (int r = 0; r < R; ++r) value[r] = e[r].value();
    extract(e, std::index_sequence_for<Vars...>{}, H...);
    return value;
  }

 private:
  static constexpr std::array<int, sizeof...(Vars)> offsets() {
    std::array<int, sizeof...(Vars)> o{};
    int acc = 0, i = 0;
    ((o[i++] = acc, acc += Vars::dim), ...);
    return o;
  }
  template <std::size_t... I>
  static auto seed(std::index_sequence<I...>, const typename Vars::Vector&... x) {
    return std::make_tuple(seed_one<Vars>(x, offsets()[I])...);
  }
  template <class V>
  static Eigen::Matrix<Dual, V::dim, 1> seed_one(const typename V::Vector& x, int offset) {
    Eigen::Matrix<Dual, V::dim, 1> d;
    for (int k = 0; k < V::dim; ++k) d[k] = Dual(x[k], kTotal, offset + k);
    return d;
  }
  template <std::size_t... I, class... Js>
  static void extract(const Eigen::Matrix<Dual, R, 1>& e, std::index_sequence<I...>, Js*... H) {
    (extract_one(e, offsets()[I], H), ...);
  }
  template <class J>
  static void extract_one(const Eigen::Matrix<Dual, R, 1>& e, int offset, J* H) {
    if (!H) return;
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < J::ColsAtCompileTime; ++c)
        (*H)(r, c) = e[r].derivatives().size() ? e[r].derivatives()[offset + c] : 0.0;
  }
};

}  // namespace canyon
