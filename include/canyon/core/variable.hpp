// SPDX-License-Identifier: MIT
#pragma once
/// \file variable.hpp
/// Typed vector-space variables. A variable kind is a type with a compile-time dimension and a
/// name; its values live contiguously in canyon::Values. Declare a new kind in one line:
///
///     CANYON_VARIABLE(Temperature, 1, "sensor temperature, K");
///
/// Every kind is a vector space: the update of a linearisation step is plain addition, which is
/// what the positioning states of canyon (positions, velocities, clock terms) need.

#include <Eigen/Core>

namespace canyon {

/// Base of every variable kind. `Tag` makes kinds with the same dimension distinct types.
template <class Tag, int Dim>
struct VectorVariable {
  static_assert(Dim > 0, "a variable needs at least one dimension");
  static constexpr int dim = Dim;
  using Vector = Eigen::Matrix<double, Dim, 1>;
};

/// True for every type declared with CANYON_VARIABLE.
template <class V, class = void>
struct is_variable : std::false_type {};
template <class V>
struct is_variable<V, std::void_t<decltype(V::dim), decltype(V::name()), typename V::Vector>>
    : std::true_type {};
template <class V>
inline constexpr bool is_variable_v = is_variable<V>::value;

}  // namespace canyon

/// Declares a variable kind `Name` of dimension `Dim` in the current namespace.
/// `Description` says what it is and its unit; it appears in error messages and docs.
#define CANYON_VARIABLE(Name, Dim, Description)                                  \
  struct Name : ::canyon::VectorVariable<Name, Dim> {                            \
    static constexpr const char* name() { return #Name; }                        \
    static constexpr const char* description() { return Description; }          \
  }
