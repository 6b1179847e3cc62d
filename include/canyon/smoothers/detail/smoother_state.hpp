// SPDX-License-Identifier: MIT
#pragma once
/// \file smoother_state.hpp
/// canyon::detail::SmootherState: what the incremental smoothers hold besides their policy — the
/// factor graph, its linearisation point θ, the variables (each a slice of one node of the
/// elimination tree, smoothers/detail/elimination_tree.hpp), each factor's variables, the dense
/// marginalisation priors ("linear terms"), and the assembly of the factors' normal-equation terms
/// into the tree's blocks of H and g.
///
/// Variables have ids in elimination order, never reused: var(var_base) is the oldest held
/// (marginalisation drops variables from the front, with their nodes). Invariants: a variable's
/// node holds its scalars at [offset, offset + dim); `factors` lists every factor and linear term
/// on it; H and g are the sums of the terms of all factors at θ and of the linear terms.

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/values.hpp>
#include <canyon/linear/dense_kernels.hpp>
#include <canyon/smoothers/detail/elimination_tree.hpp>
#include <canyon/solvers/optimizer_summary.hpp>
#include <canyon/util/block_pool.hpp>
#include <canyon/util/error.hpp>
#include <canyon/util/huge_page_allocator.hpp>

namespace canyon::detail {

struct SmootherState {
  static constexpr int kMax = EliminationTree::kMaxNodeDim;
  static constexpr std::uint32_t kLinearTermStore = 0xfffffffeu;  ///< FactorRef::store of a linear term

  struct FactorRef {
    std::uint32_t store;
    std::uint32_t index;
  };
  // The per-variable arrays come from the tree's BlockPool (util/block_pool.hpp).
  struct Var {
    Var() = default;
    explicit Var(BlockPool* p) : factors(PoolAllocator<FactorRef>(p)), theta_shift(PoolAllocator<double>(p)) {}
    RawKey key = 0;
    std::uint32_t slot = 0;        ///< in theta
    std::uint64_t node = 0;
    int offset = 0;                ///< first scalar inside its node
    int dim = 0;
    bool alive = false;
    bool candidate = false;        ///< queued for the relinearisation check
    std::uint32_t pending = 0;     ///< factors about to be attached (attach_factors)
    PoolVector<FactorRef> factors;
    PoolVector<double> theta_shift;  ///< change of the linearisation point in this update
  };
  /// A dense Gaussian term ½ δᵀ P δ + gᵀ δ, δ = x − x̄, on a set of variables (a marginalisation prior).
  struct LinearTerm {
    bool alive = false;
    std::vector<std::uint64_t> vars;
    std::vector<int> offsets;  ///< of each variable inside the term
    int dim = 0;
    Eigen::MatrixXd P;
    Eigen::VectorXd g;         ///< gradient at the current linearisation point
    std::uint64_t stamp = 0;
  };
  /// Which blocks apply_factor writes: all; only those outside the rows and columns of the nodes
  /// re-assembled in this pass (Node::reassembled == tree.pass()); only those inside.
  enum class Blocks { kAll, kPlain, kReassembled };

  // Declared first: the tree owns the pool the variables' arrays come from.
  EliminationTree tree;
  FactorGraph graph;
  Values theta;  ///< linearisation points
  template <class T>
  using GrowingArray = std::vector<T, HugePageAllocator<T>>;
  GrowingArray<Var> vars;
  std::uint64_t var_base = 0;
  std::unordered_map<RawKey, std::uint64_t> var_index;
  std::vector<LinearTerm> linear_terms;
  // per factor store: variables of each factor (store arity per factor), stamps
  std::vector<GrowingArray<std::uint64_t>> fvars, fstamp;
  std::vector<int> farity;
  // scratch of one factor's linearisation (reused: no allocation once sizes are reached)
  std::vector<double> A, b;
  std::array<double, kMax * kMax> G{};  ///< one factor's AᵀA
  std::array<double, kMax> gb{};
  std::array<int, kMax> pos{};
  std::vector<const double*> ptrs;
  std::vector<const Var*> blk;
  std::vector<RawKey> keys;
  std::vector<std::uint64_t> attach_scratch;
  // keys marginalised recently, for clear messages (bounded: the oldest are forgotten)
  std::unordered_set<RawKey> marginalized;
  std::vector<RawKey> marginalized_fifo;
  std::size_t marginalized_head = 0;
  static constexpr std::size_t kRememberMarginalized = 1u << 18;

  // ---------------- access ----------------
  std::uint64_t vars_end() const { return var_base + vars.size(); }
  Var& var(std::uint64_t v) { return vars[v - var_base]; }
  const Var& var(std::uint64_t v) const { return vars[v - var_base]; }
  bool var_alive(std::uint64_t v) const { return v >= var_base && v < vars_end() && var(v).alive; }
  double* delta_of(const Var& v) { return tree.node(v.node).delta.data() + v.offset; }
  const double* delta_of(const Var& v) const { return tree.node(v.node).delta.data() + v.offset; }
  double* theta_of(const Var& v) { return theta.data() + theta.slots()[v.slot].offset; }
  const double* theta_of(const Var& v) const { return theta.data() + theta.slots()[v.slot].offset; }
  std::uint64_t& factor_stamp(const FactorRef& f) { return fstamp[f.store][f.index]; }
  const std::uint64_t* factor_vars(const FactorRef& f) const {
    return fvars[f.store].data() + static_cast<std::size_t>(f.index) * farity[f.store];
  }
  int arity(const FactorRef& f) const { return graph.stores()[f.store]->arity_of(f.index); }
  bool reassembled_now(std::uint64_t k) const { return tree.node(k).reassembled == tree.pass(); }

  // ---------------- building ----------------
  void add_variables(const Values& nv, double time, std::uint64_t serial, int max_node_dim);
  void register_factor(const FactorId& id);
  void attach_factors(const std::vector<FactorId>& ids);
  void apply_factor(const FactorRef& f, double sign, Blocks which = Blocks::kAll);
  void zero_node_blocks(std::uint64_t k);
  /// θ + Δ of the alive variables with ids in [first, end).
  Values estimates_of(std::uint64_t first, std::uint64_t end) const;
  /// Forgets the variables [var_base, end) (marginalised): their entries and θ; remembers their keys.
  void forget_front_vars(std::uint64_t end) {
    for (std::uint64_t v = var_base; v < end; ++v) {
      var_index.erase(var(v).key);
      theta.erase(var(v).key);
      remember_marginalized(var(v).key);
    }
    vars.erase(vars.begin(), vars.begin() + static_cast<std::ptrdiff_t>(end - var_base));
    var_base = end;
  }

  void remember_marginalized(RawKey k) {
    if (marginalized_fifo.capacity() == 0) {
      // sized for the bound at the first one: the set never rehashes mid-stream (a rehash of 10^5
      // keys took one fixed-lag update 22 ms) and the list is compacted in place
      marginalized.reserve(kRememberMarginalized + 1);
      marginalized_fifo.reserve(2 * kRememberMarginalized + 2);
    }
    marginalized.insert(k);
    marginalized_fifo.push_back(k);
    if (marginalized_fifo.size() - marginalized_head > kRememberMarginalized) {
      marginalized.erase(marginalized_fifo[marginalized_head]);
      ++marginalized_head;
      if (marginalized_head * 2 > marginalized_fifo.size()) {
        marginalized_fifo.erase(marginalized_fifo.begin(),
                                marginalized_fifo.begin() + static_cast<std::ptrdiff_t>(marginalized_head));
        marginalized_head = 0;
      }
    }
  }
  /// Throws IndeterminateSystemError naming the variables of node k.
  [[noreturn]] void throw_indeterminate(std::uint64_t k) const {
    std::vector<RawKey> named;
    std::string names;
    for (std::uint64_t v : tree.node(k).vars) {
      named.push_back(var(v).key);
      names += (names.empty() ? "" : ", ") + key_to_string(var(v).key);
    }
    throw IndeterminateSystemError("canyon::IncrementalSmoother: indeterminate linear system: the factors do not "
                                   "determine (some direction of) " + names,
                                   named);
  }
  /// The id of the variable with key k; names it (and says when it was marginalised) if absent.
  std::uint64_t checked_var(RawKey k) const {
    const auto it = var_index.find(k);
    if (it == var_index.end()) {
      if (marginalized.count(k)) throw Error("canyon::IncrementalSmoother: " + key_to_string(k) + " was marginalised");
      throw Error("canyon::IncrementalSmoother: no variable " + key_to_string(k));
    }
    return it->second;
  }

 private:
  void apply_one_node(const double* A, int R, int D, int n, double sign, Blocks which);
};

inline void SmootherState::add_variables(const Values& nv, double time, std::uint64_t serial, int max_node_dim) {
  const auto& slots = nv.slots();
  int node_dim = max_node_dim + 1;  // forces a new node for the first variable
  for (std::uint32_t s = 0; s < slots.size(); ++s) {
    if (!slots[s].alive) continue;
    const int dim = slots[s].dim;
    if (dim > max_node_dim)
      throw Error("canyon::IncrementalSmoother: " + key_to_string(slots[s].key) + " has dimension " +
                  std::to_string(dim) + ", more than max_node_dim = " + std::to_string(max_node_dim));
    if (node_dim + dim > max_node_dim) {
      tree.add_node(time, serial);
      node_dim = 0;
    }
    const std::uint64_t k = tree.end() - 1;
    EliminationTree::Node& node = tree.node(k);
    const std::uint64_t v = vars_end();
    vars.emplace_back(tree.pool());
    Var& var = vars.back();
    var.key = slots[s].key;
    theta.insert_raw(var.key, dim, nv.data() + slots[s].offset);
    var.slot = theta.slot_of(var.key);
    var.node = k;
    var.offset = node.dim;
    var.dim = dim;
    var.alive = true;
    node.vars.push_back(v);
    node.dim += dim;
    node_dim = node.dim;
    var_index.emplace(var.key, v);
  }
  tree.size_new_nodes();
}

inline void SmootherState::register_factor(const FactorId& id) {
  const auto& store = *graph.stores()[id.store];
  const int n = store.arity();  // the store's largest arity: factors of a dynamic store vary
  if (fvars.size() <= id.store) {
    fvars.resize(id.store + 1);
    fstamp.resize(id.store + 1);
    farity.resize(id.store + 1, 0);
  }
  farity[id.store] = n;
  // grown by doubling, or exactly while within what reserve() set aside (nothing is copied then)
  const std::size_t need = (static_cast<std::size_t>(id.index) + 1) * n;
  GrowingArray<std::uint64_t>& fv_all = fvars[id.store];
  GrowingArray<std::uint64_t>& fs_all = fstamp[id.store];
  if (fv_all.size() < need) fv_all.resize(need <= fv_all.capacity() ? need : std::max(need, 2 * fv_all.size()));
  if (fs_all.size() <= id.index)
    fs_all.resize(id.index < fs_all.capacity() ? id.index + 1 : std::max<std::size_t>(id.index + 1, 2 * fs_all.size()), 0);
  fstamp[id.store][id.index] = 0;
  keys.resize(n);
  store.keys_into(id.index, keys.data());
  std::uint64_t* fv = fvars[id.store].data() + static_cast<std::size_t>(id.index) * n;
  const int ni = store.arity_of(id.index);
  for (int j = 0; j < ni; ++j) fv[j] = var_index.at(keys[j]);
  int rows = store.residual_dim_of(id.index), cols = 0;
  for (int j = 0; j < ni; ++j) cols += store.var_dim_of(id.index, j);
  if (cols > kMax)
    throw Error(std::string("canyon::IncrementalSmoother: a factor (") + store.type_name() + ") connects " +
                std::to_string(cols) + " scalars, more than " + std::to_string(kMax));
  if (A.size() < static_cast<std::size_t>(rows * cols)) A.resize(rows * cols);
  if (b.size() < static_cast<std::size_t>(rows)) b.resize(rows);
  if (ptrs.size() < static_cast<std::size_t>(n)) ptrs.resize(n), blk.resize(n);
}

/// Appends the new factors to their variables' factor lists, each list grown once to its final
/// size (a position variable gets ~25 factors in one update: growing by push_back cost five
/// allocations per variable).
inline void SmootherState::attach_factors(const std::vector<FactorId>& ids) {
  std::vector<std::uint64_t>& touched = attach_scratch;
  touched.clear();
  for (const FactorId& id : ids) {
    const std::uint64_t* fv = factor_vars(FactorRef{id.store, id.index});
    for (int j = 0; j < arity(FactorRef{id.store, id.index}); ++j) {
      Var& v = var(fv[j]);
      if (v.pending == 0) touched.push_back(fv[j]);
      ++v.pending;
    }
  }
  for (std::uint64_t vi : touched) {
    Var& v = var(vi);
    v.factors.reserve(v.factors.size() + v.pending);
    v.pending = 0;
  }
  for (const FactorId& id : ids) {
    const std::uint64_t* fv = factor_vars(FactorRef{id.store, id.index});
    for (int j = 0; j < arity(FactorRef{id.store, id.index}); ++j) var(fv[j]).factors.push_back(FactorRef{id.store, id.index});
  }
}

/// Adds sign × (AᵀA, Aᵀb) of one factor, linearised at θ, to H and g. The factor is a few scalars
/// wide (R rows, D ≤ kMax columns): its terms are formed by plain loops over the contiguous columns
/// of A into a fixed buffer, then scattered into the blocks of H.
inline void SmootherState::apply_factor(const FactorRef& f, double sign, Blocks which) {
  const FactorStoreBase& store = *graph.stores()[f.store];
  const int n = store.arity_of(f.index);
  const int R = store.residual_dim_of(f.index);
  const std::uint64_t* fv = factor_vars(f);
  int D = 0;
  for (int j = 0; j < n; ++j) {
    const Var& v = var(fv[j]);
    ptrs[j] = theta_of(v);
    blk[j] = &v;
    D += v.dim;
  }
  store.linearize_one(f.index, ptrs.data(), A.data(), b.data());
  bool one_node = true;
  for (int j = 1; j < n; ++j) one_node &= blk[j]->node == blk[0]->node;
  if (one_node) return apply_one_node(A.data(), R, D, n, sign, which);
  double* Gp = G.data();  // column-major D × D, upper triangle
  detail::small::normal_terms(A.data(), b.data(), R, D, sign, Gp, kMax, gb.data());
  auto wanted = [&](std::uint64_t ka, std::uint64_t kb) {
    if (which == Blocks::kAll) return true;
    const bool re = reassembled_now(ka) || reassembled_now(kb);
    return which == Blocks::kReassembled ? re : !re;
  };
  int ca = 0;
  for (int a = 0; a < n; ++a) {
    const Var& va = *blk[a];
    EliminationTree::Node& na = tree.node(va.node);
    if (wanted(va.node, va.node)) {
      double* g = na.g.data() + va.offset;
      for (int i = 0; i < va.dim; ++i) g[i] += gb[ca + i];
      tree.mark_changed(va.node);
    }
    int cb = 0;
    for (int bi = 0; bi < n; ++bi) {
      const Var& vb = *blk[bi];
      if (va.node <= vb.node && wanted(va.node, vb.node)) {
        double* H = va.node == vb.node ? na.Hkk.data() : tree.h_block(tree.node(vb.node), va.node, na.dim);
        H += static_cast<std::size_t>(vb.offset) * na.dim + va.offset;
        for (int c = 0; c < vb.dim; ++c) {
          double* col = H + static_cast<std::size_t>(c) * na.dim;
          const int j = cb + c;
          for (int i = 0; i < va.dim; ++i) {
            const int q = ca + i;
            col[i] += q <= j ? Gp[j * kMax + q] : Gp[q * kMax + j];
          }
        }
        tree.mark_changed(vb.node);  // the later node's row of L reads column vb.node of H
      }
      cb += vb.dim;
    }
    ca += va.dim;
  }
}

/// apply_factor of a factor inside one node (all GNSS factors): the columns of A map to rows of
/// the node's dense H_kk, and one D × D loop adds the whole term.
inline void SmootherState::apply_one_node(const double* Am, int R, int D, int n, double sign, Blocks which) {
  const std::uint64_t k = blk[0]->node;
  if (which != Blocks::kAll && reassembled_now(k) != (which == Blocks::kReassembled)) return;
  EliminationTree::Node& nk = tree.node(k);
  int* p = pos.data();
  for (int j = 0, c = 0; j < n; ++j)
    for (int q = 0; q < blk[j]->dim; ++q) p[c++] = blk[j]->offset + q;
  const std::size_t dk = static_cast<std::size_t>(nk.dim);
  double* H = nk.Hkk.data();
  double* g = nk.g.data();
  if (R == 1) {  // pseudorange, Doppler: G = sign · a aᵀ
    const double sb = sign * b[0];
    for (int j = 0; j < D; ++j) {
      const double sa = sign * Am[j];
      g[p[j]] += sb * Am[j];
      double* col = H + p[j] * dk;
      for (int i = 0; i < D; ++i) col[p[i]] += sa * Am[i];
    }
    tree.mark_changed(k);
    return;
  }
  for (int j = 0; j < D; ++j) {
    const double* aj = Am + static_cast<std::ptrdiff_t>(j) * R;
    double s = 0.0;
    for (int r = 0; r < R; ++r) s += aj[r] * b[r];
    g[p[j]] += sign * s;
    double* col = H + p[j] * dk;
    for (int i = 0; i <= j; ++i) {
      const double* ai = Am + static_cast<std::ptrdiff_t>(i) * R;
      double t = 0.0;
      for (int r = 0; r < R; ++r) t += ai[r] * aj[r];
      t *= sign;
      col[p[i]] += t;
      if (i != j) H[p[i] * dk + p[j]] += t;
    }
  }
  tree.mark_changed(k);
}

/// Zeroes row and column k of H (H_kk, the blocks H_jk stored in k and H_kj stored in later
/// nodes j) and g_k before re-assembly. The later nodes are found through k's factors.
inline void SmootherState::zero_node_blocks(std::uint64_t k) {
  EliminationTree::Node& nk = tree.node(k);
  std::fill(nk.Hkk.begin(), nk.Hkk.end(), 0.0);
  std::fill(nk.g.begin(), nk.g.end(), 0.0);
  std::fill(nk.hpool.begin(), nk.hpool.end(), 0.0);
  for (std::uint64_t u : nk.vars)
    for (const FactorRef& f : var(u).factors) {
      const std::uint64_t* fv = factor_vars(f);
      for (int j = 0; j < arity(f); ++j) {
        const std::uint64_t kj = var(fv[j]).node;
        if (kj <= k) continue;
        EliminationTree::Node& nj = tree.node(kj);
        double* H = tree.h_block(nj, k, nk.dim);
        std::fill(H, H + static_cast<std::size_t>(nk.dim) * nj.dim, 0.0);
      }
    }
  tree.mark_changed(k);
}

inline Values SmootherState::estimates_of(std::uint64_t first, std::uint64_t end) const {
  Values out;
  std::vector<double> x;
  for (std::uint64_t v = first; v < end; ++v) {
    if (!var_alive(v)) continue;
    const Var& vr = var(v);
    const double* th = theta_of(vr);
    const double* d = delta_of(vr);
    x.resize(vr.dim);
    for (int c = 0; c < vr.dim; ++c) x[c] = th[c] + d[c];
    out.insert_raw(vr.key, vr.dim, x.data());
  }
  return out;
}

}  // namespace canyon::detail
