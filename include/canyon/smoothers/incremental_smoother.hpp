// SPDX-License-Identifier: MIT
#pragma once
/// \file incremental_smoother.hpp
/// canyon::IncrementalSmoother: a re-linearising smoother for streaming use, in the spirit of iSAM2
/// (Kaess et al. 2012), built on an incremental block Cholesky factorisation H = L Lᵀ of the
/// Gauss-Newton system in a fixed elimination order: the order in which variables were added.
///
/// Why this design (docs/smoothers.md has the measurements): on a positioning chain the newest
/// variables come last, so a new epoch changes only the last rows of L — exactly the part an
/// up-looking Cholesky recomputes from the rows above it, which are kept. Each update therefore
///  1. relinearises the variables whose linearisation point moved by more than a per-kind threshold
///     (fluid relinearisation): their factors are linearised again at the new point (robust-kernel
///     weights refreshed); a node most of whose factors moved has its blocks of H and g re-assembled
///     from scratch, elsewhere the factors' old terms are subtracted and the new ones added. Past
///     epochs are checked every relinearize_skip updates, the newest at every one;
///  2. adds the new factors' terms;
///  3. recomputes, in elimination order, the rows of L whose column of H changed and their ancestors
///     in the elimination tree (for a chain: the last one or two epochs), each row by a sparse block
///     triangular solve against the kept rows;
///  4. back-substitutes from the newest variables towards the past and stops in every branch whose
///     solution changed by less than a threshold ("wildfire", as iSAM2).
/// Variables are grouped into *nodes* — the variables of one update, up to max_node_dim scalars —
/// whose blocks are dense, so the inner loops are small dense matrix products on contiguous storage.
/// Nothing is reordered: a factor that links the newest variables with very old ones (a loop
/// closure) makes the whole range between them be recomputed; positioning chains have none.
///
/// estimate(key) is the current linearisation point plus the (wildfire) solution; estimate() of all
/// variables does one exact back-substitution over the whole history (O(n), cached until the next
/// update). marginal_covariance(key) solves with L for the variable's columns: O(1) for the newest
/// variables, growing with the number of epochs after it.
///
/// The same engine marginalises its oldest nodes into a dense Gaussian prior on their separator
/// (Schur complement, see FixedLagSmoother in fixed_lag_smoother.hpp), which keeps time and memory
/// per update bounded forever.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <queue>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "canyon/core/factor_graph.hpp"
#include "canyon/core/values.hpp"
#include "canyon/solvers/optimizer_summary.hpp"
#include "canyon/util/block_pool.hpp"
#include "canyon/util/error.hpp"
#include "canyon/util/huge_page_allocator.hpp"

namespace canyon {

struct IncrementalSmootherSettings {
  /// A variable is relinearised when a component of its solution Δ (distance of the estimate from the
  /// linearisation point, in the variable's units) exceeds this. Per-kind values override it.
  double relinearize_threshold = 0.1;
  /// Back-substitution continues into older variables only while their Δ changes by more than this
  /// (largest component). 0 gives the exact solution at every update.
  double wildfire_threshold = 1e-3;
  /// Largest node (the dense unit of the factorisation): variables added in one update are split into
  /// nodes of at most this many scalars.
  int max_node_dim = 32;
  /// Variables older than the newest epoch are checked for relinearisation only at every
  /// relinearize_skip-th update (iSAM2's relinearizeSkip); an update's new variables are checked in
  /// that update and at the start of the next one. Candidates found meanwhile wait, with their Δ
  /// still solved and used, so a past epoch that keeps moving is relinearised once per skip rather
  /// than at every update, and each relinearisation's refactorisation from it to the newest row is
  /// shared. finish(), and the fixed-lag smoother's relinearisation of its front, check everything.
  /// 1 checks all at every update.
  int relinearize_skip = 10;
  /// Gauss-Newton iterations per update: after the first, variables that moved beyond their
  /// threshold (mostly the new epoch's, linearised at their initial values) are relinearised and
  /// the changed rows solved again, so the newest estimate is converged rather than one step.
  int iterations_per_update = 2;
  /// Largest max_node_dim (the dense workspaces have this fixed capacity: no allocation per row).
  static constexpr int kMaxNodeDim = 64;

  template <class V>
  void set_relinearize_threshold(double t) {
    if (!(t >= 0.0)) throw Error("canyon: relinearisation threshold must be >= 0");
    per_kind_[detail::kind_index<V>()] = t;
  }
  double relinearize_threshold_of(RawKey k) const {
    const double t = per_kind_[raw_key_kind(k)];
    return std::isnan(t) ? relinearize_threshold : t;
  }

 private:
  std::array<double, 256> per_kind_ = [] {
    std::array<double, 256> a{};
    a.fill(std::numeric_limits<double>::quiet_NaN());
    return a;
  }();
};

/// What one update did.
struct SmootherUpdateStats {
  std::size_t variables_added = 0;
  std::size_t factors_added = 0;
  std::size_t variables_relinearized = 0;
  std::size_t factors_relinearized = 0;
  std::size_t nodes_reassembled = 0;     ///< nodes whose blocks of H were re-assembled from scratch
  std::size_t rows_refactored = 0;       ///< nodes whose row of L was recomputed
  std::size_t nodes_back_substituted = 0;
  std::size_t variables_marginalized = 0;
};

namespace detail {
/// Dense kernels on the small column-major blocks of the smoother (a node is ≤ kMaxNodeDim wide,
/// typically 5-9): plain loops, which at these sizes beat the dispatch and blocking of Eigen's
/// dynamic-size products and triangular solves.
namespace small {
/// C (m × n, leading dimension ldc) −= A (m × p) · B (p × n).
inline void sub_ab(double* C, int ldc, const double* A, int lda, const double* B, int ldb, int m, int p, int n) {
  for (int j = 0; j < n; ++j) {
    double* c = C + static_cast<std::ptrdiff_t>(j) * ldc;
    for (int q = 0; q < p; ++q) {
      const double b = B[q + static_cast<std::ptrdiff_t>(j) * ldb];
      const double* a = A + static_cast<std::ptrdiff_t>(q) * lda;
      for (int i = 0; i < m; ++i) c[i] -= a[i] * b;
    }
  }
}
/// X (d × n) ← L⁻¹ X for lower-triangular L (d × d) whose reciprocal pivots 1/L_ii are inv (d).
/// (The reciprocals are kept with L: a division per pivot in the chain of dependent steps cost
/// more than the rest of a back-substitution step.)
inline void solve_lower(const double* L, const double* inv, int d, double* X, int n) {
  for (int j = 0; j < n; ++j) {
    double* x = X + static_cast<std::ptrdiff_t>(j) * d;
    for (int i = 0; i < d; ++i) {
      const double* l = L + static_cast<std::ptrdiff_t>(i) * d;
      const double xi = x[i] * inv[i];
      x[i] = xi;
      for (int r = i + 1; r < d; ++r) x[r] -= l[r] * xi;
    }
  }
}
/// x (d) ← L⁻ᵀ x for lower-triangular L (d × d) with reciprocal pivots inv (d).
inline void solve_lower_transposed(const double* L, const double* inv, int d, double* x) {
  for (int i = d; i-- > 0;) {
    const double* l = L + static_cast<std::ptrdiff_t>(i) * d;
    double s = x[i];
    for (int r = i + 1; r < d; ++r) s -= l[r] * x[r];
    x[i] = s * inv[i];
  }
}
/// One factor's normal-equation terms: the upper triangle of G (D × D, column-major, leading
/// dimension ldg) = sign · AᵀA and gb (D) = sign · Aᵀb, for A (R × D, column-major) and b (R).
inline void normal_terms(const double* A, const double* b, int R, int D, double sign, double* G, int ldg, double* gb) {
  for (int j = 0; j < D; ++j) {
    const double* aj = A + static_cast<std::ptrdiff_t>(j) * R;
    double s = 0.0;
    for (int r = 0; r < R; ++r) s += aj[r] * b[r];
    gb[j] = sign * s;
    for (int i = 0; i <= j; ++i) {
      const double* ai = A + static_cast<std::ptrdiff_t>(i) * R;
      double t = 0.0;
      for (int r = 0; r < R; ++r) t += ai[r] * aj[r];
      G[static_cast<std::ptrdiff_t>(j) * ldg + i] = sign * t;
    }
  }
}
/// Lower triangle of S (n × n) −= Xᵀ X, and r (n) −= Xᵀ y, for X (d × n).
inline void sub_gram(double* S, double* r, const double* X, const double* y, int d, int n) {
  for (int c = 0; c < n; ++c) {
    const double* xc = X + static_cast<std::ptrdiff_t>(c) * d;
    double t = 0.0;
    for (int i = 0; i < d; ++i) t += xc[i] * y[i];
    r[c] -= t;
    for (int q = c; q < n; ++q) {
      const double* xq = X + static_cast<std::ptrdiff_t>(q) * d;
      double u = 0.0;
      for (int i = 0; i < d; ++i) u += xq[i] * xc[i];
      S[q + static_cast<std::ptrdiff_t>(c) * n] -= u;
    }
  }
}
/// In-place Cholesky of the lower triangle of S (n × n): S = L Lᵀ, the strict upper part set to 0.
/// Returns the first column whose pivot is not positive (or not finite), or −1.
inline int cholesky(double* S, int n) {
  for (int j = 0; j < n; ++j) {
    double* sj = S + static_cast<std::ptrdiff_t>(j) * n;
    for (int q = 0; q < j; ++q) {
      const double* sq = S + static_cast<std::ptrdiff_t>(q) * n;
      const double l = sq[j];
      for (int i = j; i < n; ++i) sj[i] -= sq[i] * l;
    }
    const double p = sj[j];
    if (!(p > 0.0) || !std::isfinite(p)) return j;
    const double piv = std::sqrt(p);
    sj[j] = piv;
    for (int i = j + 1; i < n; ++i) sj[i] /= piv;
    for (int i = 0; i < j; ++i) sj[i] = 0.0;
  }
  return -1;
}
}  // namespace small
}  // namespace detail

class IncrementalSmoother {
 public:
  explicit IncrementalSmoother(IncrementalSmootherSettings settings = {}) : settings_(settings) {
    if (settings_.max_node_dim < 1 || settings_.max_node_dim > IncrementalSmootherSettings::kMaxNodeDim)
      throw Error("canyon: max_node_dim must be in [1, " + std::to_string(IncrementalSmootherSettings::kMaxNodeDim) + "]");
    if (settings_.relinearize_skip < 1) throw Error("canyon: relinearize_skip must be >= 1");
  }
  IncrementalSmoother(const IncrementalSmoother&) = delete;
  IncrementalSmoother& operator=(const IncrementalSmoother&) = delete;
  /// Movable; a moved-from smoother may only be destroyed or assigned a new one.
  IncrementalSmoother(IncrementalSmoother&&) = default;
  IncrementalSmoother& operator=(IncrementalSmoother&&) = default;
  virtual ~IncrementalSmoother() = default;

  /// Adds new variables (with their initial estimates) and new factors, relinearises what moved,
  /// updates the factorisation and the estimate. Throws, leaving the smoother as it was, when a
  /// variable is added twice, a factor refers to a variable the smoother does not hold (naming it,
  /// and saying so when it was marginalised), a new variable is touched by no factor, or the system
  /// becomes indeterminate (IndeterminateSystemError names the variables).
  /// `time` stamps the new variables (used by FixedLagSmoother).
  SmootherUpdateStats update(FactorGraph new_factors, const Values& new_values,
                             double time = std::numeric_limits<double>::quiet_NaN()) {
    SmootherUpdateStats st;
    // ---- validate before touching anything ----
    for (const Slot& s : new_values.slots()) {
      if (!s.alive) continue;
      if (var_index_.count(s.key))
        throw Error("canyon::IncrementalSmoother: variable " + key_to_string(s.key) + " was added twice");
      if (marginalized_.count(s.key))
        throw Error("canyon::IncrementalSmoother: variable " + key_to_string(s.key) +
                    " was marginalised already and cannot be added again");
    }
    {
      std::vector<std::uint8_t>& touched_new = touched_new_;  // scratch kept between updates
      touched_new.assign(new_values.slots().size(), 0);
      std::vector<RawKey>& keys = keys_;
      for (const auto& store : new_factors.stores()) {
        if (!store) continue;
        keys.resize(store->arity());  // the largest arity of the store
        for (std::size_t i = 0; i < store->capacity(); ++i) {
          if (!store->alive(i)) continue;
          store->keys_into(i, keys.data());
          for (int j = 0; j < store->arity_of(i); ++j) {
            const RawKey k = keys[j];
            const std::uint32_t ns = new_values.slot_of(k);
            if (ns != Values::kNoSlot) {
              if (new_values.slots()[ns].dim != store->var_dim_of(i, j))
                throw Error("canyon::IncrementalSmoother: " + key_to_string(k) + " has dimension " +
                            std::to_string(new_values.slots()[ns].dim) + " but a factor expects " +
                            std::to_string(store->var_dim_of(i, j)));
              touched_new[ns] = 1;
            } else if (!var_index_.count(k)) {
              if (marginalized_.count(k))
                throw Error("canyon::IncrementalSmoother: a new factor refers to " + key_to_string(k) +
                            ", which was marginalised (it is older than the smoother's window)");
              throw Error("canyon::IncrementalSmoother: a new factor refers to " + key_to_string(k) +
                          ", which is neither in the smoother nor among the new values");
            }
          }
        }
      }
      for (std::uint32_t s = 0; s < new_values.slots().size(); ++s)
        if (new_values.slots()[s].alive && !touched_new[s])
          throw IndeterminateSystemError(
              "canyon::IncrementalSmoother: new variable " + key_to_string(new_values.slots()[s].key) +
                  " is touched by no factor (add a prior or a measurement)",
              {new_values.slots()[s].key});
    }
    const std::uint64_t first_new_node = nodes_end();
    const std::uint64_t first_new_var = vars_end();
    const std::size_t factors_before = graph_.size();
    ++stamp_;
    changed_nodes_.clear();

    // ---- 1. fluid relinearisation of the variables that moved ----
    ++update_count_;
    check_all_ = settings_.relinearize_skip <= 1 || threshold_factor_ != 1.0 ||
                 update_count_ % static_cast<std::uint64_t>(settings_.relinearize_skip) == 0;
    relinearize_moved(st);

    // ---- 2. new variables and nodes ----
    if (!new_values.empty()) ++update_serial_;
    add_variables(new_values, time);
    st.variables_added = vars_end() - first_new_var;

    // ---- 3. new factors ----
    std::vector<FactorId>& ids = new_ids_;  // scratch kept between updates
    graph_.absorb(std::move(new_factors), ids);
    for (const FactorId& id : ids) register_factor(id);
    attach_factors(ids);
    for (const FactorId& id : ids) apply_factor(FactorRef{id.store, id.index}, +1.0);
    st.factors_added = graph_.size() - factors_before;

    // ---- 4. refactorise the changed rows and their ancestors ----
    try {
      st.rows_refactored = refactor();
    } catch (const IndeterminateSystemError&) {
      rollback(ids, first_new_var, first_new_node);
      throw;
    }
    // ---- 5./6. back-substitution (wildfire), and further Gauss-Newton iterations on what moved ----
    // Between iterations only this update's new nodes are solved (they are the last in the
    // elimination order, so their Δ is exact without the older ones): the new epoch, linearised at
    // its initial values, is what the next iteration relinearises. Older variables that moved are
    // found by the one wildfire back-substitution at the end, over every row refactored in the
    // update, and are relinearised at the next update. One wildfire pass per update instead of one
    // per iteration (on the streaming chain 61 nodes solved per update instead of 106). An update
    // without new variables (finish()) has no newest part: each iteration solves in full.
    for (int it = 1; it < settings_.iterations_per_update; ++it) {
      if (first_new_node < nodes_end())
        st.nodes_back_substituted += back_substitute_from(first_new_node);
      else
        st.nodes_back_substituted += back_substitute(settings_.wildfire_threshold);
      if (relin_candidates_.empty()) break;
      ++stamp_;
      changed_nodes_.clear();
      relinearize_moved(st);
      if (relin_vars_.empty()) break;
      try {
        st.rows_refactored += refactor();
      } catch (const IndeterminateSystemError&) {
        rollback({}, vars_end(), nodes_end());
        throw;
      }
    }
    st.nodes_back_substituted += back_substitute(settings_.wildfire_threshold);
    exact_valid_ = settings_.wildfire_threshold == 0.0;
    after_update(st, time);
    return st;
  }

  /// Ends a stream: relinearises, with the thresholds scaled by `threshold_factor`, until no variable
  /// moves beyond them (at most `max_updates` rounds, each an update without new factors), so the
  /// whole track reaches the batch optimum. Returns the number of rounds.
  int finish(int max_updates = 10, double threshold_factor = 0.05) {
    threshold_factor_ = threshold_factor;
    int n = 0;
    try {
      refresh_stale_rows();
      back_substitute(0.0, /*all=*/true);  // exact Δ everywhere; collects the candidates
      for (; n < max_updates && !relin_candidates_.empty(); ++n) {
        const SmootherUpdateStats st = update(FactorGraph(), Values());
        if (st.variables_relinearized == 0) break;
      }
    } catch (...) {
      threshold_factor_ = 1.0;
      throw;
    }
    threshold_factor_ = 1.0;
    return n;
  }

  /// Current estimate of one variable: linearisation point + Δ (Δ from the wildfire back-substitution).
  template <class V>
  typename V::Vector estimate(Key<V> key) const {
    const Var& var = var_at(checked_var(key.raw()));
    typename V::Vector x = theta_.get(key);
    const double* d = delta_of(var);
    for (int c = 0; c < V::dim; ++c) x[c] += d[c];
    return x;
  }
  /// Estimates of all variables, from an exact back-substitution over the whole history.
  Values estimate() {
    refresh_stale_rows();
    if (!exact_valid_) {
      back_substitute(0.0, /*all=*/true);
      exact_valid_ = true;
    }
    return estimates_of(var_base_, vars_end());
  }
  /// Marginal covariance of one variable (the Gaussian approximation at the current linearisation).
  template <class V>
  Eigen::Matrix<double, V::dim, V::dim> marginal_covariance(Key<V> key) {
    const Var& var = var_at(checked_var(key.raw()));
    refresh_stale_rows();
    const Eigen::MatrixXd S = marginal_block(var);
    return S;
  }

  bool exists(RawKey key) const { return var_index_.count(key) != 0; }
  template <class V>
  bool exists(Key<V> key) const { return exists(key.raw()); }
  /// Number of variables and factors held now (marginalised ones excluded).
  std::size_t num_variables() const { return var_index_.size(); }
  std::size_t num_factors() const { return graph_.size(); }
  /// The factors held now and their linearisation points (for a batch solve of the same graph).
  const FactorGraph& factors() const noexcept { return graph_; }
  const Values& linearization_point() const noexcept { return theta_; }
  const IncrementalSmootherSettings& settings() const noexcept { return settings_; }
  /// Number of nodes (dense elimination units) held now.
  std::size_t num_nodes() const { return nodes_.size(); }

 protected:
  struct FactorRef {
    std::uint32_t store;
    std::uint32_t index;
  };
  static constexpr std::uint32_t kLinearTermStore = 0xfffffffeu;
  static constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();

  // The per-variable and per-node arrays come from the smoother's BlockPool (util/block_pool.hpp):
  // an update creates a node and five variables with some thirty small arrays (41.9 heap
  // allocations per update on the streaming chain, and fresh 4 KiB heap pages; now 10.0).
  struct Var {
    Var() = default;
    explicit Var(BlockPool* p) : factors(PoolAllocator<FactorRef>(p)), theta_shift(PoolAllocator<double>(p)) {}
    RawKey key = 0;
    std::uint32_t slot = 0;        // in theta_
    std::uint64_t node = 0;
    int offset = 0;                // first scalar inside its node
    int dim = 0;
    bool alive = false;
    bool candidate = false;        // queued for the relinearisation check
    std::uint32_t pending = 0;     // factors about to be attached (attach_factors)
    PoolVector<FactorRef> factors;
    PoolVector<double> theta_shift;  // change of the linearisation point in this update
  };

  /// One elimination unit: consecutive variables, their block row of H (upper blocks H_jk, j < k,
  /// stored in this node k) and of L (blocks L_kj, j < k), and their parts of g, y and Δ.
  struct Node {
    Node() = default;
    explicit Node(BlockPool* p)
        : vars(PoolAllocator<std::uint64_t>(p)), Hkk(PoolAllocator<double>(p)), g(PoolAllocator<double>(p)),
          hcols(PoolAllocator<std::uint64_t>(p)), hoff(PoolAllocator<std::uint32_t>(p)), hpool(PoolAllocator<double>(p)),
          Lkk(PoolAllocator<double>(p)), lcols(PoolAllocator<std::uint64_t>(p)), loff(PoolAllocator<std::uint32_t>(p)),
          lpool(PoolAllocator<double>(p)), parents(PoolAllocator<std::uint64_t>(p)), y(PoolAllocator<double>(p)),
          delta(PoolAllocator<double>(p)) {}
    int dim = 0;
    double time = std::numeric_limits<double>::quiet_NaN();
    std::uint64_t serial = 0;  // the update that added it
    PoolVector<std::uint64_t> vars;
    // H: full dense diagonal block (dim × dim, column-major) and upper blocks from earlier nodes
    PoolVector<double> Hkk, g;
    PoolVector<std::uint64_t> hcols;  // sorted earlier nodes j with H_jk != 0
    PoolVector<std::uint32_t> hoff;   // offsets into hpool of the d_j × dim blocks
    PoolVector<double> hpool;
    // L: lower-triangular diagonal block (dim × dim, followed by its dim reciprocal pivots 1/L_ii:
    // pivots()) and row blocks L_kj (dim × d_j) for j in lcols (sorted)
    PoolVector<double> Lkk;
    PoolVector<std::uint64_t> lcols;
    PoolVector<std::uint32_t> loff;
    PoolVector<double> lpool;
    PoolVector<std::uint64_t> parents;  // later nodes i whose row has a block in this column
    std::uint64_t etree_parent = kNone;
    PoolVector<double> y, delta;
    std::uint64_t stamp = 0;       // workspace marks
    std::uint64_t queued = 0;
    std::uint64_t forced = 0;      // == the back-substitution's mark: refactored, children must be visited
    std::uint64_t reassembled = 0;  // == stamp_: H's row and column and g re-assembled from scratch now
    std::uint64_t considered = 0;
    bool stale = false;            // row of L not recomputed since H changed (mark_stale)
    std::uint32_t ws = 0;          // workspace offset during a row solve
    const double* pivots() const { return Lkk.data() + static_cast<std::ptrdiff_t>(dim) * dim; }
  };

  /// A dense Gaussian term ½ δᵀ P δ + gᵀ δ, δ = x − x̄, on a set of variables (a marginalisation prior).
  struct LinearTerm {
    bool alive = false;
    std::vector<std::uint64_t> vars;
    std::vector<int> offsets;  // of each variable inside the term
    int dim = 0;
    Eigen::MatrixXd P;
    Eigen::VectorXd g;         // gradient at the current linearisation point
    std::uint64_t stamp = 0;
  };

  /// Fluid relinearisation: the candidates whose Δ exceeds their threshold get a new linearisation
  /// point (θ += Δ, Δ = 0); their factors' terms are subtracted at the old point and added at the new.
  /// Candidates of nodes added before the last update wait (stay queued) unless check_all_ is set
  /// (relinearize_skip).
  void relinearize_moved(SmootherUpdateStats& st) {
    relin_vars_.clear();
    deferred_.clear();
    for (std::uint64_t v : relin_candidates_) {
      if (!var_alive(v)) continue;
      Var& var = var_at(v);
      if (!check_all_ && node_at(var.node).serial < update_serial_) {
        deferred_.push_back(v);  // still Var::candidate: queued once
        continue;
      }
      var.candidate = false;
      const double* d = delta_of(var);
      const double thr = threshold_factor_ * settings_.relinearize_threshold_of(var.key);
      bool move = false;
      for (int c = 0; c < var.dim; ++c) move |= std::abs(d[c]) > thr;
      if (move) relin_vars_.push_back(v);
    }
    relin_candidates_.swap(deferred_);
    // Undo log so that a failed update leaves the smoother as it was.
    undo_theta_.clear();
    if (!relin_vars_.empty()) {
      relin_factors_.clear();
      relin_terms_.clear();
      for (std::uint64_t v : relin_vars_) {
        for (const FactorRef& f : var_at(v).factors) {
          if (f.store == kLinearTermStore) {
            if (linear_terms_[f.index].stamp != stamp_) linear_terms_[f.index].stamp = stamp_, relin_terms_.push_back(f.index);
          } else if (factor_stamp(f) != stamp_) {
            factor_stamp(f) = stamp_;
            relin_factors_.push_back(f);
          }
        }
      }
      choose_reassembled_nodes();
      // old terms out of the blocks that are not re-assembled (at the old linearisation point)
      for (const FactorRef& f : relin_factors_)
        if (touches_plain_block(f)) apply_factor(f, -1.0, Blocks::kPlain);
      for (std::uint64_t k : reassembled_) zero_node_blocks(k);
      for (std::uint64_t v : relin_vars_) {
        Var& var = var_at(v);
        double* th = theta_.data() + theta_.slots()[var.slot].offset;
        const double* d = delta_of(var);
        for (int c = 0; c < var.dim; ++c) {
          undo_theta_.push_back(th[c]);
          th[c] += d[c];
        }
        var.theta_shift.assign(d, d + var.dim);
      }
      for (const FactorRef& f : relin_factors_) apply_factor(f, +1.0);
      // factors that did not move but touch a re-assembled node: their unchanged terms, there only
      for (const FactorRef& f : reassembly_factors_) apply_factor(f, +1.0, Blocks::kReassembled);
      for (std::uint32_t t : relin_terms_) shift_linear_term(t, +1.0);
      for (std::uint64_t v : relin_vars_) {
        Var& var = var_at(v);
        double* d = delta_of(var);
        for (int c = 0; c < var.dim; ++c) d[c] = 0.0;
      }
      st.variables_relinearized += relin_vars_.size();
      st.factors_relinearized += relin_factors_.size() + relin_terms_.size();
      st.nodes_reassembled += reassembled_.size();
    }

  }

  /// Which nodes of the relinearised variables get their blocks of H and g re-assembled from
  /// scratch rather than by subtracting and re-adding each relinearised factor. Re-assembling node k
  /// evaluates every factor on k once (the relinearised ones at the new point, the others at their
  /// unchanged one); subtract + add evaluates each relinearised factor twice. A node is re-assembled
  /// when that is no more work (#not relinearised ≤ #relinearised among its factors) — on a GNSS
  /// epoch whose position moved nearly all its factors move — and no marginalisation prior touches
  /// it (the prior's Hessian lives only in H). Re-assembled blocks also carry no rounding from
  /// earlier subtractions. Fills reassembled_ (marked Node::reassembled = stamp_) and
  /// reassembly_factors_ (the unmoved factors on them; relin_factors_ are stamped stamp_ already).
  void choose_reassembled_nodes() {
    reassembled_.clear();
    reassembly_factors_.clear();
    for (std::uint64_t v : relin_vars_) {
      const std::uint64_t k = var_at(v).node;
      Node& nk = node_at(k);
      if (nk.reassembled == stamp_ || nk.considered == stamp_) continue;
      nk.considered = stamp_;
      std::size_t moved = 0, unmoved = 0;
      bool prior = false;
      for (std::uint64_t u : nk.vars)
        for (const FactorRef& f : var_at(u).factors) {
          if (f.store == kLinearTermStore) prior = true;
          else if (factor_stamp(f) == stamp_) ++moved;
          else ++unmoved;
        }
      if (prior || unmoved > moved) continue;
      nk.reassembled = stamp_;
      reassembled_.push_back(k);
    }
    for (std::uint64_t k : reassembled_)
      for (std::uint64_t u : node_at(k).vars)
        for (const FactorRef& f : var_at(u).factors)
          if (factor_stamp(f) != stamp_) {
            factor_stamp(f) = stamp_;
            reassembly_factors_.push_back(f);
          }
  }
  bool reassembled_now(std::uint64_t k) const { return node_at(k).reassembled == stamp_; }
  /// Whether factor f has a block of H outside the re-assembled nodes' rows and columns.
  bool touches_plain_block(const FactorRef& f) const {
    const std::uint64_t* fv = factor_vars(f);
    const int n = graph_.stores()[f.store]->arity_of(f.index);
    for (int j = 0; j < n; ++j)
      if (!reassembled_now(var_at(fv[j]).node)) return true;
    return false;
  }
  /// Zeroes row and column k of H (H_kk, the blocks H_jk stored in k and H_kj stored in later
  /// nodes j) and g_k before re-assembly. The later nodes are found through k's factors.
  void zero_node_blocks(std::uint64_t k) {
    Node& nk = node_at(k);
    std::fill(nk.Hkk.begin(), nk.Hkk.end(), 0.0);
    std::fill(nk.g.begin(), nk.g.end(), 0.0);
    std::fill(nk.hpool.begin(), nk.hpool.end(), 0.0);
    for (std::uint64_t u : nk.vars)
      for (const FactorRef& f : var_at(u).factors) {
        const std::uint64_t* fv = factor_vars(f);
        const int n = graph_.stores()[f.store]->arity_of(f.index);
        for (int j = 0; j < n; ++j) {
          const std::uint64_t kj = var_at(fv[j]).node;
          if (kj <= k) continue;
          Node& nj = node_at(kj);
          double* H = h_block(nj, k, nk.dim);
          std::fill(H, H + static_cast<std::size_t>(nk.dim) * nj.dim, 0.0);
        }
      }
    mark_changed(k);
  }

  /// θ + Δ of the alive variables with ids in [first, end).
  Values estimates_of(std::uint64_t first, std::uint64_t end) const {
    Values out;
    std::vector<double> x;
    for (std::uint64_t v = first; v < end; ++v) {
      if (!var_alive(v)) continue;
      const Var& var = var_at(v);
      const double* th = theta_.data() + theta_.slots()[var.slot].offset;
      const double* d = delta_of(var);
      x.resize(var.dim);
      for (int c = 0; c < var.dim; ++c) x[c] = th[c] + d[c];
      out.insert_raw(var.key, var.dim, x.data());
    }
    return out;
  }

  /// Relinearises, at their current estimate, the variables of the given nodes whose Δ exceeds
  /// `threshold_factor` × their threshold, then refactorises and solves in full. FixedLagSmoother
  /// calls it on the front of the window, whose estimate (the point at which its factors are frozen
  /// into the marginalisation priors) is the better for the second Gauss-Newton step this gives.
  /// Δ is taken as the last back-substitution left it. The other queued candidates keep their place
  /// for the next update.
  /// If the refactorisation fails (it cannot on the same structure unless the new point is
  /// degenerate) the relinearisation is undone. Returns whether Δ was solved in full (something was
  /// relinearised, or undone); if not, Δ is as it was.
  bool relinearize_nodes(const std::vector<std::uint64_t>& nodes, double threshold_factor, SmootherUpdateStats& st) {
    std::vector<std::uint64_t>& others = other_candidates_;
    others.clear();
    others.swap(relin_candidates_);
    for (std::uint64_t v : others)
      if (var_alive(v)) var_at(v).candidate = false;  // out of the list until restored below
    for (std::uint64_t k : nodes)
      for (std::uint64_t v : node_at(k).vars)
        if (var_alive(v)) relin_candidates_.push_back(v);
    const double saved_factor = threshold_factor_;
    const bool saved_check = check_all_;
    threshold_factor_ = threshold_factor;
    check_all_ = true;
    ++stamp_;
    changed_nodes_.clear();
    relinearize_moved(st);
    threshold_factor_ = saved_factor;
    check_all_ = saved_check;
    const bool solved = !relin_vars_.empty();
    if (solved) {
      try {
        st.rows_refactored += refactor();
        st.nodes_back_substituted += back_substitute(0.0, /*all=*/true);
      } catch (const IndeterminateSystemError&) {
        rollback({}, vars_end(), nodes_end());  // ends with a full back-substitution
      }
    }
    // the candidates queued before stay queued (once: the solve above may have queued them again)
    for (std::uint64_t v : others)
      if (var_alive(v) && !var_at(v).candidate) {
        var_at(v).candidate = true;
        relin_candidates_.push_back(v);
      }
    return solved;
  }

  /// Rows of L left stale on purpose: FixedLagSmoother changes the rows of H of a marginalisation
  /// prior's separator without recomputing their rows of L (which would recompute every later row:
  /// the whole window). The stale rows and everything computed from them describe the system as it
  /// was when they were computed; refresh_stale_rows() recomputes them from H.
  void mark_stale(std::uint64_t k) {
    Node& n = node_at(k);
    if (n.stale) return;
    n.stale = true;
    stale_rows_.push_back(k);
  }
  /// Forgets stale rows that were marginalised (or recomputed meanwhile).
  void prune_stale_rows() {
    stale_rows_.erase(std::remove_if(stale_rows_.begin(), stale_rows_.end(),
                                     [&](std::uint64_t k) { return k < node_base_ || !node_at(k).stale; }),
                      stale_rows_.end());
  }
  /// Recomputes the stale rows of L and their ancestors, and solves in full.
  void refresh_stale_rows() {
    if (stale_rows_.empty()) return;
    ++stamp_;
    changed_nodes_.clear();
    for (std::uint64_t k : stale_rows_)
      if (k >= node_base_ && k < nodes_end() && node_at(k).stale) mark_changed(k);
    stale_rows_.clear();
    refactor();
    back_substitute(0.0, /*all=*/true);
    exact_valid_ = true;
  }

  /// Hook run at the end of every update (FixedLagSmoother marginalises there).
  virtual void after_update(SmootherUpdateStats& /*st*/, double /*time*/) {}

  /// Keys marginalised recently, for clear messages (bounded: the oldest are forgotten).
  void remember_marginalized(RawKey k) {
    marginalized_.insert(k);
    marginalized_fifo_.push_back(k);
    if (marginalized_fifo_.size() - marginalized_head_ > kRememberMarginalized) {
      marginalized_.erase(marginalized_fifo_[marginalized_head_]);
      ++marginalized_head_;
      if (marginalized_head_ * 2 > marginalized_fifo_.size()) {
        marginalized_fifo_.erase(marginalized_fifo_.begin(), marginalized_fifo_.begin() + static_cast<std::ptrdiff_t>(marginalized_head_));
        marginalized_head_ = 0;
      }
    }
  }
  static constexpr std::size_t kRememberMarginalized = 1u << 18;

  // ---------------- storage helpers ----------------
  std::uint64_t nodes_end() const { return node_base_ + nodes_.size(); }
  std::uint64_t vars_end() const { return var_base_ + vars_.size(); }
  Node& node_at(std::uint64_t k) { return nodes_[k - node_base_]; }
  const Node& node_at(std::uint64_t k) const { return nodes_[k - node_base_]; }
  Var& var_at(std::uint64_t v) { return vars_[v - var_base_]; }
  const Var& var_at(std::uint64_t v) const { return vars_[v - var_base_]; }
  bool var_alive(std::uint64_t v) const { return v >= var_base_ && v < vars_end() && var_at(v).alive; }
  double* delta_of(Var& v) { return node_at(v.node).delta.data() + v.offset; }
  const double* delta_of(const Var& v) const { return node_at(v.node).delta.data() + v.offset; }
  std::uint64_t checked_var(RawKey k) const {
    const auto it = var_index_.find(k);
    if (it == var_index_.end()) {
      if (marginalized_.count(k))
        throw Error("canyon::IncrementalSmoother: " + key_to_string(k) + " was marginalised");
      throw Error("canyon::IncrementalSmoother: no variable " + key_to_string(k));
    }
    return it->second;
  }
  std::uint64_t& factor_stamp(const FactorRef& f) { return fstamp_[f.store][f.index]; }
  const std::uint64_t* factor_vars(const FactorRef& f) const {
    return fvars_[f.store].data() + static_cast<std::size_t>(f.index) * farity_[f.store];
  }

  void add_variables(const Values& nv, double time) {
    const auto& slots = nv.slots();
    int node_dim = settings_.max_node_dim + 1;  // forces a new node for the first variable
    for (std::uint32_t s = 0; s < slots.size(); ++s) {
      if (!slots[s].alive) continue;
      const int dim = slots[s].dim;
      if (dim > settings_.max_node_dim)
        throw Error("canyon::IncrementalSmoother: " + key_to_string(slots[s].key) + " has dimension " +
                    std::to_string(dim) + ", more than max_node_dim = " + std::to_string(settings_.max_node_dim));
      if (node_dim + dim > settings_.max_node_dim) {
        nodes_.emplace_back(pool_.get());
        nodes_.back().time = time;
        nodes_.back().serial = update_serial_;
        node_dim = 0;
      }
      const std::uint64_t k = nodes_end() - 1;
      Node& node = node_at(k);
      const std::uint64_t v = vars_end();
      vars_.emplace_back(pool_.get());
      Var& var = vars_.back();
      var.key = slots[s].key;
      theta_.insert_raw(var.key, dim, nv.data() + slots[s].offset);
      var.slot = theta_.slot_of(var.key);
      var.node = k;
      var.offset = node.dim;
      var.dim = dim;
      var.alive = true;
      node.vars.push_back(v);
      node.dim += dim;
      node_dim = node.dim;
      var_index_.emplace(var.key, v);
    }
    for (std::uint64_t k = first_unsized_node_; k < nodes_end(); ++k) {
      Node& node = node_at(k);
      node.Hkk.assign(static_cast<std::size_t>(node.dim) * node.dim, 0.0);
      node.g.assign(node.dim, 0.0);
      node.y.assign(node.dim, 0.0);
      node.delta.assign(node.dim, 0.0);
      mark_changed(k);
    }
    first_unsized_node_ = nodes_end();
  }

  void register_factor(const FactorId& id) {
    const auto& store = *graph_.stores()[id.store];
    const int n = store.arity();  // the store's largest arity: factors of a dynamic store vary
    if (fvars_.size() <= id.store) {
      fvars_.resize(id.store + 1);
      fstamp_.resize(id.store + 1);
      farity_.resize(id.store + 1, 0);
    }
    farity_[id.store] = n;
    const std::size_t need = (static_cast<std::size_t>(id.index) + 1) * n;
    if (fvars_[id.store].size() < need) fvars_[id.store].resize(std::max(need, 2 * fvars_[id.store].size()));
    if (fstamp_[id.store].size() <= id.index) fstamp_[id.store].resize(std::max<std::size_t>(id.index + 1, 2 * fstamp_[id.store].size()), 0);
    fstamp_[id.store][id.index] = 0;
    keys_.resize(n);
    store.keys_into(id.index, keys_.data());
    std::uint64_t* fv = fvars_[id.store].data() + static_cast<std::size_t>(id.index) * n;
    const int ni = store.arity_of(id.index);
    for (int j = 0; j < ni; ++j) fv[j] = var_index_.at(keys_[j]);
    int rows = store.residual_dim_of(id.index), cols = 0;
    for (int j = 0; j < ni; ++j) cols += store.var_dim_of(id.index, j);
    if (cols > IncrementalSmootherSettings::kMaxNodeDim)
      throw Error(std::string("canyon::IncrementalSmoother: a factor (") + store.type_name() + ") connects " +
                  std::to_string(cols) + " scalars, more than " + std::to_string(IncrementalSmootherSettings::kMaxNodeDim));
    if (A_.size() < static_cast<std::size_t>(rows * cols)) A_.resize(rows * cols);
    if (b_.size() < static_cast<std::size_t>(rows)) b_.resize(rows);
    if (ptrs_.size() < static_cast<std::size_t>(n)) ptrs_.resize(n), blk_.resize(n);
  }

  /// Appends the new factors to their variables' factor lists, each list grown once to its final
  /// size (a position variable gets ~25 factors in one update: growing by push_back cost five
  /// allocations per variable).
  void attach_factors(const std::vector<FactorId>& ids) {
    attach_vars_.clear();
    for (const FactorId& id : ids) {
      const std::uint64_t* fv = factor_vars(FactorRef{id.store, id.index});
      const int ni = graph_.stores()[id.store]->arity_of(id.index);
      for (int j = 0; j < ni; ++j) {
        Var& v = var_at(fv[j]);
        if (v.pending == 0) attach_vars_.push_back(fv[j]);
        ++v.pending;
      }
    }
    for (std::uint64_t vi : attach_vars_) {
      Var& v = var_at(vi);
      v.factors.reserve(v.factors.size() + v.pending);
      v.pending = 0;
    }
    for (const FactorId& id : ids) {
      const std::uint64_t* fv = factor_vars(FactorRef{id.store, id.index});
      const int ni = graph_.stores()[id.store]->arity_of(id.index);
      for (int j = 0; j < ni; ++j) var_at(fv[j]).factors.push_back(FactorRef{id.store, id.index});
    }
  }

  /// Adds sign × (AᵀA, Aᵀb) of one factor, linearised at the current linearisation point, to H and g.
  /// The factor is a few scalars wide (R rows, D ≤ kMaxNodeDim columns): G = sign·AᵀA and sign·Aᵀb
  /// are formed by plain loops over the contiguous columns of A into a fixed buffer, then scattered
  /// into the blocks of H — dynamic-size matrix products cost more than the arithmetic at this size.
  /// Which blocks apply_factor writes: all; only those outside the rows and columns of the nodes
  /// re-assembled now; only those inside.
  enum class Blocks { kAll, kPlain, kReassembled };
  void apply_factor(const FactorRef& f, double sign, Blocks which = Blocks::kAll) {
    const FactorStoreBase& store = *graph_.stores()[f.store];
    const int n = store.arity_of(f.index);
    const int R = store.residual_dim_of(f.index);
    const std::uint64_t* fv = factor_vars(f);
    int D = 0;
    for (int j = 0; j < n; ++j) {
      const Var& v = var_at(fv[j]);
      ptrs_[j] = theta_.data() + theta_.slots()[v.slot].offset;
      blk_[j] = &v;
      D += v.dim;
    }
    store.linearize_one(f.index, ptrs_.data(), A_.data(), b_.data());
    const double* A = A_.data();  // column-major R × D
    // most factors (all GNSS ones) lie inside one node: the columns of A map to rows of its dense
    // H_kk, and one D × D loop adds the whole term
    bool one_node = true;
    for (int j = 1; j < n; ++j) one_node &= blk_[j]->node == blk_[0]->node;
    if (one_node) {
      const std::uint64_t k = blk_[0]->node;
      if (which != Blocks::kAll && reassembled_now(k) != (which == Blocks::kReassembled)) return;
      Node& nk = node_at(k);
      int* pos = pos_.data();
      for (int j = 0, c = 0; j < n; ++j)
        for (int q = 0; q < blk_[j]->dim; ++q) pos[c++] = blk_[j]->offset + q;
      const std::size_t dk = static_cast<std::size_t>(nk.dim);
      double* H = nk.Hkk.data();
      double* g = nk.g.data();
      if (R == 1) {  // pseudorange, Doppler: G = sign · a aᵀ
        const double sb = sign * b_[0];
        for (int j = 0; j < D; ++j) {
          const double sa = sign * A[j];
          g[pos[j]] += sb * A[j];
          double* col = H + pos[j] * dk;
          for (int i = 0; i < D; ++i) col[pos[i]] += sa * A[i];
        }
        mark_changed(k);
        return;
      }
      for (int j = 0; j < D; ++j) {
        const double* aj = A + static_cast<std::ptrdiff_t>(j) * R;
        double s = 0.0;
        for (int r = 0; r < R; ++r) s += aj[r] * b_[r];
        g[pos[j]] += sign * s;
        double* col = H + pos[j] * dk;
        for (int i = 0; i <= j; ++i) {
          const double* ai = A + static_cast<std::ptrdiff_t>(i) * R;
          double t = 0.0;
          for (int r = 0; r < R; ++r) t += ai[r] * aj[r];
          t *= sign;
          col[pos[i]] += t;
          if (i != j) H[pos[i] * dk + pos[j]] += t;
        }
      }
      mark_changed(k);
      return;
    }
    double* G = G_.data();        // column-major D × D, upper triangle
    double* gb = gb_.data();
    detail::small::normal_terms(A, b_.data(), R, D, sign, G, kMax, gb);
    auto wanted = [&](std::uint64_t ka, std::uint64_t kb) {
      if (which == Blocks::kAll) return true;
      const bool re = reassembled_now(ka) || reassembled_now(kb);
      return which == Blocks::kReassembled ? re : !re;
    };
    int ca = 0;
    for (int a = 0; a < n; ++a) {
      const Var& va = *blk_[a];
      Node& na = node_at(va.node);
      if (wanted(va.node, va.node)) {
        double* g = na.g.data() + va.offset;
        for (int i = 0; i < va.dim; ++i) g[i] += gb[ca + i];
        mark_changed(va.node);
      }
      int cb = 0;
      for (int b = 0; b < n; ++b) {
        const Var& vb = *blk_[b];
        if (va.node <= vb.node && wanted(va.node, vb.node)) {
          double* H = va.node == vb.node ? na.Hkk.data() : h_block(node_at(vb.node), va.node, na.dim);
          H += static_cast<std::size_t>(vb.offset) * na.dim + va.offset;
          for (int c = 0; c < vb.dim; ++c) {
            double* col = H + static_cast<std::size_t>(c) * na.dim;
            const int j = cb + c;
            for (int i = 0; i < va.dim; ++i) {
              const int q = ca + i;
              col[i] += q <= j ? G[j * kMax + q] : G[q * kMax + j];
            }
          }
          mark_changed(vb.node);  // the later node's row of L reads column vb.node of H
        }
        cb += vb.dim;
      }
      ca += va.dim;
    }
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
  const double* find_h_block(const Node& nk, std::uint64_t j) const {
    const auto it = std::lower_bound(nk.hcols.begin(), nk.hcols.end(), j);
    if (it == nk.hcols.end() || *it != j) return nullptr;
    return nk.hpool.data() + nk.hoff[it - nk.hcols.begin()];
  }
  const double* find_l_block(const Node& ni, std::uint64_t k) const {
    const auto it = std::lower_bound(ni.lcols.begin(), ni.lcols.end(), k);
    if (it == ni.lcols.end() || *it != k) return nullptr;
    return ni.lpool.data() + ni.loff[it - ni.lcols.begin()];
  }

  void mark_changed(std::uint64_t k) {
    Node& n = node_at(k);
    if (n.queued == stamp_) return;
    n.queued = stamp_;
    changed_nodes_.push_back(k);
  }

  /// Shifts a linear term's gradient for the change of its variables' linearisation points:
  /// g += P Δθ, added (sign) to the nodes' g.
  void shift_linear_term(std::uint32_t t, double sign) {
    LinearTerm& lt = linear_terms_[t];
    Eigen::VectorXd dth = Eigen::VectorXd::Zero(lt.dim);
    for (std::size_t i = 0; i < lt.vars.size(); ++i) {
      const Var& v = var_at(lt.vars[i]);
      if (v.theta_shift.size() == static_cast<std::size_t>(v.dim) && relinearized_now(lt.vars[i]))
        for (int c = 0; c < v.dim; ++c) dth[lt.offsets[i] + c] = v.theta_shift[c];
    }
    const Eigen::VectorXd dg = sign * (lt.P * dth);
    lt.g += dg;
    for (std::size_t i = 0; i < lt.vars.size(); ++i) {
      const Var& v = var_at(lt.vars[i]);
      Node& nd = node_at(v.node);
      for (int c = 0; c < v.dim; ++c) nd.g[v.offset + c] += dg[lt.offsets[i] + c];
      mark_changed(v.node);
    }
  }
  bool relinearized_now(std::uint64_t v) const {
    return std::find(relin_vars_.begin(), relin_vars_.end(), v) != relin_vars_.end();
  }

  // ---------------- factorisation ----------------
  static constexpr int kMax = IncrementalSmootherSettings::kMaxNodeDim;
  using MapM = Eigen::Map<Eigen::MatrixXd>;
  using CMapM = Eigen::Map<const Eigen::MatrixXd>;

  /// Recomputes the rows of L (and y) of the changed nodes and all their ancestors, in order.
  std::size_t refactor() {
    // min-heap of node ids on a reused vector
    auto& heap = heap_;
    heap.assign(changed_nodes_.begin(), changed_nodes_.end());
    const auto later = std::greater<std::uint64_t>();
    std::make_heap(heap.begin(), heap.end(), later);
    std::size_t count = 0;
    std::uint64_t last = kNone;
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), later);
      const std::uint64_t k = heap.back();
      heap.pop_back();
      if (k == last) continue;
      last = k;
      compute_row(k);
      ++count;
      const Node& n = node_at(k);
      if (n.etree_parent != kNone && node_at(n.etree_parent).queued != stamp_) {
        node_at(n.etree_parent).queued = stamp_;
        heap.push_back(n.etree_parent);
        std::push_heap(heap.begin(), heap.end(), later);
      }
      refactored_.push_back(k);
    }
    return count;
  }

  /// Row k of L by a sparse block triangular solve against the rows above (up-looking Cholesky):
  /// X_j = L_jj⁻¹ (H_jk − Σ_i L_ji X_i) for j in the row's pattern, L_kj = X_jᵀ,
  /// L_kk = chol(H_kk − Σ_j X_jᵀ X_j), and y_k = L_kk⁻¹ (−g_k − Σ_j L_kj y_j).
  void compute_row(std::uint64_t k) {
    Node& nk = node_at(k);
    const int dk = nk.dim;
    const std::uint64_t mark = ++mark_;
    // pattern: the nodes reached from H's column k up the elimination tree
    pattern_.clear();
    for (std::uint64_t j : nk.hcols) {
      for (std::uint64_t p = j; p != kNone && p < k; p = node_at(p).etree_parent) {
        Node& np = node_at(p);
        if (np.stamp == mark) break;
        np.stamp = mark;
        pattern_.push_back(p);
      }
    }
    // keep the old pattern's columns too (the pattern only grows; a robust weight of 0 keeps its block)
    for (std::uint64_t j : nk.lcols)
      if (j >= node_base_ && node_at(j).stamp != mark) {
        node_at(j).stamp = mark;
        pattern_.push_back(j);
      }
    std::sort(pattern_.begin(), pattern_.end());
    // workspace X_j (d_j × dk), one after another
    std::size_t total = 0;
    for (std::uint64_t j : pattern_) {
      Node& nj = node_at(j);
      nj.ws = static_cast<std::uint32_t>(total);
      total += static_cast<std::size_t>(nj.dim) * dk;
    }
    if (X_.size() < total) X_.resize(total);
    std::fill(X_.begin(), X_.begin() + total, 0.0);
    for (std::size_t q = 0; q < nk.hcols.size(); ++q) {
      const Node& nj = node_at(nk.hcols[q]);
      std::copy(nk.hpool.begin() + nk.hoff[q], nk.hpool.begin() + nk.hoff[q] + static_cast<std::size_t>(nj.dim) * dk,
                X_.begin() + nj.ws);
    }
    double* S = S_.data();  // dk × dk
    double* rhs = rhs_.data();
    std::copy(nk.Hkk.begin(), nk.Hkk.end(), S);
    for (int c = 0; c < dk; ++c) rhs[c] = -nk.g[c];
    namespace sm = detail::small;
    for (std::uint64_t j : pattern_) {
      const Node& nj = node_at(j);
      double* Xj = X_.data() + nj.ws;
      for (std::size_t q = 0; q < nj.lcols.size(); ++q) {
        const std::uint64_t i = nj.lcols[q];
        if (i < node_base_) continue;
        const Node& ni = node_at(i);
        if (ni.stamp != mark) continue;
        sm::sub_ab(Xj, nj.dim, nj.lpool.data() + nj.loff[q], nj.dim, X_.data() + ni.ws, ni.dim, nj.dim, ni.dim, dk);
      }
      sm::solve_lower(nj.Lkk.data(), nj.pivots(), nj.dim, Xj, dk);
      sm::sub_gram(S, rhs, Xj, nj.y.data(), nj.dim, dk);
    }
    if (sm::cholesky(S, dk) >= 0) throw_indeterminate(k);
    // pivots far below the diagonal's scale: a direction the factors do not constrain
    for (int c = 0; c < dk; ++c) {
      const double piv = S[static_cast<std::size_t>(c) * dk + c];
      const double h = nk.Hkk[static_cast<std::size_t>(c) * dk + c];
      if (!(piv * piv > 1e-12 * std::max(h, 1e-300))) throw_indeterminate(k);
    }
    // store the row
    auto& old_cols = old_cols_;  // only for the parents lists
    old_cols.assign(nk.lcols.begin(), nk.lcols.end());
    nk.lcols.assign(pattern_.begin(), pattern_.end());
    nk.loff.resize(pattern_.size());
    std::size_t off = 0;
    for (std::size_t q = 0; q < pattern_.size(); ++q) {
      nk.loff[q] = static_cast<std::uint32_t>(off);
      off += static_cast<std::size_t>(node_at(pattern_[q]).dim) * dk;
    }
    nk.lpool.resize(off);
    for (std::size_t q = 0; q < pattern_.size(); ++q) {
      const Node& nj = node_at(pattern_[q]);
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
      Node& nj = node_at(j);
      if (nj.etree_parent == kNone || nj.etree_parent > k) nj.etree_parent = k;
      if (!std::binary_search(old_cols.begin(), old_cols.end(), j)) nj.parents.push_back(k);
    }
  }

  [[noreturn]] void throw_indeterminate(std::uint64_t k) {
    std::vector<RawKey> keys;
    std::string names;
    for (std::uint64_t v : node_at(k).vars) {
      keys.push_back(var_at(v).key);
      names += (names.empty() ? "" : ", ") + key_to_string(var_at(v).key);
    }
    throw IndeterminateSystemError("canyon::IncrementalSmoother: indeterminate linear system: the factors do not "
                                   "determine (some direction of) " + names,
                                   keys);
  }

  /// Solves Δ of nodes first..end only (the newest nodes: their parents are among them), without
  /// touching the list of refactored rows that the next back_substitute() starts from.
  std::size_t back_substitute_from(std::uint64_t first) {
    std::size_t count = 0;
    for (std::uint64_t k = nodes_end(); k-- > std::max(first, node_base_);) {
      solve_node(k);
      ++count;
    }
    return count;
  }

  /// Δ of node k from its y and its parents' Δ (Lᵀ Δ = y); queues the node's variables whose Δ
  /// exceeds their threshold for relinearisation. Returns the largest change of Δ.
  double solve_node(std::uint64_t k) {
    Node& nk = node_at(k);
    const int dk = nk.dim;
    double* r = rhs_.data();
    std::copy(nk.y.begin(), nk.y.end(), r);
    for (std::uint64_t i : nk.parents) {
      const Node& ni = node_at(i);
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
    for (int c = 0; c < dk; ++c) {
      change = std::max(change, std::abs(r[c] - nk.delta[c]));
      nk.delta[c] = r[c];
    }
    for (std::uint64_t v : nk.vars) {
      Var& var = var_at(v);
      if (!var.candidate) {
        const double thr = threshold_factor_ * settings_.relinearize_threshold_of(var.key);
        for (int c = 0; c < var.dim; ++c)
          if (std::abs(nk.delta[var.offset + c]) > thr) {
            var.candidate = true;
            relin_candidates_.push_back(v);
            break;
          }
      }
    }
    return change;
  }

  /// Δ from Lᵀ Δ = y, newest node first. With a threshold > 0 only the refactored nodes and the
  /// older nodes whose Δ keeps changing by more than it are visited.
  std::size_t back_substitute(double threshold, bool all = false) {
    std::size_t count = 0;
    auto solve_counted = [&](std::uint64_t k) -> double {
      ++count;
      return solve_node(k);
    };
    if (all) {
      for (std::uint64_t k = nodes_end(); k-- > node_base_;) solve_counted(k);
      refactored_.clear();
      return count;
    }
    // max-heap of node ids on a reused vector; the rows refactored since the last back-substitution
    // (refactored_, possibly over several iterations of one update) must be solved and their
    // children visited, older ones only while the change propagates
    auto& heap = heap_;
    const std::uint64_t mark = ++mark_;
    heap.clear();
    for (std::uint64_t k : refactored_) {
      Node& n = node_at(k);
      n.forced = mark;
      if (n.stamp == mark) continue;  // refactored in two iterations
      n.stamp = mark;
      heap.push_back(k);
    }
    std::make_heap(heap.begin(), heap.end());
    refactored_.clear();
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end());
      const std::uint64_t k = heap.back();
      heap.pop_back();
      const bool forced = node_at(k).forced == mark;
      const double change = solve_counted(k);
      if (forced || change > threshold) {
        for (std::uint64_t j : node_at(k).lcols)
          if (j >= node_base_ && node_at(j).stamp != mark) {
            node_at(j).stamp = mark;
            heap.push_back(j);
            std::push_heap(heap.begin(), heap.end());
          }
      }
    }
    return count;
  }

  /// Marginal covariance block of one variable: Σ_vv = Σ_i Z_iᵀ Z_i with Z = L⁻¹ E_v, where the
  /// non-zero block rows of Z are the variable's node and its ancestors.
  Eigen::MatrixXd marginal_block(const Var& var) {
    const std::uint64_t k0 = var.node;
    const Node& n0 = node_at(k0);
    // Z blocks, kept per node in a map from node to columns (ancestors only)
    std::unordered_map<std::uint64_t, Eigen::MatrixXd> Z;
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n0.dim, var.dim);
    E.block(var.offset, 0, var.dim, var.dim).setIdentity();
    Z[k0] = CMapM(n0.Lkk.data(), n0.dim, n0.dim).triangularView<Eigen::Lower>().solve(E);
    Eigen::MatrixXd S = Z[k0].transpose() * Z[k0];
    std::priority_queue<std::uint64_t, std::vector<std::uint64_t>, std::greater<std::uint64_t>> heap;
    std::unordered_set<std::uint64_t> seen;
    for (std::uint64_t i : n0.parents) if (seen.insert(i).second) heap.push(i);
    while (!heap.empty()) {
      const std::uint64_t i = heap.top();
      heap.pop();
      const Node& ni = node_at(i);
      Eigen::MatrixXd r = Eigen::MatrixXd::Zero(ni.dim, var.dim);
      for (std::size_t q = 0; q < ni.lcols.size(); ++q) {
        const auto it = Z.find(ni.lcols[q]);
        if (it == Z.end()) continue;
        r.noalias() -= CMapM(ni.lpool.data() + ni.loff[q], ni.dim, node_at(ni.lcols[q]).dim) * it->second;
      }
      CMapM(ni.Lkk.data(), ni.dim, ni.dim).triangularView<Eigen::Lower>().solveInPlace(r);
      S.noalias() += r.transpose() * r;
      Z[i] = std::move(r);
      for (std::uint64_t p : ni.parents) if (seen.insert(p).second) heap.push(p);
    }
    return 0.5 * (S + S.transpose());
  }

  /// Undoes an update whose factorisation failed: new factors, new variables and relinearisations.
  void rollback(const std::vector<FactorId>& ids, std::uint64_t first_new_var, std::uint64_t first_new_node) {
    ++stamp_;
    changed_nodes_.clear();
    for (const FactorId& id : ids) apply_factor(FactorRef{id.store, id.index}, -1.0);
    // relinearisations back to the old points
    if (!relin_vars_.empty()) {
      for (const FactorRef& f : relin_factors_) apply_factor(f, -1.0);
      std::size_t u = 0;
      for (std::uint64_t v : relin_vars_) {
        Var& var = var_at(v);
        double* th = theta_.data() + theta_.slots()[var.slot].offset;
        for (int c = 0; c < var.dim; ++c) {
          th[c] = undo_theta_[u++];
        }
      }
      for (const FactorRef& f : relin_factors_) apply_factor(f, +1.0);
      for (std::uint32_t t : relin_terms_) shift_linear_term(t, -1.0);
      for (std::uint64_t v : relin_vars_) {
        Var& var = var_at(v);
        double* d = delta_of(var);
        for (int c = 0; c < var.dim; ++c) d[c] = var.theta_shift[c];  // Δ as before the update
      }
    }
    // newest first: a variable's list ends with this update's factors in the order of ids
    for (auto it = ids.rbegin(); it != ids.rend(); ++it) {
      const FactorId& id = *it;
      const std::uint64_t* fv = factor_vars(FactorRef{id.store, id.index});
      for (int j = 0; j < graph_.stores()[id.store]->arity_of(id.index); ++j) {
        auto& fl = var_at(fv[j]).factors;
        if (!fl.empty() && fl.back().store == id.store && fl.back().index == id.index) fl.pop_back();
      }
      graph_.remove(id);
    }
    // drop new variables and nodes; blocks they added to older nodes are zero now and stay
    std::vector<std::uint64_t> keep_changed;
    for (std::uint64_t k : changed_nodes_)
      if (k < first_new_node) keep_changed.push_back(k);
    for (std::uint64_t v = first_new_var; v < vars_end(); ++v) {
      var_index_.erase(var_at(v).key);
      theta_.erase(var_at(v).key);
    }
    vars_.resize(first_new_var - var_base_);
    nodes_.resize(first_new_node - node_base_);
    first_unsized_node_ = nodes_end();
    for (std::uint64_t k = node_base_; k < nodes_end(); ++k) {
      Node& n = node_at(k);
      while (!n.hcols.empty() && n.hcols.back() >= first_new_node) n.hcols.pop_back(), n.hoff.pop_back();
      n.parents.erase(std::remove_if(n.parents.begin(), n.parents.end(),
                                     [&](std::uint64_t i) { return i >= first_new_node; }),
                      n.parents.end());
      if (n.etree_parent != kNone && n.etree_parent >= first_new_node) n.etree_parent = kNone;
    }
    // the etree parents of the kept nodes are recomputed by refactoring the changed ones
    changed_nodes_ = keep_changed;
    for (std::uint64_t k : changed_nodes_) node_at(k).queued = stamp_;
    refactored_.clear();
    refactor();
    back_substitute(0.0, true);
    relin_candidates_.clear();
    for (auto& v : vars_) v.candidate = false;
  }

  IncrementalSmootherSettings settings_;
  // Declared before the arrays whose storage it holds, so it is destroyed after them; held by
  // pointer, so its address survives moving the smoother. Move assignment swaps the pools: the
  // arrays this smoother held are freed into their own pool, which the moved-from smoother keeps.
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
  FactorGraph graph_;
  Values theta_;  // linearisation points
  // contiguous; element 0 has id var_base_ / node_base_ (marginalisation erases from the front).
  // The arrays that grow with the history use huge-page blocks (util/huge_page_allocator.hpp): with
  // 4 KiB pages their growth cost a page fault every few updates each.
  template <class T>
  using GrowingArray = std::vector<T, HugePageAllocator<T>>;
  GrowingArray<Var> vars_;
  GrowingArray<Node> nodes_;
  std::uint64_t var_base_ = 0, node_base_ = 0, first_unsized_node_ = 0;
  std::unordered_map<RawKey, std::uint64_t> var_index_;
  std::unordered_set<RawKey> marginalized_;
  std::vector<RawKey> marginalized_fifo_;
  std::size_t marginalized_head_ = 0;
  std::uint64_t update_serial_ = 0;
  std::uint64_t update_count_ = 0;  // calls of update()
  bool check_all_ = true;           // relinearize_moved checks every candidate (relinearize_skip)
  std::vector<LinearTerm> linear_terms_;
  // per factor store: variables of each factor (arity per factor), stamps
  std::vector<GrowingArray<std::uint64_t>> fvars_;
  std::vector<GrowingArray<std::uint64_t>> fstamp_;
  std::vector<int> farity_;
  // scratch (reused: no allocation once sizes are reached)
  std::vector<double> A_, b_, X_;
  std::array<double, kMax * kMax> G_{};  // one factor's AᵀA
  std::array<double, kMax> gb_{};
  std::array<int, kMax> pos_{};
  std::vector<const double*> ptrs_;
  std::vector<const Var*> blk_;
  std::vector<RawKey> keys_;
  std::vector<std::uint8_t> touched_new_;
  std::vector<std::uint64_t> pattern_, changed_nodes_, refactored_, relin_vars_, relin_candidates_, stale_rows_, other_candidates_;
  std::vector<FactorRef> relin_factors_, reassembly_factors_;
  std::vector<std::uint64_t> reassembled_;
  std::vector<std::uint32_t> relin_terms_;
  std::vector<double> undo_theta_;
  std::vector<std::uint64_t> heap_, old_cols_, attach_vars_;
  std::vector<FactorId> new_ids_;
  std::vector<std::uint64_t> deferred_;
  std::array<double, kMax * kMax> S_{};
  std::array<double, kMax> rhs_{};
  std::uint64_t stamp_ = 0, mark_ = 0;
  bool exact_valid_ = true;
  double threshold_factor_ = 1.0;
};

}  // namespace canyon
