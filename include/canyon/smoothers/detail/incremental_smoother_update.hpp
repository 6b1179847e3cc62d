// SPDX-License-Identifier: MIT
#pragma once
/// \file incremental_smoother_update.hpp
/// The update policy of canyon::IncrementalSmoother (smoothers/incremental_smoother.hpp, which
/// includes this file at its end): validation, fluid relinearisation, the Gauss-Newton iterations of
/// one update and the rollback of a failed one. The numbered steps are those of the class comment.

#include <canyon/smoothers/incremental_smoother.hpp>

namespace canyon {

inline SmootherUpdateStats IncrementalSmoother::update(FactorGraph new_factors, const Values& new_values, double time) {
  SmootherUpdateStats st;
  validate_new(new_factors, new_values);  // before touching anything
  const std::uint64_t first_new_node = s_.tree.end();
  const std::uint64_t first_new_var = s_.vars_end();
  const std::size_t factors_before = s_.graph.size();
  s_.tree.new_pass();

  // ---- 1. fluid relinearisation of the variables that moved ----
  ++update_count_;
  check_all_ = settings_.relinearize_skip <= 1 || threshold_factor_ != 1.0 ||
               update_count_ % static_cast<std::uint64_t>(settings_.relinearize_skip) == 0;
  relinearize_moved(st);

  // ---- 2. new variables and nodes ----
  if (!new_values.empty()) ++update_serial_;
  s_.add_variables(new_values, time, update_serial_, settings_.max_node_dim);
  st.variables_added = s_.vars_end() - first_new_var;
  for (std::uint64_t v = first_new_var; v < s_.vars_end(); ++v) {  // the wildfire test in each kind's units
    const Var& var = s_.var(v);
    const double thr = settings_.relinearize_threshold_of(var.key);
    double* w = s_.tree.node(var.node).wildfire_weight.data() + var.offset;
    for (int c = 0; c < var.dim; ++c) w[c] = thr > 0.0 ? 1.0 / thr : 1e300;  // threshold 0: always onwards
  }

  // ---- 3. new factors ----
  std::vector<FactorId>& ids = new_ids_;  // scratch kept between updates
  s_.graph.absorb(std::move(new_factors), ids);
  for (const FactorId& id : ids) s_.register_factor(id);
  s_.attach_factors(ids);
  for (const FactorId& id : ids) s_.apply_factor(FactorRef{id.store, id.index}, +1.0);
  st.factors_added = s_.graph.size() - factors_before;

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
  // update, and are relinearised at the next update. An update without new variables (finish())
  // has no newest part: each iteration solves in full.
  for (int it = 1; it < settings_.iterations_per_update; ++it) {
    if (first_new_node < s_.tree.end())
      st.nodes_back_substituted += back_substitute_from(first_new_node);
    else
      st.nodes_back_substituted += back_substitute(settings_.wildfire_threshold);
    if (relin_candidates_.empty()) break;
    s_.tree.new_pass();
    relinearize_moved(st);
    if (relin_vars_.empty()) break;
    try {
      st.rows_refactored += refactor();
    } catch (const IndeterminateSystemError&) {
      rollback({}, s_.vars_end(), s_.tree.end());
      throw;
    }
  }
  st.nodes_back_substituted += back_substitute(settings_.wildfire_threshold);
  exact_valid_ = settings_.wildfire_threshold == 0.0;
  if (reserve_to_ > update_serial_) reserve_new_stores();
  after_update(st, time);
  return st;
}

inline void IncrementalSmoother::reserve(std::size_t updates) {
  if (update_serial_ == 0 || updates == 0) return;
  reserve_to_ = update_serial_ + updates;
  reserved_stores_.clear();
  const detail::PrefaultScope prefault;  // the room is touched now, not by the updates that fill it
  const std::size_t carved = s_.tree.pool()->carved_bytes();
  s_.tree.pool()->reserve(room(carved) - carved);
  const std::size_t n = room(s_.tree.size());
  s_.vars.reserve(room(s_.vars.size()));
  s_.var_index.reserve(room(s_.var_index.size()));
  s_.theta.reserve(room(s_.theta.slots().size()), room(s_.theta.buffer_size()));
  s_.tree.reserve(n);
  reserve_new_stores();
}

/// `now` plus the room for the updates still reserved (reserve_to_) at the mean rate so far, and a
/// quarter more for the variation between updates.
inline std::size_t IncrementalSmoother::room(std::size_t now) const {
  if (reserve_to_ <= update_serial_ || update_serial_ == 0) return now;
  const double f = 1.25 * static_cast<double>(reserve_to_ - update_serial_) / static_cast<double>(update_serial_);
  return now + static_cast<std::size_t>(std::ceil(f * static_cast<double>(now)));
}

/// Reserves the factor stores that have no reservation yet (a factor type may first appear after
/// reserve(): the links between epochs come with the second).
inline void IncrementalSmoother::reserve_new_stores() {
  const auto& stores = s_.graph.stores();
  if (reserved_stores_.size() < stores.size()) reserved_stores_.resize(stores.size(), 0);
  for (std::size_t k = 0; k < stores.size(); ++k) {
    if (!stores[k] || reserved_stores_[k] || k >= s_.fvars.size()) continue;
    const std::size_t n = room(stores[k]->capacity());
    stores[k]->reserve(n);
    s_.fvars[k].reserve(n * static_cast<std::size_t>(s_.farity[k]));
    s_.fstamp[k].reserve(n);
    reserved_stores_[k] = 1;
  }
}

/// Throws unless every new variable is new, of the dimension its factors expect and touched by a
/// factor, and every factor's other variables are held.
inline void IncrementalSmoother::validate_new(const FactorGraph& new_factors, const Values& new_values) {
  for (const Slot& s : new_values.slots()) {
    if (!s.alive) continue;
    if (s_.var_index.count(s.key))
      throw Error("canyon::IncrementalSmoother: variable " + key_to_string(s.key) + " was added twice");
    if (s_.marginalized.count(s.key))
      throw Error("canyon::IncrementalSmoother: variable " + key_to_string(s.key) +
                  " was marginalised already and cannot be added again");
  }
  std::vector<std::uint8_t>& touched_new = touched_new_;  // scratch kept between updates
  touched_new.assign(new_values.slots().size(), 0);
  std::vector<RawKey>& keys = s_.keys;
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
        } else if (!s_.var_index.count(k)) {
          if (s_.marginalized.count(k))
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
      throw IndeterminateSystemError("canyon::IncrementalSmoother: new variable " +
                                         key_to_string(new_values.slots()[s].key) +
                                         " is touched by no factor (add a prior or a measurement)",
                                     {new_values.slots()[s].key});
}

/// Fluid relinearisation: the candidates whose Δ exceeds their threshold get a new linearisation
/// point (θ += Δ, Δ = 0); their factors' terms are subtracted at the old point and added at the new.
/// Candidates of nodes added before the last update wait (stay queued) unless check_all_ is set
/// (relinearize_skip). Keeps an undo log (undo_theta_, Var::theta_shift) for rollback().
inline void IncrementalSmoother::relinearize_moved(SmootherUpdateStats& st) {
  relin_vars_.clear();
  relin_nodes_.clear();
  deferred_.clear();
  const std::uint64_t pass = s_.tree.pass();
  relin_pass_ = pass;
  for (std::uint64_t v : relin_candidates_) {
    if (!s_.var_alive(v)) continue;
    Var& var = s_.var(v);
    if (!check_all_ && s_.tree.node(var.node).serial < update_serial_) {
      deferred_.push_back(v);  // still Var::candidate: queued once
      continue;
    }
    var.candidate = false;
    const double* d = s_.delta_of(var);
    const double thr = threshold_factor_ * settings_.relinearize_threshold_of(var.key);
    bool move = false;
    for (int c = 0; c < var.dim; ++c) move |= std::abs(d[c]) > thr;
    Node& nk = s_.tree.node(var.node);
    if (move && nk.relinearized != pass) {
      nk.relinearized = pass;
      relin_nodes_.push_back(var.node);
    }
  }
  relin_candidates_.swap(deferred_);
  undo_theta_.clear();
  // the whole node moves with any of its variables (see the class comment)
  for (std::uint64_t k : relin_nodes_)
    for (std::uint64_t u : s_.tree.node(k).vars)
      if (s_.var_alive(u)) relin_vars_.push_back(u);
  if (relin_vars_.empty()) return;
  relin_factors_.clear();
  relin_terms_.clear();
  for (std::uint64_t v : relin_vars_)
    for (const FactorRef& f : s_.var(v).factors) {
      if (f.store == kLinearTermStore) {
        if (s_.linear_terms[f.index].stamp != pass) s_.linear_terms[f.index].stamp = pass, relin_terms_.push_back(f.index);
      } else if (s_.factor_stamp(f) != pass) {
        s_.factor_stamp(f) = pass;
        relin_factors_.push_back(f);
      }
    }
  choose_reassembled_nodes();
  // old terms out of the blocks that are not re-assembled (at the old linearisation point)
  for (const FactorRef& f : relin_factors_)
    if (touches_plain_block(f)) s_.apply_factor(f, -1.0, Blocks::kPlain);
  for (std::uint64_t k : reassembled_) s_.zero_node_blocks(k);
  for (std::uint64_t v : relin_vars_) {
    Var& var = s_.var(v);
    double* th = s_.theta_of(var);
    const double* d = s_.delta_of(var);
    for (int c = 0; c < var.dim; ++c) {
      undo_theta_.push_back(th[c]);
      th[c] += d[c];
    }
    var.theta_shift.assign(d, d + var.dim);
  }
  for (const FactorRef& f : relin_factors_) s_.apply_factor(f, +1.0);
  // factors that did not move but touch a re-assembled node: their unchanged terms, there only
  for (const FactorRef& f : reassembly_factors_) s_.apply_factor(f, +1.0, Blocks::kReassembled);
  for (std::uint32_t t : relin_terms_) shift_linear_term(t, +1.0);
  for (std::uint64_t v : relin_vars_) {
    Var& var = s_.var(v);
    double* d = s_.delta_of(var);
    for (int c = 0; c < var.dim; ++c) d[c] = 0.0;
  }
  st.variables_relinearized += relin_vars_.size();
  st.factors_relinearized += relin_factors_.size() + relin_terms_.size();
  st.nodes_reassembled += reassembled_.size();
}

/// Which nodes of the relinearised variables get their blocks of H and g re-assembled from
/// scratch rather than by subtracting and re-adding each relinearised factor. Re-assembling node k
/// evaluates every factor on k once (the relinearised ones at the new point, the others at their
/// unchanged one); subtract + add evaluates each relinearised factor twice. A node is re-assembled
/// when that is no more work (#not relinearised ≤ #relinearised among its factors) — on a GNSS
/// epoch whose position moved nearly all its factors move — and no marginalisation prior touches
/// it (the prior's Hessian lives only in H). Re-assembled blocks also carry no rounding from
/// earlier subtractions. Fills reassembled_ (marked Node::reassembled = pass) and
/// reassembly_factors_ (the unmoved factors on them; relin_factors_ are stamped with the pass).
inline void IncrementalSmoother::choose_reassembled_nodes() {
  const std::uint64_t pass = s_.tree.pass();
  reassembled_.clear();
  reassembly_factors_.clear();
  for (std::uint64_t v : relin_vars_) {
    const std::uint64_t k = s_.var(v).node;
    Node& nk = s_.tree.node(k);
    if (nk.reassembled == pass || nk.considered == pass) continue;
    nk.considered = pass;
    std::size_t moved = 0, unmoved = 0;
    bool prior = false;
    for (std::uint64_t u : nk.vars)
      for (const FactorRef& f : s_.var(u).factors) {
        if (f.store == kLinearTermStore) prior = true;
        else if (s_.factor_stamp(f) == pass) ++moved;
        else ++unmoved;
      }
    if (prior || unmoved > moved) continue;
    nk.reassembled = pass;
    reassembled_.push_back(k);
  }
  for (std::uint64_t k : reassembled_)
    for (std::uint64_t u : s_.tree.node(k).vars)
      for (const FactorRef& f : s_.var(u).factors)
        if (s_.factor_stamp(f) != pass) {
          s_.factor_stamp(f) = pass;
          reassembly_factors_.push_back(f);
        }
}

inline void IncrementalSmoother::shift_linear_term(std::uint32_t t, double sign) {
  detail::SmootherState::LinearTerm& lt = s_.linear_terms[t];
  Eigen::VectorXd dth = Eigen::VectorXd::Zero(lt.dim);
  for (std::size_t i = 0; i < lt.vars.size(); ++i) {
    const Var& v = s_.var(lt.vars[i]);
    if (v.theta_shift.size() == static_cast<std::size_t>(v.dim) && relinearized_now(lt.vars[i]))
      for (int c = 0; c < v.dim; ++c) dth[lt.offsets[i] + c] = v.theta_shift[c];
  }
  const Eigen::VectorXd dg = sign * (lt.P * dth);
  lt.g += dg;
  for (std::size_t i = 0; i < lt.vars.size(); ++i) {
    const Var& v = s_.var(lt.vars[i]);
    Node& nd = s_.tree.node(v.node);
    for (int c = 0; c < v.dim; ++c) nd.g[v.offset + c] += dg[lt.offsets[i] + c];
    s_.tree.mark_changed(v.node);
  }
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
inline bool IncrementalSmoother::relinearize_nodes(const std::vector<std::uint64_t>& nodes, double threshold_factor,
                                                   SmootherUpdateStats& st) {
  std::vector<std::uint64_t>& others = other_candidates_;
  others.clear();
  others.swap(relin_candidates_);
  for (std::uint64_t v : others)
    if (s_.var_alive(v)) s_.var(v).candidate = false;  // out of the list until restored below
  for (std::uint64_t k : nodes)
    for (std::uint64_t v : s_.tree.node(k).vars)
      if (s_.var_alive(v)) relin_candidates_.push_back(v);
  const double saved_factor = threshold_factor_;
  const bool saved_check = check_all_;
  threshold_factor_ = threshold_factor;
  check_all_ = true;
  s_.tree.new_pass();
  relinearize_moved(st);
  threshold_factor_ = saved_factor;
  check_all_ = saved_check;
  const bool solved = !relin_vars_.empty();
  if (solved) {
    try {
      st.rows_refactored += refactor();
      st.nodes_back_substituted += back_substitute(0.0, /*all=*/true);
    } catch (const IndeterminateSystemError&) {
      rollback({}, s_.vars_end(), s_.tree.end());  // ends with a full back-substitution
    }
  }
  // the candidates queued before stay queued (once: the solve above may have queued them again)
  for (std::uint64_t v : others)
    if (s_.var_alive(v) && !s_.var(v).candidate) {
      s_.var(v).candidate = true;
      relin_candidates_.push_back(v);
    }
  return solved;
}

/// Undoes an update whose factorisation failed: new factors, new variables and relinearisations.
inline void IncrementalSmoother::rollback(const std::vector<FactorId>& ids, std::uint64_t first_new_var,
                                          std::uint64_t first_new_node) {
  s_.tree.new_pass();
  for (const FactorId& id : ids) s_.apply_factor(FactorRef{id.store, id.index}, -1.0);
  // relinearisations back to the old points
  if (!relin_vars_.empty()) {
    for (const FactorRef& f : relin_factors_) s_.apply_factor(f, -1.0);
    std::size_t u = 0;
    for (std::uint64_t v : relin_vars_) {
      double* th = s_.theta_of(s_.var(v));
      for (int c = 0; c < s_.var(v).dim; ++c) th[c] = undo_theta_[u++];
    }
    for (const FactorRef& f : relin_factors_) s_.apply_factor(f, +1.0);
    for (std::uint32_t t : relin_terms_) shift_linear_term(t, -1.0);
    for (std::uint64_t v : relin_vars_) {
      Var& var = s_.var(v);
      double* d = s_.delta_of(var);
      for (int c = 0; c < var.dim; ++c) d[c] = var.theta_shift[c];  // Δ as before the update
    }
  }
  // newest first: a variable's list ends with this update's factors in the order of ids
  for (auto it = ids.rbegin(); it != ids.rend(); ++it) {
    const FactorRef f{it->store, it->index};
    const std::uint64_t* fv = s_.factor_vars(f);
    for (int j = 0; j < s_.arity(f); ++j) {
      auto& fl = s_.var(fv[j]).factors;
      if (!fl.empty() && fl.back().store == f.store && fl.back().index == f.index) fl.pop_back();
    }
    s_.graph.remove(*it);
  }
  // drop new variables and nodes; blocks they added to older nodes are zero now and stay
  for (std::uint64_t v = first_new_var; v < s_.vars_end(); ++v) {
    s_.var_index.erase(s_.var(v).key);
    s_.theta.erase(s_.var(v).key);
  }
  s_.vars.resize(first_new_var - s_.var_base);
  s_.tree.truncate(first_new_node);
  refactor();
  solve_exact();
  relin_candidates_.clear();
  for (auto& v : s_.vars) v.candidate = false;
}

}  // namespace canyon
