// SPDX-License-Identifier: MIT
#pragma once
/// \file optimizer_diagnostics.hpp
/// The optimiser's error path: naming the factor, the variables and their values where a cost,
/// residual or Jacobian is not finite (OptimizerSummary::message). Nothing here runs in an
/// iteration that succeeds.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/key.hpp>
#include <canyon/core/values.hpp>

#if defined(__GNUG__)
#include <cxxabi.h>
#endif

namespace canyon::detail {

inline std::string format_double(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
inline std::string readable_type(const char* mangled) {
#if defined(__GNUG__)
  int status = 0;
  char* d = abi::__cxa_demangle(mangled, nullptr, nullptr, &status);
  if (status == 0 && d) {
    std::string s(d);
    std::free(d);
    return s;
  }
#endif
  return mangled;
}

/// Names the first factor whose cost, whitened residual or Jacobian is not finite at x (a
/// buffer with the layout of `values`), and the variable of a non-finite Jacobian block. Runs
/// only on the error path: one linearisation of every factor, with allocation.
inline std::string describe_non_finite(const FactorGraph& graph, const Values& values, const double* x) {
  std::vector<RawKey> keys;
  std::vector<const double*> ptrs;
  std::vector<double> A, b;
  const auto& stores = graph.stores();
  for (const auto& st : stores) {
    if (!st || !st->alive_count()) continue;
    for (std::size_t i = 0; i < st->capacity(); ++i) {
      if (!st->alive(i)) continue;
      const int n = st->arity_of(i), r = st->residual_dim_of(i);
      keys.resize(static_cast<std::size_t>(n));
      ptrs.resize(static_cast<std::size_t>(n));
      st->keys_into(i, keys.data());
      int width = 0;
      for (int j = 0; j < n; ++j) {
        ptrs[j] = x + values.slots()[values.checked_slot(keys[j])].offset;
        width += st->var_dim_of(i, j);
      }
      A.assign(static_cast<std::size_t>(r) * width, 0.0);
      b.assign(static_cast<std::size_t>(r), 0.0);
      const double c = st->linearize_one(i, ptrs.data(), A.data(), b.data());
      std::string what;
      if (!std::all_of(b.begin(), b.end(), [](double v) { return std::isfinite(v); })) what = "residual";
      else if (!std::isfinite(c)) what = "cost";
      int col = 0;
      for (int j = 0; j < n && what.empty(); ++j) {
        const int d = st->var_dim_of(i, j);
        for (int q = col * r; q < (col + d) * r; ++q)
          if (!std::isfinite(A[q])) {
            what = "Jacobian with respect to " + key_to_string(keys[j]);
            break;
          }
        col += d;
      }
      if (what.empty()) continue;
      std::string on;
      for (int j = 0; j < n; ++j) on += (j ? ", " : "") + key_to_string(keys[j]);
      std::string at;
      for (int j = 0; j < n; ++j) {
        at += (j ? "; " : "") + key_to_string(keys[j]) + " = (";
        for (int k = 0; k < st->var_dim_of(i, j); ++k) at += (k ? ", " : "") + format_double(ptrs[j][k]);
        at += ")";
      }
      return "factor " + readable_type(st->type_name()) + " #" + std::to_string(i) + " on " + on +
             " has a non-finite " + what + " at " + at;
    }
  }
  return "no single factor is non-finite (their sum overflowed)";
}

}  // namespace canyon::detail
