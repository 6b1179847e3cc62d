// SPDX-License-Identifier: MIT
#pragma once
/// \file block_cholesky.hpp
/// canyon's own supernodal Cholesky factorisation H = L Lᵀ, for the normal equations of factor
/// graphs whose variables make dense blocks (a GNSS epoch: position, velocity, clock biases and
/// drift, 9 columns with one sparsity pattern).
///
/// The symbolic analysis finds the elimination tree (Liu's algorithm), the row pattern of L by row
/// subtrees, and merges consecutive columns whose patterns nest (parent(j) = j + 1 and
/// |L(:,j)| = |L(:,j+1)| + 1) into supernodes: a supernode's columns are one dense panel of
/// rows × columns. It also precomputes where every entry of H lands in L and where every update
/// of a supernode lands in its ancestors, so the numeric factorisation does no search: it zeroes
/// the panels, scatters H, and per supernode (in column order) factorises the panel's diagonal
/// block, solves the rows below against it, and subtracts the panel's outer product from the
/// ancestors' panels (right-looking). Repeated factorisations allocate nothing.
///
/// The matrix is factorised in its column order: this backend is meant for the block-AMD layout of
/// NormalEquations (or the natural order); other orderings are refused.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <canyon/linear/linear_solver.hpp>

namespace canyon {

namespace detail {

/// 1. Elimination tree of an upper CSC (column j holds the rows i ≤ j of H), Liu's algorithm
///    with path compression; parent[j] = -1 at a root.
inline std::vector<int> elimination_tree(const SymmetricCsc& A) {
  const int n = A.n;
  std::vector<int> parent(n, -1), ancestor(n, -1);
  for (int j = 0; j < n; ++j)
    for (int p = A.colptr[j]; p < A.colptr[j + 1]; ++p)
      for (int i = A.rowidx[p]; i != -1 && i < j;) {
        const int next = ancestor[i];
        ancestor[i] = j;
        if (next == -1) parent[i] = j;
        i = next;
      }
  return parent;
}

/// Visits the columns i < j of row j of L (its row subtree): from every entry H(i, j), i < j, up
/// the tree until a node already marked for j. `mark` (size n) must hold no j before the call.
template <class Visit>
void for_each_in_row_subtree(const SymmetricCsc& A, const std::vector<int>& parent, std::vector<int>& mark, int j,
                             Visit&& visit) {
  mark[j] = j;
  for (int p = A.colptr[j]; p < A.colptr[j + 1]; ++p)
    for (int i = A.rowidx[p]; i < j && mark[i] != j; i = parent[i]) {
      mark[i] = j;
      visit(i);
    }
}

/// 2. Column counts |L(:, i)| (diagonal included) from the row subtrees. `mark` (size n, all -1)
///    is scratch.
inline std::vector<int> column_counts(const SymmetricCsc& A, const std::vector<int>& parent, std::vector<int>& mark) {
  std::vector<int> count(A.n, 1);
  for (int j = 0; j < A.n; ++j) for_each_in_row_subtree(A, parent, mark, j, [&](int i) { ++count[i]; });
  return count;
}

}  // namespace detail

class BlockCholeskySolver final : public LinearSolver {
 public:
  explicit BlockCholeskySolver(Ordering ordering) {
    if (ordering != Ordering::BlockAmd && ordering != Ordering::Natural)
      throw Error(std::string("canyon: the block_cholesky solver factorises H in its column layout: use the "
                              "block_amd or natural ordering, not ") +
                  to_string(ordering));
  }
  const char* name() const override { return "block_cholesky"; }

  void analyze(const SymmetricCsc& A) override {
    const int n = A.n;
    n_ = n;
    const std::vector<int> parent = detail::elimination_tree(A);
    std::vector<int> mark(n, -1);
    const std::vector<int> count = detail::column_counts(A, parent, mark);
    fundamental_supernodes(parent, count);
    amalgamate(parent, count);
    supernode_rows(A, parent, count, mark);
    map_entries(A);
    plan_updates();
    Lx_.assign(static_cast<std::size_t>(px_.back()), 0.0);
    y_.assign(n, 0.0);
    nnz_ = 0;
    for (int s = 0; s + 1 < static_cast<int>(first_.size()); ++s) {
      const long nc = first_[s + 1] - first_[s], nr = rowptr_[s + 1] - rowptr_[s];
      nnz_ += nc * (nc + 1) / 2 + nc * (nr - nc);
    }
  }

  FactorizationStatus factorize(const SymmetricCsc& A) override {
    FactorizationStatus st;
    std::fill(Lx_.begin(), Lx_.end(), 0.0);
    const int nnz = A.nnz();
    for (int p = 0; p < nnz; ++p) Lx_[static_cast<std::size_t>(amap_[p])] = A.values[p];
    const int ns = static_cast<int>(first_.size()) - 1;
    for (int s = 0; s < ns; ++s) {
      const int f = first_[s];
      const int nc = first_[s + 1] - f;
      const int nr = rowptr_[s + 1] - rowptr_[s];
      double* P = Lx_.data() + px_[s];
      // Panel factorisation: Cholesky of the nc × nc diagonal block and, in the same sweep, the
      // rows below solved against it (L21 = A21 L11⁻ᵀ).
      for (int k = 0; k < nc; ++k) {
        double* ck = P + static_cast<long>(k) * nr;
        const double d = ck[k];
        const double ajj = A.values[diag_pos_[f + k]];
        if (!(d > pivot_tolerance * std::fabs(ajj)) || !std::isfinite(d)) {
          // Not determined: reported, and the column is decoupled (unit pivot, nothing below) so
          // that the sweep goes on and finds every such column in one factorisation.
          st.ok = false;
          st.deficient_columns.push_back(f + k);
          ck[k] = 1.0;
          for (int r = k + 1; r < nr; ++r) ck[r] = 0.0;
          continue;
        }
        const double l = std::sqrt(d), inv = 1.0 / l;
        ck[k] = l;
        for (int r = k + 1; r < nr; ++r) ck[r] *= inv;
        for (int j = k + 1; j < nc; ++j) {
          double* cj = P + static_cast<long>(j) * nr;
          const double ljk = ck[j];
          for (int r = j; r < nr; ++r) cj[r] -= ck[r] * ljk;
        }
      }
      // Updates of the ancestors: W = L(q0:, :) L(q0:q0+g, :)ᵀ, subtracted at the stored positions.
      for (int u = upd_begin_[s]; u < upd_begin_[s + 1]; ++u) {
        const Update& up = updates_[u];
        const int m = nr - up.q0;
        double* W = work_.data();
        std::fill(W, W + static_cast<std::size_t>(m) * up.g, 0.0);
        for (int k = 0; k < nc; ++k) {
          const double* ck = P + static_cast<long>(k) * nr + up.q0;
          for (int jj = 0; jj < up.g; ++jj) {
            const double f_jk = ck[jj];
            double* w = W + static_cast<long>(jj) * m;
            for (int ii = jj; ii < m; ++ii) w[ii] += ck[ii] * f_jk;
          }
        }
        const int* rel = rel_.data() + up.rel;
        const int ntr = rowptr_[up.t + 1] - rowptr_[up.t];
        double* T = Lx_.data() + px_[up.t];
        for (int jj = 0; jj < up.g; ++jj) {
          double* tc = T + static_cast<long>(rel[jj]) * ntr;
          const double* w = W + static_cast<long>(jj) * m;
          for (int ii = jj; ii < m; ++ii) tc[rel[ii]] -= w[ii];
        }
      }
    }
    return st;
  }

  void solve(const double* b, double* x) override {
    const int ns = static_cast<int>(first_.size()) - 1;
    double* y = y_.data();
    std::copy(b, b + n_, y);
    for (int s = 0; s < ns; ++s) {  // L y = b
      const int f = first_[s], nc = first_[s + 1] - f, nr = rowptr_[s + 1] - rowptr_[s];
      const double* P = Lx_.data() + px_[s];
      const int* r = rows_.data() + rowptr_[s];
      for (int k = 0; k < nc; ++k) {
        const double* ck = P + static_cast<long>(k) * nr;
        const double yk = (y[f + k] /= ck[k]);
        for (int q = k + 1; q < nc; ++q) y[f + q] -= ck[q] * yk;
        for (int q = nc; q < nr; ++q) y[r[q]] -= ck[q] * yk;
      }
    }
    for (int s = ns - 1; s >= 0; --s) {  // Lᵀ x = y
      const int f = first_[s], nc = first_[s + 1] - f, nr = rowptr_[s + 1] - rowptr_[s];
      const double* P = Lx_.data() + px_[s];
      const int* r = rows_.data() + rowptr_[s];
      for (int k = nc - 1; k >= 0; --k) {
        const double* ck = P + static_cast<long>(k) * nr;
        double v = y[f + k];
        for (int q = k + 1; q < nc; ++q) v -= ck[q] * y[f + q];
        for (int q = nc; q < nr; ++q) v -= ck[q] * y[r[q]];
        y[f + k] = v / ck[k];
      }
    }
    std::copy(y, y + n_, x);
  }

  /// Non-zeros of the lower triangle of L (the panels also store the upper part of their
  /// diagonal blocks, unused).
  long factor_nnz() const override { return nnz_; }
  /// Relaxed amalgamation (set before analyze()): explicit zeros allowed in a merged panel, as a
  /// fraction of its entries, and its largest width.
  /// 0.1 measured fastest on the GNSS chain of canyon_bench (block_cholesky_zeros/* there).
  double max_zero_fraction = 0.1;
  int max_width = 32;
  /// Number of supernodes (after analysis).
  int num_supernodes() const noexcept { return first_.empty() ? 0 : static_cast<int>(first_.size()) - 1; }

 private:
  /// 3. Supernodes: column j joins j − 1 when L(:, j−1) = {j−1} ∪ L(:, j).
  void fundamental_supernodes(const std::vector<int>& parent, const std::vector<int>& count) {
    const int n = static_cast<int>(parent.size());
    super_of_.assign(n, 0);
    first_.clear();
    for (int j = 0; j < n; ++j) {
      if (j == 0 || parent[j - 1] != j || count[j - 1] != count[j] + 1) first_.push_back(j);
      super_of_[j] = static_cast<int>(first_.size()) - 1;
    }
    first_.push_back(n);
  }

  /// 3b. Relaxed amalgamation: a supernode s is merged with s + 1 when s + 1 holds the parent of
  /// s's last column; the merged panel has the rows of s + 1 and the columns of both, so it stores
  /// explicit zeros. Merging goes on while those stay under max_zero_fraction of the panel (and
  /// the panel at most max_width columns wide): wider panels make longer dense loops and fewer,
  /// larger updates.
  void amalgamate(const std::vector<int>& parent, const std::vector<int>& count) {
    const int n = static_cast<int>(parent.size());
    std::vector<int> merged{0};
    long true_nnz = 0;  // of the current group
    auto trapezoid = [](long nc, long nr) { return nc * (nc + 1) / 2 + nc * (nr - nc); };
    const int nf = static_cast<int>(first_.size()) - 1;
    for (int s = 0; s < nf; ++s) {
      const int a = first_[s], b = first_[s + 1];
      long nnz_s = 0;
      for (int j = a; j < b; ++j) nnz_s += count[j];
      const int g0 = merged.back();
      if (a > g0) {  // try to append s to the group [g0, a)
        const int p = parent[a - 1];
        const long nc = b - g0, nr = (b - g0) + count[b - 1] - 1;
        const long total = trapezoid(nc, nr);
        if (p >= a && p < b && nc <= max_width &&
            static_cast<double>(total - true_nnz - nnz_s) <= max_zero_fraction * static_cast<double>(total)) {
          true_nnz += nnz_s;
          continue;
        }
        merged.push_back(a);
      }
      true_nnz = nnz_s;
    }
    if (nf > 0) merged.push_back(n);
    first_.swap(merged);
    for (int s = 0; s + 1 < static_cast<int>(first_.size()); ++s)
      for (int j = first_[s]; j < first_[s + 1]; ++j) super_of_[j] = s;
  }

  /// 4. Row lists of the supernodes: their own columns, then the rows below (sorted, since j
  ///    increases, from the row subtrees), and the panel offsets. `mark` is scratch of size n.
  void supernode_rows(const SymmetricCsc& A, const std::vector<int>& parent, const std::vector<int>& count,
                      std::vector<int>& mark) {
    const int n = A.n, ns = static_cast<int>(first_.size()) - 1;
    rowptr_.assign(ns + 1, 0);
    px_.assign(ns + 1, 0);
    for (int s = 0; s < ns; ++s) {
      const int nc = first_[s + 1] - first_[s];
      const int nr = nc + count[first_[s + 1] - 1] - 1;
      rowptr_[s + 1] = rowptr_[s] + nr;
      px_[s + 1] = px_[s] + static_cast<long>(nr) * nc;
    }
    rows_.assign(rowptr_[ns], 0);
    std::vector<int> fill(ns);
    for (int s = 0; s < ns; ++s) {
      fill[s] = rowptr_[s];
      for (int j = first_[s]; j < first_[s + 1]; ++j) rows_[fill[s]++] = j;
    }
    std::fill(mark.begin(), mark.end(), -1);
    std::vector<int> last_row(ns, -1);
    for (int j = 0; j < n; ++j)
      detail::for_each_in_row_subtree(A, parent, mark, j, [&](int i) {
        const int s = super_of_[i];
        if (j >= first_[s + 1] && last_row[s] != j) {
          last_row[s] = j;
          rows_[fill[s]++] = j;
        }
      });
    for (int s = 0; s < ns; ++s)
      if (fill[s] != rowptr_[s + 1]) throw Error("canyon: internal error in the block Cholesky analysis (row count)");
  }

  /// Index of `row` in the row list of supernode s.
  int row_position(int s, int row) const {
    const int* b = rows_.data() + rowptr_[s];
    const int* e = rows_.data() + rowptr_[s + 1];
    const int* it = std::lower_bound(b, e, row);
    if (it == e || *it != row) throw Error("canyon: internal error in the block Cholesky analysis (row missing)");
    return static_cast<int>(it - b);
  }

  /// 5. Where each entry H(i, j), i ≤ j, goes: L(j, i), in the panel of i's supernode; and where
  ///    the diagonal entries are in H (every one must be in the pattern).
  void map_entries(const SymmetricCsc& A) {
    const int n = A.n;
    amap_.resize(A.nnz());
    diag_pos_.assign(n, -1);
    for (int j = 0; j < n; ++j)
      for (int p = A.colptr[j]; p < A.colptr[j + 1]; ++p) {
        const int i = A.rowidx[p];
        const int s = super_of_[i];
        const int nr = rowptr_[s + 1] - rowptr_[s];
        amap_[p] = px_[s] + static_cast<long>(i - first_[s]) * nr + row_position(s, j);
        if (i == j) diag_pos_[j] = p;
      }
    for (int j = 0; j < n; ++j)
      if (diag_pos_[j] < 0)
        throw Error("canyon: block_cholesky needs every diagonal entry in the pattern (column " + std::to_string(j) +
                    " has none)");
  }

  /// 6. Updates: the rows of supernode s below its columns fall, in runs, into the columns of
  ///    ancestor supernodes t; run [q0, q0 + g) updates g columns of t, on the rows q0.. of s,
  ///    whose positions in t's row list are stored in rel_. Sizes the workspace for the largest.
  void plan_updates() {
    const int ns = static_cast<int>(first_.size()) - 1;
    upd_begin_.assign(ns + 1, 0);
    updates_.clear();
    rel_.clear();
    std::size_t work = 1;
    for (int s = 0; s < ns; ++s) {
      const int nc = first_[s + 1] - first_[s];
      const int nr = rowptr_[s + 1] - rowptr_[s];
      const int* r = rows_.data() + rowptr_[s];
      for (int q0 = nc; q0 < nr;) {
        const int t = super_of_[r[q0]];
        int q1 = q0;
        while (q1 < nr && r[q1] < first_[t + 1]) ++q1;
        updates_.push_back({t, q0, q1 - q0, static_cast<int>(rel_.size())});
        for (int q = q0; q < nr; ++q) rel_.push_back(row_position(t, r[q]));
        work = std::max(work, static_cast<std::size_t>(nr - q0) * static_cast<std::size_t>(q1 - q0));
        q0 = q1;
      }
      upd_begin_[s + 1] = static_cast<int>(updates_.size());
    }
    work_.assign(work, 0.0);
  }

  struct Update {
    int t;   // target supernode
    int q0;  // first row (in the source's row list) of the run inside t's columns
    int g;   // length of the run: columns of t updated
    int rel; // start of the row positions in rel_
  };
  std::vector<int> first_, super_of_, rowptr_, rows_, diag_pos_, upd_begin_, rel_;
  std::vector<long> px_, amap_;
  std::vector<Update> updates_;
  std::vector<double> Lx_, work_, y_;
  long nnz_ = 0;
};

}  // namespace canyon
