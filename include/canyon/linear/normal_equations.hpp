// SPDX-License-Identifier: MIT
#pragma once
/// \file normal_equations.hpp
/// canyon::NormalEquations: the Gauss-Newton system H δ = −g (H = Jᵀ W J, g = Jᵀ W e) of a factor
/// graph, assembled block by block straight into the upper triangle of a compressed-column matrix
/// that CHOLMOD (stype = 1) and Eigen read without a copy.
///
/// bind() runs once per structural change: it resolves keys to slots, lays out the columns, builds
/// the sparsity pattern and gives every factor the positions its blocks add into. assemble() then
/// only zeroes and adds numbers: no map lookups, no allocation.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "canyon/core/factor_graph.hpp"
#include "canyon/core/values.hpp"
#include "canyon/util/error.hpp"

namespace canyon {

/// Read-only view of a symmetric matrix stored as its upper triangle in CSC form.
struct SymmetricCsc {
  int n = 0;
  const int* colptr = nullptr;
  const int* rowidx = nullptr;
  const double* values = nullptr;
  int nnz() const { return n ? colptr[n] : 0; }
};

class NormalEquations {
 public:
  /// True if the graph or the values changed structure since the last bind().
  bool needs_bind(const FactorGraph& graph, const Values& values) const {
    return !bound_ || graph_version_ != graph.structure_version() ||
           values_version_ != values.structure_version() || graph_ptr_ != &graph ||
           values_ptr_ != &values;
  }

  /// Builds layout, pattern and factor caches. Throws, naming the key, when a factor refers to a
  /// missing variable or a variable is touched by no factor.
  void bind(const FactorGraph& graph, const Values& values) {
    bound_ = false;
    const auto& slots = values.slots();
    // 1. Columns in slot order.
    layout_.slot_col.assign(slots.size(), ColumnLayout::kNone);
    layout_.col_slot.clear();
    int n = 0;
    for (std::uint32_t s = 0; s < slots.size(); ++s) {
      if (!slots[s].alive) continue;
      layout_.slot_col[s] = n;
      for (int k = 0; k < slots[s].dim; ++k) layout_.col_slot.push_back(s);
      n += slots[s].dim;
    }
    layout_.n = n;
    // 2. Factor caches and coupled slots.
    const auto& stores = graph.stores();
    caches_.resize(stores.size());
    std::vector<std::uint8_t> touched(slots.size(), 0);
    pattern_.reset(slots.size());
    for (std::size_t i = 0; i < stores.size(); ++i)
      if (stores[i]) stores[i]->bind(values, layout_, pattern_, caches_[i], touched);
    std::string untouched;
    int n_untouched = 0;
    for (std::uint32_t s = 0; s < slots.size(); ++s)
      if (slots[s].alive && !touched[s]) {
        if (n_untouched++ < 10) untouched += (untouched.empty() ? "" : ", ") + key_to_string(slots[s].key);
      }
    if (n_untouched > 0)
      throw Error("canyon: " + std::to_string(n_untouched) + " variable(s) are touched by no factor: " +
                  untouched + (n_untouched > 10 ? ", ..." : "") +
                  " (add a prior or a measurement, or erase them)");
    // 3. Block pattern: for every block column, its upper block rows sorted by column.
    build_pattern(slots);
    // 4. Block offsets into the factor caches.
    for (std::size_t i = 0; i < stores.size(); ++i)
      if (stores[i]) stores[i]->bind_offsets(offsets_, caches_[i]);
    Hx_.assign(rowidx_.size(), 0.0);
    g_.assign(n, 0.0);
    graph_version_ = graph.structure_version();
    values_version_ = values.structure_version();
    graph_ptr_ = &graph;
    values_ptr_ = &values;
    bound_ = true;
  }

  /// Fills H and g at the current values; returns the cost ½Σρ.
  double assemble(const FactorGraph& graph, const Values& values) {
    std::fill(Hx_.begin(), Hx_.end(), 0.0);
    std::fill(g_.begin(), g_.end(), 0.0);
    const AssemblyTarget t{colptr_.data(), Hx_.data(), g_.data()};
    double c = 0.0;
    const auto& stores = graph.stores();
    for (std::size_t i = 0; i < stores.size(); ++i)
      if (stores[i] && stores[i]->alive_count()) c += stores[i]->accumulate(values.data(), caches_[i], t);
    return c;
  }

  /// The cost ½Σρ at `x`, a buffer with the layout of the bound Values.
  double cost(const FactorGraph& graph, const double* x) const {
    double c = 0.0;
    const auto& stores = graph.stores();
    for (std::size_t i = 0; i < stores.size(); ++i)
      if (stores[i] && stores[i]->alive_count()) c += stores[i]->cost(x, caches_[i]);
    return c;
  }

  int n() const noexcept { return layout_.n; }
  const ColumnLayout& layout() const noexcept { return layout_; }
  SymmetricCsc hessian() const { return {layout_.n, colptr_.data(), rowidx_.data(), Hx_.data()}; }
  double* hessian_values() noexcept { return Hx_.data(); }
  const std::vector<int>& colptr() const noexcept { return colptr_; }
  const std::vector<int>& rowidx() const noexcept { return rowidx_; }
  /// Position of H(j, j) in the CSC values.
  int diagonal_index(int j) const noexcept { return colptr_[j + 1] - 1; }
  const std::vector<double>& gradient() const noexcept { return g_; }
  const std::vector<std::vector<std::uint32_t>>& caches() const noexcept { return caches_; }

  /// "Position(3) component 1" for column j.
  std::string describe_column(const Values& values, int j) const {
    const std::uint32_t s = layout_.col_slot[j];
    const int comp = j - layout_.slot_col[s];
    return key_to_string(values.slots()[s].key) + " component " + std::to_string(comp);
  }

 private:
  class Offsets final : public BlockOffsets {
   public:
    std::vector<int> col_begin;          // per slot: range in rows/rel
    std::vector<std::uint32_t> rows;     // block-row slots of each block column, sorted by column
    std::vector<int> rel;                // offset of each block row inside its column
    const ColumnLayout* layout = nullptr;
    int offset(std::uint32_t row_slot, std::uint32_t col_slot) const override {
      const auto first = rows.begin() + col_begin[col_slot];
      const auto last = rows.begin() + col_begin[col_slot + 1];
      const int key = layout->slot_col[row_slot];
      const auto it = std::lower_bound(first, last, key, [this](std::uint32_t s, int c) {
        return layout->slot_col[s] < c;
      });
      if (it == last || *it != row_slot) throw Error("canyon: internal error, block missing from the pattern");
      return rel[it - rows.begin()];
    }
  };

  void build_pattern(const std::vector<Slot>& slots) {
    auto& pairs = pattern_.pairs();
    // orient: (row slot with the smaller column, column slot)
    for (auto& p : pairs)
      if (layout_.slot_col[p.first] > layout_.slot_col[p.second]) std::swap(p.first, p.second);
    std::sort(pairs.begin(), pairs.end(), [this](const auto& a, const auto& b) {
      const int ca = layout_.slot_col[a.second], cb = layout_.slot_col[b.second];
      if (ca != cb) return ca < cb;
      return layout_.slot_col[a.first] < layout_.slot_col[b.first];
    });
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    const std::size_t ns = slots.size();
    offsets_.layout = &layout_;
    offsets_.col_begin.assign(ns + 1, 0);
    offsets_.rows.resize(pairs.size());
    offsets_.rel.resize(pairs.size());
    // count per column slot
    std::vector<int> count(ns, 0);
    for (const auto& p : pairs) ++count[p.second];
    for (std::size_t s = 0; s < ns; ++s) offsets_.col_begin[s + 1] = offsets_.col_begin[s] + count[s];
    // pairs are sorted by column (not by slot): place them per slot
    std::vector<int> fill(offsets_.col_begin.begin(), offsets_.col_begin.end() - 1);
    for (const auto& p : pairs) offsets_.rows[fill[p.second]++] = p.first;
    // scalar CSC
    const int n = layout_.n;
    colptr_.assign(n + 1, 0);
    std::size_t nnz = 0;
    for (std::uint32_t s = 0; s < ns; ++s) {
      if (!slots[s].alive) continue;
      int above = 0;
      for (int q = offsets_.col_begin[s]; q < offsets_.col_begin[s + 1]; ++q) {
        offsets_.rel[q] = above;
        above += slots[offsets_.rows[q]].dim;
      }
      const int c0 = layout_.slot_col[s];
      for (int k = 0; k < slots[s].dim; ++k) {
        nnz += static_cast<std::size_t>(above + k + 1);
        if (nnz > static_cast<std::size_t>(std::numeric_limits<int>::max()))
          throw Error("canyon: the normal equations have more than 2^31 non-zeros");
        colptr_[c0 + k + 1] = static_cast<int>(nnz);
      }
    }
    rowidx_.resize(nnz);
    for (std::uint32_t s = 0; s < ns; ++s) {
      if (!slots[s].alive) continue;
      const int c0 = layout_.slot_col[s];
      for (int k = 0; k < slots[s].dim; ++k) {
        int* out = rowidx_.data() + colptr_[c0 + k];
        for (int q = offsets_.col_begin[s]; q < offsets_.col_begin[s + 1]; ++q) {
          const std::uint32_t r = offsets_.rows[q];
          const int r0 = layout_.slot_col[r];
          for (int d = 0; d < slots[r].dim; ++d) *out++ = r0 + d;
        }
        for (int d = 0; d <= k; ++d) *out++ = c0 + d;
      }
    }
    pairs.clear();
    pairs.shrink_to_fit();
  }

  ColumnLayout layout_;
  BlockPatternBuilder pattern_;
  Offsets offsets_;
  std::vector<std::vector<std::uint32_t>> caches_;
  std::vector<int> colptr_, rowidx_;
  std::vector<double> Hx_, g_;
  bool bound_ = false;
  std::uint64_t graph_version_ = 0, values_version_ = 0;
  const FactorGraph* graph_ptr_ = nullptr;
  const Values* values_ptr_ = nullptr;
};

}  // namespace canyon
