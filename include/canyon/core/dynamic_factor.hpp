// SPDX-License-Identifier: MIT
#pragma once
/// \file dynamic_factor.hpp
/// Factors whose residual dimension and connected variables are known only at run time, and the
/// FactorGraph store that holds them.
///
/// A dynamic factor derives from `DynamicFactor`, is given its keys as a `KeyList` (each key typed,
/// so its dimension comes from its kind) and implements
///
///     void evaluate_error(const double* const* x, ErrorMap e, JacobianMap* J) const;
///
/// which writes the *unwhitened* error e(x) (residual_dim() entries) and, when J is non-null, the
/// Jacobian ∂e/∂x as one residual_dim() × total_dim() column-major block in which the variables
/// stand side by side in key order (`jacobian_block(*J, j)` is variable j's part; `variable(x, j)`
/// maps x[j]). The base adds the noise model, the robust kernel and what the optimisers need, as
/// `Factor` does for fixed sizes. All buffers are provided by the caller: evaluating a factor
/// allocates nothing.
///
/// `DynamicFactorStore<F>` keeps the factors of one dynamic type F in one contiguous vector and
/// lends them scratch buffers sized once when the graph is bound, so assembly, cost and the
/// per-factor calls of FactorStoreBase allocate nothing per iteration.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <canyon/core/factor.hpp>
#include <canyon/core/factor_graph.hpp>
#include <canyon/core/key.hpp>
#include <canyon/core/noise_model.hpp>
#include <canyon/core/robust_kernel.hpp>
#include <canyon/core/values.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

/// The keys of a dynamic factor with their dimensions, built from typed keys:
/// `KeyList().add(position_key(3)).add(velocity_key(3))`.
class KeyList {
 public:
  template <class V>
  KeyList& add(Key<V> key) {
    return add_raw(key.raw(), V::dim);
  }
  /// An untyped key and its dimension (e.g. copied from another factor's keys).
  KeyList& add_raw(RawKey key, int dim) {
    if (dim <= 0) throw Error("canyon::KeyList: " + key_to_string(key) + " given with dimension " + std::to_string(dim));
    if (std::find(keys_.begin(), keys_.end(), key) != keys_.end())
      throw Error("canyon::KeyList: " + key_to_string(key) + " listed twice");
    keys_.push_back(key);
    dims_.push_back(dim);
    total_dim_ += dim;
    return *this;
  }
  const std::vector<RawKey>& keys() const noexcept { return keys_; }
  const std::vector<int>& dims() const noexcept { return dims_; }
  int size() const noexcept { return static_cast<int>(keys_.size()); }
  int total_dim() const noexcept { return total_dim_; }

 private:
  std::vector<RawKey> keys_;
  std::vector<int> dims_;
  int total_dim_ = 0;
};

class DynamicFactor : public DynamicFactorTag {
 public:
  using ErrorMap = Eigen::Map<Eigen::VectorXd>;
  using JacobianMap = Eigen::Map<Eigen::MatrixXd>;
  using Noise = NoiseModel<Eigen::Dynamic>;

  /// A factor whose error is already whitened (unit noise) with `residual_dim` rows.
  DynamicFactor(KeyList keys, int residual_dim, RobustKernel kernel = {})
      : DynamicFactor(std::move(keys), check_dim(residual_dim), kernel, 0) {
    W_.assign(static_cast<std::size_t>(R_), 1.0);
  }
  /// Independent residual components with standard deviations `sigmas` (one per row).
  DynamicFactor(KeyList keys, const Eigen::VectorXd& sigmas, RobustKernel kernel = {})
      : DynamicFactor(std::move(keys), check_dim(static_cast<int>(sigmas.size())), kernel, 0) {
    W_.resize(static_cast<std::size_t>(R_));
    for (int i = 0; i < R_; ++i) {
      if (!(sigmas[i] > 0.0) || !std::isfinite(sigmas[i]))
        throw Error("canyon: sigma " + std::to_string(sigmas[i]) + " of component " + std::to_string(i) +
                    " of a dynamic factor must be positive and finite");
      W_[i] = 1.0 / sigmas[i];
    }
  }
  /// A factor with noise model `noise` (its dimension is the residual dimension).
  DynamicFactor(KeyList keys, const Noise& noise, RobustKernel kernel = {})
      : DynamicFactor(std::move(keys), check_dim(noise.dim()), kernel, 0) {
    full_ = noise.kind() == NoiseKind::Full;
    const Eigen::MatrixXd W = noise.sqrt_information();
    if (full_) {
      W_.assign(W.data(), W.data() + W.size());
    } else {
      W_.resize(R_);
      for (int i = 0; i < R_; ++i) W_[i] = W(i, i);
    }
  }
  virtual ~DynamicFactor() = default;
  DynamicFactor(const DynamicFactor&) = default;
  DynamicFactor(DynamicFactor&&) = default;
  DynamicFactor& operator=(const DynamicFactor&) = default;
  DynamicFactor& operator=(DynamicFactor&&) = default;

  /// The unwhitened error at x (x[j] points at variable j's value) into e; the Jacobian ∂e/∂x into
  /// *J when J is non-null (residual_dim() × total_dim(), variables side by side in key order).
  virtual void evaluate_error(const double* const* x, ErrorMap e, JacobianMap* J) const = 0;

  int residual_dim() const noexcept { return R_; }
  int arity() const noexcept { return static_cast<int>(keys_.size()); }
  int var_dim(int j) const { return dims_[j]; }
  /// First column of variable j in the Jacobian.
  int var_offset(int j) const { return offsets_[j]; }
  int total_dim() const noexcept { return D_; }
  const std::vector<RawKey>& keys() const noexcept { return keys_; }
  const std::vector<int>& var_dims() const noexcept { return dims_; }
  const RobustKernel& kernel() const noexcept { return kernel_; }
  void set_kernel(RobustKernel k) noexcept { kernel_ = k; }

  /// Variable j's value as a vector (for evaluate_error).
  Eigen::Map<const Eigen::VectorXd> variable(const double* const* x, int j) const {
    return Eigen::Map<const Eigen::VectorXd>(x[j], dims_[j]);
  }
  /// Variable j's columns of the Jacobian (for evaluate_error).
  auto jacobian_block(JacobianMap& J, int j) const { return J.middleCols(offsets_[j], dims_[j]); }

  /// Whitened error into e (residual_dim() entries).
  void whitened_error(const double* const* x, double* e) const {
    evaluate_error(x, ErrorMap(e, R_), nullptr);
    whiten(e, 1);
  }
  /// Whitened error into e and whitened Jacobian into J (residual_dim() × total_dim(), column
  /// major); returns the squared whitened norm.
  double linearize(const double* const* x, double* e, double* J) const {
    JacobianMap Jm(J, R_, D_);
    evaluate_error(x, ErrorMap(e, R_), &Jm);
    whiten(e, 1);
    whiten(J, D_);
    return ErrorMap(e, R_).squaredNorm();
  }
  /// The cost ½ρ(‖W e‖²); `e` is a scratch buffer of residual_dim() doubles.
  double cost(const double* const* x, double* e) const {
    whitened_error(x, e);
    return 0.5 * kernel_.rho(ErrorMap(e, R_).squaredNorm());
  }

  /// The unwhitened error at x (allocates; for users and tests).
  Eigen::VectorXd error_at(const double* const* x) const {
    Eigen::VectorXd e(R_);
    evaluate_error(x, ErrorMap(e.data(), R_), nullptr);
    return e;
  }
  /// Typed access for users: the unwhitened error at the values of the connected variables.
  Eigen::VectorXd error(const Values& values) const {
    std::vector<const double*> ptrs(keys_.size());
    for (std::size_t j = 0; j < keys_.size(); ++j)
      ptrs[j] = values.data() + values.slots()[values.checked_slot(keys_[j])].offset;
    return error_at(ptrs.data());
  }

 protected:
  static void require_finite(const Eigen::Ref<const Eigen::MatrixXd>& v, const char* what) {
    if (!v.allFinite()) throw Error(std::string("canyon: ") + what + " is not finite");
  }

 private:
  DynamicFactor(KeyList keys, int residual_dim, RobustKernel kernel, int /*tag: noise set by the caller*/)
      : keys_(keys.keys()), dims_(keys.dims()), R_(residual_dim), D_(keys.total_dim()), kernel_(kernel) {
    if (keys_.empty()) throw Error("canyon: a dynamic factor connects at least one variable");
    offsets_.resize(dims_.size());
    for (std::size_t j = 0, c = 0; j < dims_.size(); c += static_cast<std::size_t>(dims_[j]), ++j)
      offsets_[j] = static_cast<int>(c);
  }
  static int check_dim(int r) {
    if (r <= 0) throw Error("canyon: a dynamic factor needs a positive residual dimension, got " + std::to_string(r));
    return r;
  }
  // v ← W v for `cols` column-major columns of R_ rows, in place (W upper triangular: row i only
  // reads rows ≥ i, which are still unchanged when row i is written).
  void whiten(double* v, int cols) const {
    for (int c = 0; c < cols; ++c) {
      double* col = v + static_cast<std::size_t>(c) * R_;
      if (full_) {
        for (int i = 0; i < R_; ++i) {
          double s = 0.0;
          for (int k = i; k < R_; ++k) s += W_[static_cast<std::size_t>(k) * R_ + i] * col[k];
          col[i] = s;
        }
      } else {
        for (int i = 0; i < R_; ++i) col[i] *= W_[i];
      }
    }
  }

  std::vector<RawKey> keys_;
  std::vector<int> dims_, offsets_;
  int R_ = 0, D_ = 0;
  bool full_ = false;
  std::vector<double> W_;  ///< diagonal of W, or W (R_ × R_, column major) for a full model
  RobustKernel kernel_;
};

namespace detail {
/// Buffers of doubles lent to the (at most two) threads that work on one store at the same time
/// (NormalEquations' caller and its worker). Sized by reserve() when the graph is bound, so a lease
/// allocates nothing; a third concurrent user gets a buffer of its own.
class ScratchPool {
 public:
  ScratchPool() = default;
  ScratchPool(const ScratchPool&) = delete;
  ScratchPool& operator=(const ScratchPool&) = delete;

  /// Not thread-safe: call while no lease is out (bind time).
  void reserve(std::size_t n) {
    for (auto& b : buffers_)
      if (b.size() < n) b.resize(n);
  }

  class Lease {
   public:
    Lease(const ScratchPool& pool, std::size_t n) : pool_(&pool) {
      for (int k = 0; k < kSlots; ++k)
        if (pool.buffers_[k].size() >= n && !pool.busy_[k].exchange(true, std::memory_order_acquire)) {
          slot_ = k;
          data_ = const_cast<double*>(pool.buffers_[k].data());
          return;
        }
      own_.resize(n);
      data_ = own_.data();
    }
    ~Lease() {
      if (slot_ >= 0) pool_->busy_[slot_].store(false, std::memory_order_release);
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    double* data() const noexcept { return data_; }

   private:
    const ScratchPool* pool_;
    int slot_ = -1;
    double* data_ = nullptr;
    std::vector<double> own_;
  };

 private:
  static constexpr int kSlots = 2;
  std::vector<double> buffers_[kSlots];
  mutable std::atomic<bool> busy_[kSlots] = {};
};

/// The value pointers of one factor: on the stack for up to 16 variables, else in a vector that
/// grows once to the largest arity met.
class PointerArray {
 public:
  const double** get(int n) {
    if (n <= kStack) return stack_;
    if (heap_.size() < static_cast<std::size_t>(n)) heap_.resize(static_cast<std::size_t>(n));
    return heap_.data();
  }

 private:
  static constexpr int kStack = 16;
  const double* stack_[kStack];
  std::vector<const double*> heap_;
};
}  // namespace detail

/// Storage and kernels for all factors of the dynamic type F (derived from DynamicFactor).
///
/// The per-store cache holds, for capacity() factors, first their starts (capacity() + 1 entries),
/// then per factor: value offsets [N], columns [N], block offsets [N(N−1)/2], N its arity.
template <class F>
class DynamicFactorStore final : public FactorStoreBase, public detail::FactorSlots<F> {
  static_assert(std::is_base_of_v<DynamicFactor, F>, "DynamicFactorStore<F>: F must derive from DynamicFactor");
  using detail::FactorSlots<F>::factors_;
  using detail::FactorSlots<F>::alive_;
  using detail::FactorSlots<F>::generation_;
  using detail::FactorSlots<F>::alive_count_;

 public:
  const char* type_name() const override { return typeid(F).name(); }
  void reserve(std::size_t n) override { this->reserve_slots(n); }
  std::size_t capacity() const override { return factors_.size(); }
  std::size_t alive_count() const override { return alive_count_; }
  bool alive(std::size_t i) const override { return alive_[i] != 0; }
  std::uint32_t generation(std::size_t i) const override { return generation_[i]; }
  void remove(std::uint32_t i) override { this->remove_slot(i); }
  std::vector<RawKey> keys_of(std::size_t i) const override { return factors_[i].keys(); }

  bool uniform_shape() const override { return false; }
  int residual_dim_of(std::size_t i) const override { return factors_[i].residual_dim(); }
  int arity_of(std::size_t i) const override { return factors_[i].arity(); }
  int var_dim_of(std::size_t i, int j) const override { return factors_[i].var_dim(j); }
  /// The largest over the stored factors (see FactorStoreBase).
  int residual_dim() const override {
    int r = 0;
    for (const F& f : factors_) r = std::max(r, f.residual_dim());
    return r;
  }
  int arity() const override {
    int n = 0;
    for (const F& f : factors_) n = std::max(n, f.arity());
    return n;
  }
  int var_dim(int j) const override {
    int d = 0;
    for (const F& f : factors_)
      if (j < f.arity()) d = std::max(d, f.var_dim(j));
    return d;
  }
  void keys_into(std::size_t i, RawKey* out) const override {
    const auto& k = factors_[i].keys();
    std::copy(k.begin(), k.end(), out);
  }
  double linearize_one(std::size_t i, const double* const* x, double* A, double* b) const override {
    const F& f = factors_[i];
    const double s = f.linearize(x, b, A);
    const RobustKernel& k = f.kernel();
    const double sw = std::sqrt(std::max(0.0, k.weight(s)));
    const std::size_t R = static_cast<std::size_t>(f.residual_dim());
    for (std::size_t r = 0; r < R; ++r) b[r] *= sw;
    for (std::size_t q = 0; q < R * static_cast<std::size_t>(f.total_dim()); ++q) A[q] *= sw;
    return 0.5 * k.rho(s);
  }
  double cost_one(std::size_t i, const double* const* x) const override {
    const detail::ScratchPool::Lease e(scratch_, static_cast<std::size_t>(factors_[i].residual_dim()));
    return factors_[i].cost(x, e.data());
  }

  void move_into(FactorGraph& dst, std::vector<FactorId>& ids) override {
    for (std::size_t i = 0; i < factors_.size(); ++i)
      if (alive_[i]) ids.push_back(dst.add(std::move(factors_[i])));
  }

  const F& operator[](std::size_t i) const { return factors_[i]; }
  F& mutable_factor(std::size_t i) { return factors_[i]; }

  void bind(const Values& values, BlockPatternBuilder& pattern, std::vector<std::uint32_t>& cache,
            std::vector<std::uint8_t>& touched) const override {
    const std::size_t cap = factors_.size();
    cache.assign(cap + 1, 0);
    std::size_t need = 0;  // largest scratch: error + Jacobian
    for (std::size_t f = 0; f < cap; ++f) {
      const std::size_t n = static_cast<std::size_t>(factors_[f].arity());
      cache[f + 1] = cache[f] + static_cast<std::uint32_t>(alive_[f] ? 2 * n + n * (n - 1) / 2 : 0);
    }
    for (std::size_t f = 0; f <= cap; ++f) cache[f] += static_cast<std::uint32_t>(cap + 1);
    cache.resize(cache[cap], 0);
    const auto& slots = values.slots();
    std::vector<std::uint32_t> slot;
    for (std::size_t f = 0; f < cap; ++f) {
      if (!alive_[f]) continue;
      const F& factor = factors_[f];
      const int N = factor.arity();
      std::uint32_t* c = cache.data() + cache[f];
      slot.resize(N);
      for (int j = 0; j < N; ++j) {
        const RawKey key = factor.keys()[j];
        const std::uint32_t s = values.slot_of(key);
        if (s == Values::kNoSlot)
          throw Error("canyon: a factor (" + std::string(type_name()) + ") refers to " + key_to_string(key) +
                      ", which is not in the Values");
        if (slots[s].dim != factor.var_dim(j))
          throw Error("canyon: " + key_to_string(key) + " has dimension " + std::to_string(slots[s].dim) +
                      " but the factor expects " + std::to_string(factor.var_dim(j)));
        slot[j] = s;
        c[j] = slots[s].offset;
        c[N + j] = s;  // the slot until bind_columns() replaces it by the column
        touched[s] = 1;
      }
      for (int a = 0; a < N; ++a)
        for (int b = a + 1; b < N; ++b) pattern.couple(slot[a], slot[b]);
      const std::size_t R = static_cast<std::size_t>(factor.residual_dim());
      need = std::max(need, R + R * static_cast<std::size_t>(factor.total_dim()));
    }
    scratch_.reserve(need);
  }

  void bind_columns(const ColumnLayout& layout, const BlockOffsets& offsets,
                    std::vector<std::uint32_t>& cache) const override {
    for (std::size_t f = 0; f < factors_.size(); ++f) {
      if (!alive_[f]) continue;
      const int N = factors_[f].arity();
      std::uint32_t* c = cache.data() + cache[f];
      int p = 0;
      for (int a = 0; a < N; ++a)
        for (int b = a + 1; b < N; ++b, ++p) {
          const std::uint32_t sa = c[N + a], sb = c[N + b];
          // The upper block has the smaller column as its block row.
          const bool a_first = layout.slot_col[sa] < layout.slot_col[sb];
          c[2 * N + p] = static_cast<std::uint32_t>(a_first ? offsets.offset(sa, sb) : offsets.offset(sb, sa));
        }
      for (int j = 0; j < N; ++j) c[N + j] = static_cast<std::uint32_t>(layout.slot_col[c[N + j]]);
    }
  }

  double accumulate(const double* x, const std::vector<std::uint32_t>& cache, const AssemblyTarget& t,
                    std::size_t begin, std::size_t end) const override {
    const std::size_t count = std::min(end, factors_.size());
    if (begin >= count) return 0.0;
    const detail::ScratchPool::Lease scratch(scratch_, need_of(begin, count));
    double total = 0.0;
    detail::PointerArray pa;
    for (std::size_t f = begin; f < count; ++f) {
      if (!alive_[f]) continue;
      const F& factor = factors_[f];
      const int N = factor.arity();
      const int R = factor.residual_dim();
      const std::uint32_t* c = cache.data() + cache[f];
      const double** ptrs = pointers(f, x, cache, pa);
      double* e = scratch.data();
      double* Jd = e + R;
      const double s = factor.linearize(ptrs, e, Jd);
      const RobustKernel& k = factor.kernel();
      total += 0.5 * k.rho(s);
      const double w = k.weight(s);
      if (w == 0.0) continue;
      const Eigen::Map<const Eigen::MatrixXd> J(Jd, R, factor.total_dim());
      const Eigen::Map<const Eigen::VectorXd> ev(e, R);
      int pair = 0;
      for (int i = 0; i < N; ++i) {
        const int di = factor.var_dim(i), oi = factor.var_offset(i);
        const int ci = static_cast<int>(c[N + i]);
        for (int r = 0; r < di; ++r) t.g[ci + r] += w * J.col(oi + r).dot(ev);
        // diagonal block, upper triangle: in column ci+cc the block's rows are the last cc+1 rows
        for (int cc = 0; cc < di; ++cc) {
          double* col_end = t.Hx + t.colptr[ci + cc + 1] - (cc + 1);
          for (int r = 0; r <= cc; ++r) col_end[r] += w * J.col(oi + r).dot(J.col(oi + cc));
        }
        for (int k2 = i + 1; k2 < N; ++k2, ++pair) {
          const int dk = factor.var_dim(k2), ok = factor.var_offset(k2);
          const int ck = static_cast<int>(c[N + k2]);
          const int rel = static_cast<int>(c[2 * N + pair]);
          // the variable with the smaller column gives the block rows
          const bool i_first = ci < ck;
          const int cr = i_first ? oi : ok, dr = i_first ? di : dk;
          const int cq = i_first ? ok : oi, dq = i_first ? dk : di, c0 = i_first ? ck : ci;
          for (int cc = 0; cc < dq; ++cc) {
            double* dst = t.Hx + t.colptr[c0 + cc] + rel;
            for (int r = 0; r < dr; ++r) dst[r] += w * J.col(cr + r).dot(J.col(cq + cc));
          }
        }
      }
    }
    return total;
  }

  double cost(const double* x, const std::vector<std::uint32_t>& cache) const override {
    const detail::ScratchPool::Lease scratch(scratch_, need_of(0, factors_.size()));
    double total = 0.0;
    detail::PointerArray pa;
    for (std::size_t f = 0; f < factors_.size(); ++f)
      if (alive_[f]) total += factors_[f].cost(pointers(f, x, cache, pa), scratch.data());
    return total;
  }

  void whitened_norms(const double* x, const std::vector<std::uint32_t>& cache,
                      std::vector<double>& out) const override {
    const detail::ScratchPool::Lease scratch(scratch_, need_of(0, factors_.size()));
    detail::PointerArray pa;
    for (std::size_t f = 0; f < factors_.size(); ++f) {
      if (!alive_[f]) continue;
      factors_[f].whitened_error(pointers(f, x, cache, pa), scratch.data());
      out.push_back(Eigen::Map<const Eigen::VectorXd>(scratch.data(), factors_[f].residual_dim()).norm());
    }
  }

 private:
  // Scratch doubles for the factors in [begin, end): error and Jacobian of the largest.
  std::size_t need_of(std::size_t begin, std::size_t end) const {
    std::size_t need = 0;
    for (std::size_t f = begin; f < end; ++f) {
      const std::size_t R = static_cast<std::size_t>(factors_[f].residual_dim());
      need = std::max(need, R + R * static_cast<std::size_t>(factors_[f].total_dim()));
    }
    return need;
  }
  // Pointers into x for factor f's variables.
  const double** pointers(std::size_t f, const double* x, const std::vector<std::uint32_t>& cache,
                          detail::PointerArray& pa) const {
    const int N = factors_[f].arity();
    const std::uint32_t* c = cache.data() + cache[f];
    const double** ptrs = pa.get(N);
    for (int j = 0; j < N; ++j) ptrs[j] = x + c[j];
    return ptrs;
  }

  mutable detail::ScratchPool scratch_;
};

}  // namespace canyon
