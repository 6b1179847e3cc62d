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
///  1. relinearises the nodes with a variable whose linearisation point moved by more than its
///     per-kind threshold (fluid relinearisation), all the node's variables together, as GTSAM's
///     whole-state variables move: relinearising each variable on its own threshold left an epoch's
///     other variables (a velocity just below its threshold beside a drift just above) linearised
///     at stale points for good, which kept old epochs oscillating between two points and ended
///     streams 0.25 % above the batch cost on the benchmark's GNSS graph, against 0.02 % this way
///     (docs/smoothers.md). The factors are linearised again at the new point (robust-kernel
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
/// Structure (as GTSAM separates its BayesTree from ISAM2): the factorisation and its solves are
/// detail::EliminationTree (smoothers/detail/elimination_tree.hpp), the variables, factors and the
/// assembly of H detail::SmootherState (smoothers/detail/smoother_state.hpp), the small dense
/// kernels linear/dense_kernels.hpp; this class is the update policy, its steps defined in
/// smoothers/detail/incremental_smoother_update.hpp.
///
/// The same engine marginalises its oldest nodes into a dense Gaussian prior on their separator
/// (Schur complement, see FixedLagSmoother in fixed_lag_smoother.hpp), which keeps time and memory
/// per update bounded forever.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/values.hpp>
#include <canyon/smoothers/detail/elimination_tree.hpp>
#include <canyon/smoothers/detail/smoother_state.hpp>
#include <canyon/smoothers/smoother_update_stats.hpp>
#include <canyon/solvers/optimizer_summary.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

struct IncrementalSmootherSettings {
  /// A node is relinearised when a component of one of its variables' solution Δ (distance of the
  /// estimate from the linearisation point, in the variable's units) exceeds this. Per-kind values
  /// override it.
  double relinearize_threshold = 0.1;
  /// Back-substitution continues into an older node only while its Δ changes by more than this
  /// fraction of the relinearisation threshold of the variable the component belongs to, in some
  /// component (0.01: 1 mm at the default 0.1 threshold), so the test is in each kind's units like
  /// the thresholds. 0 gives the exact solution at every update.
  double wildfire_threshold = 0.01;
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
  /// finish() without arguments: at most this many relinearisation rounds, with the thresholds
  /// scaled by finish_threshold_factor (0.001: a 0.5 m position threshold becomes 0.5 mm), so the
  /// whole track reaches the batch optimum also on long streams. `canyon run --stream` uses the same
  /// (methods/streaming_options.hpp).
  int finish_max_rounds = 200;
  double finish_threshold_factor = 0.001;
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

/// The incremental smoother: the iSAM2-style update policy (validation, fluid relinearisation,
/// relinearize_skip, Gauss-Newton iterations, wildfire back-substitution, rollback of a failed
/// update) over the smoother's state and its elimination tree (smoothers/detail/).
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
                             double time = std::numeric_limits<double>::quiet_NaN());

  /// Ends a stream: relinearises, with the thresholds scaled by `threshold_factor`, until no variable
  /// moves beyond them (at most `max_updates` rounds, each an update without new factors), so the
  /// whole track reaches the batch optimum. Returns the number of rounds.
  int finish() { return finish(settings_.finish_max_rounds, settings_.finish_threshold_factor); }
  int finish(int max_updates, double threshold_factor) {
    threshold_factor_ = threshold_factor;
    int n = 0;
    try {
      refresh_stale_rows();
      solve_exact();  // exact Δ everywhere; collects the candidates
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

  /// Sets aside room for `updates` more updates the size of the mean one so far, plus a quarter for
  /// their variation: the factors of every type seen, the variables and their scalars, the nodes.
  /// Without it the arrays grow by doubling, and the update in which one doubles copies it whole: an
  /// hour at 10 Hz takes the pseudorange store to 262 144 factors, and that update ~100 ms
  /// (docs/benchmarks.md). The room includes the block pool's slabs (the per-node arrays), and all
  /// of it is faulted in by this call (util/huge_page_allocator.hpp, PrefaultScope): the first touch
  /// of a huge page costs up to a few ms, which then falls here rather than in some later update.
  /// Call it once the updates so far are a fair sample of the rest: the sizes of the first are
  /// not (satellites come and go; links between epochs start with the second). `canyon run
  /// --stream` reserves the rest of its input after StreamingOptions::reserve_after_updates.
  void reserve(std::size_t updates);

  /// Current estimate of one variable: linearisation point + Δ (Δ from the wildfire back-substitution).
  template <class V>
  typename V::Vector estimate(Key<V> key) const {
    const Var& var = s_.var(s_.checked_var(key.raw()));
    typename V::Vector x = s_.theta.get(key);
    const double* d = s_.delta_of(var);
    for (int c = 0; c < V::dim; ++c) x[c] += d[c];
    return x;
  }
  /// Estimates of all variables, from an exact back-substitution over the whole history.
  Values estimate() {
    refresh_stale_rows();
    if (!exact_valid_) {
      solve_exact();
      exact_valid_ = true;
    }
    return s_.estimates_of(s_.var_base, s_.vars_end());
  }
  /// Marginal covariance of one variable (the Gaussian approximation at the current linearisation).
  template <class V>
  Eigen::Matrix<double, V::dim, V::dim> marginal_covariance(Key<V> key) {
    const Var& var = s_.var(s_.checked_var(key.raw()));
    refresh_stale_rows();
    const Eigen::MatrixXd S = s_.tree.marginal_covariance(var.node, var.offset, var.dim);
    return S;
  }

  bool exists(RawKey key) const { return s_.var_index.count(key) != 0; }
  template <class V>
  bool exists(Key<V> key) const { return exists(key.raw()); }
  /// Number of variables and factors held now (marginalised ones excluded).
  std::size_t num_variables() const { return s_.var_index.size(); }
  std::size_t num_factors() const { return s_.graph.size(); }
  /// The factors held now and their linearisation points (for a batch solve of the same graph).
  const FactorGraph& factors() const noexcept { return s_.graph; }
  const Values& linearization_point() const noexcept { return s_.theta; }
  const IncrementalSmootherSettings& settings() const noexcept { return settings_; }
  /// Number of nodes (dense elimination units) held now.
  std::size_t num_nodes() const { return s_.tree.size(); }

 protected:
  using Var = detail::SmootherState::Var;
  using Node = detail::EliminationTree::Node;

  /// Hook run at the end of every update (FixedLagSmoother marginalises there).
  virtual void after_update(SmootherUpdateStats& /*st*/, double /*time*/) {}
  /// The variables, factors, priors and elimination tree (for FixedLagSmoother's marginalisation).
  detail::SmootherState& state() noexcept { return s_; }
  const detail::SmootherState& state() const noexcept { return s_; }
  /// Number of updates that added variables (Node::serial of the newest nodes).
  std::uint64_t update_serial() const noexcept { return update_serial_; }
  /// Exact Δ everywhere (a full back-substitution), queuing the variables that moved.
  void solve_exact() { back_substitute(0.0, /*all=*/true); }
  bool relinearize_nodes(const std::vector<std::uint64_t>& nodes, double threshold_factor, SmootherUpdateStats& st);
  /// Recomputes the stale rows of L (detail::EliminationTree::mark_stale) and their ancestors, and
  /// solves in full.
  void refresh_stale_rows() {
    if (!s_.tree.has_stale()) return;
    s_.tree.queue_stale();
    refactor();
    solve_exact();
    exact_valid_ = true;
  }

 private:
  using FactorRef = detail::SmootherState::FactorRef;
  using Blocks = detail::SmootherState::Blocks;
  static constexpr std::uint32_t kLinearTermStore = detail::SmootherState::kLinearTermStore;
  static_assert(IncrementalSmootherSettings::kMaxNodeDim == detail::EliminationTree::kMaxNodeDim,
                "the settings' node limit is the tree's workspace capacity");

  void validate_new(const FactorGraph& new_factors, const Values& new_values);
  void relinearize_moved(SmootherUpdateStats& st);
  void choose_reassembled_nodes();
  bool touches_plain_block(const FactorRef& f) const {
    const std::uint64_t* fv = s_.factor_vars(f);
    for (int j = 0; j < s_.arity(f); ++j)
      if (!s_.reassembled_now(s_.var(fv[j]).node)) return true;
    return false;
  }
  /// Shifts a linear term's gradient for the change of its variables' linearisation points:
  /// g += P Δθ, added (sign) to the nodes' g.
  void shift_linear_term(std::uint32_t t, double sign);
  /// Whether the last relinearize_moved() moved v (its node is stamped with that pass).
  bool relinearized_now(std::uint64_t v) const {
    return relin_pass_ != 0 && s_.tree.node(s_.var(v).node).relinearized == relin_pass_;
  }
  /// Refactorises the changed rows; throws IndeterminateSystemError naming the variables of the
  /// node whose pivot failed.
  std::size_t refactor() {
    const detail::EliminationTree::Refactored r = s_.tree.refactor();
    if (r.singular != detail::EliminationTree::kNone) s_.throw_indeterminate(r.singular);
    return r.rows;
  }
  /// Queues node k's variables whose Δ exceeds their threshold for relinearisation.
  void queue_candidates(const Node& nk) {
    for (std::uint64_t v : nk.vars) {
      Var& var = s_.var(v);
      if (var.candidate) continue;
      const double thr = threshold_factor_ * settings_.relinearize_threshold_of(var.key);
      for (int c = 0; c < var.dim; ++c)
        if (std::abs(nk.delta[var.offset + c]) > thr) {
          var.candidate = true;
          relin_candidates_.push_back(v);
          break;
        }
    }
  }
  std::size_t back_substitute(double threshold, bool all = false) {
    return s_.tree.back_substitute(threshold, all, [this](const Node& n) { queue_candidates(n); });
  }
  std::size_t back_substitute_from(std::uint64_t first) {
    return s_.tree.back_substitute_from(first, [this](const Node& n) { queue_candidates(n); });
  }
  void rollback(const std::vector<FactorId>& ids, std::uint64_t first_new_var, std::uint64_t first_new_node);

  IncrementalSmootherSettings settings_;
  detail::SmootherState s_;
  std::uint64_t update_serial_ = 0;
  std::uint64_t update_count_ = 0;  // calls of update()
  bool check_all_ = true;           // relinearize_moved checks every candidate (relinearize_skip)
  std::uint64_t relin_pass_ = 0;    // the pass of the last relinearize_moved (Node::relinearized)
  bool exact_valid_ = true;
  double threshold_factor_ = 1.0;
  // scratch (reused: no allocation once sizes are reached)
  std::vector<std::uint8_t> touched_new_;
  std::vector<std::uint64_t> relin_vars_, relin_nodes_, relin_candidates_, other_candidates_, deferred_, reassembled_;
  std::vector<FactorRef> relin_factors_, reassembly_factors_;
  std::vector<std::uint32_t> relin_terms_;
  std::vector<double> undo_theta_;
  std::vector<FactorId> new_ids_;
  // reserve(): room up to this update serial; the factor stores reserved so far
  std::uint64_t reserve_to_ = 0;
  std::vector<std::uint8_t> reserved_stores_;
  std::size_t room(std::size_t now) const;
  void reserve_new_stores();
};

}  // namespace canyon

#include <canyon/smoothers/detail/incremental_smoother_update.hpp>
