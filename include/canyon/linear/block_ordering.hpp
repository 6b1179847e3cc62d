// SPDX-License-Identifier: MIT
#pragma once
/// \file block_ordering.hpp
/// Fill-reducing ordering computed on the variable graph instead of the scalar pattern: AMD
/// (SuiteSparse's amd_order) on the block pattern, expanded so each variable's columns stay
/// together. The fill is that of scalar AMD on block-structured matrices, and the analysis is
/// cheaper by the square of the mean block size.

#include <string>
#include <vector>

#include <amd.h>

#include "canyon/linear/normal_equations.hpp"
#include "canyon/util/error.hpp"

namespace canyon {

/// `block_starts`: first column of every block, followed by n. Returns a scalar permutation
/// (perm[k] = original column placed at position k).
inline std::vector<int> block_amd_ordering(const SymmetricCsc& A, const std::vector<int>& block_starts) {
  const int n = A.n;
  if (block_starts.size() < 2 || block_starts.back() != n)
    throw Error("canyon: block_amd_ordering needs the block layout of the matrix");
  const int nb = static_cast<int>(block_starts.size()) - 1;
  std::vector<int> block_of(n);
  for (int b = 0; b < nb; ++b)
    for (int j = block_starts[b]; j < block_starts[b + 1]; ++j) block_of[j] = b;
  // Block pattern (upper, from the first column of every block; all columns of a block share it).
  std::vector<int> bp(nb + 1, 0), bi;
  bi.reserve(A.nnz() / 4 + nb);
  for (int b = 0; b < nb; ++b) {
    const int j = block_starts[b];
    int last = -1;
    for (int q = A.colptr[j]; q < A.colptr[j + 1]; ++q) {
      const int rb = block_of[A.rowidx[q]];
      if (rb != last && rb != b) bi.push_back(rb);
      last = rb;
    }
    bp[b + 1] = static_cast<int>(bi.size());
  }
  std::vector<int> bperm(nb);
  double control[AMD_CONTROL], info[AMD_INFO];
  amd_defaults(control);
  const int status = amd_order(nb, bp.data(), bi.empty() ? nullptr : bi.data(), bperm.data(), control, info);
  if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED)
    throw Error("canyon: AMD ordering of the variable graph failed (status " + std::to_string(status) + ")");
  std::vector<int> perm;
  perm.reserve(n);
  for (int k = 0; k < nb; ++k)
    for (int j = block_starts[bperm[k]]; j < block_starts[bperm[k] + 1]; ++j) perm.push_back(j);
  return perm;
}

/// First column of every variable of a bound system, followed by n.
inline std::vector<int> block_starts_of(const ColumnLayout& layout) {
  std::vector<int> starts;
  for (int j = 0; j < layout.n; ++j)
    if (j == 0 || layout.col_slot[j] != layout.col_slot[j - 1]) starts.push_back(j);
  starts.push_back(layout.n);
  return starts;
}

}  // namespace canyon
