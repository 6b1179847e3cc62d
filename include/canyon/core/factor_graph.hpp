// SPDX-License-Identifier: MIT
#pragma once
/// \file factor_graph.hpp
/// canyon::FactorGraph: a container of factors, one contiguous std::vector per factor type.
///
/// Per-type storage lets the optimiser call one statically typed loop per factor type (one virtual
/// call per type and iteration, none per factor or scalar). Factors can be removed; their places are
/// reused by later factors of the same type, and FactorId carries a generation so a stale id is
/// detected instead of silently removing another factor.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <canyon/core/factor_store.hpp>
#include <canyon/core/values.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

class FactorGraph {
 public:
  FactorGraph() = default;
  FactorGraph(FactorGraph&&) = default;
  FactorGraph& operator=(FactorGraph&&) = default;

  /// Adds a factor; returns its id.
  template <class F>
  FactorId add(F factor) {
    auto& store = store_for<F>();
    const std::uint32_t i = store.add(std::move(factor));
    ++structure_version_;
    ++alive_count_;
    return FactorId{store_index<F>(), i, store.generation(i)};
  }
  template <class F, class... Args>
  FactorId emplace(Args&&... args) {
    return add(F(std::forward<Args>(args)...));
  }

  /// Removes a factor. Throws if the id is stale (already removed) or foreign.
  void remove(FactorId id) {
    if (!contains(id)) throw Error("canyon::FactorGraph: factor id does not refer to a factor of this graph");
    stores_[id.store]->remove(id.index);
    --alive_count_;
    ++structure_version_;
  }
  bool contains(FactorId id) const {
    if (id.store >= stores_.size() || !stores_[id.store]) return false;
    const auto& s = *stores_[id.store];
    return id.index < s.capacity() && s.alive(id.index) && s.generation(id.index) == id.generation;
  }

  /// Moves all factors of `other` into this graph (other is left empty); returns their new ids, store
  /// by store in storage order. Incremental smoothers take a batch of new factors this way.
  std::vector<FactorId> absorb(FactorGraph&& other) {
    std::vector<FactorId> ids;
    absorb(std::move(other), ids);
    return ids;
  }
  /// The same, replacing the contents of `ids` (a buffer the caller reuses).
  void absorb(FactorGraph&& other, std::vector<FactorId>& ids) {
    ids.clear();
    ids.reserve(other.size());
    for (auto& st : other.stores_)
      if (st) st->move_into(*this, ids);
    other = FactorGraph();
  }

  /// Number of factors.
  std::size_t size() const noexcept { return alive_count_; }
  bool empty() const noexcept { return alive_count_ == 0; }
  /// Changes whenever a factor is added or removed.
  std::uint64_t structure_version() const noexcept { return structure_version_; }

  /// The per-type stores (null entries for types this graph never held).
  const std::vector<std::unique_ptr<FactorStoreBase>>& stores() const noexcept { return stores_; }

  /// Typed access to all factors of type F (nullptr if the graph holds none).
  template <class F>
  const store_type_t<F>* factors() const {
    const std::uint32_t i = detail::store_index_of<F>();
    if (i >= stores_.size() || !stores_[i]) return nullptr;
    return static_cast<const store_type_t<F>*>(stores_[i].get());
  }
  template <class F>
  store_type_t<F>* mutable_factors() {
    const std::uint32_t i = detail::store_index_of<F>();
    if (i >= stores_.size() || !stores_[i]) return nullptr;
    return static_cast<store_type_t<F>*>(stores_[i].get());
  }
  /// The graph's cost at `values`, Σ ½ρ(‖W e‖²) over every factor (ρ the factor's robust kernel,
  /// ρ(s) = s without one): the objective the optimisers minimise and report as
  /// OptimizerSummary::initial_cost / final_cost (GTSAM's NonlinearFactorGraph::error). Throws
  /// naming the key when a factor's variable is not in `values`.
  double error(const Values& values) const {
    std::vector<RawKey> keys;
    std::vector<const double*> x;
    double total = 0.0;
    for (const auto& store : stores_) {
      if (!store) continue;
      for (std::size_t i = 0; i < store->capacity(); ++i) {
        if (!store->alive(i)) continue;
        const int arity = store->arity_of(i);
        keys.resize(static_cast<std::size_t>(arity));
        x.resize(static_cast<std::size_t>(arity));
        store->keys_into(i, keys.data());
        for (int j = 0; j < arity; ++j) {
          const std::uint32_t slot = values.slot_of(keys[j]);
          if (slot == Values::kNoSlot)
            throw Error(std::string("canyon::FactorGraph::error: a ") + store->type_name() + " factor needs " +
                        key_to_string(keys[j]) + ", which is not in the values");
          x[j] = values.data() + values.slots()[slot].offset;
        }
        total += store->cost_one(i, x.data());
      }
    }
    return total;
  }

  /// Marks the graph's numbers as changed without a structural change (e.g. kernels edited).
  void touch() noexcept { ++value_version_; }
  std::uint64_t value_version() const noexcept { return value_version_; }

 private:
  template <class F>
  static std::uint32_t store_index() {
    std::uint32_t& i = detail::store_index_of<F>();
    // One index per factor type for the whole program, so all graphs agree.
    static const std::uint32_t assigned = next_store_index()++;
    i = assigned;
    return i;
  }
  static std::atomic<std::uint32_t>& next_store_index() {
    static std::atomic<std::uint32_t> next{0};
    return next;
  }
  template <class F>
  store_type_t<F>& store_for() {
    const std::uint32_t i = store_index<F>();
    if (stores_.size() <= i) stores_.resize(i + 1);
    if (!stores_[i]) stores_[i] = std::make_unique<store_type_t<F>>();
    return static_cast<store_type_t<F>&>(*stores_[i]);
  }

  std::vector<std::unique_ptr<FactorStoreBase>> stores_;
  std::size_t alive_count_ = 0;
  std::uint64_t structure_version_ = 0;
  std::uint64_t value_version_ = 0;
};

template <class F>
void FactorStore<F>::move_into(FactorGraph& dst, std::vector<FactorId>& ids) {
  for (std::size_t i = 0; i < factors_.size(); ++i)
    if (alive_[i]) ids.push_back(dst.add(std::move(factors_[i])));
}

}  // namespace canyon
