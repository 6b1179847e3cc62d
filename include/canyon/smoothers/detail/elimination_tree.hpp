// SPDX-License-Identifier: MIT
#pragma once
/// \file elimination_tree.hpp
/// canyon::detail::EliminationTree: the incremental block Cholesky factorisation H = L Lᵀ under
/// IncrementalSmoother and FixedLagSmoother (smoothers/), the part GTSAM calls the Bayes tree.
///
/// The system is held in *nodes*, dense elimination units numbered in elimination order by ids that
/// are never reused ([begin(), end()); marginalisation drops nodes from the front). Node k stores
/// H_kk (full), the upper blocks H_jk (j < k) and g_k; L's row (L_kk lower-triangular followed by
/// its reciprocal pivots, and L_kj, j < k) and y_k (L y = −g); Δ_k (Lᵀ Δ = y); its elimination-tree
/// parent and `parents`, every later node whose row of L has a block in column k.
/// Invariant after refactor(): every row of L that is not stale is the Cholesky row of the current
/// H; a row's pattern `lcols` only grows (a block that became zero keeps its place).
///
/// The caller writes H and g (node(k).Hkk, h_block(), node(k).g) and reports each changed node with
/// mark_changed() inside a pass (new_pass()); refactor() recomputes, in order, the rows of the
/// changed nodes and of their elimination-tree ancestors, each by a sparse block triangular solve
/// against the rows above (up-looking Cholesky): on a chain whose new variables come last, the last
/// row or two. back_substitute() solves Lᵀ Δ = y from the newest node back and, with a threshold,
/// stops in every branch whose Δ changed by less, each scalar's change times its node's
/// wildfire_weight ("wildfire"). marginal_covariance() gives a block
/// of H⁻¹ from L. Kernels: linear/dense_kernels.hpp; the workspaces have a fixed capacity
/// (kMaxNodeDim), so no row solve allocates. Node arrays come from one BlockPool
/// (util/block_pool.hpp), which the caller may share for arrays of the same lifetime (pool()).

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include <canyon/linear/dense_kernels.hpp>
#include <canyon/util/block_pool.hpp>
#include <canyon/util/huge_page_allocator.hpp>

namespace canyon::detail {

class EliminationTree {
 public:
  static constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  /// Largest node dimension (the dense workspaces have this fixed capacity).
  static constexpr int kMaxNodeDim = 64;

  /// One elimination unit (see the file comment for the blocks it holds).
  struct Node {
    Node() = default;
    explicit Node(BlockPool* p)
        : vars(PoolAllocator<std::uint64_t>(p)), Hkk(PoolAllocator<double>(p)), g(PoolAllocator<double>(p)),
          hcols(PoolAllocator<std::uint64_t>(p)), hoff(PoolAllocator<std::uint32_t>(p)), hpool(PoolAllocator<double>(p)),
          Lkk(PoolAllocator<double>(p)), lcols(PoolAllocator<std::uint64_t>(p)), loff(PoolAllocator<std::uint32_t>(p)),
          lpool(PoolAllocator<double>(p)), parents(PoolAllocator<std::uint64_t>(p)), y(PoolAllocator<double>(p)),
          delta(PoolAllocator<double>(p)), wildfire_weight(PoolAllocator<double>(p)) {}
    int dim = 0;
    double time = std::numeric_limits<double>::quiet_NaN();  ///< the caller's time stamp
    std::uint64_t serial = 0;                                ///< the caller's update number
    PoolVector<std::uint64_t> vars;  ///< the caller's ids of the variables whose scalars this node holds
    PoolVector<double> Hkk, g;
    PoolVector<std::uint64_t> hcols;  ///< sorted earlier nodes j with a block H_jk
    PoolVector<std::uint32_t> hoff;   ///< offsets into hpool of the d_j × dim blocks
    PoolVector<double> hpool;
    PoolVector<double> Lkk;           ///< dim × dim lower triangle, then dim reciprocal pivots
    PoolVector<std::uint64_t> lcols;  ///< sorted pattern of the row of L
    PoolVector<std::uint32_t> loff;
    PoolVector<double> lpool;
    PoolVector<std::uint64_t> parents;  ///< later nodes i whose row has a block in this column
    std::uint64_t etree_parent = kNone;
    PoolVector<double> y, delta;
    /// Per scalar, what a change of Δ is multiplied by before back_substitute() compares it with its
    /// threshold (the caller's units; all 1 after size_new_nodes()).
    PoolVector<double> wildfire_weight;
    std::uint64_t stamp = 0;        ///< workspace mark of the row solve and the back-substitution
    std::uint64_t queued = 0;       ///< == pass(): among the changed nodes of this pass
    std::uint64_t forced = 0;       ///< refactored: the back-substitution must visit its children
    std::uint64_t reassembled = 0;  ///< free marks for the caller's own passes
    std::uint64_t considered = 0;
    std::uint64_t relinearized = 0;
    bool stale = false;             ///< row of L not recomputed since H changed (mark_stale)
    std::uint32_t ws = 0;           ///< workspace offset during a row solve
    const double* pivots() const { return Lkk.data() + static_cast<std::ptrdiff_t>(dim) * dim; }
  };

  /// Result of refactor(): rows recomputed, and the node whose pivot failed (kNone: none).
  struct Refactored {
    std::size_t rows = 0;
    std::uint64_t singular = kNone;
  };

  EliminationTree() = default;
  EliminationTree(const EliminationTree&) = delete;
  EliminationTree& operator=(const EliminationTree&) = delete;
  /// Movable; a moved-from tree may only be destroyed or assigned a new one.
  EliminationTree(EliminationTree&&) = default;
  EliminationTree& operator=(EliminationTree&&) = default;

  // ---------------- nodes ----------------
  std::uint64_t begin() const { return node_base_; }
  std::uint64_t end() const { return node_base_ + nodes_.size(); }
  std::size_t size() const { return nodes_.size(); }
  Node& node(std::uint64_t k) { return nodes_[k - node_base_]; }
  const Node& node(std::uint64_t k) const { return nodes_[k - node_base_]; }
  /// The pool the node arrays come from (for the caller's arrays of the same lifetime).
  BlockPool* pool() const noexcept { return pool_.get(); }

  /// Room for `n` nodes in all (the node array is not moved until then).
  void reserve(std::size_t n) { nodes_.reserve(n); }

  /// Appends an empty node (dim 0): the caller adds its variables (vars, dim), then size_new_nodes().
  Node& add_node(double time, std::uint64_t serial) {
    nodes_.emplace_back(pool_.get());
    nodes_.back().time = time;
    nodes_.back().serial = serial;
    return nodes_.back();
  }
  /// Allocates H_kk, g, y and Δ (zero) of the nodes added since the last call; marks them changed.
  void size_new_nodes() {
    for (std::uint64_t k = first_unsized_node_; k < end(); ++k) {
      Node& n = node(k);
      n.Hkk.assign(static_cast<std::size_t>(n.dim) * n.dim, 0.0);
      n.g.assign(n.dim, 0.0);
      n.y.assign(n.dim, 0.0);
      n.delta.assign(n.dim, 0.0);
      n.wildfire_weight.assign(n.dim, 1.0);
      mark_changed(k);
    }
    first_unsized_node_ = end();
  }

  /// The d_j × d_k block H_jk stored in node k, created (zero) if absent.
  double* h_block(Node& nk, std::uint64_t j, int dj) {
    auto it = std::lower_bound(nk.hcols.begin(), nk.hcols.end(), j);
    const std::size_t pos = static_cast<std::size_t>(it - nk.hcols.begin());
    if (it != nk.hcols.end() && *it == j) return nk.hpool.data() + nk.hoff[pos];
    const std::uint32_t off = static_cast<std::uint32_t>(nk.hpool.size());
    nk.hpool.resize(nk.hpool.size() + static_cast<std::size_t>(dj) * nk.dim, 0.0);
    nk.hcols.insert(it, j);
    nk.hoff.insert(nk.hoff.begin() + pos, off);
    return nk.hpool.data() + off;
  }
  /// The block L_ik (d_i × d_k) of row i, or nullptr.
  const double* find_l_block(const Node& ni, std::uint64_t k) const {
    const auto it = std::lower_bound(ni.lcols.begin(), ni.lcols.end(), k);
    if (it == ni.lcols.end() || *it != k) return nullptr;
    return ni.lpool.data() + ni.loff[it - ni.lcols.begin()];
  }

  // ---------------- changes ----------------
  /// Starts a pass: forgets the changed nodes of the previous one. Returns the pass's mark, also
  /// usable by the caller to stamp its own objects once per pass.
  std::uint64_t new_pass() {
    changed_.clear();
    return ++stamp_;
  }
  std::uint64_t pass() const noexcept { return stamp_; }
  /// Node k's column of H (or g_k) changed in this pass: its row of L is recomputed by refactor().
  void mark_changed(std::uint64_t k) {
    Node& n = node(k);
    if (n.queued == stamp_) return;
    n.queued = stamp_;
    changed_.push_back(k);
  }
  /// Leaves row k of L stale on purpose (H changed, L not recomputed): the stale rows and what was
  /// computed from them describe the system as it was; refresh_stale() recomputes them.
  void mark_stale(std::uint64_t k) {
    Node& n = node(k);
    if (n.stale) return;
    n.stale = true;
    stale_rows_.push_back(k);
  }
  bool has_stale() const noexcept { return !stale_rows_.empty(); }
  /// Starts a pass whose changed nodes are the stale rows (forgotten as stale): refactor() then
  /// recomputes them and their ancestors.
  void queue_stale() {
    new_pass();
    for (std::uint64_t k : stale_rows_)
      if (k >= node_base_ && k < end() && node(k).stale) mark_changed(k);
    stale_rows_.clear();
  }

  // ---------------- factorisation ----------------
  Refactored refactor();
  /// Δ of nodes first..end() only (the newest nodes: their parents are among them), without touching
  /// the list of refactored rows that the next back_substitute() starts from. on_solved(node) is
  /// called after each node's Δ is solved.
  template <class OnSolved>
  std::size_t back_substitute_from(std::uint64_t first, OnSolved&& on_solved) {
    std::size_t count = 0;
    for (std::uint64_t k = end(); k-- > std::max(first, node_base_);) {
      solve_node(k);
      on_solved(node(k));
      ++count;
    }
    return count;
  }
  template <class OnSolved>
  std::size_t back_substitute(double threshold, bool all, OnSolved&& on_solved);
  /// Block (offset .. offset + dim) of H⁻¹ on node k's columns: Σ = Σ_i Z_iᵀ Z_i with Z = L⁻¹ E,
  /// whose non-zero block rows are node k and its ancestors. Symmetric by construction.
  Eigen::MatrixXd marginal_covariance(std::uint64_t k, int offset, int dim) const;

  // ---------------- removal ----------------
  /// Drops the nodes from first_new on (an update that failed) and every reference to them in the
  /// older nodes; the changed nodes among the older ones stay queued, to be refactored.
  void truncate(std::uint64_t first_new);
  /// Drops the first m nodes, whose rows and columns the caller has eliminated already, and their
  /// blocks in the staying rows `rows` (every row of H or L with a block in the leaving columns).
  void drop_front(std::size_t m, const std::vector<std::uint64_t>& rows);

 private:
  bool compute_row(std::uint64_t k);
  double solve_node(std::uint64_t k);

  // Declared before the arrays whose storage it holds, so it is destroyed after them; held by
  // pointer, so its address survives moving the tree. Move assignment swaps the pools: the arrays
  // this tree held are freed into their own pool, which the moved-from tree keeps.
  struct PoolOwner {
    std::unique_ptr<BlockPool> pool = std::make_unique<BlockPool>();
    PoolOwner() = default;
    PoolOwner(PoolOwner&&) noexcept = default;
    PoolOwner& operator=(PoolOwner&& o) noexcept {
      pool.swap(o.pool);
      return *this;
    }
    BlockPool* get() const noexcept { return pool.get(); }
  };
  PoolOwner pool_;
  // contiguous; element 0 has id node_base_. Huge-page blocks (util/huge_page_allocator.hpp): with
  // 4 KiB pages the growth of the history cost a page fault every few updates.
  std::vector<Node, HugePageAllocator<Node>> nodes_;
  std::uint64_t node_base_ = 0, first_unsized_node_ = 0;
  std::uint64_t stamp_ = 0, mark_ = 0;
  // scratch (reused: no allocation once sizes are reached)
  std::vector<std::uint64_t> changed_, refactored_, stale_rows_, pattern_, heap_, old_cols_;
  std::vector<double> X_;
  std::array<double, kMaxNodeDim * kMaxNodeDim> S_{};
  std::array<double, kMaxNodeDim> rhs_{};
};

/// Recomputes the rows of L (and y) of the changed nodes and all their ancestors, in order. Stops
/// at the first row whose pivot is not positive, or far below the diagonal's scale (a direction the
/// factors do not constrain), and returns that node in `singular`.
inline EliminationTree::Refactored EliminationTree::refactor() {
  // min-heap of node ids on a reused vector
  auto& heap = heap_;
  heap.assign(changed_.begin(), changed_.end());
  const auto later = std::greater<std::uint64_t>();
  std::make_heap(heap.begin(), heap.end(), later);
  Refactored out;
  std::uint64_t last = kNone;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const std::uint64_t k = heap.back();
    heap.pop_back();
    if (k == last) continue;
    last = k;
    if (!compute_row(k)) {
      out.singular = k;
      return out;
    }
    ++out.rows;
    const Node& n = node(k);
    if (n.etree_parent != kNone && node(n.etree_parent).queued != stamp_) {
      node(n.etree_parent).queued = stamp_;
      heap.push_back(n.etree_parent);
      std::push_heap(heap.begin(), heap.end(), later);
    }
    refactored_.push_back(k);
  }
  return out;
}

/// Row k of L by a sparse block triangular solve against the rows above (up-looking Cholesky):
/// X_j = L_jj⁻¹ (H_jk − Σ_i L_ji X_i) for j in the row's pattern, L_kj = X_jᵀ,
/// L_kk = chol(H_kk − Σ_j X_jᵀ X_j), and y_k = L_kk⁻¹ (−g_k − Σ_j L_kj y_j). False: singular.
inline bool EliminationTree::compute_row(std::uint64_t k) {
  Node& nk = node(k);
  const int dk = nk.dim;
  const std::uint64_t mark = ++mark_;
  // pattern: the nodes reached from H's column k up the elimination tree
  pattern_.clear();
  for (std::uint64_t j : nk.hcols) {
    for (std::uint64_t p = j; p != kNone && p < k; p = node(p).etree_parent) {
      Node& np = node(p);
      if (np.stamp == mark) break;
      np.stamp = mark;
      pattern_.push_back(p);
    }
  }
  // keep the old pattern's columns too (the pattern only grows; a robust weight of 0 keeps its block)
  for (std::uint64_t j : nk.lcols)
    if (j >= node_base_ && node(j).stamp != mark) {
      node(j).stamp = mark;
      pattern_.push_back(j);
    }
  std::sort(pattern_.begin(), pattern_.end());
  // workspace X_j (d_j × dk), one after another
  std::size_t total = 0;
  for (std::uint64_t j : pattern_) {
    Node& nj = node(j);
    nj.ws = static_cast<std::uint32_t>(total);
    total += static_cast<std::size_t>(nj.dim) * dk;
  }
  if (X_.size() < total) X_.resize(total);
  std::fill(X_.begin(), X_.begin() + total, 0.0);
  for (std::size_t q = 0; q < nk.hcols.size(); ++q) {
    const Node& nj = node(nk.hcols[q]);
    std::copy(nk.hpool.begin() + nk.hoff[q], nk.hpool.begin() + nk.hoff[q] + static_cast<std::size_t>(nj.dim) * dk,
              X_.begin() + nj.ws);
  }
  double* S = S_.data();  // dk × dk
  double* rhs = rhs_.data();
  std::copy(nk.Hkk.begin(), nk.Hkk.end(), S);
  for (int c = 0; c < dk; ++c) rhs[c] = -nk.g[c];
  namespace sm = detail::small;
  for (std::uint64_t j : pattern_) {
    const Node& nj = node(j);
    double* Xj = X_.data() + nj.ws;
    for (std::size_t q = 0; q < nj.lcols.size(); ++q) {
      const std::uint64_t i = nj.lcols[q];
      if (i < node_base_) continue;
      const Node& ni = node(i);
      if (ni.stamp != mark) continue;
      sm::sub_ab(Xj, nj.dim, nj.lpool.data() + nj.loff[q], nj.dim, X_.data() + ni.ws, ni.dim, nj.dim, ni.dim, dk);
    }
    sm::solve_lower(nj.Lkk.data(), nj.pivots(), nj.dim, Xj, dk);
    sm::sub_gram(S, rhs, Xj, nj.y.data(), nj.dim, dk);
  }
  if (sm::cholesky(S, dk) >= 0) return false;
  // pivots far below the diagonal's scale: a direction the factors do not constrain
  for (int c = 0; c < dk; ++c) {
    const double piv = S[static_cast<std::size_t>(c) * dk + c];
    const double h = nk.Hkk[static_cast<std::size_t>(c) * dk + c];
    if (!(piv * piv > 1e-12 * std::max(h, 1e-300))) return false;
  }
  // store the row
  auto& old_cols = old_cols_;  // only for the parents lists
  old_cols.assign(nk.lcols.begin(), nk.lcols.end());
  nk.lcols.assign(pattern_.begin(), pattern_.end());
  nk.loff.resize(pattern_.size());
  std::size_t off = 0;
  for (std::size_t q = 0; q < pattern_.size(); ++q) {
    nk.loff[q] = static_cast<std::uint32_t>(off);
    off += static_cast<std::size_t>(node(pattern_[q]).dim) * dk;
  }
  nk.lpool.resize(off);
  for (std::size_t q = 0; q < pattern_.size(); ++q) {
    const Node& nj = node(pattern_[q]);
    double* Lkj = nk.lpool.data() + nk.loff[q];  // dk × d_j = X_jᵀ
    const double* Xj = X_.data() + nj.ws;
    for (int c = 0; c < dk; ++c)
      for (int r = 0; r < nj.dim; ++r) Lkj[c + static_cast<std::ptrdiff_t>(r) * dk] = Xj[r + static_cast<std::ptrdiff_t>(c) * nj.dim];
  }
  nk.Lkk.resize(static_cast<std::size_t>(dk) * dk + dk);
  std::copy(S, S + static_cast<std::size_t>(dk) * dk, nk.Lkk.begin());
  for (int c = 0; c < dk; ++c) nk.Lkk[static_cast<std::size_t>(dk) * dk + c] = 1.0 / S[static_cast<std::size_t>(c) * dk + c];
  nk.stale = false;
  sm::solve_lower(nk.Lkk.data(), nk.pivots(), dk, rhs, 1);
  std::copy(rhs, rhs + dk, nk.y.begin());
  // elimination tree and column lists
  for (std::uint64_t j : pattern_) {
    Node& nj = node(j);
    if (nj.etree_parent == kNone || nj.etree_parent > k) nj.etree_parent = k;
    if (!std::binary_search(old_cols.begin(), old_cols.end(), j)) nj.parents.push_back(k);
  }
  return true;
}

inline void EliminationTree::truncate(std::uint64_t first_new) {
  // blocks the dropped nodes added to older nodes are zero now (the caller subtracted them) and stay
  std::vector<std::uint64_t> keep_changed;
  for (std::uint64_t k : changed_)
    if (k < first_new) keep_changed.push_back(k);
  nodes_.resize(first_new - node_base_);
  first_unsized_node_ = end();
  for (std::uint64_t k = node_base_; k < end(); ++k) {
    Node& n = node(k);
    while (!n.hcols.empty() && n.hcols.back() >= first_new) n.hcols.pop_back(), n.hoff.pop_back();
    n.parents.erase(std::remove_if(n.parents.begin(), n.parents.end(), [&](std::uint64_t i) { return i >= first_new; }),
                    n.parents.end());
    if (n.etree_parent != kNone && n.etree_parent >= first_new) n.etree_parent = kNone;
  }
  // the etree parents of the kept nodes are recomputed by refactoring the changed ones
  changed_ = keep_changed;
  for (std::uint64_t k : changed_) node(k).queued = stamp_;
  refactored_.clear();
}

inline void EliminationTree::drop_front(std::size_t m, const std::vector<std::uint64_t>& rows) {
  const std::uint64_t c = node_base_ + m;  // first node that stays
  for (std::uint64_t k : rows) {
    Node& nk = node(k);
    std::size_t q = 0;
    while (q < nk.lcols.size() && nk.lcols[q] < c) ++q;
    if (q > 0) {
      const std::uint32_t cut = q < nk.lcols.size() ? nk.loff[q] : static_cast<std::uint32_t>(nk.lpool.size());
      nk.lpool.erase(nk.lpool.begin(), nk.lpool.begin() + cut);
      nk.lcols.erase(nk.lcols.begin(), nk.lcols.begin() + q);
      nk.loff.erase(nk.loff.begin(), nk.loff.begin() + q);
      for (auto& o : nk.loff) o -= cut;
    }
    std::size_t h = 0;
    while (h < nk.hcols.size() && nk.hcols[h] < c) ++h;
    if (h > 0) {
      // the blocks that stay move to the front of the pool, in order
      std::uint32_t out = 0;
      for (std::size_t p = h; p < nk.hcols.size(); ++p) {
        const std::size_t len = static_cast<std::size_t>(node(nk.hcols[p]).dim) * nk.dim;
        std::copy(nk.hpool.begin() + nk.hoff[p], nk.hpool.begin() + nk.hoff[p] + len, nk.hpool.begin() + out);
        nk.hoff[p] = out;
        out += static_cast<std::uint32_t>(len);
      }
      nk.hpool.resize(out);
      nk.hcols.erase(nk.hcols.begin(), nk.hcols.begin() + h);
      nk.hoff.erase(nk.hoff.begin(), nk.hoff.begin() + h);
    }
  }
  nodes_.erase(nodes_.begin(), nodes_.begin() + static_cast<std::ptrdiff_t>(m));
  node_base_ = c;
  // forget stale rows that were dropped (or recomputed meanwhile)
  stale_rows_.erase(std::remove_if(stale_rows_.begin(), stale_rows_.end(),
                                   [&](std::uint64_t k) { return k < node_base_ || !node(k).stale; }),
                    stale_rows_.end());
}

}  // namespace canyon::detail

#include <canyon/smoothers/detail/elimination_tree_solve.hpp>
