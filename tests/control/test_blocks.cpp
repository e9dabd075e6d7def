// The control blocks against closed forms, hand-computed thesis numbers and scipy.
#include <gtest/gtest.h>

#include "control_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "cmfm/control/blocks.hpp"
#include "cmfm/control/lti.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {
namespace {

using Complex = std::complex<double>;

using testing::polynomial;

Complex value_at(const TransferFunction& transfer_function, Complex s) {
  return polynomial(transfer_function.numerator(), s) / polynomial(transfer_function.denominator(), s);
}

Complex s_of(double frequency_hz) {
  return Complex(0.0, 2 * M_PI * frequency_hz);
}

Complex response(const TransferFunction& transfer_function, double frequency_hz) {
  return value_at(transfer_function, s_of(frequency_hz));
}

double degrees(Complex value) {
  return std::arg(value) * 180.0 / M_PI;
}

using testing::input_error_of;

#define EXPECT_INPUT_ERROR(action, fragment) \
  EXPECT_NE(input_error_of([&] { action; }).find(fragment), std::string::npos) << #action

// Relative comparison of coefficient lists.
void expect_coefficients(const std::vector<double>& actual, const std::vector<double>& expected,
                         double relative_tolerance) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR(actual[k], expected[k], relative_tolerance * std::abs(expected[k])) << "coefficient " << k;
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Round-off of a few operations on O(1) numbers: the closed forms below are evaluated with at most
// tens of flops on well-scaled values, so 1e-12 relative leaves 1e4 ulps of margin.
constexpr double kRoundOff = 1e-12;

TEST(ControlBlocks, ProductMultipliesAndCancelsCommonIntegrators) {
  const TransferFunction first({1.0, 1.0}, {1.0, 2.0}), second({1.0, 3.0}, {1.0, 1.0, 1.0});
  const TransferFunction both = product(first, second);
  expect_coefficients(both.numerator(), {1.0, 4.0, 3.0}, 0.0);
  expect_coefficients(both.denominator(), {1.0, 3.0, 3.0, 2.0}, 0.0);
  // (2 / s) * (s^2 / (s^2 + s + 4)): the s cancels, 2 s / (s^2 + s + 4) remains.
  const TransferFunction cancelled =
      product(TransferFunction({2.0}, {1.0, 0.0}), TransferFunction({1.0, 0.0, 0.0}, {1.0, 1.0, 4.0}));
  expect_coefficients(cancelled.numerator(), {2.0, 0.0}, 0.0);
  expect_coefficients(cancelled.denominator(), {1.0, 1.0, 4.0}, 0.0);
}

TEST(ControlBlocks, SecondOrderFiltersAgainstClosedForms) {
  // Eq. 3.18: H2 at wr = 87 Hz with zeta_r = 0.07 peaks at 1 / (2 zeta) = 7.14 (17.1 dB, the
  // thesis' "17 dB"), -90 deg; H1 at its corner has the same magnitude at +90 deg.
  const TransferFunction low = second_order_low_pass(87.0, 0.07);
  const Complex at_peak = response(low, 87.0);
  EXPECT_NEAR(std::abs(at_peak), 1.0 / 0.14, kRoundOff * 10);
  EXPECT_NEAR(20 * std::log10(std::abs(at_peak)), 17.08, 0.005);
  EXPECT_NEAR(degrees(at_peak), -90.0, 1e-9);
  const TransferFunction high = second_order_high_pass(1.0, 0.7);
  EXPECT_NEAR(std::abs(response(high, 1.0)), 1.0 / 1.4, kRoundOff);
  EXPECT_NEAR(degrees(response(high, 1.0)), 90.0, 1e-9);
  // |H2| = 1 / sqrt((1 - x^2)^2 + (2 zeta x)^2), |H1| = x^2 |H2| with x = f / f0, everywhere.
  for (double x : {1e-3, 0.1, 0.5, 2.0, 10.0, 1e3}) {
    const double magnitude = 1.0 / std::hypot(1.0 - x * x, 2 * 0.07 * x);
    EXPECT_NEAR(std::abs(response(low, 87.0 * x)), magnitude, kRoundOff * magnitude) << x;
    const double high_magnitude = x * x / std::hypot(1.0 - x * x, 2 * 0.7 * x);
    EXPECT_NEAR(std::abs(response(high, x)), high_magnitude, kRoundOff * high_magnitude) << x;
  }
  // Asymptotes: H2 -> 1 and H1 -> x^2 well below, H2 -> 1 / x^2 and H1 -> 1 well above; at
  // x = 1e-3 (1e3) the relative deviation is |1 - 2 zeta^2| x^2 (/ x^2) <= 1e-6.
  EXPECT_NEAR(std::abs(response(low, 0.087)), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(response(low, 87e3)), 1e-6, 1e-12);
  EXPECT_NEAR(std::abs(response(high, 1e-3)), 1e-6, 1e-12);
  EXPECT_NEAR(std::abs(response(high, 1e3)), 1.0, 1e-6);
  // Zero damping is allowed (an undamped pair on the axis).
  expect_coefficients(second_order_low_pass(1.0, 0.0).denominator(), {1.0, 0.0, 4 * M_PI * M_PI}, kRoundOff);
}

TEST(ControlBlocks, FirstOrderZeroAndLeadLag) {
  // w / (s + w) at w: 1 / (1 + i), -45 deg; (s + w) / w at w: 1 + i, +45 deg.
  EXPECT_NEAR(std::abs(response(first_order_low_pass(20.0), 20.0)), std::sqrt(0.5), kRoundOff);
  EXPECT_NEAR(degrees(response(first_order_low_pass(20.0), 20.0)), -45.0, 1e-9);
  const TransferFunction zero = zero_block(140.0);  // H3 of Eq. 3.18
  EXPECT_NEAR(std::abs(response(zero, 140.0)), std::sqrt(2.0), kRoundOff);
  EXPECT_NEAR(degrees(response(zero, 140.0)), 45.0, 1e-9);
  EXPECT_NEAR(std::abs(response(zero, 0.0)), 1.0, kRoundOff);
  // Lead (s / wz + 1) / (s / wp + 1), a = fp / fz = 9: 1 at DC, a at high frequency, the maximum
  // phase asin((a - 1) / (a + 1)) = 53.13 deg at sqrt(fz fp).
  const TransferFunction lead = lead_lag(10.0, 90.0);
  EXPECT_NEAR(std::abs(response(lead, 0.0)), 1.0, kRoundOff);
  EXPECT_NEAR(std::abs(response(lead, 1e8)), 9.0, 1e-5);  // off by (90 / 1e8)^2 relative
  EXPECT_NEAR(degrees(response(lead, 30.0)), std::asin(0.8) * 180 / M_PI, 1e-9);
  EXPECT_LT(degrees(response(lead, 29.0)), degrees(response(lead, 30.0)));
  EXPECT_LT(degrees(response(lead, 31.0)), degrees(response(lead, 30.0)));
  EXPECT_NEAR(degrees(response(lead_lag(90.0, 10.0), 30.0)), -std::asin(0.8) * 180 / M_PI, 1e-9);  // lag
}

TEST(ControlBlocks, NotchDepthAndDefaultsOfEq514) {
  const double f0 = 87.0, w0 = 2 * M_PI * f0;
  const TransferFunction n = notch(f0);
  // Eq. 5.14: (s^2 + 1e-4 w s + w^2) / (s^2 + 0.1 w s + w^2).
  expect_coefficients(n.numerator(), {1.0, 1e-4 * w0, w0 * w0}, kRoundOff);
  expect_coefficients(n.denominator(), {1.0, 0.1 * w0, w0 * w0}, kRoundOff);
  // At w0 the s^2 and w0^2 terms cancel exactly: depth zeta_z / zeta_p = 1e-3 (-60 dB), 0 deg.
  EXPECT_NEAR(std::abs(response(n, f0)), 1e-3, 1e-3 * 1e-9);
  EXPECT_NEAR(degrees(response(n, f0)), 0.0, 1e-6);
  EXPECT_NEAR(std::abs(response(notch(f0, 0.01, 0.2), f0)), 0.05, 0.05 * 1e-9);
  // Two decades away |N - 1| ~ 2 zeta_p / x ~ 1e-3: the notch is narrow.
  EXPECT_NEAR(std::abs(response(n, 0.87)), 1.0, 2e-3);
  EXPECT_NEAR(std::abs(response(n, 8700.0)), 1.0, 2e-3);
  EXPECT_EQ(std::abs(response(notch(f0, 0.0, 0.05), f0)), 0.0);  // an exact zero on the axis
}

TEST(ControlBlocks, VirtualMassAndSkyhookGainsOfTheThesis) {
  // Ch. 3 (Eq. 3.15-3.16): m1 = 6.5 kg, 22 Hz -> 14 Hz, zeta_n = 0.7. By hand:
  //   Ka = 6.5 (484 / 196 - 1) = 6.5 * 288 / 196 = 9.55102,
  //   Kv = 2 * 0.7 * 6.5 * (22 / 14) * 2 pi 22 = 9.1 * (11 / 7) * 44 pi = 629.2 pi = 1976.69.
  // The thesis prints Ka = 9.6 and Kv = 1977.
  const VirtualMassSkyhook chapter3 = virtual_mass_skyhook(6.5, 22.0, 14.0, 0.7);
  EXPECT_NEAR(chapter3.added_mass, 6.5 * 288.0 / 196.0, kRoundOff);
  EXPECT_NEAR(chapter3.skyhook_damping, 629.2 * M_PI, 1e-9);
  EXPECT_NEAR(chapter3.added_mass, 9.6, 0.05);
  EXPECT_NEAR(chapter3.skyhook_damping, 1977.0, 0.5);
  // Ch. 4 (Eq. 4.8): m1 = 0.2 kg, 30 Hz -> 22 Hz, zeta = 0.3:
  //   Ka = 0.2 * 416 / 484 = 0.171901, Kv = 0.12 * (15 / 11) * 60 pi = 108 pi / 11 = 30.8447.
  // The thesis prints 0.172 and 30.8.
  const VirtualMassSkyhook chapter4 = virtual_mass_skyhook(0.2, 30.0, 22.0, 0.3);
  EXPECT_NEAR(chapter4.added_mass, 0.2 * 416.0 / 484.0, kRoundOff);
  EXPECT_NEAR(chapter4.skyhook_damping, 108.0 * M_PI / 11.0, 1e-11);
  EXPECT_NEAR(chapter4.added_mass, 0.172, 0.0005);
  EXPECT_NEAR(chapter4.skyhook_damping, 30.8, 0.05);
  // Raising the frequency removes mass: Ka = m (1/4 - 1).
  EXPECT_NEAR(virtual_mass_skyhook(2.0, 10.0, 20.0, 0.1).added_mass, -1.5, kRoundOff);
}

TEST(ControlBlocks, PiAccelerationFeedbackClosesToTheNewSuspension) {
  // C1 = -(Ka + Kv / s) around m y'' + d y' + k y = Fa with a = s^2 y measured and Fa = +C1 a
  // (positive feedback in lti's terms). The loop's characteristic polynomial is
  // s ((m + Ka) s^2 + (d + Kv) s + k) (the integrator cancels against the plant's s^2 zero).
  const double m = 6.5, fs = 22.0, ws = 2 * M_PI * fs, k = m * ws * ws;
  const VirtualMassSkyhook gains = virtual_mass_skyhook(m, fs, 14.0, 0.7);
  const TransferFunction controller = pi_acceleration_feedback(gains);
  expect_coefficients(controller.numerator(), {-gains.added_mass, -gains.skyhook_damping}, 0.0);
  expect_coefficients(controller.denominator(), {1.0, 0.0}, 0.0);
  const Complex s = s_of(3.0);
  EXPECT_NEAR(std::abs(value_at(controller, s) + gains.added_mass + gains.skyhook_damping / s), 0.0,
              kRoundOff * gains.skyhook_damping);
  for (double d : {0.0, 50.0}) {
    const TransferFunction acceleration_per_force({1.0, 0.0, 0.0}, {m, d, k});
    const Eigen::VectorXcd closed = poles(
        feedback(to_state_space(acceleration_per_force), to_state_space(controller), FeedbackSign::positive));
    ASSERT_EQ(closed.size(), 3);
    // The complex pair: natural frequency sqrt(k / (m + Ka)) = 14 Hz for any d, damping
    // (d + Kv) / (2 sqrt(k (m + Ka))) = 0.7 for d = 0. Eigenvalues of a 3 x 3 companion-like
    // matrix with entries up to k / m ~ 2e4: 1e-9 relative is ample.
    const Eigen::Index pair = std::abs(closed[0].imag()) > 0 ? 0 : 1;
    const Complex p = closed[pair];
    EXPECT_NEAR(std::abs(p), 2 * M_PI * 14.0, 1e-9 * std::abs(p)) << d;
    const double expected_damping = (d + gains.skyhook_damping) / (2 * std::sqrt(k * (m + gains.added_mass)));
    EXPECT_NEAR(-p.real() / std::abs(p), expected_damping, 1e-9) << d;
    if (d == 0.0) {
      EXPECT_NEAR(expected_damping, 0.7, kRoundOff);
    }
    double smallest = std::abs(closed[0]);
    for (Eigen::Index i = 1; i < closed.size(); ++i)
      smallest = std::min(smallest, std::abs(closed[i]));
    EXPECT_LT(smallest, 1e-6);  // the cancelled integrator
  }
}

TEST(ControlBlocks, SkyhookFeedbackOfEq418) {
  // -(Kv / s) H1 = -Kv s / (s^2 + 2 zeta w s + w^2): the s of H1 cancels the integrator.
  const double kv = 30.8, w = 2 * M_PI;
  const TransferFunction high_pass = second_order_high_pass(1.0, 0.7);
  const TransferFunction c2 = skyhook_feedback(kv, high_pass);
  expect_coefficients(c2.numerator(), {-kv, 0.0}, 0.0);
  expect_coefficients(c2.denominator(), {1.0, 1.4 * w, w * w}, kRoundOff);
  EXPECT_TRUE(is_stable(to_state_space(c2)));
  for (double f : {0.1, 1.0, 175.0}) {
    const Complex expected = -kv / s_of(f) * response(high_pass, f);
    EXPECT_NEAR(std::abs(response(c2, f) - expected), 0.0, kRoundOff * std::abs(expected)) << f;
  }
}

TEST(ControlBlocks, CoriolisModeDampingOfEq321) {
  // kp = 200e3, wl = 39 Hz, zeta_l = 0.5, notch at 87 Hz. At s = i wl the high-pass is
  // -wl^2 / (2 zeta i wl^2) = i / (2 zeta) (+90 deg: a D-action) and the roll-off 2 / (2 + i).
  const double kp = 200e3, fl = 39.0, zeta = 0.5;
  const TransferFunction n = notch(87.0);
  const TransferFunction c = coriolis_mode_damping(kp, fl, zeta, n);
  EXPECT_EQ(c.numerator().size(), 5u);  // s^2 times the notch's quadratic
  EXPECT_EQ(c.denominator().size(), 6u);
  const Complex expected = kp * Complex(0.0, 1.0 / (2 * zeta)) * 2.0 / Complex(2.0, 1.0) * response(n, fl);
  EXPECT_NEAR(std::abs(response(c, fl) - expected), 0.0, kRoundOff * std::abs(expected));
  // Without the notch's small phase, +90 deg - atan(1/2) = 63.43 deg; the notch adds ~ +-1 deg.
  EXPECT_NEAR(degrees(response(c, fl)), 90.0 - std::atan(0.5) * 180 / M_PI + degrees(response(n, fl)), 1e-9);
  // At the actuation frequency the notch removes all but 1e-3 of the action.
  const double wa = 2 * M_PI * 87.0, wl = 2 * M_PI * fl;
  const Complex sa(0.0, wa);
  const Complex without_notch =
      kp * sa * sa / (sa * sa + 2 * zeta * wl * sa + wl * wl) * 2.0 * wl / (sa + 2 * wl);
  EXPECT_NEAR(std::abs(response(c, 87.0)), 1e-3 * std::abs(without_notch), 1e-9 * std::abs(without_notch));
  EXPECT_TRUE(is_stable(to_state_space(c)));
}

TEST(ControlBlocks, CmsPositionFeedbackOfEq514) {
  const double kp = 3.0, fc = 116.0, fa = 175.0, wc = 2 * M_PI * fc, wa = 2 * M_PI * fa;
  const TransferFunction c = cms_position_feedback(kp, fc, fa);
  for (double f : {1.0, 116.0, 150.0, 175.0, 1e3}) {
    const Complex s = s_of(f);
    const Complex expected = kp * wc * wc / (s * s + 0.01 * wc * s + wc * wc) *
                             (s * s + 1e-4 * wa * s + wa * wa) / (s * s + 0.1 * wa * s + wa * wa);
    // The expanded quartic at f = 175 Hz cancels s^2 + wa^2 to 1e-4 of its terms: 1e-10 relative.
    EXPECT_NEAR(std::abs(response(c, f) - expected), 0.0, 1e-10 * std::abs(expected)) << f;
  }
  EXPECT_NEAR(std::abs(response(c, 0.0)), kp, kRoundOff * kp);
  EXPECT_NEAR(std::abs(response(c, fc)), kp * 100.0 * std::abs(response(notch(fa), fc)), 1e-9 * kp * 100.0);
}

TEST(ControlBlocks, BesselPolynomialsAndHalfPowerCutOff) {
  // The delay-normalised Bessel denominators (reverse Bessel polynomials): bessel_low_pass is
  // theta(s / a) a^n, so its descending coefficient k is theta_k a^k with a = den[1] / theta_1.
  const std::vector<std::vector<double>> theta = {
      {1.0, 1.0}, {1.0, 3.0, 3.0}, {1.0, 6.0, 15.0, 15.0}, {1.0, 10.0, 45.0, 105.0, 105.0}};
  for (const std::vector<double>& expected : theta) {
    const int order = static_cast<int>(expected.size()) - 1;
    const double cutoff = 10.0;
    const TransferFunction h = bessel_low_pass(order, cutoff);
    const std::vector<double>& den = h.denominator();
    ASSERT_EQ(den.size(), expected.size());
    const double a = den[1] / expected[1];
    for (std::size_t k = 0; k < expected.size(); ++k)
      EXPECT_NEAR(den[k], expected[k] * std::pow(a, static_cast<double>(k)), kRoundOff * std::abs(den[k]))
          << order;
    // Unit DC gain, and -3 dB at the cut-off to the bisection's full precision (a few ulps of x3,
    // times the slope of |H| there, O(1)).
    EXPECT_NEAR(std::abs(response(h, 0.0)), 1.0, kRoundOff) << order;
    EXPECT_NEAR(std::abs(response(h, cutoff)), std::sqrt(0.5), kRoundOff) << order;
  }
  // Order 2 in closed form: |theta(i x)|^2 = x^4 + 3 x^2 + 9 = 18 at x3^2 = (sqrt(45) - 3) / 2,
  // so the denominator is s^2 + 3 a s + 3 a^2 with a = wc / x3.
  const double wc = 2 * M_PI * 10.0, a = wc / std::sqrt((std::sqrt(45.0) - 3.0) / 2.0);
  expect_coefficients(bessel_low_pass(2, 10.0).denominator(), {1.0, 3 * a, 3 * a * a}, kRoundOff);
  expect_coefficients(bessel_low_pass(2, 10.0).numerator(), {3 * a * a}, kRoundOff);
  // Order 1 is the first-order low-pass.
  expect_coefficients(bessel_low_pass(1, 10.0).denominator(), first_order_low_pass(10.0).denominator(),
                      kRoundOff);
  // The highest order stays monotone and -3 dB at the cut-off.
  EXPECT_NEAR(std::abs(response(bessel_low_pass(10, 2.0), 2.0)), std::sqrt(0.5), kRoundOff);
}

TEST(ControlBlocks, BesselMatchesScipy) {
  // python3 -c "import numpy as np, scipy.signal as sg; np.set_printoptions(precision=17);
  //   print(sg.bessel(4, 2*np.pi*10, analog=True, norm='mag')); print(sg.bessel(7, 1, analog=True,
  //   norm='mag'))"   (scipy 1.17.1)
  // scipy finds the -3 dB frequency by Newton's method and expands the poles into a polynomial;
  // both agree with the bisection here to 8e-15 relative. 1e-12 leaves a margin of 100.
  const TransferFunction order4 = bessel_low_pass(4, 10.0);
  expect_coefficients(
      order4.denominator(),
      {1.0, 2.9722942297004425e+02, 3.9755398445597464e+04, 2.7571772993167965e+06, 8.1951421770203665e+07},
      1e-12);
  expect_coefficients(order4.numerator(), {81951421.77020372}, 1e-12);
  const TransferFunction order7 = bessel_low_pass(7, 1.0 / (2 * M_PI));  // wc = 1 rad/s
  expect_coefficients(order7.denominator(),
                      {1.0, 9.485987706563323, 43.38512490651614, 122.4853456877757, 228.22927353057844,
                       278.3545820985787, 204.32193970288668, 69.22126457866985},
                      1e-12);
}

TEST(ControlBlocks, ButterworthClosedForms) {
  // Order 5 at 1 rad/s: 1, 1 + sqrt5, 3 + sqrt5, 3 + sqrt5, 1 + sqrt5, 1 (scipy.signal.butter(5, 1,
  // analog=True) prints the same); the poles' expansion is accurate to round-off.
  const double r5 = std::sqrt(5.0);
  const TransferFunction order5 = butterworth_low_pass(5, 1.0 / (2 * M_PI));
  expect_coefficients(order5.denominator(), {1.0, 1 + r5, 3 + r5, 3 + r5, 1 + r5, 1.0}, kRoundOff);
  expect_coefficients(order5.numerator(), {1.0}, kRoundOff);
  // |H|^2 = 1 / (1 + x^(2n)) at any frequency.
  for (int order : {1, 2, 3, 6, 10}) {
    const TransferFunction h = butterworth_low_pass(order, 20.0);
    for (double x : {0.0, 0.3, 1.0, 1.7, 4.0}) {
      const double expected = 1.0 / std::sqrt(1.0 + std::pow(x, 2 * order));
      EXPECT_NEAR(std::abs(response(h, 20.0 * x)), expected, 1e-11 * std::max(expected, 1e-3))
          << order << " " << x;
    }
  }
}

// The discrete response sum b_q z^-q / sum a_q z^-q of stored coefficients at f [Hz].
Complex discrete_response(const TransferFunction& filter, double frequency_hz) {
  const Complex z = std::exp(Complex(0.0, 2 * M_PI * frequency_hz * filter.sample_time()));
  return polynomial(filter.numerator(), z) / polynomial(filter.denominator(), z);
}

// The bilinear Butterworth band-pass with prewarped edges: |H|^2 = 1 / (1 + x^(2n)) with
// x = (W^2 - W1 W2) / (W (W2 - W1)) and W = (2 / T) tan(pi f T) (W1, W2 the prewarped edges).
double butterworth_band_pass_magnitude(int order, double f_low_hz, double f_high_hz, double sample_time,
                                       double frequency_hz) {
  const auto warped = [&](double f) { return 2 / sample_time * std::tan(M_PI * f * sample_time); };
  const double w = warped(frequency_hz), w1 = warped(f_low_hz), w2 = warped(f_high_hz);
  const double x = (w * w - w1 * w2) / (w * (w2 - w1));
  return 1.0 / std::sqrt(1.0 + std::pow(x, 2 * order));
}

TEST(ControlBlocks, ButterworthBandPassSectionsAgainstTheClosedForm) {
  const double t = 1e-4;
  const std::vector<double> frequencies = {20.0,  100.0, 150.0, 160.0, 173.2,
                                           190.0, 200.0, 260.0, 700.0, 3500.0};
  // Every order on the narrow band of N (Ch. 4) and on a wide one. The cascade rounds each section's
  // coefficients once (1e-16) and their poles lie ~3e-3 from the unit circle: ~1e-13 relative in
  // the response, also far down in the stop band (a product of factors does not cancel), so 1e-9
  // is a wide margin against a wrong pole, zero or gain (errors of order 1).
  double worst = 0.0;
  for (const auto& [low, high] : {std::pair{150.0, 200.0}, std::pair{1000.0, 3000.0}}) {
    for (int order = 1; order <= 10; ++order) {
      const std::vector<TransferFunction> sections = butterworth_band_pass_sections(order, low, high, t);
      ASSERT_EQ(sections.size(), static_cast<std::size_t>(order));
      for (const TransferFunction& section : sections) {
        EXPECT_EQ(section.denominator().size(), 3u);
        EXPECT_EQ(section.sample_time(), t);
      }
      for (double f : frequencies) {
        Complex cascade = 1.0;
        for (const TransferFunction& section : sections)
          cascade *= discrete_response(section, f);
        const double expected = butterworth_band_pass_magnitude(order, low, high, t, f);
        EXPECT_NEAR(std::abs(cascade), expected, 1e-9 * expected) << order << " " << low << " " << f;
        worst = std::max(worst, std::abs(std::abs(cascade) - expected) / expected);
      }
    }
  }
  std::printf("[ sections ] largest relative difference to the closed form: %.2g\n", worst);
  // As one polynomial ratio: order 3 on the narrow band keeps its poles to ~1e-9 of their distance
  // to the unit circle (the response to ~1e-7, as scipy's zpk2tf gives), so 1e-6; order 5 there
  // moves them by twice that distance and is refused, with the way out; on the wide band order 5 is
  // fine.
  const TransferFunction order3 = butterworth_band_pass(3, 150.0, 200.0, t);
  for (double f : frequencies) {
    const double expected = butterworth_band_pass_magnitude(3, 150.0, 200.0, t, f);
    EXPECT_NEAR(std::abs(discrete_response(order3, f)), expected, 1e-6 * expected) << f;
  }
  EXPECT_INPUT_ERROR(butterworth_band_pass(5, 150.0, 200.0, t), "butterworth_band_pass_sections");
  EXPECT_INPUT_ERROR(butterworth_band_pass(10, 150.0, 200.0, t), "ill-conditioned");
  const TransferFunction wide5 = butterworth_band_pass(5, 1000.0, 3000.0, t);
  EXPECT_NEAR(std::abs(discrete_response(wide5, 1732.05)), 1.0, 1e-6);
  // The arguments.
  for (int bad : {0, -1, 11}) {
    EXPECT_INPUT_ERROR(butterworth_band_pass(bad, 150.0, 200.0, t), "order");
    EXPECT_INPUT_ERROR(butterworth_band_pass_sections(bad, 150.0, 200.0, t), "order");
  }
  for (const auto& band :
       {std::tuple{0.0, 200.0, t}, std::tuple{200.0, 150.0, t}, std::tuple{150.0, 5000.0, t},
        std::tuple{150.0, 200.0, 0.0}, std::tuple{kNan, 200.0, t}, std::tuple{150.0, 200.0, kInf}}) {
    // Named copies: the macro's lambda may not capture structured bindings (C++17).
    const double low = std::get<0>(band), high = std::get<1>(band), period = std::get<2>(band);
    EXPECT_INPUT_ERROR(butterworth_band_pass(2, low, high, period), "give 0 < f_low < f_high < 1 / (2 T)");
    EXPECT_INPUT_ERROR(butterworth_band_pass_sections(2, low, high, period),
                       "give 0 < f_low < f_high < 1 / (2 T)");
  }
}

TEST(ControlBlocks, BandPassIsTheExactSubstitution) {
  // F_BP(i w) = F_LP(i (w^2 - w0^2) / (2 w)) for any w; Bessel 4 at 5 Hz around 87 Hz (the
  // thesis' 10 Hz band-pass). The expanded octic cancels by up to (f0 / fc)^4 ~ 1e5 near the
  // centre, so 1e-16 * 1e5 * (degree 8) ~ 1e-10 relative; tolerance 1e-9.
  const double f0 = 87.0, fc = 5.0, w0 = 2 * M_PI * f0;
  const TransferFunction low = bessel_low_pass(4, fc);
  const TransferFunction band = low_pass_to_band_pass(low, f0);
  EXPECT_EQ(band.denominator().size(), 9u);
  EXPECT_EQ(band.numerator().size(), 5u);  // (2 s)^4 times the constant numerator
  for (double f : {1.0, 40.0, 80.0, 86.0, 87.0, 88.5, 95.0, 200.0, 2e3}) {
    const double w = 2 * M_PI * f;
    const Complex expected = value_at(low, Complex(0.0, (w * w - w0 * w0) / (2 * w)));
    EXPECT_NEAR(std::abs(response(band, f) - expected), 0.0, 1e-9 * std::max(std::abs(expected), 1e-6)) << f;
  }
  EXPECT_NEAR(std::abs(response(band, f0) - 1.0), 0.0, 1e-9);  // F_LP(0) at the centre
  // The low-pass's -3 dB point maps to f = sqrt(f0^2 + fc^2) +- fc: width exactly 2 fc.
  const double upper = std::sqrt(f0 * f0 + fc * fc) + fc, lower = upper - 2 * fc;
  EXPECT_NEAR(std::abs(response(band, upper)), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(std::abs(response(band, lower)), std::sqrt(0.5), 1e-9);
  EXPECT_TRUE(is_stable(to_state_space(band)));
}

TEST(ControlBlocks, BandPassIsTheShiftedLowPassNearTheCentre) {
  // F_BP(i w) = F_LP(i d (1 - d / (2 w))) with d = w - w0, so by the mean-value theorem
  // |F_BP(i w) - F_LP(i d)| <= d^2 / (2 w) max |F_LP'| on the segment between the two arguments.
  // For wc / (p + wc), |F'(i y)| = wc / (wc^2 + y^2): the bound is d^2 / (2 w) wc / (wc^2 + y_min^2)
  // (<= d^2 / (2 w wc)), y_min the segment's smallest |y|. The error's leading term is
  // d^2 / (2 w) |F'(i d)|, so it is also above half the same expression at the largest |y|.
  const double f0 = 87.0, fc = 5.0, wc = 2 * M_PI * fc;
  const TransferFunction first = first_order_low_pass(fc);
  const TransferFunction first_band = low_pass_to_band_pass(first, f0);
  for (double offset : {-15.0, -5.0, -1.0, 1.0, 5.0, 15.0}) {
    const double w = 2 * M_PI * (f0 + offset), d = 2 * M_PI * offset, shift = d * d / (2 * w);
    const double y_min = std::min(std::abs(d), std::abs(d - shift)),
                 y_max = std::max(std::abs(d), std::abs(d - shift));
    const double error = std::abs(response(first_band, f0 + offset) - value_at(first, Complex(0.0, d)));
    EXPECT_LE(error, shift * wc / (wc * wc + y_min * y_min) + 1e-12) << offset;
    EXPECT_LE(error, shift / wc + 1e-12) << offset;
    EXPECT_GT(error, 0.5 * shift * wc / (wc * wc + y_max * y_max)) << offset;
  }
  // Bessel 4: max |F'(i y)| over the segments from a fine grid (F' = (N' D - N D') / D^2), times
  // 1.01 for the grid spacing (F' changes by < 1 % between 0.01 Hz points).
  const TransferFunction bessel = bessel_low_pass(4, fc);
  const TransferFunction bessel_band = low_pass_to_band_pass(bessel, f0);
  const std::vector<double>& den = bessel.denominator();
  std::vector<double> den_derivative;
  for (std::size_t k = 0; k + 1 < den.size(); ++k)
    den_derivative.push_back(den[k] * static_cast<double>(den.size() - 1 - k));
  const auto slope = [&](double y) {
    const Complex p(0.0, y), d = polynomial(den, p);
    return std::abs(bessel.numerator()[0] * polynomial(den_derivative, p) / (d * d));
  };
  for (double offset : {-10.0, -5.0, -2.0, 2.0, 5.0, 10.0}) {
    const double w = 2 * M_PI * (f0 + offset), d = 2 * M_PI * offset;
    double steepest = 0.0;
    for (double y = std::min(0.0, d); y <= std::max(0.0, d); y += 2 * M_PI * 0.01)
      steepest = std::max(steepest, slope(y));
    const double bound = 1.01 * d * d / (2 * w) * steepest;
    const double error = std::abs(response(bessel_band, f0 + offset) - value_at(bessel, Complex(0.0, d)));
    EXPECT_LE(error, bound + 1e-9) << offset;
  }
}

TEST(ControlBlocks, DemodulationFilterGainAndBandPass) {
  const double f_act = 87.0, fc = 5.0;
  const DemodulationFilter filter(f_act, fc);  // Bessel order 4
  EXPECT_EQ(filter.actuation_frequency_hz(), f_act);
  EXPECT_EQ(filter.cutoff_hz(), fc);
  expect_coefficients(filter.low_pass().denominator(), bessel_low_pass(4, fc).denominator(), 0.0);
  EXPECT_NEAR(std::abs(filter.gain(f_act) - 1.0), 0.0, kRoundOff);
  EXPECT_NEAR(std::abs(filter.gain(f_act + fc)), std::sqrt(0.5), kRoundOff);
  // Real coefficients: the weight below the carrier is the conjugate of the one above.
  EXPECT_NEAR(std::abs(filter.gain(f_act - 3.0) - std::conj(filter.gain(f_act + 3.0))), 0.0, kRoundOff);
  EXPECT_NEAR(std::abs(filter.gain(f_act + 2.0) - response(filter.low_pass(), 2.0)), 0.0, kRoundOff);
  expect_coefficients(filter.band_pass().denominator(),
                      low_pass_to_band_pass(filter.low_pass(), f_act).denominator(), 0.0);
  // A user low-pass, and another Bessel order.
  const DemodulationFilter first(f_act, fc, first_order_low_pass(fc));
  EXPECT_NEAR(std::abs(first.gain(f_act + fc)), std::sqrt(0.5), kRoundOff);
  EXPECT_EQ(DemodulationFilter(f_act, fc, 6).low_pass().denominator().size(), 7u);
}

TEST(ControlBlocks, NoiseBandwidthAgainstClosedFormsAndQuadrature) {
  const double f_act = 87.0, fc = 5.0;
  // Integral of 1 / (1 + (nu / fc)^(2n)) over all nu: fc (pi / n) / sin(pi / (2n)) (pi fc for
  // n = 1). The Lyapunov solve on the normalised model is accurate to round-off.
  EXPECT_NEAR(DemodulationFilter(f_act, fc, first_order_low_pass(fc)).noise_bandwidth_hz(), M_PI * fc,
              1e-12 * fc);
  for (int order : {2, 4, 8}) {
    const double expected = fc * (M_PI / order) / std::sin(M_PI / (2 * order));
    EXPECT_NEAR(DemodulationFilter(f_act, fc, butterworth_low_pass(order, fc)).noise_bandwidth_hz(), expected,
                1e-10 * expected)
        << order;
  }
  // Bessel 4: the integral of |gain(f)|^2 over f >= 0 by Simpson's rule with h = 0.01 Hz up to
  // f_act + 1000 Hz. Simpson's error ~ h^4 |f''''| ~ (0.01 / 5)^4 ~ 2e-11 relative; the cut tail
  // beyond 1000 Hz (|F|^2 ~ (fc / nu)^8) and the one below -f_act are < 1e-8 of the total.
  const DemodulationFilter bessel(f_act, fc);
  const double h = 0.01, end = f_act + 1000.0;
  const int steps = static_cast<int>(std::round(end / h));
  double sum = 0.0;
  for (int i = 0; i <= steps; ++i) {
    const double weight = (i == 0 || i == steps) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += weight * std::norm(bessel.gain(i * h));
  }
  const double quadrature = sum * h / 3.0;
  EXPECT_NEAR(bessel.noise_bandwidth_hz(), quadrature, 1e-8 * quadrature);
  // Between the brick wall's 2 fc and the first-order pi fc.
  EXPECT_GT(quadrature, 2 * fc);
  EXPECT_LT(quadrature, M_PI * fc);
}

TEST(ControlBlocks, RejectsBadInput) {
  const TransferFunction discrete({1.0}, {1.0, -0.5}, 0.01);
  const TransferFunction improper({1.0, 0.0, 1.0}, {1.0, 1.0});
  EXPECT_INPUT_ERROR(product(first_order_low_pass(1.0), discrete), "sample times differ");
  for (double bad : {0.0, -1.0, kNan, kInf}) {
    EXPECT_INPUT_ERROR(second_order_high_pass(bad, 0.7), "frequency");
    EXPECT_INPUT_ERROR(second_order_low_pass(bad, 0.7), "frequency");
    EXPECT_INPUT_ERROR(first_order_low_pass(bad), "frequency");
    EXPECT_INPUT_ERROR(zero_block(bad), "frequency");
    EXPECT_INPUT_ERROR(lead_lag(bad, 1.0), "zero frequency");
    EXPECT_INPUT_ERROR(lead_lag(1.0, bad), "pole frequency");
    EXPECT_INPUT_ERROR(notch(bad), "frequency");
    EXPECT_INPUT_ERROR(virtual_mass_skyhook(bad, 22.0, 14.0, 0.7), "mass");
    EXPECT_INPUT_ERROR(virtual_mass_skyhook(6.5, bad, 14.0, 0.7), "suspension frequency");
    EXPECT_INPUT_ERROR(virtual_mass_skyhook(6.5, 22.0, bad, 0.7), "new suspension frequency");
    EXPECT_INPUT_ERROR(coriolis_mode_damping(1.0, bad, 0.5, notch(87.0)), "mode frequency");
    EXPECT_INPUT_ERROR(cms_position_feedback(1.0, bad, 175.0), "Coriolis frequency");
    EXPECT_INPUT_ERROR(cms_position_feedback(1.0, 116.0, bad), "actuation frequency");
    EXPECT_INPUT_ERROR(bessel_low_pass(4, bad), "cut-off");
    EXPECT_INPUT_ERROR(butterworth_low_pass(4, bad), "cut-off");
    EXPECT_INPUT_ERROR(low_pass_to_band_pass(first_order_low_pass(1.0), bad), "centre frequency");
    EXPECT_INPUT_ERROR(DemodulationFilter(bad, 5.0), "actuation frequency");
    EXPECT_INPUT_ERROR(DemodulationFilter(87.0, bad), "cut-off");
    EXPECT_INPUT_ERROR(DemodulationFilter(87.0, bad, first_order_low_pass(5.0)), "cut-off");
  }
  for (double bad : {-0.1, kNan, kInf}) {
    EXPECT_INPUT_ERROR(second_order_high_pass(1.0, bad), "damping ratio");
    EXPECT_INPUT_ERROR(second_order_low_pass(1.0, bad), "damping ratio");
    EXPECT_INPUT_ERROR(notch(1.0, bad, 0.05), "zero damping ratio");
    EXPECT_INPUT_ERROR(notch(1.0, 1e-4, bad), "pole damping ratio");
    EXPECT_INPUT_ERROR(virtual_mass_skyhook(6.5, 22.0, 14.0, bad), "damping ratio");
    EXPECT_INPUT_ERROR(coriolis_mode_damping(1.0, 39.0, bad, notch(87.0)), "damping ratio");
  }
  EXPECT_INPUT_ERROR(notch(1.0, 1e-4, 0.0), "pole damping ratio");  // an undamped pole pair
  for (double bad : {kNan, kInf, -kInf}) {
    EXPECT_INPUT_ERROR(pi_acceleration_feedback({bad, 1.0}), "added mass");
    EXPECT_INPUT_ERROR(pi_acceleration_feedback({1.0, bad}), "skyhook damping");
    EXPECT_INPUT_ERROR(skyhook_feedback(bad, second_order_high_pass(1.0, 0.7)), "skyhook damping");
    EXPECT_INPUT_ERROR(coriolis_mode_damping(bad, 39.0, 0.5, notch(87.0)), "gain");
    EXPECT_INPUT_ERROR(cms_position_feedback(bad, 116.0, 175.0), "gain");
  }
  EXPECT_INPUT_ERROR(skyhook_feedback(1.0, discrete), "discrete");
  EXPECT_INPUT_ERROR(coriolis_mode_damping(1.0, 39.0, 0.5, discrete), "discrete");
  for (int bad : {0, -1, 11}) {
    EXPECT_INPUT_ERROR(bessel_low_pass(bad, 1.0), "order");
    EXPECT_INPUT_ERROR(butterworth_low_pass(bad, 1.0), "order");
    EXPECT_INPUT_ERROR(DemodulationFilter(87.0, 5.0, bad), "order");
  }
  EXPECT_INPUT_ERROR(low_pass_to_band_pass(discrete, 87.0), "discrete");
  EXPECT_INPUT_ERROR(low_pass_to_band_pass(improper, 87.0), "improper");
  EXPECT_INPUT_ERROR(DemodulationFilter(87.0, 87.0), "not below the actuation frequency");
  EXPECT_INPUT_ERROR(DemodulationFilter(87.0, 100.0, first_order_low_pass(5.0)), "not below");
  EXPECT_INPUT_ERROR(DemodulationFilter(87.0, 5.0, discrete), "discrete");
  EXPECT_INPUT_ERROR(DemodulationFilter(87.0, 5.0, improper), "improper");
  const DemodulationFilter filter(87.0, 5.0);
  for (double bad : {-1.0, kNan, kInf})
    EXPECT_INPUT_ERROR(filter.gain(bad), "one-sided");
  // A low-pass with an undamped pair at 2 Hz: the disturbance at 87 + 2 Hz mixes onto the pole.
  const double w = 2 * M_PI * 2.0;
  const DemodulationFilter resonant(87.0, 5.0, TransferFunction({w * w}, {1.0, 0.0, w * w}));
  EXPECT_INPUT_ERROR(resonant.gain(89.0), "pole");
  EXPECT_INPUT_ERROR(resonant.noise_bandwidth_hz(), "not stable");
  EXPECT_INPUT_ERROR(
      DemodulationFilter(87.0, 5.0, TransferFunction({1.0, 1.0}, {1.0, 2.0})).noise_bandwidth_hz(),
      "not strictly proper");
  EXPECT_INPUT_ERROR(DemodulationFilter(87.0, 5.0, TransferFunction({1.0}, {1.0, -1.0})).noise_bandwidth_hz(),
                     "not stable");
}

}  // namespace
}  // namespace cmfm::control
