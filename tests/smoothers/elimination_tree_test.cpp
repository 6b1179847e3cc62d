// SPDX-License-Identifier: MIT
// detail::EliminationTree on its own: a block chain (and a chain with a long-range block) solved
// against a dense LDLT of the same system, partial re-elimination after new blocks against a tree
// factorised from scratch, marginal covariances against the dense inverse, and a singular node.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include <canyon/smoothers/detail/elimination_tree.hpp>

namespace canyon {
namespace elimination_tree_test {

using detail::EliminationTree;

// A random symmetric positive definite system on nodes of the given sizes, coupled along the chain
// (k−1, k) and by the extra pairs `links` (j < k); every other block is zero.
struct BlockSystem {
  std::vector<int> dims, offsets;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  BlockSystem(std::vector<int> d, const std::vector<std::pair<int, int>>& links, unsigned seed) : dims(std::move(d)) {
    int n = 0;
    for (int x : dims) offsets.push_back(n), n += x;
    std::mt19937 rng(seed);
    std::normal_distribution<double> N(0.0, 1.0);
    // H = Σ over coupled pairs of AᵀA (rows touching both nodes) + a small diagonal: SPD with the pattern
    H = Eigen::MatrixXd::Zero(n, n);
    auto couple = [&](int j, int k) {
      const int w = dims[j] + (j == k ? 0 : dims[k]);
      Eigen::MatrixXd A(w + 2, w);
      for (int r = 0; r < A.rows(); ++r)
        for (int c = 0; c < w; ++c) A(r, c) = N(rng);
      const Eigen::MatrixXd G = A.transpose() * A;
      std::vector<int> idx;
      for (int q = 0; q < dims[j]; ++q) idx.push_back(offsets[j] + q);
      if (j != k)
        for (int q = 0; q < dims[k]; ++q) idx.push_back(offsets[k] + q);
      for (int a = 0; a < w; ++a)
        for (int b = 0; b < w; ++b) H(idx[a], idx[b]) += G(a, b);
    };
    for (int k = 0; k < static_cast<int>(dims.size()); ++k) couple(k, k);
    for (int k = 1; k < static_cast<int>(dims.size()); ++k) couple(k - 1, k);
    for (const auto& [j, k] : links) couple(j, k);
    g = Eigen::VectorXd(n);
    for (int i = 0; i < n; ++i) g[i] = N(rng);
  }
  int size() const { return static_cast<int>(dims.size()); }
};

// Adds nodes [tree.end(), sys.size()) and writes the blocks of every node k ≥ from (H_kk, g_k and
// H_jk, j < k) from the dense system, marking them changed.
void load(EliminationTree& tree, const BlockSystem& sys, int from) {
  tree.new_pass();
  for (int k = static_cast<int>(tree.end()); k < sys.size(); ++k) tree.add_node(0.0, 0).dim = sys.dims[k];
  tree.size_new_nodes();
  for (int k = from; k < sys.size(); ++k) {
    EliminationTree::Node& nk = tree.node(k);
    const int dk = sys.dims[k], ok = sys.offsets[k];
    for (int c = 0; c < dk; ++c) {
      nk.g[c] = sys.g[ok + c];
      for (int r = 0; r < dk; ++r) nk.Hkk[c * dk + r] = sys.H(ok + r, ok + c);
    }
    for (int j = 0; j < k; ++j) {
      const Eigen::MatrixXd B = sys.H.block(sys.offsets[j], ok, sys.dims[j], dk);
      if (B.isZero(0.0)) continue;
      double* h = tree.h_block(nk, j, sys.dims[j]);
      for (int c = 0; c < dk; ++c)
        for (int r = 0; r < sys.dims[j]; ++r) h[c * sys.dims[j] + r] = B(r, c);
    }
    tree.mark_changed(k);
  }
}

Eigen::VectorXd delta_of(const EliminationTree& tree, const BlockSystem& sys) {
  Eigen::VectorXd d(sys.H.rows());
  for (int k = 0; k < sys.size(); ++k)
    for (int c = 0; c < sys.dims[k]; ++c) d[sys.offsets[k] + c] = tree.node(k).delta[c];
  return d;
}

const auto kNoCallback = [](const EliminationTree::Node&) {};

TEST(EliminationTree, ChainSolveEqualsDenseSolve) {
  const BlockSystem sys({3, 2, 5, 3, 4, 2}, {}, 1);
  EliminationTree tree;
  load(tree, sys, 0);
  const EliminationTree::Refactored r = tree.refactor();
  EXPECT_EQ(r.singular, EliminationTree::kNone);
  EXPECT_EQ(r.rows, 6u);
  EXPECT_EQ(tree.back_substitute(0.0, /*all=*/true, kNoCallback), 6u);
  const Eigen::VectorXd dense = sys.H.ldlt().solve(-sys.g);
  EXPECT_LT((delta_of(tree, sys) - dense).norm(), 1e-10 * dense.norm());
  // a chain's elimination tree is the chain
  for (int k = 0; k + 1 < sys.size(); ++k) EXPECT_EQ(tree.node(k).etree_parent, static_cast<std::uint64_t>(k + 1));
}

TEST(EliminationTree, LongRangeBlockFillsInAndStillSolves) {
  const BlockSystem sys({2, 3, 2, 3, 2}, {{0, 4}}, 2);
  EliminationTree tree;
  load(tree, sys, 0);
  ASSERT_EQ(tree.refactor().singular, EliminationTree::kNone);
  tree.back_substitute(0.0, true, kNoCallback);
  const Eigen::VectorXd dense = sys.H.ldlt().solve(-sys.g);
  EXPECT_LT((delta_of(tree, sys) - dense).norm(), 1e-10 * dense.norm());
  EXPECT_EQ(tree.node(0).lcols.size(), 0u);
  EXPECT_EQ(tree.node(4).lcols.size(), 4u);  // fill: the row of node 4 reaches every earlier node
}

// Two new nodes appended to a factorised chain, one of them coupled to the old last node: only the
// changed rows and their ancestors are recomputed, and L, y and Δ are those of a tree factorised
// from scratch on the whole system.
TEST(EliminationTree, PartialReEliminationMatchesFullElimination) {
  const BlockSystem full({3, 2, 4, 3, 2, 3}, {}, 3);
  // the incremental tree first holds nodes 0..3 alone, node 3's diagonal block different from the
  // full system's (as a new factor on node 3 would change it)
  BlockSystem first = full;
  first.dims.resize(4);
  first.offsets.resize(4);
  const int n4 = full.offsets[4];
  first.H = full.H.topLeftCorner(n4, n4);
  first.H.block(full.offsets[3], full.offsets[3], 3, 3) += Eigen::Matrix3d::Identity();
  first.g = full.g.head(n4);
  EliminationTree inc;
  load(inc, first, 0);
  ASSERT_EQ(inc.refactor().singular, EliminationTree::kNone);
  inc.back_substitute(0.0, true, kNoCallback);
  // now the full system: nodes 4 and 5 are new, node 3's blocks are rewritten (its diagonal changes
  // with the new coupling), nodes 0..2 are untouched
  load(inc, full, 3);
  const EliminationTree::Refactored r = inc.refactor();
  ASSERT_EQ(r.singular, EliminationTree::kNone);
  EXPECT_EQ(r.rows, 3u);  // rows 3, 4, 5
  inc.back_substitute(0.0, /*all=*/false, kNoCallback);

  EliminationTree batch;
  load(batch, full, 0);
  ASSERT_EQ(batch.refactor().singular, EliminationTree::kNone);
  batch.back_substitute(0.0, true, kNoCallback);
  for (int k = 0; k < full.size(); ++k) {
    const auto& a = inc.node(k);
    const auto& b = batch.node(k);
    ASSERT_EQ(a.lcols.size(), b.lcols.size()) << "node " << k;
    for (std::size_t i = 0; i < a.Lkk.size(); ++i) EXPECT_NEAR(a.Lkk[i], b.Lkk[i], 1e-12) << "L_kk of node " << k;
    for (std::size_t i = 0; i < a.lpool.size(); ++i) EXPECT_NEAR(a.lpool[i], b.lpool[i], 1e-12) << "L_kj of node " << k;
    for (int c = 0; c < a.dim; ++c) {
      EXPECT_NEAR(a.y[c], b.y[c], 1e-12) << "y of node " << k;
      EXPECT_NEAR(a.delta[c], b.delta[c], 1e-10) << "delta of node " << k;
    }
  }
  const Eigen::VectorXd dense = full.H.ldlt().solve(-full.g);
  EXPECT_LT((delta_of(inc, full) - dense).norm(), 1e-10 * dense.norm());
}

TEST(EliminationTree, MarginalCovarianceEqualsDenseInverse) {
  const BlockSystem sys({3, 2, 4, 3, 2}, {{1, 4}}, 4);
  EliminationTree tree;
  load(tree, sys, 0);
  ASSERT_EQ(tree.refactor().singular, EliminationTree::kNone);
  const Eigen::MatrixXd inv = sys.H.inverse();
  for (int k = 0; k < sys.size(); ++k) {
    // the whole node, and a slice of it (a variable inside the node)
    const Eigen::MatrixXd S = tree.marginal_covariance(k, 0, sys.dims[k]);
    const Eigen::MatrixXd ref = inv.block(sys.offsets[k], sys.offsets[k], sys.dims[k], sys.dims[k]);
    EXPECT_LT((S - ref).norm(), 1e-10 * ref.norm()) << "node " << k;
    const Eigen::MatrixXd S1 = tree.marginal_covariance(k, 1, sys.dims[k] - 1);
    EXPECT_LT((S1 - ref.bottomRightCorner(sys.dims[k] - 1, sys.dims[k] - 1)).norm(), 1e-10 * ref.norm());
  }
}

TEST(EliminationTree, SingularNodeIsReportedAndTruncateRestores) {
  const BlockSystem sys({2, 3, 2}, {}, 5);
  EliminationTree tree;
  load(tree, sys, 0);
  ASSERT_EQ(tree.refactor().singular, EliminationTree::kNone);
  tree.back_substitute(0.0, true, kNoCallback);
  const Eigen::VectorXd before = delta_of(tree, sys);
  // a new node whose diagonal is zero in one direction: the factorisation stops there
  tree.new_pass();
  tree.add_node(0.0, 1).dim = 2;
  tree.size_new_nodes();
  EliminationTree::Node& n3 = tree.node(3);
  n3.Hkk = {1.0, 0.0, 0.0, 0.0};
  const EliminationTree::Refactored r = tree.refactor();
  EXPECT_EQ(r.singular, 3u);
  tree.truncate(3);
  EXPECT_EQ(tree.size(), 3u);
  ASSERT_EQ(tree.refactor().singular, EliminationTree::kNone);
  tree.back_substitute(0.0, true, kNoCallback);
  EXPECT_LT((delta_of(tree, sys) - before).norm(), 1e-14 * before.norm());
}

}  // namespace elimination_tree_test
}  // namespace canyon
