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

#include <functional>
#include <limits>

#include "canyon/core/linear_prior_factor.hpp"
#include "canyon/smoothers/incremental_smoother.hpp"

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
    FactorGraph out;
    for (const LinearTerm& lt : linear_terms_) {
      if (!lt.alive) continue;
      // stacked in the order of lt.vars; P and g are indexed by lt.offsets
      KeyList keys;
      std::vector<int> index;
      for (std::size_t i = 0; i < lt.vars.size(); ++i) {
        const Var& v = var_at(lt.vars[i]);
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
        const Var& v = var_at(vi);
        const double* th = theta_.data() + theta_.slots()[v.slot].offset;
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
    // how many front nodes leave the window
    std::size_t m = 0;
    while (m + 1 < nodes_.size()) {  // the newest node always stays
      const Node& n = nodes_[m];
      const bool old_time = fl_.lag_s > 0.0 && !std::isnan(n.time) && n.time < latest_ - fl_.lag_s;
      const bool old_count = fl_.lag_updates > 0 && n.serial + fl_.lag_updates <= update_serial_;
      if (!old_time && !old_count) break;
      ++m;
    }
    if (m == 0) return;
    // the front of the window at its estimate, live, every K updates: the separator and the nodes
    // that leave in the next K updates (their rows of L and all later ones are recomputed, and
    // everything is solved again, which makes the estimates the next priors are linearised at one
    // Gauss-Newton step better); a relinearisation solves in full, else the full solve is done here
    // (the callback's estimates and x̄ need exact Δ)
    bool solved = false;
    const std::uint64_t c = node_base_ + m;  // first node that stays
    if (fl_.marginalization_threshold_factor >= 0.0 && fl_.front_relinearization_fraction > 0.0) {
      const std::uint64_t first_serial = node_at(c).serial;
      const double window_updates = static_cast<double>(update_serial_ - first_serial + 1);
      const std::uint64_t K =
          std::max<std::uint64_t>(1, static_cast<std::uint64_t>(fl_.front_relinearization_fraction * window_updates));
      if (updates_since_front_ == 0 || updates_since_front_ >= K) {  // the first marginalisation, then every K
        updates_since_front_ = 0;
        std::vector<std::uint64_t>& nodes = relin_nodes_;
        nodes.clear();
        for (std::uint64_t k = node_base_; k < c; ++k)
          for (std::uint64_t i : node_at(k).parents)
            if (i >= c) nodes.push_back(i);
        for (std::uint64_t k = c; k < nodes_end() && node_at(k).serial < first_serial + K; ++k) nodes.push_back(k);
        std::sort(nodes.begin(), nodes.end());
        nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
        solved = relinearize_nodes(nodes, fl_.marginalization_threshold_factor, st);
      }
      ++updates_since_front_;
    }
    if (!solved) back_substitute(0.0, /*all=*/true);  // exact Δ: the estimates handed out and the prior's point
    st.variables_marginalized = marginalize_front(m);
    marginalized_count_ += st.variables_marginalized;
  }

 private:
  /// Marginalises the first m nodes (Δ must be exact: back_substitute(0, true)); returns the number
  /// of variables removed.
  std::size_t marginalize_front(std::size_t m) {
    const std::uint64_t c = node_base_ + m;  // first node that stays
    // --- the leaving variables, their estimates, factors and linear terms ---
    const std::uint64_t first_var = var_base_;
    std::uint64_t end_var = first_var;
    while (end_var < vars_end() && var_at(end_var).node < c) ++end_var;
    if (on_marginalize_) on_marginalize_(estimates_of(first_var, end_var));
    ++stamp_;
    std::vector<FactorRef>& removed = removed_;
    std::vector<std::uint32_t>& removed_terms = removed_terms_;
    removed.clear();
    removed_terms.clear();
    for (std::uint64_t v = first_var; v < end_var; ++v)
      for (const FactorRef& f : var_at(v).factors) {
        if (f.store == kLinearTermStore) {
          if (linear_terms_[f.index].stamp != stamp_) linear_terms_[f.index].stamp = stamp_, removed_terms.push_back(f.index);
        } else if (factor_stamp(f) != stamp_) {
          factor_stamp(f) = stamp_;
          removed.push_back(f);
        }
      }
    // --- separator S: the staying nodes that the removed factors and terms reach ---
    std::vector<std::uint64_t>& S = separator_;
    S.clear();
    for (const FactorRef& f : removed) {
      const std::uint64_t* fv = factor_vars(f);
      for (int j = 0; j < graph_.stores()[f.store]->arity_of(f.index); ++j)
        if (var_at(fv[j]).node >= c) S.push_back(var_at(fv[j]).node);
    }
    for (std::uint32_t t : removed_terms)
      for (std::uint64_t v : linear_terms_[t].vars)
        if (var_at(v).node >= c) S.push_back(var_at(v).node);
    std::sort(S.begin(), S.end());
    S.erase(std::unique(S.begin(), S.end()), S.end());
    // local numbering: the leaving nodes' scalars first (nO), then S's (nS)
    std::vector<int>& ooff = ooff_;
    ooff.assign(m + 1, 0);
    for (std::size_t a = 0; a < m; ++a) ooff[a + 1] = ooff[a] + node_at(node_base_ + a).dim;
    const int nO = ooff.back();
    std::vector<int>& soff = soff_;
    soff.assign(S.size() + 1, nO);
    for (std::size_t a = 0; a < S.size(); ++a) soff[a + 1] = soff[a] + node_at(S[a]).dim;
    const int n = soff.back(), nS = n - nO;
    auto local = [&](const Var& v) -> int {
      if (v.node < c) return ooff[v.node - node_base_] + v.offset;
      return soff[std::lower_bound(S.begin(), S.end(), v.node) - S.begin()] + v.offset;
    };
    // --- the prior's linearisation point x̄: the estimate θ + Δ where Δ exceeds the fraction of the
    // threshold, else θ (s = x̄ − θ, per local scalar) ---
    Eigen::VectorXd& s = shift_;
    s.setZero(n);
    bool moved = false;
    const double fac = fl_.marginalization_threshold_factor;
    auto take_shift = [&](const Var& v) {
      if (fac < 0.0) return;
      const double thr = fac * settings_.relinearize_threshold_of(v.key);
      const double* d = delta_of(v);
      bool over = false;
      for (int q = 0; q < v.dim; ++q) over |= std::abs(d[q]) > thr;
      if (!over) return;
      moved = true;
      const int o = local(v);
      for (int q = 0; q < v.dim; ++q) s[o + q] = d[q];
    };
    for (std::uint64_t v = first_var; v < end_var; ++v) take_shift(var_at(v));
    for (std::uint64_t k : S)
      for (std::uint64_t v : node_at(k).vars) take_shift(var_at(v));
    // the rows of L that stay describe the system they were computed from; the prior changes S's
    // rows of H beyond what dropping the leaving rows of L accounts for when x̄ ≠ θ, or when the
    // leaving rows were stale already
    bool stale = moved;
    for (std::size_t a = 0; a < m; ++a) stale |= node_at(node_base_ + a).stale;
    // --- the removed factors and terms over O ∪ S at x̄ (H, g), and the parts on S × S at θ, which
    // H of the nodes holds now (H0, g0): only the factors that reach S contribute there ---
    Eigen::MatrixXd& H = local_h_;
    Eigen::VectorXd& g = local_g_;
    Eigen::MatrixXd& H0 = held_h_;
    Eigen::VectorXd& g0 = held_g_;
    H.setZero(n, n);
    g.setZero(n);
    if (moved) H0.setZero(nS, nS), g0.setZero(nS);
    xbar_.resize(static_cast<std::size_t>(n));
    for (std::uint64_t v = first_var; v < end_var; ++v) put_point(var_at(v), local(var_at(v)), s);
    for (std::uint64_t k : S)
      for (std::uint64_t v : node_at(k).vars) put_point(var_at(v), local(var_at(v)), s);
    for (const FactorRef& f : removed) {
      accumulate_factor(f, local, /*at_xbar=*/moved, /*from=*/0, H, g);
      if (moved) accumulate_factor(f, local, /*at_xbar=*/false, /*from=*/nO, H0, g0);
    }
    for (std::uint32_t t : removed_terms) {
      const LinearTerm& lt = linear_terms_[t];
      for (std::size_t a = 0; a < lt.vars.size(); ++a) {
        const Var& va = var_at(lt.vars[a]);
        const int ia = local(va);
        g.segment(ia, va.dim) += lt.g.segment(lt.offsets[a], va.dim);
        if (moved && ia >= nO) g0.segment(ia - nO, va.dim) += lt.g.segment(lt.offsets[a], va.dim);
        for (std::size_t b = 0; b < lt.vars.size(); ++b) {
          const Var& vb = var_at(lt.vars[b]);
          const int ib = local(vb);
          const auto Pab = lt.P.block(lt.offsets[a], lt.offsets[b], va.dim, vb.dim);
          H.block(ia, ib, va.dim, vb.dim) += Pab;
          if (moved) {
            g.segment(ia, va.dim).noalias() += Pab * s.segment(ib, vb.dim);  // its gradient at x̄
            if (ia >= nO && ib >= nO) H0.block(ia - nO, ib - nO, va.dim, vb.dim) += Pab;
          }
        }
      }
    }
    if (!moved) H0 = H.bottomRightCorner(nS, nS), g0 = g.tail(nS);
    // --- Schur complement onto S at x̄: P = H_SS − H_SO H_OO⁻¹ H_OS, g_P = g_S − H_SO H_OO⁻¹ g_O,
    // then moved to θ_S (the point S keeps): g ← g_P − P s_S ---
    Eigen::LLT<Eigen::MatrixXd>& llt = llt_;
    llt.compute(H.topLeftCorner(nO, nO));
    if (llt.info() != Eigen::Success) throw_indeterminate(node_base_);
    Eigen::MatrixXd& W = schur_w_;
    W = H.topRightCorner(nO, nS);
    llt.matrixL().solveInPlace(W);
    Eigen::VectorXd& w = schur_v_;
    w = g.head(nO);
    llt.matrixL().solveInPlace(w);
    Eigen::MatrixXd& P = prior_P_;
    P = H.bottomRightCorner(nS, nS);
    P.noalias() -= W.transpose() * W;
    P = 0.5 * (P + P.transpose());
    Eigen::VectorXd& gP = prior_g_;
    gP = g.tail(nS);
    gP.noalias() -= W.transpose() * w;
    if (moved) gP.noalias() -= P * s.tail(nS);
    // --- H and g of S: the removed terms out (at θ), the prior in ---
    for (std::size_t a = 0; a < S.size(); ++a) {
      Node& nk = node_at(S[a]);
      const int ra = soff[a] - nO;
      for (int r = 0; r < nk.dim; ++r) nk.g[r] += gP[ra + r] - g0[ra + r];
      for (std::size_t b = 0; b <= a; ++b) {
        Node& nj = node_at(S[b]);
        const int rb = soff[b] - nO;
        double* Hb = (b == a) ? nk.Hkk.data() : h_block(nk, S[b], nj.dim);  // H_jk: rows of j, columns of k
        for (int cc = 0; cc < nk.dim; ++cc)
          for (int r = 0; r < nj.dim; ++r)
            Hb[static_cast<std::size_t>(cc) * nj.dim + r] += P(rb + r, ra + cc) - H0(rb + r, ra + cc);
      }
      if (stale) mark_stale(S[a]);
    }
    // --- the prior as a linear term on all variables of S (removed terms die first: their place is
    // reused) ---
    for (std::uint32_t t : removed_terms) drop_linear_term(t, c);
    std::uint32_t ti = 0;
    while (ti < linear_terms_.size() && linear_terms_[ti].alive) ++ti;
    if (ti == linear_terms_.size()) linear_terms_.emplace_back();
    LinearTerm& lt = linear_terms_[ti];
    lt.alive = true;
    lt.vars.clear();
    lt.offsets.clear();
    lt.dim = nS;
    for (std::size_t a = 0; a < S.size(); ++a)
      for (std::uint64_t v : node_at(S[a]).vars) {
        lt.vars.push_back(v);
        lt.offsets.push_back(soff[a] - nO + var_at(v).offset);
        var_at(v).factors.push_back(FactorRef{kLinearTermStore, ti});
      }
    lt.P = P;
    lt.g = gP;
    // --- remove the factors from the graph and from the lists of the staying variables ---
    for (const FactorRef& f : removed) {
      const std::uint64_t* fv = factor_vars(f);
      for (int j = 0; j < graph_.stores()[f.store]->arity_of(f.index); ++j)
        if (fv[j] >= end_var) {
          auto& fl = var_at(fv[j]).factors;
          fl.erase(std::remove_if(fl.begin(), fl.end(), [&](const FactorRef& q) { return q.store == f.store && q.index == f.index; }),
                   fl.end());
        }
      graph_.remove(FactorId{f.store, f.index, graph_.stores()[f.store]->generation(f.index)});
    }
    // --- drop the leaving nodes' blocks from the staying rows: S and every row of L that reaches
    // them ---
    std::vector<std::uint64_t>& rows = rows_;
    rows.assign(S.begin(), S.end());
    for (std::uint64_t o = node_base_; o < c; ++o)
      for (std::uint64_t i : node_at(o).parents)
        if (i >= c) rows.push_back(i);
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    for (std::uint64_t k : rows) {
      Node& nk = node_at(k);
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
          const std::size_t len = static_cast<std::size_t>(node_at(nk.hcols[p]).dim) * nk.dim;
          std::copy(nk.hpool.begin() + nk.hoff[p], nk.hpool.begin() + nk.hoff[p] + len, nk.hpool.begin() + out);
          nk.hoff[p] = out;
          out += static_cast<std::uint32_t>(len);
        }
        nk.hpool.resize(out);
        nk.hcols.erase(nk.hcols.begin(), nk.hcols.begin() + h);
        nk.hoff.erase(nk.hoff.begin(), nk.hoff.begin() + h);
      }
    }
    // --- forget the variables and nodes ---
    for (std::uint64_t v = first_var; v < end_var; ++v) {
      const RawKey k = var_at(v).key;
      var_index_.erase(k);
      theta_.erase(k);
      remember_marginalized(k);
    }
    vars_.erase(vars_.begin(), vars_.begin() + static_cast<std::ptrdiff_t>(end_var - first_var));
    var_base_ = end_var;
    nodes_.erase(nodes_.begin(), nodes_.begin() + static_cast<std::ptrdiff_t>(m));
    node_base_ = c;
    prune_stale_rows();
    return end_var - first_var;
  }

  /// The linearisation point of variable v for the local system: θ + s (s = x̄ − θ) at its local
  /// offset o of xbar_.
  void put_point(const Var& v, int o, const Eigen::VectorXd& s) {
    const double* th = theta_.data() + theta_.slots()[v.slot].offset;
    for (int q = 0; q < v.dim; ++q) xbar_[static_cast<std::size_t>(o + q)] = th[q] + s[o + q];
  }

  /// Adds AᵀA and Aᵀb of removed factor f, linearised at θ or at x̄ (xbar_), to the local H and g:
  /// the rows and columns of local index ≥ `from`, shifted by −from (from = 0: all). The terms come
  /// from the same kernel as IncrementalSmoother::apply_factor's (detail::small::normal_terms).
  template <class Local>
  void accumulate_factor(const FactorRef& f, const Local& local, bool at_xbar, int from, Eigen::MatrixXd& H,
                         Eigen::VectorXd& g) {
    const FactorStoreBase& store = *graph_.stores()[f.store];
    const int na = store.arity_of(f.index), R = store.residual_dim_of(f.index);
    const std::uint64_t* fv = factor_vars(f);
    int D = 0;
    bool reaches = false;
    for (int j = 0; j < na; ++j) {
      const Var& v = var_at(fv[j]);
      const int o = local(v);
      reaches |= o >= from;
      ptrs_[j] = at_xbar ? xbar_.data() + o : theta_.data() + theta_.slots()[v.slot].offset;
      for (int q = 0; q < v.dim; ++q) pos_[D + q] = o + q - from;
      D += v.dim;
    }
    if (!reaches) return;
    store.linearize_one(f.index, ptrs_.data(), A_.data(), b_.data());
    detail::small::normal_terms(A_.data(), b_.data(), R, D, 1.0, G_.data(), kMax, gb_.data());
    for (int j = 0; j < D; ++j) {
      if (pos_[j] < 0) continue;
      g[pos_[j]] += gb_[j];
      for (int i = 0; i <= j; ++i) {
        if (pos_[i] < 0) continue;
        const double u = G_[static_cast<std::size_t>(j) * kMax + i];
        H(pos_[i], pos_[j]) += u;
        if (i != j) H(pos_[j], pos_[i]) += u;
      }
    }
  }

  void drop_linear_term(std::uint32_t t, std::uint64_t first_staying_node) {
    LinearTerm& lt = linear_terms_[t];
    for (std::uint64_t v : lt.vars)
      if (var_alive(v) && var_at(v).node >= first_staying_node) {
        auto& fl = var_at(v).factors;
        fl.erase(std::remove_if(fl.begin(), fl.end(), [&](const FactorRef& g) { return g.store == kLinearTermStore && g.index == t; }),
                 fl.end());
      }
    lt.alive = false;
    lt.vars.clear();
    lt.offsets.clear();
  }

  FixedLagSmootherSettings fl_;
  double latest_ = std::numeric_limits<double>::quiet_NaN();
  std::size_t marginalized_count_ = 0;
  // scratch of marginalize_front (kept between updates: no allocation once sizes are reached)
  std::uint64_t updates_since_front_ = 0;
  std::vector<std::uint64_t> relin_nodes_;
  std::vector<FactorRef> removed_;
  std::vector<std::uint32_t> removed_terms_;
  std::vector<std::uint64_t> separator_, rows_;
  std::vector<int> ooff_, soff_;
  std::vector<double> xbar_;
  Eigen::VectorXd shift_, schur_v_, prior_g_;
  Eigen::MatrixXd local_h_, held_h_;
  Eigen::VectorXd local_g_, held_g_;
  Eigen::MatrixXd schur_w_, prior_P_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  std::function<void(const Values&)> on_marginalize_;
};

}  // namespace canyon
