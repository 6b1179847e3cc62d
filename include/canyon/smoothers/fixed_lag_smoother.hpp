// SPDX-License-Identifier: MIT
#pragma once
/// \file fixed_lag_smoother.hpp
/// canyon::FixedLagSmoother: the incremental smoother restricted to a window of the last T seconds
/// (or N updates). After each update the variables that left the window are marginalised: since
/// they are the first in the elimination order, their rows of L are the first rows, and the
/// information they carried is the Schur complement
///     P = H^X_SS − L_SO L_SOᵀ,   g_P = g^X_S + L_SO y_O
/// on their separator S (the later variables their rows of L reach; H^X, g^X the terms of the
/// factors being removed). P and g_P become one dense Gaussian prior ("linear term") on S, kept at
/// the linearisation point of the moment: when a variable of S is relinearised later, the prior's
/// gradient is shifted by P Δθ (its Hessian does not change), which is the usual first-estimate
/// treatment of marginalisation priors. Since the prior is frozen, the point matters: before they
/// leave, the leaving variables and their separator are relinearised at their estimate
/// (FixedLagSmootherSettings::marginalization_threshold_factor), which refactors the window. The
/// rows of L that remain are unchanged by the marginalisation itself, so an update costs O(window)
/// and time and memory per update stay bounded however long the stream.
///
/// The estimate each variable had when it left the window (exact back-substitution at that moment)
/// is handed to an optional callback: that is the fixed-lag smoothed track.

#include <functional>
#include <limits>

#include "canyon/smoothers/incremental_smoother.hpp"

namespace canyon {

struct FixedLagSmootherSettings {
  IncrementalSmootherSettings incremental;
  /// Window length in seconds of update time stamps (NaN: not used; then updates that add variables
  /// must carry a time stamp).
  double lag_s = std::numeric_limits<double>::quiet_NaN();
  /// Window length in updates that added variables (0: not used). With both set, a variable leaves
  /// the window when either says so.
  std::size_t lag_updates = 0;
  /// Before variables leave the window, they and the separator variables the prior will be on are
  /// relinearised at their estimate where their Δ exceeds this fraction of their relinearisation
  /// threshold, so that the factors frozen into the marginalisation prior are linearised (and
  /// robust-weighted) where the variables are, not where fluid relinearisation last put them (up to a
  /// whole threshold away). It costs a refactorisation of the window per update (docs/smoothers.md,
  /// "Fixed-lag against batch"). Negative: off; the prior then keeps the linearisation point of the
  /// moment, as GTSAM's fixed-lag smoothers do.
  double marginalization_threshold_factor = 0.02;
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
    // the leaving nodes and their separator, at their estimate: judged on Δ as the wildfire pass left
    // it; a relinearisation refactors and solves in full, else the full solve is done here (the
    // callback's estimates must be exact)
    bool solved = false;
    if (fl_.marginalization_threshold_factor >= 0.0) {
      std::vector<std::uint64_t>& nodes = relin_nodes_;
      nodes.clear();
      const std::uint64_t c = node_base_ + m;  // first node that stays
      for (std::uint64_t k = node_base_; k < c; ++k) {
        nodes.push_back(k);
        for (std::uint64_t i : node_at(k).parents)
          if (i >= c) nodes.push_back(i);
      }
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      solved = relinearize_nodes(nodes, fl_.marginalization_threshold_factor, st);
    }
    if (!solved) back_substitute(0.0, /*all=*/true);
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
    std::vector<FactorRef> removed;
    std::vector<std::uint32_t> removed_terms;
    for (std::uint64_t v = first_var; v < end_var; ++v)
      for (const FactorRef& f : var_at(v).factors) {
        if (f.store == kLinearTermStore) {
          if (linear_terms_[f.index].stamp != stamp_) linear_terms_[f.index].stamp = stamp_, removed_terms.push_back(f.index);
        } else if (factor_stamp(f) != stamp_) {
          factor_stamp(f) = stamp_;
          removed.push_back(f);
        }
      }
    // --- separator: the later nodes whose rows of L reach the leaving ones ---
    std::vector<std::uint64_t> S;
    for (std::uint64_t o = node_base_; o < c; ++o)
      for (std::uint64_t i : node_at(o).parents)
        if (i >= c) S.push_back(i);
    std::sort(S.begin(), S.end());
    S.erase(std::unique(S.begin(), S.end()), S.end());
    std::vector<int> soff(S.size() + 1, 0);
    for (std::size_t a = 0; a < S.size(); ++a) soff[a + 1] = soff[a] + node_at(S[a]).dim;
    const int nS = soff.back();
    auto s_index = [&](std::uint64_t node) -> int {
      const auto it = std::lower_bound(S.begin(), S.end(), node);
      return (it != S.end() && *it == node) ? static_cast<int>(it - S.begin()) : -1;
    };
    // offsets of the leaving nodes in one dense vector
    std::vector<int> ooff(m + 1, 0);
    for (std::size_t a = 0; a < m; ++a) ooff[a + 1] = ooff[a] + node_at(node_base_ + a).dim;
    const int nO = ooff.back();
    Eigen::MatrixXd HX = Eigen::MatrixXd::Zero(nS, nS);
    Eigen::VectorXd gX = Eigen::VectorXd::Zero(nS);
    // --- H^X, g^X: terms of the removed factors on S (their parts on O are dropped) ---
    for (const FactorRef& f : removed) {
      const FactorStoreBase& store = *graph_.stores()[f.store];
      const int n = store.arity_of(f.index), R = store.residual_dim_of(f.index);
      const std::uint64_t* fv = factor_vars(f);
      int D = 0;
      for (int j = 0; j < n; ++j) {
        ptrs_[j] = theta_.data() + theta_.slots()[var_at(fv[j]).slot].offset;
        D += var_at(fv[j]).dim;
      }
      store.linearize_one(f.index, ptrs_.data(), A_.data(), b_.data());
      const CMapM A(A_.data(), R, D);
      int ca = 0;
      for (int a = 0; a < n; ++a) {
        const Var& va = var_at(fv[a]);
        const int sa = va.node >= c ? s_index(va.node) : -1;
        if (sa >= 0) {
          const int ra = soff[sa] + va.offset;
          gX.segment(ra, va.dim).noalias() += A.middleCols(ca, va.dim).transpose() * Eigen::Map<const Eigen::VectorXd>(b_.data(), R);
          int cb = 0;
          for (int b = 0; b < n; ++b) {
            const Var& vb = var_at(fv[b]);
            const int sb = vb.node >= c ? s_index(vb.node) : -1;
            if (sb >= 0)
              HX.block(ra, soff[sb] + vb.offset, va.dim, vb.dim).noalias() +=
                  A.middleCols(ca, va.dim).transpose() * A.middleCols(cb, vb.dim);
            cb += vb.dim;
          }
        }
        ca += va.dim;
      }
    }
    for (std::uint32_t t : removed_terms) {
      const LinearTerm& lt = linear_terms_[t];
      for (std::size_t a = 0; a < lt.vars.size(); ++a) {
        const Var& va = var_at(lt.vars[a]);
        const int sa = va.node >= c ? s_index(va.node) : -1;
        if (sa < 0) continue;
        gX.segment(soff[sa] + va.offset, va.dim) += lt.g.segment(lt.offsets[a], va.dim);
        for (std::size_t b = 0; b < lt.vars.size(); ++b) {
          const Var& vb = var_at(lt.vars[b]);
          const int sb = vb.node >= c ? s_index(vb.node) : -1;
          if (sb >= 0)
            HX.block(soff[sa] + va.offset, soff[sb] + vb.offset, va.dim, vb.dim) +=
                lt.P.block(lt.offsets[a], lt.offsets[b], va.dim, vb.dim);
        }
      }
    }
    // --- Y = L_SO (dense) and y_O ---
    Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(nS, nO);
    Eigen::VectorXd yO(nO);
    for (std::size_t a = 0; a < m; ++a) {
      const Node& no = node_at(node_base_ + a);
      yO.segment(ooff[a], no.dim) = Eigen::Map<const Eigen::VectorXd>(no.y.data(), no.dim);
    }
    for (std::size_t a = 0; a < S.size(); ++a) {
      const Node& nk = node_at(S[a]);
      for (std::size_t q = 0; q < nk.lcols.size() && nk.lcols[q] < c; ++q) {
        const std::size_t o = nk.lcols[q] - node_base_;
        Y.block(soff[a], ooff[o], nk.dim, node_at(nk.lcols[q]).dim) =
            CMapM(nk.lpool.data() + nk.loff[q], nk.dim, node_at(nk.lcols[q]).dim);
      }
    }
    const Eigen::MatrixXd YYt = Y * Y.transpose();
    const Eigen::VectorXd Yy = Y * yO;
    // --- H and g of S: remove H^X, add the prior P = H^X − Y Yᵀ: net −Y Yᵀ; g: net + Y y_O ---
    for (std::size_t a = 0; a < S.size(); ++a) {
      Node& nk = node_at(S[a]);
      for (int r = 0; r < nk.dim; ++r) nk.g[r] += Yy[soff[a] + r];
      for (std::size_t b = 0; b <= a; ++b) {
        Node& nj = node_at(S[b]);
        double* H = (b == a) ? nk.Hkk.data() : h_block(nk, S[b], nj.dim);
        // block H_jk (rows of j, columns of k)
        for (int cc = 0; cc < nk.dim; ++cc)
          for (int r = 0; r < nj.dim; ++r) H[static_cast<std::size_t>(cc) * nj.dim + r] -= YYt(soff[b] + r, soff[a] + cc);
      }
    }
    // --- the prior as a linear term on all variables of S ---
    std::uint32_t ti = 0;
    while (ti < linear_terms_.size() && linear_terms_[ti].alive) ++ti;
    // removed terms die first so their place can be reused
    for (std::uint32_t t : removed_terms) drop_linear_term(t, c);
    ti = 0;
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
        lt.offsets.push_back(soff[a] + var_at(v).offset);
        var_at(v).factors.push_back(FactorRef{kLinearTermStore, ti});
      }
    lt.P = HX - YYt;
    lt.P = 0.5 * (lt.P + lt.P.transpose());
    lt.g = gX + Yy;
    // --- remove the factors from the graph and from the lists of the staying variables ---
    for (const FactorRef& f : removed) {
      const std::uint64_t* fv = factor_vars(f);
      for (int j = 0; j < graph_.stores()[f.store]->arity_of(f.index); ++j)
        if (fv[j] >= end_var) {
          auto& fl = var_at(fv[j]).factors;
          fl.erase(std::remove_if(fl.begin(), fl.end(), [&](const FactorRef& g) { return g.store == f.store && g.index == f.index; }),
                   fl.end());
        }
      graph_.remove(FactorId{f.store, f.index, graph_.stores()[f.store]->generation(f.index)});
    }
    // --- drop the leaving nodes' blocks from the staying rows ---
    for (std::uint64_t k : S) {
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
        std::vector<double> pool;
        std::vector<std::uint32_t> off;
        for (std::size_t p = h; p < nk.hcols.size(); ++p) {
          const std::size_t len = static_cast<std::size_t>(node_at(nk.hcols[p]).dim) * nk.dim;
          off.push_back(static_cast<std::uint32_t>(pool.size()));
          pool.insert(pool.end(), nk.hpool.begin() + nk.hoff[p], nk.hpool.begin() + nk.hoff[p] + len);
        }
        nk.hcols.erase(nk.hcols.begin(), nk.hcols.begin() + h);
        nk.hpool.swap(pool);
        nk.hoff.swap(off);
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
    return end_var - first_var;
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
  std::vector<std::uint64_t> relin_nodes_;  // scratch
  std::function<void(const Values&)> on_marginalize_;
};

}  // namespace canyon
