// SPDX-License-Identifier: MIT
#pragma once
/// \file factor.hpp
/// The base of factors with a fixed residual dimension R and fixed variable kinds, in the spirit
/// of GTSAM's NoiseModelFactorN::evaluateError. A factor derives from
/// `Factor<Derived, R, V1, V2, ...>` and implements
///
///     Residual evaluate_error(const V1::Vector& x1, const V2::Vector& x2,
///                             Jacobian<0>* H1, Jacobian<1>* H2) const;
///
/// which returns the *unwhitened* error e(x) = h(x) − z and, where a pointer is non-null, writes the
/// analytic Jacobian ∂e/∂x_i into the fixed-size block it points to. The base adds the noise model
/// (whitening), the robust kernel and everything optimisers need; optimisers call it through
/// statically typed per-type loops (FactorGraph keeps one contiguous vector per factor type), so
/// the inner loop has no virtual call and no allocation.

#include <array>
#include <cmath>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include <canyon/core/key.hpp>
#include <canyon/core/noise_model.hpp>
#include <canyon/core/robust_kernel.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

namespace detail {
/// Calls fn(std::integral_constant<std::size_t, I>) for I = 0 .. N-1 (compile-time loop).
template <std::size_t... I, class Fn>
inline void static_for_impl(std::index_sequence<I...>, Fn&& fn) {
  (fn(std::integral_constant<std::size_t, I>{}), ...);
}
template <std::size_t N, class Fn>
inline void static_for(Fn&& fn) {
  static_for_impl(std::make_index_sequence<N>{}, std::forward<Fn>(fn));
}
}  // namespace detail

/// Base of the factors whose residual dimension and variables are known only at run time
/// (core/dynamic_factor.hpp); FactorGraph stores them in a DynamicFactorStore.
struct DynamicFactorTag {};
template <class F>
inline constexpr bool is_dynamic_factor_v = std::is_base_of_v<DynamicFactorTag, F>;

template <class Derived, int R, class... Vars>
class Factor {
  static_assert(sizeof...(Vars) >= 1, "a factor connects at least one variable");
  static_assert(R > 0, "the residual dimension must be fixed and positive");

 public:
  static constexpr int residual_dim = R;
  static constexpr int arity = static_cast<int>(sizeof...(Vars));
  using Variables = std::tuple<Vars...>;
  template <int I>
  using VariableAt = std::tuple_element_t<I, Variables>;
  template <int I>
  static constexpr int var_dim = VariableAt<I>::dim;
  using Residual = Eigen::Matrix<double, R, 1>;
  template <int I>
  using Jacobian = Eigen::Matrix<double, R, VariableAt<I>::dim>;
  using Noise = NoiseModel<R>;
  /// Dimensions of the connected variables, in order.
  static constexpr std::array<int, sizeof...(Vars)> var_dims{Vars::dim...};

  Factor(Key<Vars>... keys, const Noise& noise, RobustKernel kernel = {})
      : keys_{keys.raw()...}, noise_(noise), kernel_(kernel) {
    for (int i = 0; i < arity; ++i)
      for (int j = i + 1; j < arity; ++j)
        if (keys_[i] == keys_[j])
          throw Error(std::string("canyon: factor connects ") + key_to_string(keys_[i]) + " twice");
  }

  const std::array<RawKey, sizeof...(Vars)>& keys() const noexcept { return keys_; }
  const Noise& noise() const noexcept { return noise_; }
  const RobustKernel& kernel() const noexcept { return kernel_; }
  void set_kernel(RobustKernel k) noexcept { kernel_ = k; }

  /// Unwhitened error at variable values given as raw pointers (one per connected variable).
  Residual unwhitened_error(const double* const* x) const {
    return call_error(x, std::index_sequence_for<Vars...>{}, static_cast<void*>(nullptr));
  }
  /// Whitened error e = W (h(x) − z).
  Residual whitened_error(const double* const* x) const {
    Residual e = unwhitened_error(x);
    noise_.whiten_in_place(e);
    return e;
  }
  /// The factor's cost ½ρ(‖W e‖²).
  double cost(const double* const* x) const {
    const Residual e = whitened_error(x);
    return 0.5 * kernel_.rho(e.squaredNorm());
  }

  /// Whitened error and whitened Jacobians (W ∂e/∂x_i) at x; returns the squared whitened norm.
  template <class JTuple>
  double linearize(const double* const* x, Residual& e, JTuple& J) const {
    e = call_error(x, std::index_sequence_for<Vars...>{}, &J);
    noise_.whiten_in_place(e);
    whiten_jacobians(J, std::index_sequence_for<Vars...>{});
    return e.squaredNorm();
  }

  /// Typed access for users: the error at the values of the connected variables.
  template <class ValuesT>
  Residual error(const ValuesT& values) const {
    std::array<const double*, sizeof...(Vars)> ptrs;
    for (int i = 0; i < arity; ++i) ptrs[i] = values.data() + values.slots()[values.checked_slot(keys_[i])].offset;
    return unwhitened_error(ptrs.data());
  }

 protected:
  /// For derived constructors: throws a clear error when a measurement is not finite.
  static void require_finite(double v, const char* what) {
    if (!std::isfinite(v)) throw Error(std::string("canyon: ") + what + " is not finite");
  }
  template <class M>
  static void require_finite(const Eigen::MatrixBase<M>& v, const char* what) {
    if (!v.allFinite()) throw Error(std::string("canyon: ") + what + " is not finite");
  }

 private:
  using JacobianTuple = std::tuple<Eigen::Matrix<double, R, Vars::dim>...>;

  template <std::size_t... I>
  Residual call_error(const double* const* x, std::index_sequence<I...>, void*) const {
    return static_cast<const Derived&>(*this).evaluate_error(
        Eigen::Map<const typename Vars::Vector>(x[I])...,
        static_cast<Eigen::Matrix<double, R, Vars::dim>*>(nullptr)...);
  }
  template <class JTuple, std::size_t... I>
  Residual call_error(const double* const* x, std::index_sequence<I...>, JTuple* J) const {
    return static_cast<const Derived&>(*this).evaluate_error(
        Eigen::Map<const typename Vars::Vector>(x[I])..., &std::get<I>(*J)...);
  }
  template <class JTuple, std::size_t... I>
  void whiten_jacobians(JTuple& J, std::index_sequence<I...>) const {
    (noise_.whiten_rows(std::get<I>(J)), ...);
  }

  std::array<RawKey, sizeof...(Vars)> keys_;
  Noise noise_;
  RobustKernel kernel_;
};

/// The tuple of whitened Jacobian blocks of factor type F.
template <class F, class Seq = std::make_index_sequence<F::arity>>
struct JacobianTupleOf;
template <class F, std::size_t... I>
struct JacobianTupleOf<F, std::index_sequence<I...>> {
  using type = std::tuple<typename F::template Jacobian<static_cast<int>(I)>...>;
};
template <class F>
using jacobian_tuple_t = typename JacobianTupleOf<F>::type;

}  // namespace canyon
