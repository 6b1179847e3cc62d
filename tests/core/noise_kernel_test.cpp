// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <ostream>
#include <string>

#include <canyon/core/noise_model.hpp>
#include <canyon/core/robust_kernel.hpp>

using namespace canyon;

TEST(NoiseModel, WhiteningMatchesInformation) {
  Eigen::Matrix3d S;
  S << 4.0, 1.2, -0.3, 1.2, 2.0, 0.4, -0.3, 0.4, 1.0;
  const auto n = NoiseModel<3>::covariance(S);
  const Eigen::Matrix3d W = n.sqrt_information();
  EXPECT_TRUE((W.transpose() * W).isApprox(S.inverse(), 1e-12));
  EXPECT_TRUE(W.isUpperTriangular(1e-15));
  const Eigen::Vector3d r(0.3, -1.0, 2.0);
  EXPECT_NEAR(n.whiten(r).squaredNorm(), r.dot(S.inverse() * r), 1e-12);
  EXPECT_TRUE(n.covariance_matrix().isApprox(S, 1e-12));

  const auto d = NoiseModel<3>::diagonal(Eigen::Vector3d(0.5, 2.0, 4.0));
  EXPECT_TRUE(d.whiten(r).isApprox(Eigen::Vector3d(0.6, -0.5, 0.5), 1e-15));
  const auto iso = NoiseModel<3>::isotropic(2.0);
  EXPECT_TRUE(iso.whiten(r).isApprox(r / 2.0, 1e-15));
  const auto inf = NoiseModel<3>::information(S.inverse());
  EXPECT_TRUE(inf.sqrt_information().isApprox(W, 1e-9));
}

TEST(NoiseModel, RejectsBadSigmas) {
  EXPECT_THROW(NoiseModel<1>::isotropic(0.0), Error);
  EXPECT_THROW(NoiseModel<1>::isotropic(-1.0), Error);
  EXPECT_THROW(NoiseModel<1>::isotropic(NAN), Error);
  EXPECT_THROW(NoiseModel<2>::diagonal(Eigen::Vector2d(1.0, 0.0)), Error);
  Eigen::Matrix2d notpd;
  notpd << 1, 2, 2, 1;
  EXPECT_THROW(NoiseModel<2>::covariance(notpd), Error);
  Eigen::Matrix2d asym;
  asym << 1, 0.1, 0.2, 1;
  EXPECT_THROW(NoiseModel<2>::covariance(asym), Error);
}

namespace canyon {
// gtest prints a parameter through PrintTo (found by ADL); without one it prints the object's bytes,
// padding included, and the test names ctest registers would change from build to build.
inline void PrintTo(const RobustKernel& k, std::ostream* os) { *os << kernel_name(k.kind()) << ":" << k.parameter(); }
}  // namespace canyon

class KernelTest : public ::testing::TestWithParam<RobustKernel> {};

// w(s) = ρ'(s): the IRLS weights are the derivative of the cost the optimiser reports.
TEST_P(KernelTest, WeightIsDerivativeOfRho) {
  const RobustKernel k = GetParam();
  for (double s : {1e-4, 0.1, 0.5, 0.99, 1.7, 3.0, 10.0, 40.0, 1e3}) {
    const double h = 1e-6 * s;
    const double numeric = (k.rho(s + h) - k.rho(s - h)) / (2 * h);
    EXPECT_NEAR(k.weight(s), numeric, 1e-6 * std::max(1.0, numeric)) << kernel_name(k.kind()) << " s=" << s;
    EXPECT_GE(k.weight(s), 0.0);
    EXPECT_LE(k.weight(s), 1.0 + 1e-15);
  }
  // Inliers: ρ(s) ≈ s near zero.
  EXPECT_NEAR(k.rho(1e-8), 1e-8, 1e-12);
  EXPECT_NEAR(k.weight(1e-8), 1.0, 1e-6);
}

// Redescending kernels give gross outliers (almost) no weight; Huber gives them k/|e|.
TEST_P(KernelTest, OutliersAreDownWeighted) {
  const RobustKernel k = GetParam();
  const double s = 1e4;  // a 100-sigma outlier
  switch (k.kind()) {
    case KernelKind::None: EXPECT_EQ(k.weight(s), 1.0); break;
    case KernelKind::Huber: EXPECT_NEAR(k.weight(s), k.parameter() / 100.0, 1e-12); break;
    case KernelKind::Tukey: EXPECT_EQ(k.weight(s), 0.0); break;
    default: EXPECT_LT(k.weight(s), 1e-3) << kernel_name(k.kind());
  }
}

INSTANTIATE_TEST_SUITE_P(AllKernels, KernelTest,
                         ::testing::Values(RobustKernel::none(), RobustKernel::huber(1.345), RobustKernel::cauchy(2.3849),
                                           RobustKernel::geman_mcclure(1.0), RobustKernel::tukey(4.6851),
                                           RobustKernel::dcs(1.0)),
                         // named by kernel: the default name prints the parameter's bytes, padding included
                         [](const ::testing::TestParamInfo<RobustKernel>& info) {
                           std::string name = kernel_name(info.param.kind());
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(RobustKernel, DcsIsSwitchableConstraintsClosedForm) {
  // DCS scales the information by s_c² with s_c = min(1, 2Φ/(Φ+χ²)) (Agarwal et al. 2013, eq. 13).
  const double phi = 2.0;
  const auto k = RobustKernel::dcs(std::sqrt(phi));
  for (double chi2 : {0.5, 2.0, 5.0, 50.0}) {
    const double sc = std::min(1.0, 2 * phi / (phi + chi2));
    EXPECT_NEAR(k.weight(chi2), sc * sc, 1e-14);
  }
}

TEST(RobustKernel, ParseAndErrors) {
  EXPECT_EQ(RobustKernel::parse("huber:2.5").kind(), KernelKind::Huber);
  EXPECT_DOUBLE_EQ(RobustKernel::parse("huber:2.5").parameter(), 2.5);
  EXPECT_DOUBLE_EQ(RobustKernel::parse("cauchy").parameter(), 2.3849);
  EXPECT_EQ(RobustKernel::parse("none").kind(), KernelKind::None);
  EXPECT_THROW(RobustKernel::parse("fancy:1"), Error);
  EXPECT_THROW(RobustKernel::parse("huber:x"), Error);
  EXPECT_THROW(RobustKernel::huber(0.0), Error);
  EXPECT_THROW(RobustKernel::tukey(-1.0), Error);
}
