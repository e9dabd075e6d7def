// classify_spectrum (cmfm/stability.hpp) on spectra whose verdict is known by construction.
#include <gtest/gtest.h>

#include <complex>

#include "cmfm/error.hpp"
#include "cmfm/stability.hpp"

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

}  // namespace
