// SPDX-License-Identifier: MIT
#pragma once
/// \file elimination_tree_solve.hpp
/// The solves of canyon::detail::EliminationTree (smoothers/detail/elimination_tree.hpp, which
/// includes this file at its end): back-substitution Lᵀ Δ = y, full or wildfire, and marginal
/// covariances from L.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <queue>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include <canyon/smoothers/detail/elimination_tree.hpp>

namespace canyon::detail {

/// Δ of node k from its y and its parents' Δ (Lᵀ Δ = y). Returns the largest change of Δ.
inline double EliminationTree::solve_node(std::uint64_t k) {
  Node& nk = node(k);
  const int dk = nk.dim;
  double* r = rhs_.data();
  std::copy(nk.y.begin(), nk.y.end(), r);
  for (std::uint64_t i : nk.parents) {
    const Node& ni = node(i);
    const double* L = find_l_block(ni, k);  // ni.dim × dk: r −= Lᵀ Δ_i
    const double* di = ni.delta.data();
    for (int c = 0; c < dk; ++c) {
      const double* l = L + static_cast<std::ptrdiff_t>(c) * ni.dim;
      double t = 0.0;
      for (int q = 0; q < ni.dim; ++q) t += l[q] * di[q];
      r[c] -= t;
    }
  }
  detail::small::solve_lower_transposed(nk.Lkk.data(), nk.pivots(), dk, r);
  double change = 0.0;
  const double* w = nk.wildfire_weight.data();
  for (int c = 0; c < dk; ++c) {
    change = std::max(change, std::abs(r[c] - nk.delta[c]) * w[c]);
    nk.delta[c] = r[c];
  }
  return change;
}

/// Δ from Lᵀ Δ = y, newest node first; on_solved(node) after each node. all: every node. Else only
/// the rows refactored since the last back-substitution (possibly over several refactor() calls),
/// their children, and older nodes while their Δ changes by more than `threshold`.
template <class OnSolved>
std::size_t EliminationTree::back_substitute(double threshold, bool all, OnSolved&& on_solved) {
  std::size_t count = 0;
  auto solve_counted = [&](std::uint64_t k) -> double {
    ++count;
    const double change = solve_node(k);
    on_solved(node(k));
    return change;
  };
  if (all) {
    for (std::uint64_t k = end(); k-- > node_base_;) solve_counted(k);
    refactored_.clear();
    return count;
  }
  // max-heap of node ids on a reused vector
  auto& heap = heap_;
  const std::uint64_t mark = ++mark_;
  heap.clear();
  for (std::uint64_t k : refactored_) {
    Node& n = node(k);
    n.forced = mark;
    if (n.stamp == mark) continue;  // refactored twice
    n.stamp = mark;
    heap.push_back(k);
  }
  std::make_heap(heap.begin(), heap.end());
  refactored_.clear();
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end());
    const std::uint64_t k = heap.back();
    heap.pop_back();
    const bool forced = node(k).forced == mark;
    const double change = solve_counted(k);
    if (forced || change > threshold) {
      for (std::uint64_t j : node(k).lcols)
        if (j >= node_base_ && node(j).stamp != mark) {
          node(j).stamp = mark;
          heap.push_back(j);
          std::push_heap(heap.begin(), heap.end());
        }
    }
  }
  return count;
}

inline Eigen::MatrixXd EliminationTree::marginal_covariance(std::uint64_t k0, int offset, int dim) const {
  using CMapM = Eigen::Map<const Eigen::MatrixXd>;
  const Node& n0 = node(k0);
  // Z blocks, kept per node in a map from node to columns (ancestors only)
  std::unordered_map<std::uint64_t, Eigen::MatrixXd> Z;
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n0.dim, dim);
  E.block(offset, 0, dim, dim).setIdentity();
  Z[k0] = CMapM(n0.Lkk.data(), n0.dim, n0.dim).triangularView<Eigen::Lower>().solve(E);
  Eigen::MatrixXd S = Z[k0].transpose() * Z[k0];
  std::priority_queue<std::uint64_t, std::vector<std::uint64_t>, std::greater<std::uint64_t>> heap;
  std::unordered_set<std::uint64_t> seen;
  for (std::uint64_t i : n0.parents)
    if (seen.insert(i).second) heap.push(i);
  while (!heap.empty()) {
    const std::uint64_t i = heap.top();
    heap.pop();
    const Node& ni = node(i);
    Eigen::MatrixXd r = Eigen::MatrixXd::Zero(ni.dim, dim);
    for (std::size_t q = 0; q < ni.lcols.size(); ++q) {
      const auto it = Z.find(ni.lcols[q]);
      if (it == Z.end()) continue;
      r.noalias() -= CMapM(ni.lpool.data() + ni.loff[q], ni.dim, node(ni.lcols[q]).dim) * it->second;
    }
    CMapM(ni.Lkk.data(), ni.dim, ni.dim).triangularView<Eigen::Lower>().solveInPlace(r);
    S.noalias() += r.transpose() * r;
    Z[i] = std::move(r);
    for (std::uint64_t p : ni.parents)
      if (seen.insert(p).second) heap.push(p);
  }
  return 0.5 * (S + S.transpose());
}

}  // namespace canyon::detail
