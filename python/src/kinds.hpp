// SPDX-License-Identifier: MIT
#pragma once
/// \file kinds.hpp
/// The variable kinds the Python module binds (factors/variables.hpp: the receiver state of the
/// paper's eq. (2) and the PDR calibration), visited at compile time so that every kind gets the
/// same overloads (Values.insert, FactorGraph.add_prior, Marginals.covariance, smoother estimates).

#include <pybind11/numpy.h>

#include <string>

#include <canyon/factors/variables.hpp>
#include <canyon/util/error.hpp>

namespace canyon::python {

template <class V>
struct KindTag {
  using Variable = V;
};

/// fn(KindTag<V>{}) for every kind, in a fixed order.
template <class Fn>
void for_each_kind(Fn&& fn) {
  fn(KindTag<Position>{});
  fn(KindTag<Velocity>{});
  fn(KindTag<ClockBias>{});
  fn(KindTag<ClockDrift>{});
  fn(KindTag<StrideScale>{});
  fn(KindTag<HeadingOffset>{});
}

/// A fixed-size vector from any Python number or array-like of N numbers (a float for N = 1);
/// canyon::Error naming `what` otherwise.
template <int N>
Eigen::Matrix<double, N, 1> to_vector(const pybind11::handle& obj, const char* what) {
  using Array = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;
  Array a = Array::ensure(obj);
  if (!a || a.size() != N)
    throw Error(std::string("canyon: ") + what + ": expected " + std::to_string(N) + " number" + (N > 1 ? "s" : "") +
                ", got " + (a ? std::to_string(a.size()) : std::string("no array")));
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = a.data()[i];
  return v;
}

}  // namespace canyon::python
