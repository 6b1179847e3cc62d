// SPDX-License-Identifier: MIT
#pragma once
/// \file fixed_lag_smoother.hpp
/// canyon::FixedLagSmoother: the incremental smoother restricted to a window of the last T seconds
/// (or N updates). After each update the variables that left the window (O, the first in the
/// elimination order) are marginalised into one dense Gaussian prior ("linear term") on their
/// separator S, the staying variables that the removed factors and priors reach. The prior is the
/// Schur complement of the removed terms, linearised at a point x̄ of O ∪ S:
///     P = H_SS − H_SO H_OO⁻¹ H_OS,   g_P = g_S − H_SO H_OO⁻¹ g_O,
/// computed locally from those terms alone (O's whole row of H is in them), then moved to the
/// linearisation point θ_S that S keeps: g ← g_P − P (x̄_S − θ_S). When a variable of S is
/// relinearised later, the prior's gradient is shifted by P Δθ (its Hessian does not change), the
/// usual first-estimate treatment of marginalisation priors.
///
/// The prior is frozen, so x̄ matters (docs/smoothers.md, "Fixed-lag against batch"): it is the
/// exact current estimate θ + Δ wherever Δ exceeds a fraction of the relinearisation threshold
/// (FixedLagSmootherSettings::marginalization_threshold_factor), not the point fluid
/// relinearisation last left, up to a whole threshold away, robust weights included. The front of the
/// window is also relinearised at its estimate in the live factorisation, which recomputes the rows
/// of the window after it and solves again, so that the estimates the priors are linearised at are
/// one Gauss-Newton step better: a batch of nodes at a time, each once, in the older half of the
/// window (front_relinearization_fraction), so the refactorisation of the window is shared.
///
/// When x̄ ≠ θ the new prior changes S's rows of H by more than dropping O's rows of L accounts for;
/// S's rows of L are not recomputed then (that would recompute every later row, the whole window)
/// but marked stale: L keeps describing the system of the moment it was computed, with the prior of
/// the fluid linearisation point, until those rows are recomputed anyway (relinearisation) or
/// estimate(), marginal_covariance() or finish() refresh them. So an update costs O(window), and
/// time and memory per update stay bounded however long the stream.
///
/// The estimate each variable had when it left the window (exact back-substitution at that moment)
/// is handed to an optional callback: that is the fixed-lag smoothed track.
///
/// Structure: the window policy here (which nodes leave, when the front is relinearised), the
/// marginalisation in smoothers/detail/front_marginalization.hpp (a member, over the Schur
/// complement of solvers/marginalization.hpp), the engine IncrementalSmoother, whose public API a
/// FixedLagSmoother has (the streaming method holds either through an IncrementalSmoother pointer).

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <canyon/core/linear_prior_factor.hpp>
#include <canyon/smoothers/detail/front_marginalization.hpp>
#include <canyon/smoothers/incremental_smoother.hpp>

namespace canyon {

struct FixedLagSmootherSettings {
  /// The engine's settings. The priors freeze the window's estimates as they are when variables
  /// leave, so how close a long window ends to the whole-graph optimum is set by how converged
  /// those estimates were: by the relinearisation thresholds and by relinearize_skip. On the
  /// dense-urban scenario a 200 s window ends 3.7 mm from it with the streaming thresholds (0.5 m,
  /// 0.05 m/s) checked at every update, 13.5 mm with thresholds × 1.1, 18.1 mm with a skip of 10 —
  /// and 3.7 mm again with the skip of 10 and thresholds × 0.5, in a sixth of the time (54 µs
  /// against 316 µs; docs/smoothers.md). So a fixed-lag smoother that skips wants thresholds about
  /// half those an incremental one is given (the streaming methods' fixed-lag settings do that).
  /// The default here checks at every update (relinearize_skip 1), which is right for any
  /// thresholds: on the 100 s chain test a skip of 10 with the same thresholds gave 0.8-2.7 mm
  /// instead of 0.8-2.2 mm, and 1.0-9.7 mm instead of 0.8-5.0 mm without the front relinearisation.
  IncrementalSmootherSettings incremental = [] {
    IncrementalSmootherSettings s;
    s.relinearize_skip = 1;
    return s;
  }();
  /// Window length in seconds of update time stamps (NaN: not used; then updates that add variables
  /// must carry a time stamp).
  double lag_s = std::numeric_limits<double>::quiet_NaN();
  /// Window length in updates that added variables (0: not used). With both set, a variable leaves
  /// the window when either says so.
  std::size_t lag_updates = 0;
  /// The marginalisation prior is linearised at the estimate θ + Δ of the leaving variables and
  /// of its separator wherever their Δ exceeds this fraction of their relinearisation threshold
  /// (elsewhere at θ), so that the factors frozen into it are linearised (and robust-weighted) where
  /// the variables are. Negative: always at θ, the linearisation point of the moment, as GTSAM's
  /// fixed-lag smoothers do (8.5-17 mm from batch on the 100 s chain test, against 0.8-2.2 mm).
  double marginalization_threshold_factor = 0.02;
  /// With marginalization_threshold_factor ≥ 0: the front of the window is also relinearised at its
  /// estimate in the live factorisation, K updates' worth at a time, K = this fraction of the
  /// updates in the window (at least 1): every K updates, the separator and the nodes that leave in
  /// the next K updates. That recomputes the window's rows of L after them and solves again, which
  /// makes the estimates the priors are linearised at one Gauss-Newton step better. 0: never (the
  /// prior at the estimate of the moment alone). docs/smoothers.md has the trade-off.
  double front_relinearization_fraction = 0.5;
};

class FixedLagSmoother final : public IncrementalSmoother {
 public:
  explicit FixedLagSmoother(FixedLagSmootherSettings s) : IncrementalSmoother(s.incremental), fl_(s) {
    if (!(s.lag_s > 0.0) && s.lag_updates == 0)
      throw Error("canyon::FixedLagSmoother: give a window (lag_s > 0 seconds or lag_updates > 0)");
  }

  /// Called with the estimates (exact at that moment) of the variables that leave the window.
  void set_marginalization_callback(std::function<void(const Values&)> cb) { on_marginalize_ = std::move(cb); }
  /// Number of variables marginalised so far.
  std::size_t num_marginalized() const noexcept { return marginalized_count_; }

  /// The marginalisation priors held now, each a LinearPriorFactor (core/linear_prior_factor.hpp)
  /// carrying the quadratic model (P, g) at the current linearisation point. With factors() they
  /// are the whole problem of the window: a batch solve of both from linearization_point() is what
  /// the smoother solves (one Gauss-Newton step gives estimate()).
  FactorGraph marginalization_priors() const {
    const detail::SmootherState& s = state();
    FactorGraph out;
    for (const detail::SmootherState::LinearTerm& lt : s.linear_terms) {
      if (!lt.alive) continue;
      // stacked in the order of lt.vars; P and g are indexed by lt.offsets
      KeyList keys;
      std::vector<int> index;
      for (std::size_t i = 0; i < lt.vars.size(); ++i) {
        const Var& v = s.var(lt.vars[i]);
        keys.add_raw(v.key, v.dim);
        for (int q = 0; q < v.dim; ++q) index.push_back(lt.offsets[i] + q);
      }
      const int n = static_cast<int>(index.size());
      Eigen::MatrixXd P(n, n);
      Eigen::VectorXd g(n), x0(n);
      for (int a = 0; a < n; ++a) {
        g[a] = lt.g[index[a]];
        for (int b = 0; b < n; ++b) P(a, b) = lt.P(index[a], index[b]);
      }
      int o = 0;
      for (std::uint64_t vi : lt.vars) {
        const Var& v = s.var(vi);
        const double* th = s.theta_of(v);
        for (int q = 0; q < v.dim; ++q) x0[o++] = th[q];
      }
      out.add(LinearPriorFactor::from_information(std::move(keys), P, g, x0));
    }
    return out;
  }

 protected:
  void after_update(SmootherUpdateStats& st, double time) override {
    if (!std::isnan(fl_.lag_s) && std::isnan(time) && st.variables_added > 0)
      throw Error("canyon::FixedLagSmoother: update() needs a time stamp when the window is in seconds");
    if (!std::isnan(time)) latest_ = std::isnan(latest_) ? time : std::max(latest_, time);
    const std::size_t m = leaving_nodes();
    if (m == 0) return;
    const bool solved = relinearize_front(m, st);
    if (!solved) solve_exact();  // exact Δ: the estimates handed out and the prior's point
    const IncrementalSmootherSettings& is = settings();
    st.variables_marginalized =
        marginalizer_.marginalize(state(), m, fl_.marginalization_threshold_factor,
                                  [&is](RawKey k) { return is.relinearize_threshold_of(k); }, on_marginalize_);
    marginalized_count_ += st.variables_marginalized;
  }

 private:
  /// How many front nodes leave the window (the newest node always stays).
  std::size_t leaving_nodes() const {
    const detail::EliminationTree& tree = state().tree;
    std::size_t m = 0;
    while (m + 1 < tree.size()) {
      const Node& n = tree.node(tree.begin() + m);
      const bool old_time = fl_.lag_s > 0.0 && !std::isnan(n.time) && n.time < latest_ - fl_.lag_s;
      const bool old_count = fl_.lag_updates > 0 && n.serial + fl_.lag_updates <= update_serial();
      if (!old_time && !old_count) break;
      ++m;
    }
    return m;
  }
  /// The front of the window at its estimate, live, every K updates: the separator and the nodes
  /// that leave in the next K updates (their rows of L and all later ones are recomputed, and
  /// everything is solved again, which makes the estimates the next priors are linearised at one
  /// Gauss-Newton step better). Returns whether Δ was solved in full.
  bool relinearize_front(std::size_t m, SmootherUpdateStats& st) {
    if (!(fl_.marginalization_threshold_factor >= 0.0 && fl_.front_relinearization_fraction > 0.0)) return false;
    const detail::EliminationTree& tree = state().tree;
    const std::uint64_t c = tree.begin() + m;  // first node that stays
    const std::uint64_t first_serial = tree.node(c).serial;
    const double window_updates = static_cast<double>(update_serial() - first_serial + 1);
    const std::uint64_t K =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(fl_.front_relinearization_fraction * window_updates));
    bool solved = false;
    if (updates_since_front_ == 0 || updates_since_front_ >= K) {  // the first marginalisation, then every K
      updates_since_front_ = 0;
      std::vector<std::uint64_t>& nodes = relin_nodes_;
      nodes.clear();
      for (std::uint64_t k = tree.begin(); k < c; ++k)
        for (std::uint64_t i : tree.node(k).parents)
          if (i >= c) nodes.push_back(i);
      for (std::uint64_t k = c; k < tree.end() && tree.node(k).serial < first_serial + K; ++k) nodes.push_back(k);
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      solved = relinearize_nodes(nodes, fl_.marginalization_threshold_factor, st);
    }
    ++updates_since_front_;
    return solved;
  }

  FixedLagSmootherSettings fl_;
  double latest_ = std::numeric_limits<double>::quiet_NaN();
  std::size_t marginalized_count_ = 0;
  std::uint64_t updates_since_front_ = 0;
  std::vector<std::uint64_t> relin_nodes_;
  detail::FrontMarginalizer marginalizer_;
  std::function<void(const Values&)> on_marginalize_;
};

}  // namespace canyon
