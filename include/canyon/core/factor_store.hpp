// SPDX-License-Identifier: MIT
#pragma once
/// \file factor_store.hpp
/// The per-type storage of a FactorGraph: FactorStore<F>, one contiguous std::vector of factors of
/// type F behind the small per-type interface FactorStoreBase that the optimisers and smoothers call
/// once per type (binding keys to Values slots, assembling the normal equations, costs), and the
/// layout types that interface shares with linear/normal_equations.hpp (AssemblyTarget,
/// ColumnLayout, BlockPatternBuilder, BlockOffsets). Removed factors leave a place that a later
/// factor of the same type reuses; a generation per place detects stale FactorIds.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <canyon/core/factor.hpp>
#include <canyon/core/values.hpp>
#include <canyon/util/error.hpp>
#include <canyon/util/huge_page_allocator.hpp>

namespace canyon {

class FactorGraph;

/// Handle of one factor in a FactorGraph.
struct FactorId {
  std::uint32_t store = 0xffffffffu;
  std::uint32_t index = 0;
  std::uint32_t generation = 0;
  friend bool operator==(FactorId a, FactorId b) {
    return a.store == b.store && a.index == b.index && a.generation == b.generation;
  }
};

/// Where the linear system lives while factors are accumulated into it. The Hessian H = Jᵀ W J is
/// the upper triangle of a symmetric matrix in compressed-column form (CHOLMOD's stype = 1), the
/// gradient g = Jᵀ W e a dense vector.
struct AssemblyTarget {
  const int* colptr = nullptr;  ///< CSC column pointers of H (size n + 1)
  double* Hx = nullptr;         ///< CSC values of H
  double* g = nullptr;          ///< gradient (size n)
};

/// How the variables map to columns of the linear system.
struct ColumnLayout {
  static constexpr std::int32_t kNone = -1;
  std::vector<std::int32_t> slot_col;   ///< first column of each Values slot, kNone if erased
  std::vector<std::uint32_t> col_slot;  ///< slot of each column
  int n = 0;                            ///< number of columns
};

/// The block sparsity of H: for every block column (a slot), the slots of its upper block rows.
class BlockPatternBuilder {
 public:
  void reset(std::size_t num_slots) {
    pairs_.clear();
    num_slots_ = num_slots;
  }
  /// Records that slots a and b are coupled (both orders are fine).
  void couple(std::uint32_t a, std::uint32_t b) { pairs_.emplace_back(a, b); }
  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs() { return pairs_; }
  std::size_t num_slots() const { return num_slots_; }

 private:
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_;
  std::size_t num_slots_ = 0;
};

/// Lookup of the position of an upper off-diagonal block inside its CSC column, made once per
/// structure change.
class BlockOffsets {
 public:
  virtual ~BlockOffsets() = default;
  /// Offset, within every column of block column `col_slot`, of the first row of block row
  /// `row_slot` (row_slot's columns come before col_slot's).
  virtual int offset(std::uint32_t row_slot, std::uint32_t col_slot) const = 0;
};

/// The per-type interface the optimisers use. Every call covers all factors of one type.
class FactorStoreBase {
 public:
  virtual ~FactorStoreBase() = default;
  virtual const char* type_name() const = 0;
  virtual std::size_t capacity() const = 0;  ///< factors stored, including removed places
  virtual std::size_t alive_count() const = 0;
  virtual bool alive(std::size_t i) const = 0;
  virtual int residual_dim() const = 0;
  /// Keys of factor i.
  virtual std::vector<RawKey> keys_of(std::size_t i) const = 0;
  virtual std::uint32_t generation(std::size_t i) const = 0;
  virtual void remove(std::uint32_t i) = 0;
  /// Room for `n` factors in all (places included), so that adding up to that many reallocates
  /// nothing (IncrementalSmoother::reserve).
  virtual void reserve(std::size_t n) = 0;
  /// Number of variables every factor of this type connects, and their dimensions.
  virtual int arity() const = 0;
  virtual int var_dim(int j) const = 0;
  /// Keys of factor i written to out[0 .. arity()), without allocating.
  virtual void keys_into(std::size_t i, RawKey* out) const = 0;
  /// Linearises factor i alone at the variable values x[0 .. arity()): writes √w times the whitened
  /// Jacobian, column-major residual_dim() × Σ var_dim, into A and √w times the whitened error into
  /// b (w the robust weight, so AᵀA and Aᵀb are the factor's terms of H and g); returns its ½ρ.
  /// For incremental solvers that relinearise a few factors at a time.
  virtual double linearize_one(std::size_t i, const double* const* x, double* A, double* b) const = 0;
  /// The cost ½ρ of factor i alone at x[0 .. arity()).
  virtual double cost_one(std::size_t i, const double* const* x) const = 0;
  /// Shape of factor i. For the fixed-size stores (FactorStore) every factor has the type's shape;
  /// a DynamicFactorStore holds factors of different shapes, and its residual_dim(), arity() and
  /// var_dim(j) are then the largest over its factors (safe sizes for buffers), while these give
  /// factor i's own.
  virtual bool uniform_shape() const { return true; }
  virtual int residual_dim_of(std::size_t /*i*/) const { return residual_dim(); }
  virtual int arity_of(std::size_t /*i*/) const { return arity(); }
  virtual int var_dim_of(std::size_t /*i*/, int j) const { return var_dim(j); }
  /// Moves every alive factor into `dst` (see FactorGraph::absorb), appending their new ids to `ids`.
  virtual void move_into(FactorGraph& dst, std::vector<FactorId>& ids) = 0;

  /// Resolves every factor's keys to Values slots (throwing, naming the factor and the key, if one
  /// is missing), records coupled slots, and fills the part of `cache` that needs no columns.
  virtual void bind(const Values& values, BlockPatternBuilder& pattern, std::vector<std::uint32_t>& cache,
                    std::vector<std::uint8_t>& touched) const = 0;
  /// Fills columns and block offsets into `cache` once the column order and the pattern are known.
  virtual void bind_columns(const ColumnLayout& layout, const BlockOffsets& offsets,
                            std::vector<std::uint32_t>& cache) const = 0;
  /// Adds the whitened, robustly weighted normal-equation terms at x of the factors with storage
  /// index in [begin, end) to `target`; returns their cost ½Σρ. Disjoint ranges may run in
  /// parallel into different targets.
  virtual double accumulate(const double* x, const std::vector<std::uint32_t>& cache, const AssemblyTarget& target,
                            std::size_t begin, std::size_t end) const = 0;
  /// The cost ½Σρ(‖e‖²) at x.
  virtual double cost(const double* x, const std::vector<std::uint32_t>& cache) const = 0;
  /// Whitened residual norms ‖e‖ (one per alive factor, in storage order), appended to `out`.
  virtual void whitened_norms(const double* x, const std::vector<std::uint32_t>& cache,
                              std::vector<double>& out) const = 0;
};

namespace detail {
template <class F>
std::uint32_t& store_index_of() {
  static std::uint32_t index = 0xffffffffu;
  return index;
}

/// The factors of one type in one contiguous vector, with the bookkeeping of removal: a removed
/// factor's place is reused by the next one added, and its generation changes. The vector's large
/// blocks are huge-page mappings (util/huge_page_allocator.hpp): a graph that grows epoch by epoch
/// inside a streaming smoother would otherwise take a page fault for every 4 KiB it adds.
template <class F>
class FactorSlots {
 public:
  std::uint32_t add(F&& f) {
    std::uint32_t i;
    if (!free_.empty()) {
      i = free_.back();
      free_.pop_back();
      factors_[i] = std::move(f);
      alive_[i] = 1;
      ++generation_[i];
    } else {
      i = static_cast<std::uint32_t>(factors_.size());
      factors_.push_back(std::move(f));
      alive_.push_back(1);
      generation_.push_back(0);
    }
    ++alive_count_;
    return i;
  }
  /// Room for `n` factors in all: no reallocation (and copy of the whole array) until then.
  void reserve_slots(std::size_t n) {
    factors_.reserve(n);
    alive_.reserve(n);
    generation_.reserve(n);
  }
  void remove_slot(std::uint32_t i) {
    alive_[i] = 0;
    free_.push_back(i);
    --alive_count_;
  }

 protected:
  std::vector<F, HugePageAllocator<F>> factors_;
  std::vector<std::uint8_t> alive_;
  std::vector<std::uint32_t> generation_;
  std::vector<std::uint32_t> free_;
  std::size_t alive_count_ = 0;
};
}  // namespace detail

template <class F>
class DynamicFactorStore;  // core/dynamic_factor.hpp
template <class F>
class FactorStore;
/// The store FactorGraph uses for factor type F.
template <class F>
using store_type_t = std::conditional_t<is_dynamic_factor_v<F>, DynamicFactorStore<F>, FactorStore<F>>;

/// Storage and statically typed kernels for all factors of type F.
template <class F>
class FactorStore final : public FactorStoreBase, public detail::FactorSlots<F> {
  using detail::FactorSlots<F>::factors_;
  using detail::FactorSlots<F>::alive_;
  using detail::FactorSlots<F>::generation_;
  using detail::FactorSlots<F>::alive_count_;
  static constexpr int N = F::arity;
  static constexpr int R = F::residual_dim;
  static constexpr int kPairs = N * (N - 1) / 2;
  // cache layout per factor: x offsets [N], columns [N], block offsets [kPairs]
  static constexpr int kStride = 2 * N + kPairs;

 public:
  const char* type_name() const override { return typeid(F).name(); }
  void reserve(std::size_t n) override { this->reserve_slots(n); }
  std::size_t capacity() const override { return factors_.size(); }
  std::size_t alive_count() const override { return alive_count_; }
  bool alive(std::size_t i) const override { return alive_[i] != 0; }
  int residual_dim() const override { return R; }
  std::vector<RawKey> keys_of(std::size_t i) const override {
    const auto& k = factors_[i].keys();
    return {k.begin(), k.end()};
  }

  int arity() const override { return N; }
  int var_dim(int j) const override { return F::var_dims[j]; }
  void keys_into(std::size_t i, RawKey* out) const override {
    const auto& k = factors_[i].keys();
    for (int j = 0; j < N; ++j) out[j] = k[j];
  }
  double linearize_one(std::size_t i, const double* const* x, double* A, double* b) const override {
    typename F::Residual e;
    jacobian_tuple_t<F> J;
    const F& factor = factors_[i];
    const double s = factor.linearize(x, e, J);
    const RobustKernel& k = factor.kernel();
    const double sw = std::sqrt(std::max(0.0, k.weight(s)));
    Eigen::Map<Eigen::Matrix<double, R, 1>> bm(b);
    bm = sw * e;
    int col = 0;
    detail::static_for<N>([&](auto I) {
      constexpr int j = static_cast<int>(decltype(I)::value);
      constexpr int dj = F::template var_dim<j>;
      Eigen::Map<Eigen::Matrix<double, R, dj>> Aj(A + R * col);
      Aj = sw * std::get<j>(J);
      col += dj;
    });
    return 0.5 * k.rho(s);
  }
  double cost_one(std::size_t i, const double* const* x) const override { return factors_[i].cost(x); }
  void move_into(FactorGraph& dst, std::vector<FactorId>& ids) override;  // defined after FactorGraph

  const F& operator[](std::size_t i) const { return factors_[i]; }
  F& mutable_factor(std::size_t i) { return factors_[i]; }
  std::uint32_t generation(std::size_t i) const override { return generation_[i]; }

  void remove(std::uint32_t i) override { this->remove_slot(i); }

  void bind(const Values& values, BlockPatternBuilder& pattern, std::vector<std::uint32_t>& cache,
            std::vector<std::uint8_t>& touched) const override {
    cache.assign(factors_.size() * kStride, 0);
    const auto& slots = values.slots();
    for (std::size_t f = 0; f < factors_.size(); ++f) {
      if (!alive_[f]) continue;
      const auto& keys = factors_[f].keys();
      std::uint32_t* c = cache.data() + f * kStride;
      std::uint32_t slot[N];
      for (int j = 0; j < N; ++j) {
        const std::uint32_t s = values.slot_of(keys[j]);
        if (s == Values::kNoSlot)
          throw Error("canyon: a factor (" + std::string(type_name()) + ") refers to " +
                      key_to_string(keys[j]) + ", which is not in the Values");
        if (slots[s].dim != F::var_dims[j])
          throw Error("canyon: " + key_to_string(keys[j]) + " has dimension " +
                      std::to_string(slots[s].dim) + " but the factor expects " +
                      std::to_string(F::var_dims[j]));
        slot[j] = s;
        c[j] = slots[s].offset;
        touched[s] = 1;
      }
      for (int a = 0; a < N; ++a)
        for (int b = a + 1; b < N; ++b) pattern.couple(slot[a], slot[b]);
      // bind_offsets needs the slots again once the pattern exists.
      slots_tmp_.resize(factors_.size() * N);
      for (int j = 0; j < N; ++j) slots_tmp_[f * N + j] = slot[j];
    }
  }

  void bind_columns(const ColumnLayout& layout, const BlockOffsets& offsets,
                    std::vector<std::uint32_t>& cache) const override {
    for (std::size_t f = 0; f < factors_.size(); ++f) {
      if (!alive_[f]) continue;
      std::uint32_t* c = cache.data() + f * kStride;
      const std::uint32_t* slot = slots_tmp_.data() + f * N;
      for (int j = 0; j < N; ++j) c[N + j] = static_cast<std::uint32_t>(layout.slot_col[slot[j]]);
      int p = 0;
      for (int a = 0; a < N; ++a)
        for (int b = a + 1; b < N; ++b, ++p) {
          // The upper block has the smaller column as its block row.
          const bool a_first = c[N + a] < c[N + b];
          c[2 * N + p] = static_cast<std::uint32_t>(
              a_first ? offsets.offset(slot[a], slot[b]) : offsets.offset(slot[b], slot[a]));
        }
    }
    slots_tmp_.clear();
    slots_tmp_.shrink_to_fit();
  }

  double accumulate(const double* x, const std::vector<std::uint32_t>& cache, const AssemblyTarget& t,
                    std::size_t begin, std::size_t end) const override {
    double total = 0.0;
    typename F::Residual e;
    jacobian_tuple_t<F> J;
    const double* ptrs[N];
    const std::size_t count = std::min(end, factors_.size());
    for (std::size_t f = begin; f < count; ++f) {
      if (!alive_[f]) continue;
      const std::uint32_t* c = cache.data() + f * kStride;
      for (int j = 0; j < N; ++j) ptrs[j] = x + c[j];
      const F& factor = factors_[f];
      const double s = factor.linearize(ptrs, e, J);
      const RobustKernel& k = factor.kernel();
      total += 0.5 * k.rho(s);
      const double w = k.weight(s);
      if (w == 0.0) continue;
      detail::static_for<N>([&](auto I) {
        constexpr int i = static_cast<int>(decltype(I)::value);
        constexpr int di = F::template var_dim<i>;
        const auto& Ji = std::get<i>(J);
        const int ci = static_cast<int>(c[N + i]);
        // gradient
        const Eigen::Matrix<double, di, 1> gi = w * (Ji.transpose() * e);
        for (int r = 0; r < di; ++r) t.g[ci + r] += gi[r];
        // diagonal block, upper triangle: in column ci+cc the block's rows are the last cc+1 rows
        const Eigen::Matrix<double, di, di> Hii = w * (Ji.transpose() * Ji);
        for (int cc = 0; cc < di; ++cc) {
          double* col_end = t.Hx + t.colptr[ci + cc + 1] - (cc + 1);
          for (int r = 0; r <= cc; ++r) col_end[r] += Hii(r, cc);
        }
        // off-diagonal blocks with the later variables of this factor
        detail::static_for<N>([&](auto K) {
          constexpr int k2 = static_cast<int>(decltype(K)::value);
          if constexpr (k2 > i) {
            constexpr int dk = F::template var_dim<k2>;
            constexpr int pair = i * (2 * N - i - 1) / 2 + (k2 - i - 1);
            const auto& Jk = std::get<k2>(J);
            const int ck = static_cast<int>(c[N + k2]);
            const int rel = static_cast<int>(c[2 * N + pair]);
            if (ci < ck) {
              const Eigen::Matrix<double, di, dk> Hik = w * (Ji.transpose() * Jk);
              for (int cc = 0; cc < dk; ++cc) {
                double* dst = t.Hx + t.colptr[ck + cc] + rel;
                for (int r = 0; r < di; ++r) dst[r] += Hik(r, cc);
              }
            } else {
              const Eigen::Matrix<double, dk, di> Hki = w * (Jk.transpose() * Ji);
              for (int cc = 0; cc < di; ++cc) {
                double* dst = t.Hx + t.colptr[ci + cc] + rel;
                for (int r = 0; r < dk; ++r) dst[r] += Hki(r, cc);
              }
            }
          }
        });
      });
    }
    return total;
  }

  double cost(const double* x, const std::vector<std::uint32_t>& cache) const override {
    double total = 0.0;
    const double* ptrs[N];
    for (std::size_t f = 0; f < factors_.size(); ++f) {
      if (!alive_[f]) continue;
      const std::uint32_t* c = cache.data() + f * kStride;
      for (int j = 0; j < N; ++j) ptrs[j] = x + c[j];
      total += factors_[f].cost(ptrs);
    }
    return total;
  }

  void whitened_norms(const double* x, const std::vector<std::uint32_t>& cache,
                      std::vector<double>& out) const override {
    const double* ptrs[N];
    for (std::size_t f = 0; f < factors_.size(); ++f) {
      if (!alive_[f]) continue;
      const std::uint32_t* c = cache.data() + f * kStride;
      for (int j = 0; j < N; ++j) ptrs[j] = x + c[j];
      out.push_back(factors_[f].whitened_error(ptrs).norm());
    }
  }

 private:
  mutable std::vector<std::uint32_t> slots_tmp_;
};

}  // namespace canyon
