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

#include <amd.h>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/values.hpp>
#include <canyon/util/error.hpp>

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
  bool needs_bind(const FactorGraph& graph, const Values& values, bool fill_reducing_layout = false) const {
    return !bound_ || fill_reducing_ != fill_reducing_layout || graph_version_ != graph.structure_version() ||
           values_version_ != values.structure_version() || graph_ptr_ != &graph ||
           values_ptr_ != &values;
  }

  /// Builds layout, pattern and factor caches. Throws, naming the key, when a factor refers to a
  /// missing variable or a variable is touched by no factor.
  ///
  /// With `fill_reducing_layout`, the columns are laid out in a fill-reducing order (AMD on the
  /// variable graph, block_ordering.hpp), so H is assembled already permuted and a backend can
  /// factorise it in natural order: CHOLMOD then needs no permuted copy of H per factorisation.
  /// Otherwise the columns follow the variables' slots and the backend orders them itself.
  void bind(const FactorGraph& graph, const Values& values, bool fill_reducing_layout = false) {
    bound_ = false;
    const auto& slots = values.slots();
    // 1. Factor caches (value offsets) and coupled slots.
    const auto& stores = graph.stores();
    caches_.resize(stores.size());
    std::vector<std::uint8_t> touched(slots.size(), 0);
    pattern_.reset(slots.size());
    for (std::size_t i = 0; i < stores.size(); ++i)
      if (stores[i]) stores[i]->bind(values, pattern_, caches_[i], touched);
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
    // 2. Column layout: slot order, or a fill-reducing order of the variable graph.
    std::vector<std::uint32_t> order;
    order.reserve(values.size());
    if (fill_reducing_layout) {
      order = amd_order_of_slots(slots, pattern_.pairs());
    } else {
      for (std::uint32_t s = 0; s < slots.size(); ++s)
        if (slots[s].alive) order.push_back(s);
    }
    layout_.slot_col.assign(slots.size(), ColumnLayout::kNone);
    layout_.col_slot.clear();
    int n = 0;
    for (std::uint32_t s : order) {
      layout_.slot_col[s] = n;
      for (int k = 0; k < slots[s].dim; ++k) layout_.col_slot.push_back(s);
      n += slots[s].dim;
    }
    layout_.n = n;
    // 3. Block pattern: for every block column, its upper block rows sorted by column.
    build_pattern(slots);
    // 4. Columns and block offsets into the factor caches.
    for (std::size_t i = 0; i < stores.size(); ++i)
      if (stores[i]) stores[i]->bind_columns(layout_, offsets_, caches_[i]);
    for (int b = 0; b < 2; ++b) {
      Hx_[b].assign(rowidx_.size(), 0.0);
      g_[b].assign(n, 0.0);
    }
    current_ = 0;
    graph_version_ = graph.structure_version();
    values_version_ = values.structure_version();
    graph_ptr_ = &graph;
    values_ptr_ = &values;
    fill_reducing_ = fill_reducing_layout;
    bound_ = true;
  }
  bool fill_reducing_layout() const noexcept { return fill_reducing_; }

  /// Fills H and g at the current values; returns the cost ½Σρ.
  double assemble(const FactorGraph& graph, const Values& values) {
    return assemble_into(graph, values.data(), current_);
  }
  /// Fills the second buffer of H and g at a trial point `x` (a buffer with the layout of the
  /// bound Values); returns its cost. accept_trial() makes it the current system. Optimisers use
  /// it so that an accepted step costs one assembly and no separate cost evaluation.
  double assemble_trial(const FactorGraph& graph, const double* x) { return assemble_into(graph, x, 1 - current_); }
  void accept_trial() noexcept { current_ = 1 - current_; }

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
  SymmetricCsc hessian() const { return {layout_.n, colptr_.data(), rowidx_.data(), Hx_[current_].data()}; }
  double* hessian_values() noexcept { return Hx_[current_].data(); }
  const std::vector<int>& colptr() const noexcept { return colptr_; }
  const std::vector<int>& rowidx() const noexcept { return rowidx_; }
  /// Position of H(j, j) in the CSC values.
  int diagonal_index(int j) const noexcept { return colptr_[j + 1] - 1; }
  const std::vector<double>& gradient() const noexcept { return g_[current_]; }
  /// The gradient of the last assemble_trial() (before accept_trial()).
  const std::vector<double>& trial_gradient() const noexcept { return g_[1 - current_]; }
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

  // Assembly of one buffer. With T threads a large graph is split into T parts of every factor
  // type (part j: slots [cap·j/T, cap·(j+1)/T) of each store): the caller fills part 0 into
  // `buffer` while worker j zeroes a private buffer and accumulates part j into it; then each thread
  // adds the private buffers into its own T-th of the Hessian entries (the caller also the
  // gradient). Each thread writes only its own buffer or its own range, so the loops need no
  // synchronisation. Nothing is allocated once the private buffers have their size.
  double assemble_into(const FactorGraph& graph, const double* x, int buffer) {
    std::vector<double>& H = Hx_[buffer];
    std::vector<double>& g = g_[buffer];
    const AssemblyTarget t{colptr_.data(), H.data(), g.data()};
    const auto& stores = graph.stores();
    std::size_t total = 0;
    for (const auto& st : stores)
      if (st) total += st->alive_count();
    const std::size_t T = static_cast<std::size_t>(threads_);
    if (T < 2 || total < kParallelMinFactors) {
      std::fill(H.begin(), H.end(), 0.0);
      std::fill(g.begin(), g.end(), 0.0);
      double c = 0.0;
      for (std::size_t i = 0; i < stores.size(); ++i)
        if (stores[i] && stores[i]->alive_count())
          c += stores[i]->accumulate(x, caches_[i], t, 0, stores[i]->capacity());
      return c;
    }
    while (workers_.size() + 1 < T) workers_.push_back(std::make_unique<Worker>());
    parts_.resize(T);
    for (std::size_t j = 0; j < T; ++j) parts_[j] = Part{this, &graph, x, buffer, j, T, Part::Phase::accumulate, 0.0};
    for (std::size_t j = 1; j < T; ++j) workers_[j - 1]->run(parts_[j]);
    std::fill(H.begin(), H.end(), 0.0);
    std::fill(g.begin(), g.end(), 0.0);
    double c = 0.0;
    for (std::size_t i = 0; i < stores.size(); ++i)
      if (stores[i] && stores[i]->alive_count()) {
        const std::size_t cap = stores[i]->capacity();
        c += stores[i]->accumulate(x, caches_[i], t, 0, cap / T);
      }
    for (std::size_t j = 1; j < T; ++j) workers_[j - 1]->wait();
    for (std::size_t j = 1; j < T; ++j) {
      c += parts_[j].cost;
      parts_[j].phase = Part::Phase::reduce;
      workers_[j - 1]->run(parts_[j]);
    }
    reduce_range(H, 0, T);
    for (std::size_t j = 1; j < T; ++j) {
      const std::vector<double>& gw = workers_[j - 1]->g;
      for (std::size_t k = 0; k < g.size(); ++k) g[k] += gw[k];
    }
    for (std::size_t j = 1; j < T; ++j) workers_[j - 1]->wait();
    return c;
  }

  class Worker;
  /// One thread's share of assemble_into: accumulate its part of the factors into its worker's
  /// buffers, or add every worker's buffer into its range of the Hessian entries.
  struct Part {
    enum class Phase { accumulate, reduce };
    NormalEquations* self = nullptr;
    const FactorGraph* graph = nullptr;
    const double* x = nullptr;
    int buffer = 0;
    std::size_t index = 0, count = 1;
    Phase phase = Phase::accumulate;
    double cost = 0.0;
    void operator()() {
      if (phase == Phase::reduce) {
        self->reduce_range(self->Hx_[buffer], index, count);
        return;
      }
      Worker& w = *self->workers_[index - 1];
      w.H.assign(self->Hx_[buffer].size(), 0.0);  // no allocation after the first call: same size
      w.g.assign(self->g_[buffer].size(), 0.0);
      const AssemblyTarget tw{self->colptr_.data(), w.H.data(), w.g.data()};
      const auto& stores = graph->stores();
      cost = 0.0;
      for (std::size_t i = 0; i < stores.size(); ++i)
        if (stores[i] && stores[i]->alive_count()) {
          const std::size_t cap = stores[i]->capacity();
          cost += stores[i]->accumulate(x, self->caches_[i], tw, cap * index / count, cap * (index + 1) / count);
        }
    }
  };
  /// H[k] += every worker's H[k] for k in the j-th of `parts` equal ranges.
  void reduce_range(std::vector<double>& H, std::size_t j, std::size_t parts) const {
    const std::size_t lo = H.size() * j / parts, hi = H.size() * (j + 1) / parts;
    for (std::size_t w = 0; w + 1 < parts; ++w) {
      const std::vector<double>& Hw = workers_[w]->H;
      for (std::size_t k = lo; k < hi; ++k) H[k] += Hw[k];
    }
  }

 public:
  /// Threads used by assemble() (any count ≥ 1; more than one only for graphs of ≥ 20 000 factors).
  /// Each extra thread keeps a private copy of the Hessian's entries.
  void set_threads(int threads) noexcept { threads_ = std::max(1, threads); }
  int threads() const noexcept { return threads_; }

 private:
  static constexpr std::size_t kParallelMinFactors = 20000;

  /// One persistent worker thread; run() hands it a job, wait() blocks until it is done.
  class Worker {
   public:
    Worker() : thread_([this] { loop(); }) {}
    ~Worker() {
      {
        std::lock_guard<std::mutex> lock(m_);
        stop_ = true;
      }
      cv_.notify_all();
      thread_.join();
    }
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;
    template <class Job>
    void run(Job& job) {
      {
        std::lock_guard<std::mutex> lock(m_);
        job_ = &invoke<Job>;
        arg_ = &job;
        done_ = false;
        ++ticket_;
      }
      cv_.notify_all();
    }
    void wait() {
      std::unique_lock<std::mutex> lock(m_);
      cv_.wait(lock, [this] { return done_; });
    }
    std::vector<double> H, g;

   private:
    template <class Job>
    static void invoke(void* a) { (*static_cast<Job*>(a))(); }
    void loop() {
      std::uint64_t seen = 0;
      for (;;) {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [&] { return stop_ || ticket_ != seen; });
        if (stop_) return;
        seen = ticket_;
        void (*job)(void*) = job_;
        void* arg = arg_;
        lock.unlock();
        job(arg);
        lock.lock();
        done_ = true;
        lock.unlock();
        cv_.notify_all();
      }
    }
    std::mutex m_;
    std::condition_variable cv_;
    void (*job_)(void*) = nullptr;
    void* arg_ = nullptr;
    std::uint64_t ticket_ = 0;
    bool done_ = true, stop_ = false;
    std::thread thread_;
  };

  // AMD (SuiteSparse amd_order) on the graph of alive slots coupled by factors.
  static std::vector<std::uint32_t> amd_order_of_slots(const std::vector<Slot>& slots,
                                                       const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
    std::vector<int> dense(slots.size(), -1);
    std::vector<std::uint32_t> alive;
    for (std::uint32_t s = 0; s < slots.size(); ++s)
      if (slots[s].alive) {
        dense[s] = static_cast<int>(alive.size());
        alive.push_back(s);
      }
    const int nb = static_cast<int>(alive.size());
    std::vector<int> count(nb + 1, 0);
    for (const auto& p : pairs) {
      ++count[dense[p.first] + 1];
      ++count[dense[p.second] + 1];
    }
    for (int b = 0; b < nb; ++b) count[b + 1] += count[b];
    std::vector<int> rows(count[nb]);
    std::vector<int> fill(count.begin(), count.end() - 1);
    for (const auto& p : pairs) {
      rows[fill[dense[p.first]]++] = dense[p.second];
      rows[fill[dense[p.second]]++] = dense[p.first];
    }
    std::vector<int> perm(nb);
    if (rows.empty()) rows.push_back(0);  // amd_order rejects a null index array even when nnz = 0
    double control[AMD_CONTROL], info[AMD_INFO];
    amd_defaults(control);
    const int status = amd_order(nb, count.data(), rows.data(), perm.data(), control, info);
    if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED)
      throw Error("canyon: AMD ordering of the variable graph failed (status " + std::to_string(status) + ")");
    std::vector<std::uint32_t> order(nb);
    for (int k = 0; k < nb; ++k) order[k] = alive[perm[k]];
    return order;
  }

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
      for (int k = 0; k < slots[s].dim; ++k) colptr_[c0 + k + 1] = above + k + 1;  // count, summed below
    }
    for (int j = 0; j < n; ++j) {
      nnz += static_cast<std::size_t>(colptr_[j + 1]);
      if (nnz > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw Error("canyon: the normal equations have more than 2^31 non-zeros");
      colptr_[j + 1] = static_cast<int>(nnz);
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
  std::vector<double> Hx_[2], g_[2];  // current system and trial system
  int current_ = 0;
  bool bound_ = false;
  bool fill_reducing_ = false;
  int threads_ = 1;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<Part> parts_;
  std::uint64_t graph_version_ = 0, values_version_ = 0;
  const FactorGraph* graph_ptr_ = nullptr;
  const Values* values_ptr_ = nullptr;
};

}  // namespace canyon
