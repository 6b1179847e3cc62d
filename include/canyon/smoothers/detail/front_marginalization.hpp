// SPDX-License-Identifier: MIT
#pragma once
/// \file front_marginalization.hpp
/// canyon::detail::FrontMarginalizer: marginalises the oldest nodes O of a smoother's state
/// (smoothers/detail/smoother_state.hpp) into one dense Gaussian prior ("linear term") on their
/// separator S, the staying nodes that the removed factors and priors reach. The prior is the Schur
/// complement of the removed terms (solvers/marginalization.hpp: the one implementation), linearised
/// at a point x̄ of O ∪ S:
///     P = H_SS − H_SO H_OO⁻¹ H_OS,   g_P = g_S − H_SO H_OO⁻¹ g_O,
/// computed locally from those terms alone (O's whole row of H is in them), then moved to the
/// linearisation point θ_S that S keeps: g ← g_P − P (x̄_S − θ_S). x̄ is θ + Δ for every variable
/// whose Δ exceeds a fraction of its relinearisation threshold, else θ. S's blocks of H and g then
/// hold the prior instead of the removed terms; when x̄ ≠ θ (or a leaving row was stale) S's rows
/// of L are marked stale rather than recomputed (that would recompute the whole window).

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include <canyon/core/values.hpp>
#include <canyon/smoothers/detail/smoother_state.hpp>
#include <canyon/solvers/marginalization.hpp>

namespace canyon::detail {

class FrontMarginalizer {
 public:
  using FactorRef = SmootherState::FactorRef;
  using Var = SmootherState::Var;

  /// Marginalises the first m nodes of s (Δ must be exact: a full back-substitution). The prior is
  /// linearised at θ + Δ for the variables whose Δ exceeds xbar_factor × threshold_of(key)
  /// (negative: always at θ). on_leave, if set, gets the estimates θ + Δ of the leaving variables.
  /// Returns the number of variables removed.
  template <class ThresholdOf>
  std::size_t marginalize(SmootherState& s, std::size_t m, double xbar_factor, const ThresholdOf& threshold_of,
                          const std::function<void(const Values&)>& on_leave) {
    first_node_ = s.tree.begin();
    c_ = first_node_ + m;  // first node that stays
    first_var_ = s.var_base;
    end_var_ = first_var_;
    while (end_var_ < s.vars_end() && s.var(end_var_).node < c_) ++end_var_;
    if (on_leave) on_leave(s.estimates_of(first_var_, end_var_));
    collect(s);
    number_locally(s, m);
    // the prior's linearisation point x̄ (s = x̄ − θ, per local scalar)
    shift_.setZero(n_);
    moved_ = false;
    auto take = [&](const Var& v) {
      if (xbar_factor >= 0.0) take_shift(s, v, xbar_factor * threshold_of(v.key));
    };
    for (std::uint64_t v = s.var_base; v < end_var_; ++v) take(s.var(v));
    for (std::uint64_t k : sep_)
      for (std::uint64_t v : s.tree.node(k).vars) take(s.var(v));
    assemble(s);
    // Schur complement onto S at x̄, then moved to θ_S (the point S keeps): g ← g_P − P s_S
    if (!schur_complement(local_h_, local_g_, n_o_, schur_, prior_P_, prior_g_)) s.throw_indeterminate(s.tree.begin());
    if (moved_) prior_g_.noalias() -= prior_P_ * shift_.tail(n_s_);
    install_prior(s, m);
    remove(s, m);
    return end_var_ - first_var_;
  }

 private:
  std::size_t n_index(const Var& v) const {
    if (v.node < c_) return static_cast<std::size_t>(ooff_[v.node - first_node_] + v.offset);
    return static_cast<std::size_t>(soff_[std::lower_bound(sep_.begin(), sep_.end(), v.node) - sep_.begin()] + v.offset);
  }
  int local(const Var& v) const { return static_cast<int>(n_index(v)); }

  /// The factors and linear terms on the leaving variables [first_var_, end_var_), and the
  /// separator S (sorted staying nodes they reach).
  void collect(SmootherState& s) {
    const std::uint64_t pass = s.tree.new_pass();
    removed_.clear();
    removed_terms_.clear();
    for (std::uint64_t v = first_var_; v < end_var_; ++v)
      for (const FactorRef& f : s.var(v).factors) {
        if (f.store == SmootherState::kLinearTermStore) {
          if (s.linear_terms[f.index].stamp != pass) s.linear_terms[f.index].stamp = pass, removed_terms_.push_back(f.index);
        } else if (s.factor_stamp(f) != pass) {
          s.factor_stamp(f) = pass;
          removed_.push_back(f);
        }
      }
    sep_.clear();
    for (const FactorRef& f : removed_) {
      const std::uint64_t* fv = s.factor_vars(f);
      for (int j = 0; j < s.arity(f); ++j)
        if (s.var(fv[j]).node >= c_) sep_.push_back(s.var(fv[j]).node);
    }
    for (std::uint32_t t : removed_terms_)
      for (std::uint64_t v : s.linear_terms[t].vars)
        if (s.var(v).node >= c_) sep_.push_back(s.var(v).node);
    std::sort(sep_.begin(), sep_.end());
    sep_.erase(std::unique(sep_.begin(), sep_.end()), sep_.end());
  }
  /// Local numbering: the leaving nodes' scalars first (n_o_), then S's (n_s_).
  void number_locally(const SmootherState& s, std::size_t m) {
    ooff_.assign(m + 1, 0);
    for (std::size_t a = 0; a < m; ++a) ooff_[a + 1] = ooff_[a] + s.tree.node(first_node_ + a).dim;
    n_o_ = ooff_.back();
    soff_.assign(sep_.size() + 1, n_o_);
    for (std::size_t a = 0; a < sep_.size(); ++a) soff_[a + 1] = soff_[a] + s.tree.node(sep_[a]).dim;
    n_ = soff_.back();
    n_s_ = n_ - n_o_;
  }
  void take_shift(const SmootherState& s, const Var& v, double thr) {
    const double* d = s.delta_of(v);
    bool over = false;
    for (int q = 0; q < v.dim; ++q) over |= std::abs(d[q]) > thr;
    if (!over) return;
    moved_ = true;
    const int o = local(v);
    for (int q = 0; q < v.dim; ++q) shift_[o + q] = d[q];
  }

  /// The removed factors and terms over O ∪ S at x̄ (local_h_, local_g_), and their parts on S × S
  /// at θ, which H of the nodes holds now (held_h_, held_g_): only the factors that reach S count.
  void assemble(SmootherState& s) {
    Eigen::MatrixXd& H = local_h_;
    Eigen::VectorXd& g = local_g_;
    H.setZero(n_, n_);
    g.setZero(n_);
    if (moved_) held_h_.setZero(n_s_, n_s_), held_g_.setZero(n_s_);
    xbar_.resize(static_cast<std::size_t>(n_));
    for (std::uint64_t v = first_var_; v < end_var_; ++v) put_point(s, s.var(v));
    for (std::uint64_t k : sep_)
      for (std::uint64_t v : s.tree.node(k).vars) put_point(s, s.var(v));
    for (const FactorRef& f : removed_) {
      accumulate_factor(s, f, /*at_xbar=*/moved_, /*from=*/0, H, g);
      if (moved_) accumulate_factor(s, f, /*at_xbar=*/false, /*from=*/n_o_, held_h_, held_g_);
    }
    for (std::uint32_t t : removed_terms_) {
      const SmootherState::LinearTerm& lt = s.linear_terms[t];
      for (std::size_t a = 0; a < lt.vars.size(); ++a) {
        const Var& va = s.var(lt.vars[a]);
        const int ia = local(va);
        g.segment(ia, va.dim) += lt.g.segment(lt.offsets[a], va.dim);
        if (moved_ && ia >= n_o_) held_g_.segment(ia - n_o_, va.dim) += lt.g.segment(lt.offsets[a], va.dim);
        for (std::size_t b = 0; b < lt.vars.size(); ++b) {
          const Var& vb = s.var(lt.vars[b]);
          const int ib = local(vb);
          const auto Pab = lt.P.block(lt.offsets[a], lt.offsets[b], va.dim, vb.dim);
          H.block(ia, ib, va.dim, vb.dim) += Pab;
          if (moved_) {
            g.segment(ia, va.dim).noalias() += Pab * shift_.segment(ib, vb.dim);  // its gradient at x̄
            if (ia >= n_o_ && ib >= n_o_) held_h_.block(ia - n_o_, ib - n_o_, va.dim, vb.dim) += Pab;
          }
        }
      }
    }
    if (!moved_) held_h_ = H.bottomRightCorner(n_s_, n_s_), held_g_ = g.tail(n_s_);
  }
  /// θ + (x̄ − θ) of variable v at its local offset of xbar_.
  void put_point(const SmootherState& s, const Var& v) {
    const int o = local(v);
    const double* th = s.theta_of(v);
    for (int q = 0; q < v.dim; ++q) xbar_[static_cast<std::size_t>(o + q)] = th[q] + shift_[o + q];
  }
  /// Adds AᵀA and Aᵀb of removed factor f, linearised at θ or at x̄ (xbar_), to H and g: the rows
  /// and columns of local index ≥ `from`, shifted by −from (from = 0: all).
  void accumulate_factor(SmootherState& s, const FactorRef& f, bool at_xbar, int from, Eigen::MatrixXd& H,
                         Eigen::VectorXd& g) {
    const FactorStoreBase& store = *s.graph.stores()[f.store];
    const int na = store.arity_of(f.index), R = store.residual_dim_of(f.index);
    const std::uint64_t* fv = s.factor_vars(f);
    int D = 0;
    bool reaches = false;
    for (int j = 0; j < na; ++j) {
      const Var& v = s.var(fv[j]);
      const int o = local(v);
      reaches |= o >= from;
      s.ptrs[j] = at_xbar ? xbar_.data() + o : s.theta_of(v);
      for (int q = 0; q < v.dim; ++q) s.pos[D + q] = o + q - from;
      D += v.dim;
    }
    if (!reaches) return;
    store.linearize_one(f.index, s.ptrs.data(), s.A.data(), s.b.data());
    add_normal_terms(s.A.data(), s.b.data(), R, D, s.pos.data(), H, g, s.G.data(), SmootherState::kMax, s.gb.data());
  }

  /// S's blocks of H and g: the removed terms out (at θ), the prior in; S's rows of L stale when
  /// x̄ ≠ θ or a leaving row was. Then the prior as a linear term on all variables of S (the removed
  /// terms die first: their place is reused).
  void install_prior(SmootherState& s, std::size_t m) {
    bool stale = moved_;
    for (std::size_t a = 0; a < m; ++a) stale |= s.tree.node(first_node_ + a).stale;
    const Eigen::MatrixXd& P = prior_P_;
    for (std::size_t a = 0; a < sep_.size(); ++a) {
      EliminationTree::Node& nk = s.tree.node(sep_[a]);
      const int ra = soff_[a] - n_o_;
      for (int r = 0; r < nk.dim; ++r) nk.g[r] += prior_g_[ra + r] - held_g_[ra + r];
      for (std::size_t b = 0; b <= a; ++b) {
        EliminationTree::Node& nj = s.tree.node(sep_[b]);
        const int rb = soff_[b] - n_o_;
        double* Hb = (b == a) ? nk.Hkk.data() : s.tree.h_block(nk, sep_[b], nj.dim);  // H_jk: rows of j, columns of k
        for (int cc = 0; cc < nk.dim; ++cc)
          for (int r = 0; r < nj.dim; ++r)
            Hb[static_cast<std::size_t>(cc) * nj.dim + r] += P(rb + r, ra + cc) - held_h_(rb + r, ra + cc);
      }
      if (stale) s.tree.mark_stale(sep_[a]);
    }
    for (std::uint32_t t : removed_terms_) drop_linear_term(s, t);
    std::uint32_t ti = 0;
    while (ti < s.linear_terms.size() && s.linear_terms[ti].alive) ++ti;
    if (ti == s.linear_terms.size()) s.linear_terms.emplace_back();
    SmootherState::LinearTerm& lt = s.linear_terms[ti];
    lt.alive = true;
    lt.vars.clear();
    lt.offsets.clear();
    lt.dim = n_s_;
    for (std::size_t a = 0; a < sep_.size(); ++a)
      for (std::uint64_t v : s.tree.node(sep_[a]).vars) {
        lt.vars.push_back(v);
        lt.offsets.push_back(soff_[a] - n_o_ + s.var(v).offset);
        s.var(v).factors.push_back(FactorRef{SmootherState::kLinearTermStore, ti});
      }
    lt.P = P;
    lt.g = prior_g_;
  }
  void drop_linear_term(SmootherState& s, std::uint32_t t) {
    SmootherState::LinearTerm& lt = s.linear_terms[t];
    for (std::uint64_t v : lt.vars)
      if (s.var_alive(v) && s.var(v).node >= c_) {
        auto& fl = s.var(v).factors;
        fl.erase(std::remove_if(fl.begin(), fl.end(),
                                [&](const FactorRef& g) { return g.store == SmootherState::kLinearTermStore && g.index == t; }),
                 fl.end());
      }
    lt.alive = false;
    lt.vars.clear();
    lt.offsets.clear();
  }

  /// Removes the factors from the graph and from the staying variables' lists, the leaving nodes'
  /// blocks from the staying rows (S and every row of L that reaches them), and the leaving
  /// variables and nodes.
  void remove(SmootherState& s, std::size_t m) {
    for (const FactorRef& f : removed_) {
      const std::uint64_t* fv = s.factor_vars(f);
      for (int j = 0; j < s.arity(f); ++j)
        if (fv[j] >= end_var_) {
          auto& fl = s.var(fv[j]).factors;
          fl.erase(std::remove_if(fl.begin(), fl.end(), [&](const FactorRef& q) { return q.store == f.store && q.index == f.index; }),
                   fl.end());
        }
      s.graph.remove(FactorId{f.store, f.index, s.graph.stores()[f.store]->generation(f.index)});
    }
    rows_.assign(sep_.begin(), sep_.end());
    for (std::uint64_t o = first_node_; o < c_; ++o)
      for (std::uint64_t i : s.tree.node(o).parents)
        if (i >= c_) rows_.push_back(i);
    std::sort(rows_.begin(), rows_.end());
    rows_.erase(std::unique(rows_.begin(), rows_.end()), rows_.end());
    s.forget_front_vars(end_var_);
    s.tree.drop_front(m, rows_);
  }

  // state of one call, and scratch kept between calls (no allocation once sizes are reached)
  std::uint64_t first_node_ = 0, c_ = 0, first_var_ = 0, end_var_ = 0;
  int n_o_ = 0, n_s_ = 0, n_ = 0;
  bool moved_ = false;
  std::vector<FactorRef> removed_;
  std::vector<std::uint32_t> removed_terms_;
  std::vector<std::uint64_t> sep_, rows_;
  std::vector<int> ooff_, soff_;
  std::vector<double> xbar_;
  Eigen::VectorXd shift_, local_g_, held_g_, prior_g_;
  Eigen::MatrixXd local_h_, held_h_, prior_P_;
  SchurWorkspace schur_;
};

}  // namespace canyon::detail
