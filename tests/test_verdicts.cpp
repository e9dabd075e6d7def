// phase_difference (cmfm/modal/phase_difference.hpp) on a mode whose eigenproblem overflowed: a
// numerical failure, never NaN as a result nor "a sensor does not see this mode" (follow-up of
// issue 13).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>

#include "cmfm/error.hpp"
#include "cmfm/modal/phase_difference.hpp"

namespace {

TEST(VerdictsPhaseDifference, NonFiniteModeIsANumericalFailure) {
  cmfm::CoriolisMode mode;
  mode.eigenvalue = std::complex<double>(0, 10);
  mode.shape =
      Eigen::VectorXcd::Constant(2, std::complex<double>(std::numeric_limits<double>::quiet_NaN(), 0));
  Eigen::RowVectorXd first(2), second(2);
  first << 1, 0;
  second << 0, 1;
  EXPECT_THROW(cmfm::phase_difference(mode, first, second, 1.0), cmfm::NumericalError);
  // The same mode with a finite shape is a result: the check above is the NaN's, not the mode's.
  mode.shape << std::complex<double>(1, 0.01), std::complex<double>(1, -0.01);
  EXPECT_TRUE(std::isfinite(cmfm::phase_difference(mode, first, second, 1.0).exact));
}

}  // namespace
