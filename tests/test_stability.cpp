// classify_spectrum (cmfm/modal/stability.hpp) on spectra whose verdict is known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "cmfm/error.hpp"
#include "cmfm/modal/flow_sweep.hpp"
#include "cmfm/modal/stability.hpp"

namespace {

using Complex = std::complex<double>;

TEST(StabilityClassify, FindsDivergenceAndFlutterAndSortsByGrowthRate) {
  // Damped pair, a real root (divergence), a growing pair (flutter) and an undamped pair with a
  // round-off real part 1e-14 (below 1e-9 max |s| = 1e-8: stable).
  Eigen::VectorXcd spectrum(7);
  spectrum << Complex(-1, 10), Complex(-1, -10), Complex(2, 0), Complex(0.5, 3), Complex(0.5, -3),
      Complex(1e-14, 5), Complex(1e-14, -5);
  const cmfm::Stability s = cmfm::classify_spectrum(spectrum);
  EXPECT_FALSE(s.stable);
  EXPECT_EQ(s.eigenvalue_count, 7);
  EXPECT_DOUBLE_EQ(s.max_growth_rate, 2.0);
  ASSERT_EQ(s.unstable.size(), 2u);  // one per conjugate pair
  EXPECT_EQ(s.unstable[0].kind, cmfm::UnstableEigenvalue::Kind::divergence);
  EXPECT_DOUBLE_EQ(s.unstable[0].growth_rate(), 2.0);
  EXPECT_EQ(s.unstable[1].kind, cmfm::UnstableEigenvalue::Kind::flutter);
  EXPECT_DOUBLE_EQ(s.unstable[1].eigenvalue.imag(), 3.0);  // the member with Im s >= 0
  EXPECT_DOUBLE_EQ(s.unstable[1].frequency_hz(), 3.0 / (2 * M_PI));
}

TEST(StabilityClassify, UndampedSpectrumIsStable) {
  Eigen::VectorXcd spectrum(4);
  spectrum << Complex(0, 1), Complex(0, -1), Complex(-1e-12, 100), Complex(-1e-12, -100);
  const cmfm::Stability s = cmfm::classify_spectrum(spectrum);
  EXPECT_TRUE(s.stable);
  EXPECT_TRUE(s.unstable.empty());
}

TEST(StabilityClassify, RejectsBadTolerancesAndSpectra) {
  Eigen::VectorXcd spectrum(1);
  spectrum << Complex(0, 1);
  EXPECT_THROW(cmfm::classify_spectrum(spectrum, 0.0), cmfm::InputError);
  EXPECT_THROW(cmfm::classify_spectrum(spectrum, -1.0), cmfm::InputError);
  EXPECT_THROW(cmfm::classify_spectrum(Eigen::VectorXcd()), cmfm::InputError);
  spectrum << Complex(NAN, 1);
  EXPECT_THROW(cmfm::classify_spectrum(spectrum), cmfm::InputError);
}

// A two-DOF conservative gyroscopic system in closed form: M = I, K = diag(1, 4), N2 = -I,
// C1 = [0 2; -2 0]. Its characteristic polynomial is s^4 + a s^2 + b with a = k1 + k2 + 4 Phi^2,
// b = k1 k2, k_i = K_ii - Phi^2: stable iff b > 0 (a > 0 and a^2 - 4b = 9 + 40 Phi^2 > 0 always).
// So it diverges at Phi = 1 (k1 = 0) and is held stable again by the gyroscopic term from Phi = 2
// (k2 = 0): a window 1 < Phi < 2.
cmfm::ReducedModel gyroscopic_window() {
  cmfm::ReducedModel reduced;
  reduced.basis = Eigen::MatrixXd::Identity(2, 2);
  reduced.stiffness = Eigen::Vector2d(1.0, 4.0).asDiagonal();
  reduced.damping = Eigen::MatrixXd::Zero(2, 2);
  reduced.coriolis = (Eigen::MatrixXd(2, 2) << 0.0, 2.0, -2.0, 0.0).finished();
  reduced.flow_stiffness = -Eigen::MatrixXd::Identity(2, 2);
  reduced.pressure_stiffness = Eigen::MatrixXd::Zero(2, 2);
  reduced.casing_inertia = Eigen::MatrixXd::Zero(2, 6);
  reduced.casing_coriolis = Eigen::MatrixXd::Zero(2, 6);
  return reduced;
}

cmfm::SweepOptions two_modes() {
  cmfm::SweepOptions options;
  options.modes.count = 2;
  return options;
}

TEST(StabilityGyroscopic, GrowthRateMatchesTheClosedForm) {
  const cmfm::ReducedModel reduced = gyroscopic_window();
  // Phi = 1.5: k1 = -1.25, k2 = 1.75, s^2 = (-a + sqrt(a^2 - 4b)) / 2 > 0.
  const double phi = 1.5, k1 = 1 - phi * phi, k2 = 4 - phi * phi, a = k1 + k2 + 4 * phi * phi, b = k1 * k2;
  const double expected = std::sqrt((-a + std::sqrt(a * a - 4 * b)) / 2);
  const cmfm::Stability s = cmfm::assess_stability(reduced, {phi, 0.0});
  ASSERT_EQ(s.unstable.size(), 1u);
  EXPECT_EQ(s.unstable[0].kind, cmfm::UnstableEigenvalue::Kind::divergence);
  // A dense eigensolve of a 4 x 4 companion: round-off of 1e-15 |s|_max; 1e-12 relative.
  EXPECT_NEAR(s.unstable[0].growth_rate(), expected, 1e-12 * expected);
  EXPECT_EQ(cmfm::negative_stiffness_count(reduced, {phi, 0.0}), 1);
  EXPECT_TRUE(cmfm::assess_stability(reduced, {2.1, 0.0}).stable);
  EXPECT_EQ(cmfm::negative_stiffness_count(reduced, {2.1, 0.0}), 2);
}

TEST(StabilityGyroscopic, TwoStepSweepFindsTheWindowInside) {
  const cmfm::FlowSweep sweep = cmfm::sweep_flow(gyroscopic_window(), {0.0, 2.1}, 0.0, two_modes());
  ASSERT_EQ(sweep.steps.size(), 2u);
  EXPECT_TRUE(sweep.steps[0].stable);
  EXPECT_TRUE(sweep.steps[1].stable);
  ASSERT_TRUE(sweep.critical.has_value());
  EXPECT_TRUE(sweep.critical->inside_step);
  EXPECT_FALSE(sweep.critical->starts_unstable);
  EXPECT_EQ(sweep.critical->kind, cmfm::CriticalFlow::Kind::divergence);
  // Bisected to 1e-9 relative (SweepOptions); the closed form is Phi = 1. The verdict's threshold
  // (Re s > 1e-9 max |s|, max |s| ~ 4) is crossed at Phi - 1 ~ 1e-17, as the growth goes as
  // sqrt(Phi - 1): the bracket's width is the error. 1e-8 is ten times it.
  EXPECT_NEAR(sweep.critical->mass_flow, 1.0, 1e-8);
}

TEST(StabilityGyroscopic, SweepStartingInsideTheWindowSaysSo) {
  const cmfm::FlowSweep sweep = cmfm::sweep_flow(gyroscopic_window(), {1.5, 1.8}, 0.0, two_modes());
  ASSERT_TRUE(sweep.critical.has_value());
  EXPECT_TRUE(sweep.critical->starts_unstable);
  EXPECT_FALSE(sweep.critical->inside_step);
  EXPECT_EQ(sweep.critical->mass_flow, 1.5);
  EXPECT_EQ(sweep.critical->bisection_steps, 0);
  ASSERT_EQ(sweep.steps[0].unstable.size(), 1u);
}

}  // namespace
