// SPDX-License-Identifier: MIT
// The typed Jacobian suite: every type of TestedFactorTypes (factor_traits.hpp: the paper's factors
// as factors.hpp lists them, core's priors and between factors, the autodiff base) checked against
// central differences at random points, bare and wrapped in each robust kernel; and a scan of
// include/canyon that fails when a factor class declared there is not in the list.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "factor_testing.hpp"
#include "factor_traits.hpp"

using namespace canyon;
using namespace canyon::testing;

namespace {

constexpr int kPoints = 8;               // random instances and points per type and kernel
constexpr std::uint32_t kSeed = 2321u;  // fixed: a failure reproduces

template <class L>
struct GTestTypes;
template <class... Fs>
struct GTestTypes<FactorTypeList<Fs...>> {
  using type = ::testing::Types<Fs...>;
};

struct FactorLabel {
  template <class F>
  static std::string GetName(int) {
    return FactorTraits<F>::label();
  }
};

std::vector<const double*> pointers(const std::vector<Eigen::VectorXd>& x) {
  std::vector<const double*> p;
  for (const auto& v : x) p.push_back(v.data());
  return p;
}

/// Whitened error and the whitened Jacobian blocks side by side, of a fixed-size or dynamic factor.
struct Linearisation {
  Eigen::VectorXd e;
  Eigen::MatrixXd J;
};
template <class F>
Linearisation linearise(const F& f, const std::vector<Eigen::VectorXd>& x) {
  const std::vector<const double*> p = pointers(x);
  if constexpr (is_dynamic_factor_v<F>) {
    Linearisation l{Eigen::VectorXd(f.residual_dim()), Eigen::MatrixXd(f.residual_dim(), f.total_dim())};
    f.linearize(p.data(), l.e.data(), l.J.data());
    return l;
  } else {
    typename F::Residual e;
    jacobian_tuple_t<F> J;
    f.linearize(p.data(), e, J);
    int cols = 0;
    for (const auto& v : x) cols += static_cast<int>(v.size());
    Linearisation l{e, Eigen::MatrixXd(F::residual_dim, cols)};
    int col = 0;
    canyon::detail::static_for<F::arity>([&](auto I) {
      const auto& block = std::get<decltype(I)::value>(J);
      // element by element: GCC 12 warns (-Warray-bounds) about Eigen's packet path for 1 × 1 blocks
      for (Eigen::Index c = 0; c < block.cols(); ++c)
        for (Eigen::Index r = 0; r < block.rows(); ++r) l.J(r, col + c) = block(r, c);
      col += static_cast<int>(block.cols());
    });
    return l;
  }
}
/// The whitened error at x through the path cost() takes (no Jacobians): for a residual formed at
/// 2e7 m the two paths may differ in the last bit.
template <class F>
Eigen::VectorXd whitened_at(const F& f, const std::vector<Eigen::VectorXd>& x) {
  const std::vector<const double*> p = pointers(x);
  if constexpr (is_dynamic_factor_v<F>) {
    Eigen::VectorXd e(f.residual_dim());
    f.whitened_error(p.data(), e.data());
    return e;
  } else {
    return f.whitened_error(p.data());
  }
}
/// The factor's cost ½ρ(‖W e‖²) at x.
template <class F>
double cost_at(const F& f, const std::vector<Eigen::VectorXd>& x) {
  const std::vector<const double*> p = pointers(x);
  if constexpr (is_dynamic_factor_v<F>) {
    Eigen::VectorXd e(f.residual_dim());
    return f.cost(p.data(), e.data());
  } else {
    return f.cost(p.data());
  }
}

/// The gradient of the cost c = ½ρ(s), s = ‖e‖² (e whitened), is w·Jᵀe with w = ρ'(s), the IRLS
/// weight optimisers apply (core/robust_kernel.hpp); `weights` gives w (the factor's own kernel, or a
/// wrong one to show the check fails). Checked against central differences of the cost with the
/// step of component k h_k = 1e-3 / max_r |J_rk|, so the whitened residual moves by at most 1e-3.
/// Rounding of the residual (≤ 1e-8 whitened, factor_traits.hpp) costs w·|e|·1e-8 / (2e-3/|J|) =
/// 5e-6 of w·|J|·|e|, and the divisor is the step actually taken (x ± h are rounded): tolerance
/// 1e-4 of the largest component. Truncation, h²/6·|c'''|, is largest where the weight changes
/// fastest, next to Tukey's cutoff (w → 0 within one step, c''' ~ |e|/k²): ~1e-7 of the unweighted
/// gradient |Jᵀe|, so 1e-6·max|Jᵀe| is added.
template <class F>
::testing::AssertionResult cost_gradient_matches(const F& f, const std::vector<Eigen::VectorXd>& x,
                                                 const RobustKernel& weights) {
  const Linearisation l = linearise(f, x);
  const Eigen::VectorXd unweighted = l.J.transpose() * l.e;
  const Eigen::VectorXd analytic = weights.weight(l.e.squaredNorm()) * unweighted;
  Eigen::VectorXd numeric(analytic.size());
  int col = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (Eigen::Index k = 0; k < x[i].size(); ++k, ++col) {
      const double jmax = l.J.col(col).cwiseAbs().maxCoeff();
      const double h = jmax > 0.0 ? 1e-3 / jmax : 1.0;
      std::vector<Eigen::VectorXd> xp = x, xm = x;
      xp[i][k] += h;
      xm[i][k] -= h;
      numeric[col] = (cost_at(f, xp) - cost_at(f, xm)) / (xp[i][k] - xm[i][k]);
    }
  }
  const double scale = std::max(analytic.cwiseAbs().maxCoeff(), numeric.cwiseAbs().maxCoeff());
  const double err = (analytic - numeric).cwiseAbs().maxCoeff();
  if (err <= 1e-4 * scale + 1e-6 * unweighted.cwiseAbs().maxCoeff() + 1e-12) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "cost gradient off by " << err << " (scale " << scale << ", s "
                                       << l.e.squaredNorm() << ")\nanalytic: " << analytic.transpose()
                                       << "\nnumeric:  " << numeric.transpose();
}

const std::vector<RobustKernel>& all_kernels() {
  static const std::vector<RobustKernel> k{RobustKernel::huber(1.345), RobustKernel::cauchy(2.3849),
                                           RobustKernel::geman_mcclure(1.0), RobustKernel::tukey(4.6851),
                                           RobustKernel::dcs(1.0)};
  return k;
}

}  // namespace

// At namespace scope: gtest derives each test from the fixture, which then must not be internal.
template <class F>
class EveryFactor : public ::testing::Test {};
TYPED_TEST_SUITE(EveryFactor, GTestTypes<TestedFactorTypes>::type, FactorLabel);

TYPED_TEST(EveryFactor, JacobiansMatchCentralDifferences) {
  using Traits = FactorTraits<TypeParam>;
  Rng rng(kSeed);
  for (int n = 0; n < kPoints; ++n) {
    const TypeParam f = Traits::make(rng, RobustKernel{});
    const std::vector<Eigen::VectorXd> x = Traits::point(rng);
    EXPECT_TRUE(jacobians_match(f, x, Traits::check())) << Traits::label() << ", draw " << n;
  }
}

// A kernel scales the factor's rows by √w at assembly; the factor's own whitened error and Jacobians
// stay those of the bare factor, and its cost is ½ρ of their squared norm with the gradient above.
TYPED_TEST(EveryFactor, RobustKernelsKeepTheLinearisationAndGiveTheCostGradient) {
  using Traits = FactorTraits<TypeParam>;
  Rng rng(kSeed + 1);
  for (const RobustKernel& kernel : all_kernels()) {
    for (int n = 0; n < kPoints; ++n) {
      const TypeParam f = Traits::make(rng, kernel);
      const std::vector<Eigen::VectorXd> x = Traits::point(rng);
      TypeParam bare = f;
      bare.set_kernel(RobustKernel{});
      const Linearisation lk = linearise(f, x), lb = linearise(bare, x);
      EXPECT_EQ(lk.e, lb.e);
      EXPECT_EQ(lk.J, lb.J);
      EXPECT_EQ(cost_at(f, x), 0.5 * kernel.rho(whitened_at(bare, x).squaredNorm()));
      EXPECT_TRUE(cost_gradient_matches(f, x, kernel)) << Traits::label() << ", " << kernel_name(kernel.kind())
                                                       << ", draw " << n;
    }
  }
}

TEST(FactorList, CostGradientCheckDetectsAWrongWeight) {
  // An outlier (s ≫ k²) under Cauchy: w ≈ k²/s, so the bare weight 1 is far off.
  const PdrFactor f(position_key(0), position_key(1), Eigen::Vector3d(1, 0, 0), NoiseModel<3>::isotropic(0.1),
                    RobustKernel::cauchy(1.0));
  const std::vector<Eigen::VectorXd> x{nominal_receiver(), Eigen::VectorXd(nominal_receiver() + Eigen::Vector3d(3, 0, 0))};
  EXPECT_TRUE(cost_gradient_matches(f, x, f.kernel()));
  EXPECT_FALSE(cost_gradient_matches(f, x, RobustKernel{}));
}

// ---- every factor class in the headers is in the suite ------------------------------------------

namespace {

/// Names of the factor classes declared in `text`: `class|struct Name [final] : [public]
/// [canyon::]Factor<...> | DynamicFactor | BetweenFactor<...> | AutoDiffFactor<...>`, comments
/// removed first (a doc comment's example is not a declaration). A declaration with the factor base
/// after another base is not matched; none exists.
std::set<std::string> factor_classes_in(const std::string& text) {
  static const std::regex comment(R"(//[^\n]*)");
  static const std::regex decl(
      R"(\b(?:class|struct)\s+(\w+)\s+(?:final\s+)?:\s*(?:public\s+)?(?:::)?(?:canyon::)?)"
      R"((?:Factor<|DynamicFactor\b|BetweenFactor<|AutoDiffFactor<))");
  const std::string code = std::regex_replace(text, comment, "");
  std::set<std::string> names;
  for (auto it = std::sregex_iterator(code.begin(), code.end(), decl); it != std::sregex_iterator(); ++it)
    names.insert((*it)[1].str());
  return names;
}

std::set<std::string> factor_classes_under(const std::filesystem::path& root) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".hpp") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::set<std::string> found = factor_classes_in(text);
    names.insert(found.begin(), found.end());
  }
  return names;
}

template <class L>
std::set<std::string> name_set(L list) {
  const std::vector<std::string> v = tested_names(list);
  return {v.begin(), v.end()};
}

}  // namespace

TEST(FactorList, ScanFindsDeclarationsNotComments) {
  const std::string text =
      "/// struct Example : canyon::AutoDiffFactor<Example, 1, X> {\n"
      "template <class V>\nclass A final\n    : public Factor<A<V>, 1, V> {};\n"
      "struct B : canyon::AutoDiffFactor<B, 1, X> {};\n"
      "class C : public DynamicFactorTag {};\n"
      "class D final : public BetweenFactor<Position> {};\n"
      "class E final : public DynamicFactor {};\n"
      "class F : public FactorStoreBase {};\n";
  EXPECT_EQ(factor_classes_in(text), (std::set<std::string>{"A", "B", "D", "E"}));
}

TEST(FactorList, EveryFactorClassInTheHeadersIsTested) {
  const std::filesystem::path include_dir = CANYON_INCLUDE_DIR;
  const std::set<std::string> declared = factor_classes_under(include_dir / "canyon");
  const std::set<std::string> tested = name_set(TestedFactorTypes{});
  for (const std::string& name : declared)
    EXPECT_EQ(tested.count(name), 1u) << name << " is a factor class in include/canyon without a FactorTraits entry in "
                                      << "TestedFactorTypes (tests/factors/factor_traits.hpp)";
  for (const std::string& name : tested)
    EXPECT_EQ(declared.count(name), 1u) << name << " is tested but the header scan did not find its declaration";
  // factors/ is the paper's layer: each of its classes is in factors.hpp's PaperFactorTypes.
  const std::set<std::string> paper = name_set(PaperFactorTypes{});
  for (const std::string& name : factor_classes_under(include_dir / "canyon" / "factors"))
    EXPECT_EQ(paper.count(name), 1u) << name << " is declared in factors/ but missing from canyon::PaperFactorTypes";
  EXPECT_GE(declared.size(), PaperFactorTypes::size);
}
