// SPDX-License-Identifier: MIT
// The supernodal block Cholesky backend against a dense reference: random sparse SPD matrices of
// several structures (chains of blocks, random couplings, a dense one), with and without relaxed
// amalgamation, repeated factorisations, the columns it reports as not determined, and the
// elimination tree and column counts of its analysis on patterns small enough to work out by hand.
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <canyon/linear/block_cholesky.hpp>

using namespace canyon;

namespace {

// A symmetric positive-definite matrix with the given variable sizes and couplings, as the upper
// triangle in CSC (rows sorted, diagonal last, as NormalEquations lays it out) and as a dense copy.
struct TestMatrix {
  int n = 0;
  std::vector<int> colptr, rowidx;
  std::vector<double> values;
  Eigen::MatrixXd dense;
  SymmetricCsc csc() const { return {n, colptr.data(), rowidx.data(), values.data()}; }
};

TestMatrix make_matrix(const std::vector<int>& dims, const std::vector<std::pair<int, int>>& couplings,
                       unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N01;
  std::vector<int> start(dims.size() + 1, 0);
  for (std::size_t v = 0; v < dims.size(); ++v) start[v + 1] = start[v] + dims[v];
  const int n = start.back();
  // H = Σ Jᵀ J over random "factors" on each coupling and a prior per variable: SPD by construction.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> pattern =
      Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, false);
  auto add_factor = [&](std::vector<int> vars) {
    int width = 0;
    for (int v : vars) width += dims[v];
    Eigen::MatrixXd J(width + 1, width);
    for (int k = 0; k < J.size(); ++k) J(k) = N01(rng);
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    int r = 0;
    for (int a : vars) {
      int c = 0;
      for (int b : vars) {
        H.block(start[a], start[b], dims[a], dims[b]) += JtJ.block(r, c, dims[a], dims[b]);
        pattern.block(start[a], start[b], dims[a], dims[b]).setConstant(true);
        c += dims[b];
      }
      r += dims[a];
    }
  };
  for (int v = 0; v < static_cast<int>(dims.size()); ++v) add_factor({v});
  for (const auto& c : couplings) add_factor({c.first, c.second});
  TestMatrix m;
  m.n = n;
  m.dense = H;
  m.colptr.push_back(0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= j; ++i)
      if (pattern(i, j)) {
        m.rowidx.push_back(i);
        m.values.push_back(H(i, j));
      }
    m.colptr.push_back(static_cast<int>(m.rowidx.size()));
  }
  return m;
}

// Solves with the backend and returns max |x − x_dense| / max |x_dense|.
double solve_error(BlockCholeskySolver& s, const TestMatrix& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N01;
  Eigen::VectorXd b(m.n);
  for (int k = 0; k < m.n; ++k) b[k] = N01(rng);
  const Eigen::VectorXd ref = m.dense.llt().solve(b);
  Eigen::VectorXd x(m.n);
  s.solve(b.data(), x.data());
  return (x - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

std::vector<std::pair<int, int>> chain(int nv, int step) {
  std::vector<std::pair<int, int>> c;
  for (int v = step; v < nv; ++v) c.emplace_back(v - step, v);
  return c;
}

}  // namespace

TEST(BlockCholesky, MatchesDenseOnSeveralStructures) {
  std::mt19937 rng(3);
  std::vector<int> mixed;  // an epoch of the GNSS state: 3, 3, 1, 1, 1
  for (int e = 0; e < 40; ++e)
    for (int d : {3, 3, 1, 1, 1}) mixed.push_back(d);
  std::vector<std::pair<int, int>> epochs;  // within an epoch all coupled, between epochs P-V-clocks
  for (int e = 0; e < 40; ++e) {
    for (int a = 0; a < 5; ++a)
      for (int b = a + 1; b < 5; ++b) epochs.emplace_back(5 * e + a, 5 * e + b);
    if (e > 0)
      for (int a = 0; a < 5; ++a) epochs.emplace_back(5 * (e - 1) + a, 5 * e + a);
  }
  std::vector<std::pair<int, int>> random_pairs;
  std::uniform_int_distribution<int> V(0, 59);
  for (int k = 0; k < 80; ++k) {
    const int a = V(rng), b = V(rng);
    if (a != b) random_pairs.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::vector<std::pair<int, int>> all_pairs;
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b) all_pairs.emplace_back(a, b);
  struct Case {
    const char* name;
    std::vector<int> dims;
    std::vector<std::pair<int, int>> couplings;
  };
  const std::vector<Case> cases{
      {"gnss epochs", mixed, epochs},
      {"chain of 3-D points", std::vector<int>(50, 3), chain(50, 1)},
      {"chain with skips", std::vector<int>(50, 2), [] {
         auto c = chain(50, 1);
         for (auto p : chain(50, 7)) c.push_back(p);
         return c;
       }()},
      {"random couplings", std::vector<int>(60, 2), random_pairs},
      {"dense", std::vector<int>(8, 4), all_pairs},
      {"uncoupled scalars", std::vector<int>(20, 1), {}},
  };
  for (const auto& c : cases)
    for (double zeros : {0.0, 0.1, 0.5}) {
      const TestMatrix m = make_matrix(c.dims, c.couplings, 11);
      BlockCholeskySolver s(Ordering::Natural);
      s.max_zero_fraction = zeros;
      s.analyze(m.csc());
      ASSERT_GT(s.num_supernodes(), 0);
      for (int round = 0; round < 2; ++round) {  // a second factorisation reuses the storage
        const auto st = s.factorize(m.csc());
        ASSERT_TRUE(st.ok) << c.name;
        // Dense LLT of a well-conditioned random SPD matrix: both solutions agree to ~1e-13.
        EXPECT_LT(solve_error(s, m, 5 + round), 1e-10) << c.name << ", zero fraction " << zeros;
      }
      if (zeros == 0.0) {
        const Eigen::MatrixXd L = m.dense.llt().matrixL();
        long nnz = 0;
        for (int j = 0; j < m.n; ++j)
          for (int i = j; i < m.n; ++i) nnz += std::abs(L(i, j)) > 1e-14 * L.cwiseAbs().maxCoeff();
        // Without amalgamation the factor stores exactly the structural non-zeros (random values
        // give no numerical cancellation).
        EXPECT_EQ(s.factor_nnz(), nnz) << c.name;
      }
    }
}

TEST(BlockCholesky, ReportsEveryUndeterminedColumnInOneFactorisation) {
  // A chain of 2-D variables where variables 3 and 7 are touched by nothing: zero rows/columns
  // (kept in the pattern with a zero diagonal, as a factor with a zero Jacobian gives).
  TestMatrix m = make_matrix(std::vector<int>(10, 2), chain(10, 1), 4);
  for (int j = 0; j < m.n; ++j)
    for (int p = m.colptr[j]; p < m.colptr[j + 1]; ++p) {
      const int i = m.rowidx[p];
      if (i / 2 == 3 || i / 2 == 7 || j / 2 == 3 || j / 2 == 7) m.values[p] = 0.0;
    }
  BlockCholeskySolver s(Ordering::BlockAmd);
  s.analyze(m.csc());
  const auto st = s.factorize(m.csc());
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.deficient_columns, (std::vector<int>{6, 7, 14, 15}));
}

TEST(BlockCholesky, RefusesOrderingsItDoesNotApply) {
  EXPECT_THROW((void)BlockCholeskySolver(Ordering::Amd), Error);
  EXPECT_THROW((void)BlockCholeskySolver(Ordering::Metis), Error);
  EXPECT_NO_THROW((void)BlockCholeskySolver(Ordering::BlockAmd));
  EXPECT_NO_THROW((void)BlockCholeskySolver(Ordering::Natural));
}

TEST(BlockCholesky, EmptyMatrixAndMissingDiagonal) {
  BlockCholeskySolver s(Ordering::Natural);
  const int colptr0[1] = {0};
  s.analyze(SymmetricCsc{0, colptr0, nullptr, nullptr});
  EXPECT_EQ(s.num_supernodes(), 0);
  EXPECT_TRUE(s.factorize(SymmetricCsc{0, colptr0, nullptr, nullptr}).ok);
  // 2 × 2 with H(0, 1) but no H(1, 1): refused by name, not read out of bounds.
  const int colptr[3] = {0, 1, 2};
  const int rowidx[2] = {0, 0};
  const double values[2] = {4.0, 1.0};
  try {
    s.analyze(SymmetricCsc{2, colptr, rowidx, values});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("column 1"), std::string::npos) << e.what();
  }
}

TEST(BlockCholesky, EliminationTreeAndColumnCountsOfSmallPatterns) {
  // Upper CSC of a 3 × 3 pattern with H(0, 1) and H(0, 2) but no H(1, 2): eliminating column 0
  // fills L(2, 1), so the tree is the chain 0 → 1 → 2 and the column counts are 3, 2, 1.
  const int colptr[4] = {0, 1, 3, 5};
  const int rowidx[5] = {0, 0, 1, 0, 2};
  const SymmetricCsc fill{3, colptr, rowidx, nullptr};
  EXPECT_EQ(detail::elimination_tree(fill), (std::vector<int>{1, 2, -1}));
  std::vector<int> mark(3, -1);
  EXPECT_EQ(detail::column_counts(fill, detail::elimination_tree(fill), mark), (std::vector<int>{3, 2, 1}));
  // An arrow (every column coupled to the last only): a star with the last column as root, no fill.
  const int acolptr[5] = {0, 1, 2, 3, 7};
  const int arowidx[7] = {0, 1, 2, 0, 1, 2, 3};
  const SymmetricCsc arrow{4, acolptr, arowidx, nullptr};
  EXPECT_EQ(detail::elimination_tree(arrow), (std::vector<int>{3, 3, 3, -1}));
  std::vector<int> amark(4, -1);
  EXPECT_EQ(detail::column_counts(arrow, detail::elimination_tree(arrow), amark), (std::vector<int>{2, 2, 2, 1}));
}
