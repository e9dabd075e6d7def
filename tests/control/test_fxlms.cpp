// FxLMS adaptive feed-forward against independent frequency-domain computations: the converged
// weights against the FxLMS fixed point and the Wiener (least-squares) optimum of the same
// problem, the thesis' ideal weights (Eq. 4.10), the in-band attenuation of the 1D stage (Ch. 4),
// a 2 x 3 x 1 MIMO case with 15 weights, divergence and every argument check.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "cmfm/control/blocks.hpp"
#include "cmfm/control/fxlms.hpp"
#include "cmfm/control/lti.hpp"
#include "cmfm/error.hpp"
#include "control_test_support.hpp"

namespace cmfm::control {
namespace {

using Complex = std::complex<double>;
using testing::input_error_of;
using testing::polynomial;

constexpr double kT = 1e-4;                  // 10 kHz
constexpr double kCentreHz = 175.0;          // the band of N, 150-200 Hz (the thesis' region of interest)
constexpr double kPsd = 4e-6 * 9.81 * 9.81;  // 4e-6 g^2/Hz in (m/s^2)^2/Hz, as in the thesis' tests
constexpr Eigen::Index kPeriod = 1 << 16;    // multisine period: 6.55 s, bins 0.153 Hz apart

// The thesis' 1D stage (Ch. 4): m1, d1, k1 and the actuator pole w_ind = R / L.
constexpr double kM1 = 0.2, kD1 = 0.75, kK1 = 7100.0, kWind = 4.2 / 4.5e-3;

Complex s_of(double frequency_hz) {
  return Complex(0.0, 2 * M_PI * frequency_hz);
}

// A discrete transfer function at z = exp(i 2 pi f T) by Horner (independent of the library's
// filters and state spaces).
Complex response(const TransferFunction& tf, double frequency_hz) {
  const Complex z = std::exp(s_of(frequency_hz) * tf.sample_time());
  return polynomial(tf.numerator(), z) / polynomial(tf.denominator(), z);
}

// A continuous transfer function at s = i 2 pi f.
Complex continuous(const TransferFunction& tf, double frequency_hz) {
  return polynomial(tf.numerator(), s_of(frequency_hz)) / polynomial(tf.denominator(), s_of(frequency_hz));
}

// A SISO model placed on input `input` of `inputs` (the other columns of B and D zero).
StateSpaceModel on_input(const TransferFunction& tf, Eigen::Index input, Eigen::Index inputs) {
  const StateSpaceModel siso = to_state_space(tf);
  StateSpaceModel out = siso;
  out.B = Eigen::MatrixXd::Zero(siso.states(), inputs);
  out.B.col(input) = siso.B.col(0);
  out.D = Eigen::MatrixXd::Zero(1, inputs);
  out.D(0, input) = siso.D(0, 0);
  return out;
}

// P = a1/a0 = (d1 s + k1) / (m1 s^2 + d1 s + k1) (Eq. 4.5).
TransferFunction primary_path() {
  return TransferFunction({kD1, kK1}, {kM1, kD1, kK1});
}

// S = a1/U = s^2 / (m1 s^2 + d1 s + k1) * w / (s + w) (Eq. 4.6).
TransferFunction secondary_path(double actuator_pole) {
  return TransferFunction({actuator_pole, 0.0, 0.0},
                          {kM1, kD1 + kM1 * actuator_pole, kK1 + kD1 * actuator_pole, kK1 * actuator_pole});
}

// The 1D stage, inputs [a0, U], output a1, discretised with a zero-order hold (the simulated plant).
StateSpaceModel stage_plant() {
  return c2d(parallel(on_input(primary_path(), 0, 2), on_input(secondary_path(kWind), 1, 2)), kT,
             DiscretisationMethod::zero_order_hold);
}

// The complex amplitudes c_m of a periodic signal d[n] = sum_m Re(c_m e^{2 pi i m n / N}), from an FFT
// (c_m = 2 X_m / N), at the bins that carry power; `bins` gets their frequencies.
Eigen::MatrixXcd amplitudes(const std::vector<Eigen::VectorXd>& signals, std::vector<double>& bins) {
  const Eigen::Index n = signals[0].size();
  std::vector<std::vector<Complex>> spectra;
  Eigen::FFT<double> fft;
  for (const Eigen::VectorXd& signal : signals) {
    std::vector<Complex> spectrum;
    fft.fwd(spectrum, std::vector<double>(signal.data(), signal.data() + n));
    spectra.push_back(spectrum);
  }
  double largest = 0.0;
  for (const auto& spectrum : spectra)
    for (Eigen::Index m = 1; m < n / 2; ++m)
      largest = std::max(largest, std::abs(spectrum[static_cast<std::size_t>(m)]));
  std::vector<Eigen::Index> kept;
  for (Eigen::Index m = 1; m < n / 2; ++m) {
    bool any = false;
    for (const auto& spectrum : spectra)
      any = any || std::abs(spectrum[static_cast<std::size_t>(m)]) > 1e-6 * largest;
    if (any)
      kept.push_back(m);
  }
  bins.clear();
  Eigen::MatrixXcd out(static_cast<Eigen::Index>(kept.size()), static_cast<Eigen::Index>(signals.size()));
  for (std::size_t b = 0; b < kept.size(); ++b) {
    bins.push_back(static_cast<double>(kept[b]) / (static_cast<double>(n) * kT));
    for (std::size_t i = 0; i < spectra.size(); ++i)
      out(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(i)) =
          2.0 * spectra[i][static_cast<std::size_t>(kept[b])] / static_cast<double>(n);
  }
  return out;
}

// The periodic steady state in the frequency domain, one error sensor: e'_m = N_m (p_m + G_m w) with
// p_m = sum_i P_i c_im and G_m,(ijl) = S_j F_il c_im (weights in the documented order: actuator-major,
// column j M + L_0 + ... + L_(i-1) + l with M = sum L_i); G_hat the same with Shat_j for S_j (the
// filtered references x' of the algorithm). The period average of e'^2 is ||G w + p||^2 / 2.
struct FrequencyProblem {
  Eigen::MatrixXcd G, G_hat;
  Eigen::VectorXcd p;
};

FrequencyProblem frequency_problem(const std::vector<Eigen::MatrixXcd>& plant_response,  // 1 x (I + J)
                                   const std::vector<std::vector<TransferFunction>>& bases,
                                   const Eigen::VectorXd& shat, const TransferFunction& error_filter,
                                   const Eigen::MatrixXcd& c, const std::vector<double>& bins) {
  const Eigen::Index refs = static_cast<Eigen::Index>(bases.size()), acts = shat.size();
  Eigen::Index per_actuator = 0;
  for (const auto& basis : bases)
    per_actuator += static_cast<Eigen::Index>(basis.size());
  const Eigen::Index weights = acts * per_actuator;
  const Eigen::Index m_count = static_cast<Eigen::Index>(bins.size());
  FrequencyProblem out{Eigen::MatrixXcd::Zero(m_count, weights), Eigen::MatrixXcd::Zero(m_count, weights),
                       Eigen::VectorXcd::Zero(m_count)};
  for (Eigen::Index m = 0; m < m_count; ++m) {
    const double f = bins[static_cast<std::size_t>(m)];
    const Complex n = response(error_filter, f);
    const Eigen::MatrixXcd& h = plant_response[static_cast<std::size_t>(m)];
    Eigen::Index offset = 0;  // L_0 + ... + L_(i-1)
    for (Eigen::Index i = 0; i < refs; ++i) {
      out.p[m] += n * h(0, i) * c(m, i);
      const auto& basis = bases[static_cast<std::size_t>(i)];
      for (std::size_t l = 0; l < basis.size(); ++l) {
        const Complex x = n * response(basis[l], f) * c(m, i);  // N F_il r_i
        for (Eigen::Index j = 0; j < acts; ++j) {
          const Eigen::Index column = j * per_actuator + offset + static_cast<Eigen::Index>(l);
          out.G(m, column) = h(0, refs + j) * x;
          out.G_hat(m, column) = shat[j] * x;
        }
      }
      offset += static_cast<Eigen::Index>(basis.size());
    }
  }
  return out;
}

// [Re G; Im G] and [-Re p; -Im p]: min over real w of ||G w + p||^2 is a real least-squares problem.
Eigen::MatrixXd stacked(const Eigen::MatrixXcd& G) {
  Eigen::MatrixXd out(2 * G.rows(), G.cols());
  out << G.real(), G.imag();
  return out;
}

// The normal matrix's SVD (at most 15 x 15). Normal equations square the condition number, which is
// below 1e3 in these problems (1e6 squared: 1e-10 accuracy); directions with singular values below
// 1e-10 of the largest are the exact null space of a rank-deficient G (minimum-norm solution).
// (Eigen's QR-preconditioned and bidiagonalising solvers trip GCC 12's -Wmaybe-uninitialized.)
using NormalSvd = Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner>;
NormalSvd normal_svd(const Eigen::MatrixXcd& G) {
  const Eigen::MatrixXd a = stacked(G);
  NormalSvd svd(a.transpose() * a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.setThreshold(1e-10);
  return svd;
}

// The Wiener optimum: the (minimum-norm) least-squares weights.
Eigen::VectorXd wiener(const Eigen::MatrixXcd& G, const Eigen::VectorXcd& p) {
  Eigen::VectorXd b(2 * p.size());
  b << -p.real(), -p.imag();
  return normal_svd(G).solve(stacked(G).transpose() * b);
}

// The FxLMS fixed point: the averaged update sum_m Re(conj(x'_m) e'_m) vanishes,
// Re(G_hat^H G) w = -Re(G_hat^H p), solved in the span of `subspace` (columns).
Eigen::VectorXd fixed_point(const FrequencyProblem& problem, const Eigen::MatrixXd& subspace) {
  const Eigen::MatrixXd m = (problem.G_hat.adjoint() * problem.G).real();
  const Eigen::VectorXd b = -(problem.G_hat.adjoint() * problem.p).real();
  const Eigen::MatrixXd reduced = subspace.transpose() * m * subspace;
  return subspace * reduced.partialPivLu().solve(subspace.transpose() * b);
}

// ||G w + p||^2 / ||p||^2: the N-filtered error power with control over the one without.
double relative_cost(const FrequencyProblem& problem, const Eigen::VectorXd& w) {
  const Eigen::VectorXcd residual = problem.G * w.cast<Complex>() + problem.p;
  return residual.squaredNorm() / problem.p.squaredNorm();
}

Eigen::MatrixXd tiled(const Eigen::MatrixXd& period, Eigen::Index repeats) {
  Eigen::MatrixXd out(period.rows() * repeats, period.cols());
  for (Eigen::Index r = 0; r < repeats; ++r)
    out.middleRows(r * period.rows(), period.rows()) = period;
  return out;
}

// Converges (`periods` periods), then averages the weights over one more period (the periodic steady
// state's weights ripple with the band-limited signal; the average is what the fixed point predicts).
Eigen::VectorXd converged_mean_weights(const StateSpaceModel& plant, const Eigen::MatrixXd& period,
                                       FxlmsController& controller, FxlmsSimulationOptions& options,
                                       Eigen::Index periods) {
  const FxlmsSimulationResult converging = simulate_fxlms(plant, tiled(period, periods), controller, options);
  options.initial_state = converging.final_state;
  options.history_interval = 1;
  const FxlmsSimulationResult last = simulate_fxlms(plant, period, controller, options);
  options.initial_state = last.final_state;
  options.history_interval = 0;
  return last.weight_history.colwise().mean().transpose();
}

// With the weights frozen, runs two more periods and returns the complex amplitudes of output 0 over
// the last one at `bins` (from an FFT of the simulated output): a time-domain measurement.
std::vector<Complex> frozen_output_amplitudes(const StateSpaceModel& plant, const Eigen::MatrixXd& period,
                                              FxlmsController& controller, FxlmsSimulationOptions& options,
                                              const std::vector<double>& bins) {
  controller.set_adaptation(false);
  const FxlmsSimulationResult run = simulate_fxlms(plant, tiled(period, 2), controller, options);
  const Eigen::VectorXd output = run.outputs.col(0).tail(period.rows());
  Eigen::FFT<double> fft;
  std::vector<Complex> spectrum;
  fft.fwd(spectrum, std::vector<double>(output.data(), output.data() + output.size()));
  std::vector<Complex> out;
  for (double f : bins) {
    const auto m = static_cast<std::size_t>(std::lround(f * static_cast<double>(period.rows()) * kT));
    out.push_back(2.0 * spectrum[m] / static_cast<double>(period.rows()));
  }
  return out;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---------------------------------------------------------------------------------------------

TEST(ControlFxlms, DiscreteFilterMatchesTheStateSpaceSimulation) {
  // Non-monic denominator, numerator of lower degree (a delay), fourth order, stable.
  const TransferFunction tf({0.3, -0.1, 0.05}, {2.0, -2.4, 1.3, -0.36, 0.04}, kT);
  DiscreteFilter filter(tf);
  EXPECT_EQ(filter.order(), 4u);
  const Eigen::Index samples = 500;
  Eigen::MatrixXd input(samples, 1);
  for (Eigen::Index k = 0; k < samples; ++k)
    input(k, 0) = std::sin(0.37 * static_cast<double>(k)) + (k % 7 == 0 ? 1.0 : 0.0);
  const Eigen::MatrixXd expected = simulate(to_state_space(tf), input, Eigen::VectorXd::Zero(4));
  for (Eigen::Index k = 0; k < samples; ++k)  // two recursions of the same difference equation: ~1e-15
    EXPECT_NEAR(filter.step(input(k, 0)), expected(k, 0), 1e-12) << k;
  filter.reset();
  EXPECT_NEAR(filter.step(input(0, 0)), expected(0, 0), 1e-15);
  // A static gain: y = 2.5 u.
  DiscreteFilter gain(TransferFunction({5.0}, {2.0}, kT));
  EXPECT_EQ(gain.step(3.0), 7.5);
}

TEST(ControlFxlms, BasesAreTheThesisFiltersWithTheirContinuousLimits) {
  const double alpha = 2 * M_PI * 10.0, wx = 2 * M_PI * kCentreHz, alpha2 = 2 * M_PI * 500.0;
  const std::vector<TransferFunction> f = tame_integrator_basis(kT, 10.0, kCentreHz);
  const std::vector<TransferFunction> fz = z_disturbance_basis(kT, 500.0, kCentreHz);
  ASSERT_EQ(f.size(), 3u);
  ASSERT_EQ(fz.size(), 2u);
  for (double hz : {20.0, 150.0, 175.0, 200.0}) {
    const Complex s = s_of(hz), z = std::exp(s * kT);
    // Eq. 4.17 and 4.30 as written, by Horner.
    const Complex pole = z - (1.0 - alpha * kT), pole2 = z - (1.0 - alpha2 * kT);
    const Complex expected[3] = {wx * wx * kT * kT / (pole * pole), wx * kT / pole, 1.0};
    const Complex low_pass = alpha2 * alpha2 * kT * kT / (pole2 * pole2);
    const Complex expected_z[2] = {low_pass, (z - 1.0) / (kT * wx) * low_pass};
    for (std::size_t l = 0; l < 3; ++l)  // the same rational function evaluated twice: 1e-12
      EXPECT_LE(std::abs(response(f[l], hz) - expected[l]), 1e-12 * std::abs(expected[l])) << hz << " F" << l;
    for (std::size_t l = 0; l < 2; ++l)
      EXPECT_LE(std::abs(response(fz[l], hz) - expected_z[l]), 1e-12 * std::abs(expected_z[l])) << hz;
    // The continuous meaning: F2 ~ wx / (s + alpha), Fz2 ~ (s / wx) alpha2^2 / (s + alpha2)^2. Forward
    // Euler's error is a relative O(w T) (w T / 2 phase, from (z - 1) / T = s (1 + s T / 2 + ...)):
    // bound 0.7 w T (0.08 at 200 Hz).
    EXPECT_LE(std::abs(response(f[1], hz) / (wx / (s + alpha)) - 1.0), 0.7 * std::abs(s) * kT) << hz;
    const Complex continuous_z = s / wx * alpha2 * alpha2 / ((s + alpha2) * (s + alpha2));
    EXPECT_LE(std::abs(response(fz[1], hz) / continuous_z - 1.0), 0.7 * (std::abs(s) + 2 * alpha2) * kT)
        << hz;
  }
  // The low-pass of Eq. 4.30 has unit DC gain, its differentiator none.
  EXPECT_NEAR(std::abs(response(fz[0], 0.0)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(response(fz[1], 0.0)), 0.0, 1e-12);
  // feedforward_response is sum_l w_l F_l.
  const Eigen::Vector3d w(0.3, -2.0, 0.7);
  const std::vector<Complex> c = feedforward_response(f, w, {150.0, 190.0});
  for (std::size_t k = 0; k < 2; ++k) {
    const double hz = k == 0 ? 150.0 : 190.0;
    const Complex expected = 0.3 * response(f[0], hz) - 2.0 * response(f[1], hz) + 0.7 * response(f[2], hz);
    EXPECT_LE(std::abs(c[k] - expected), 1e-12 * std::abs(expected));
  }
}

TEST(ControlFxlms, MultisineHasTheFlatPsdOnTheFftBinsAndIsDeterministic) {
  const Eigen::Index n = 4096;
  const double f_lo = 5.0, f_hi = 500.0, psd = 2.5e-3;
  const Eigen::VectorXd d = flat_psd_multisine(n, kT, f_lo, f_hi, psd, 42);
  const double df = 1.0 / (static_cast<double>(n) * kT);  // 2.44 Hz
  std::vector<double> bins;
  const Eigen::MatrixXcd c = amplitudes({d}, bins);
  // Bins ceil(5 / df) = 3 .. floor(500 / df) = 204.
  ASSERT_EQ(bins.size(), 202u);
  EXPECT_NEAR(bins.front(), 3 * df, 1e-9);
  EXPECT_NEAR(bins.back(), 204 * df, 1e-9);
  const double amplitude = std::sqrt(2 * psd * df);
  for (Eigen::Index m = 0; m < c.rows(); ++m)  // an inverse and a forward FFT of size 4096: ~1e-13
    EXPECT_NEAR(std::abs(c(m, 0)), amplitude, 1e-12 * amplitude) << m;
  // Parseval: the mean square is psd x (number of bins x df).
  EXPECT_NEAR(d.squaredNorm() / static_cast<double>(n), psd * 202 * df, 1e-12 * psd * 202 * df);
  EXPECT_EQ(d, flat_psd_multisine(n, kT, f_lo, f_hi, psd, 42));
  EXPECT_GT((d - flat_psd_multisine(n, kT, f_lo, f_hi, psd, 43)).norm(), 0.5 * d.norm());
}

TEST(ControlFxlms, SisoStageConvergesToTheFixedPointNearTheWienerOptimumAndAttenuatesOver50Db) {
  const StateSpaceModel plant = stage_plant();
  const TransferFunction n_filter = butterworth_band_pass(3, 150.0, 200.0, kT);
  const std::vector<TransferFunction> basis = tame_integrator_basis(kT, 10.0, kCentreHz);
  // Shat: Re S at the band centre (2.17; |S| = 3.33 at -49 deg). What matters is that the phase error
  // of a real gain stays below 90 deg where N passes (S is -48 to -57 deg in 150-200 Hz with the ZOH):
  // then the symmetric part of Re(G_hat^H G) is positive definite (checked below) and the averaged
  // adaptation dw/dt = -Re(G_hat^H (G w + p)) descends. Beyond 90 deg it would climb the cost.
  const double shat = continuous(secondary_path(kWind), kCentreHz).real();

  FxlmsOptions options;  // the thesis: mu = 0.01, eps = 1
  FxlmsController controller({basis}, Eigen::MatrixXd::Constant(1, 1, shat), n_filter, options);
  FxlmsSimulationOptions wiring;
  wiring.reference_inputs = {0};
  wiring.error_outputs = {0};
  const Eigen::MatrixXd period = flat_psd_multisine(kPeriod, kT, 5.0, 500.0, kPsd, 1);
  const Eigen::VectorXd w = converged_mean_weights(plant, period, controller, wiring, 10);

  // The frequency-domain problem of the periodic steady state.
  std::vector<double> bins;
  const Eigen::MatrixXcd c = amplitudes({Eigen::VectorXd(period.col(0))}, bins);
  const FrequencyProblem problem = frequency_problem(frequency_response(plant, bins), {basis},
                                                     Eigen::VectorXd::Constant(1, shat), n_filter, c, bins);
  const Eigen::MatrixXd m = (problem.G_hat.adjoint() * problem.G).real();
  EXPECT_GT(
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (m + m.transpose())).eigenvalues().minCoeff(),
      0.0);
  const Eigen::VectorXd w_fixed = fixed_point(problem, Eigen::Matrix3d::Identity());
  const Eigen::VectorXd w_wiener = wiener(problem.G, problem.p);
  // Eq. 4.10 on the basis scale: C_FF = -k1/s^2 - (d1 + k1/w_ind)/s - d1/w_ind, F = [wx^2/s^2, wx/s, 1].
  const double wx = 2 * M_PI * kCentreHz;
  const Eigen::Vector3d w_ideal(-kK1 / (wx * wx), -(kD1 + kK1 / kWind) / wx, -kD1 / kWind);

  // 1. The implementation: the averaged converged weights are the fixed point of the averaged update.
  // They differ by a term that vanishes with mu: the ripple of the weights (about 1 % rms on w1, w2 at
  // mu = 0.01) correlates with the references. Measured 0.44 % of |w| at mu = 0.01 and 0.10 % at
  // 0.005 (along the ill-determined direction w1 + w3, see below): tolerance 1.5 %.
  EXPECT_LE((w - w_fixed).norm(), 0.015 * w_fixed.norm()) << w.transpose() << " vs " << w_fixed.transpose();

  // 2. The Wiener optimum. FxLMS with a real Shat converges to where Re sum conj(Shat N F) e' = 0, not
  // Re sum conj(S N F) e' = 0: with a residual r* left at the optimum, the two differ by
  // M^-1 Re(G_hat^H r*), amplified along the weak direction (F1 ~ -F3 in a narrow band: singular
  // values of G 90 : 9). That bias, computed from the fixed-point equation, is the tolerance (plus the
  // 1.5 % above); it must stay a small fraction of |w| (the phase error is below 90 deg), and the cost
  // of the converged weights must be close to the minimum.
  const double bias = (w_fixed - w_wiener).norm();
  EXPECT_LE(bias, 0.15 * w_wiener.norm());
  EXPECT_LE((w - w_wiener).norm(), bias + 0.015 * w_fixed.norm());
  const double cost = relative_cost(problem, w), cost_wiener = relative_cost(problem, w_wiener);
  const double cost_fixed = relative_cost(problem, w_fixed);
  EXPECT_LE(cost, 2.0 * cost_wiener);  // within 3 dB of the optimum (the bias costs 2.3 dB)
  EXPECT_LE(cost, 1.05 * cost_fixed);  // the 1.5 % above

  // 3. Eq. 4.10. With the ideal basis [wx^2/s^2, wx/s, 1] on the continuous plant the least-squares
  // solution is Eq. 4.10 exactly (C_FF = -P/S has no residual): the difference of the converged
  // weights comes only from the basis (tame integrators: a relative 2 alpha/w ~ 0.11 rad at 175 Hz;
  // forward Euler: -w T ~ -0.11 rad, both per double integrator) and the ZOH plant. Its effect on the
  // weights is bounded by the residual r_ideal that Eq. 4.10's weights leave in the actual problem:
  // |w_wiener - w_ideal| <= |r_ideal| / sigma_min(G) (least-squares perturbation).
  {
    FrequencyProblem ideal_problem = problem;
    for (Eigen::Index b = 0; b < ideal_problem.G.rows(); ++b) {
      const double f = bins[static_cast<std::size_t>(b)];
      const Complex s = s_of(f), n = response(n_filter, f);
      const Complex p = continuous(primary_path(), f), sp = continuous(secondary_path(kWind), f);
      ideal_problem.p[b] = n * p * c(b, 0);
      const Complex ideal[3] = {wx * wx / (s * s), wx / s, 1.0};
      for (Eigen::Index l = 0; l < 3; ++l)
        ideal_problem.G(b, l) = n * sp * ideal[l] * c(b, 0);
    }
    const Eigen::VectorXd w_continuous = wiener(ideal_problem.G, ideal_problem.p);
    // A 3-column least-squares solve with condition ~ 10: 1e-9 relative.
    EXPECT_LE((w_continuous - w_ideal).norm(), 1e-9 * w_ideal.norm()) << w_continuous.transpose();
    const double sigma_min = std::sqrt(normal_svd(problem.G).singularValues().minCoeff());
    // The residual as a named complex vector: GCC 12 at -O3 reports a false use-after-free in the
    // mixed complex-real product expression.
    const Eigen::VectorXcd residual = problem.G * w_ideal.cast<Complex>() + problem.p;
    const double bound = residual.norm() / sigma_min;
    EXPECT_LE((w_wiener - w_ideal).norm(), bound);
    EXPECT_LE((w - w_ideal).norm(), bound + bias + 0.015 * w_fixed.norm());
    std::printf(
        "[ SISO     ] weights (x1e-3): converged %.4f %.4f %.4f | fixed point %.4f %.4f %.4f | "
        "Wiener %.4f %.4f %.4f | Eq. 4.10 %.4f %.4f %.4f\n",
        1e3 * w[0], 1e3 * w[1], 1e3 * w[2], 1e3 * w_fixed[0], 1e3 * w_fixed[1], 1e3 * w_fixed[2],
        1e3 * w_wiener[0], 1e3 * w_wiener[1], 1e3 * w_wiener[2], 1e3 * w_ideal[0], 1e3 * w_ideal[1],
        1e3 * w_ideal[2]);
    std::printf(
        "[ SISO     ] |w - fixed| = %.2g, |fixed - Wiener| = %.2g, |Wiener - Eq. 4.10| = %.2g "
        "(bound %.2g), relative to |w| = %.3g; cost %.3g (fixed point %.3g, Wiener %.3g, Eq. 4.10 %.3g)\n",
        (w - w_fixed).norm(), bias, (w_wiener - w_ideal).norm(), bound, w_wiener.norm(), cost, cost_fixed,
        cost_wiener, relative_cost(problem, w_ideal));
  }

  // 4. Attenuation, measured: frozen at w, two periods, FFT of a1 over a0 per bin in 150-200 Hz. It
  // must be the frequency-domain prediction P + S C_FF (the transient of the weight change decays as
  // e^(-zeta w1 t) = e^-12 over a period: 1e-4 of |P| is ample) and below -50 dB (thesis: > 50 dB).
  controller.set_weights(w);
  const std::vector<Complex> a1 = frozen_output_amplitudes(plant, period, controller, wiring, bins);
  const std::vector<Eigen::MatrixXcd> h = frequency_response(plant, bins);
  double worst_db = -1e9, passive_db = -1e9;
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const Complex t = a1[b] / c(static_cast<Eigen::Index>(b), 0);  // measured a1 / a0
    const std::vector<Complex> c_ff = feedforward_response(basis, w, {bins[b]});
    const Complex predicted = h[b](0, 0) + h[b](0, 1) * c_ff[0];
    EXPECT_LE(std::abs(t - predicted), 1e-4 * std::abs(h[b](0, 0))) << bins[b];
    if (bins[b] >= 150.0 && bins[b] <= 200.0) {
      worst_db = std::max(worst_db, 20 * std::log10(std::abs(t)));
      passive_db = std::max(passive_db, 20 * std::log10(std::abs(h[b](0, 0))));
    }
  }
  EXPECT_LT(worst_db, -50.0);
  EXPECT_LT(worst_db, passive_db - 20.0);
  std::printf("[ SISO     ] a1/a0 in 150-200 Hz: worst %.1f dB with FxLMS, %.1f dB passive\n", worst_db,
              passive_db);
}

// Two references (y: Eq. 4.17 basis, z: Eq. 4.30 basis), three actuators, one error: 3 x 3 + 3 x 2
// = 15 weights (the thesis' yz case). Synthetic plant: a1 = P_y a0y + P_z a0z + sum_j g_j S0 f_j with
// P_y the 1D stage's primary path, P_z = 0.5 m1 s^2 / (m1 s^2 + d1 s + k1) * wp / (s + wp) (flat in
// the band, like the thesis' z-disturbance) and S0 = s^2 / (m1 s^2 + d1 s + k1) * wa / (s + wa) with
// a fast actuator (wa = 2 pi 2 kHz: S0 is -8 deg in the band with the ZOH, so a real Shat is nearly
// exact). With one error sensor and actuators of one dynamics, only sum_j g_j w_ijl is observable:
// the Wiener problem has a 10-dimensional null space and the minimum-norm solution is the one an
// LMS started from zero reaches (its updates are proportional to Shat_j = g_j s0).
TEST(ControlFxlms, MimoTwoReferencesThreeActuatorsConvergesToTheWienerSolution) {
  const Eigen::Vector3d g(1.0, -0.6, 0.4);
  const double wa = 2 * M_PI * 2000.0, wp = 2 * M_PI * 1000.0;
  const TransferFunction p_z({0.5 * kM1 * wp, 0.0, 0.0}, {kM1, kD1 + kM1 * wp, kK1 + kD1 * wp, kK1 * wp});
  StateSpaceModel s0 = to_state_space(secondary_path(wa));
  s0.B = s0.B * (Eigen::RowVectorXd(5) << 0.0, 0.0, g.transpose()).finished();
  s0.D = Eigen::MatrixXd::Zero(1, 5);
  const StateSpaceModel plant =
      c2d(parallel(parallel(on_input(primary_path(), 0, 5), on_input(p_z, 1, 5)), s0), kT,
          DiscretisationMethod::zero_order_hold);
  const TransferFunction n_filter = butterworth_band_pass(3, 150.0, 200.0, kT);
  const std::vector<std::vector<TransferFunction>> bases = {tame_integrator_basis(kT, 10.0, kCentreHz),
                                                            z_disturbance_basis(kT, 500.0, kCentreHz)};
  const Eigen::VectorXd shat = g * continuous(secondary_path(wa), kCentreHz).real();

  FxlmsController controller(bases, shat, n_filter);  // mu = 0.01, eps = 1
  ASSERT_EQ(controller.weight_count(), 15);
  // The documented order: actuator-major (5 weights per actuator: 3 for y, 2 for z).
  EXPECT_EQ(controller.weight_index(0, 2, 1), 2 * 5 + 1);
  EXPECT_EQ(controller.weight_index(1, 0, 0), 3);
  EXPECT_EQ(controller.weight_index(1, 2, 1), 2 * 5 + 3 + 1);
  FxlmsSimulationOptions wiring;
  wiring.reference_inputs = {0, 1};
  wiring.error_outputs = {0};
  Eigen::MatrixXd period(kPeriod, 2);
  period.col(0) = flat_psd_multisine(kPeriod, kT, 5.0, 500.0, kPsd, 1);
  period.col(1) = flat_psd_multisine(kPeriod, kT, 5.0, 500.0, 0.5 * kPsd, 2);
  const Eigen::VectorXd w = converged_mean_weights(plant, period, controller, wiring, 12);

  std::vector<double> bins;
  const Eigen::MatrixXcd c =
      amplitudes({Eigen::VectorXd(period.col(0)), Eigen::VectorXd(period.col(1))}, bins);
  const FrequencyProblem problem =
      frequency_problem(frequency_response(plant, bins), bases, shat, n_filter, c, bins);
  // The span of the LMS updates: w_ijl = g_j c_il (5 columns, one per (i, l)).
  Eigen::MatrixXd span = Eigen::MatrixXd::Zero(15, 5);
  for (Eigen::Index m = 0; m < 5; ++m)  // m = (i, l)
    for (Eigen::Index j = 0; j < 3; ++j)
      span(j * 5 + m, m) = g[j];
  const Eigen::VectorXd w_fixed = fixed_point(problem, span);
  const Eigen::VectorXd w_wiener = wiener(problem.G, problem.p);
  // The null space is exact (rank 5), the minimum-norm solution lies in the span.
  EXPECT_EQ(normal_svd(problem.G).rank(), 5);
  const Eigen::MatrixXd projector = span * (span.transpose() * span).inverse() * span.transpose();
  EXPECT_LE((w_wiener - projector * w_wiener).norm(), 1e-8 * w_wiener.norm());
  // The converged weights stay in the span to round-off: actuator j's weights are g_j times a common
  // filter (the (i, j, k, l) bookkeeping of the update and of Shat).
  EXPECT_LE((w - projector * w).norm(), 1e-10 * w.norm());
  // Against the fixed point: the O(mu) deviation of the averaged periodic steady state, as in the SISO
  // case (1.5 %), with two references: 2 %.
  EXPECT_LE((w - w_fixed).norm(), 0.02 * w_fixed.norm()) << w.transpose() << "\n" << w_fixed.transpose();
  // Against the Wiener solution: the bias of the real Shat (small here: Shat's phase error is 8 deg)
  // plus the 2 %.
  const double bias = (w_fixed - w_wiener).norm();
  EXPECT_LE(bias, 0.05 * w_wiener.norm());
  EXPECT_LE((w - w_wiener).norm(), bias + 0.02 * w_fixed.norm());
  const double cost = relative_cost(problem, w), cost_wiener = relative_cost(problem, w_wiener);
  EXPECT_LE(cost, 1.25 * cost_wiener);  // within 1 dB of the optimum

  // The frozen controller in the time domain against the prediction: a1_m = p_m + G_m w without N,
  // per bin (transients e^-12 after a period: 1e-4 of the passive amplitude), and the in-band gain.
  controller.set_weights(w);
  const std::vector<Complex> a1 = frozen_output_amplitudes(plant, period, controller, wiring, bins);
  const std::vector<Eigen::MatrixXcd> h = frequency_response(plant, bins);
  const std::vector<Eigen::MatrixXcd> c_ff = controller.response(bins);  // 3 x 2 each
  double controlled = 0.0, passive = 0.0;
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const auto m = static_cast<Eigen::Index>(b);
    const Complex open = h[b](0, 0) * c(m, 0) + h[b](0, 1) * c(m, 1);
    const Complex predicted = open + (h[b].rightCols(3) * c_ff[b] * c.row(m).transpose())(0, 0);
    EXPECT_LE(std::abs(a1[b] - predicted), 1e-4 * std::abs(open)) << bins[b];
    if (bins[b] >= 150.0 && bins[b] <= 200.0) {
      controlled += std::norm(a1[b]);
      passive += std::norm(open);
    }
  }
  const double reduction_db = 10 * std::log10(controlled / passive);
  EXPECT_LT(reduction_db, -25.0);
  std::printf(
      "[ MIMO     ] |w - fixed| / |w| = %.2g, |fixed - Wiener| / |w| = %.2g, |w - Wiener| / |w| = %.2g; "
      "cost %.3g (Wiener %.3g); a1 power in 150-200 Hz %.1f dB below passive\n",
      (w - w_fixed).norm() / w_wiener.norm(), bias / w_wiener.norm(), (w - w_wiener).norm() / w_wiener.norm(),
      cost, cost_wiener, reduction_db);
  std::printf("[ MIMO     ] effective weights sum_j g_j w_ijl / |g|^2: converged");
  const Eigen::VectorXd effective = (span.transpose() * span).inverse() * span.transpose() * w;
  const Eigen::VectorXd effective_wiener = (span.transpose() * span).inverse() * span.transpose() * w_wiener;
  for (Eigen::Index k = 0; k < 5; ++k)
    std::printf(" %.4g", effective[k]);
  std::printf(" | Wiener");
  for (Eigen::Index k = 0; k < 5; ++k)
    std::printf(" %.4g", effective_wiener[k]);
  std::printf("\n");
}

// A small closed loop for the state and error tests: the 1D stage, N of the SISO case, 1 s.
struct SmallLoop {
  StateSpaceModel plant = stage_plant();
  TransferFunction n_filter = butterworth_band_pass(3, 150.0, 200.0, kT);
  std::vector<TransferFunction> basis = tame_integrator_basis(kT, 10.0, kCentreHz);
  double shat = continuous(secondary_path(kWind), kCentreHz).real();
  Eigen::MatrixXd disturbance = flat_psd_multisine(10000, kT, 5.0, 500.0, kPsd, 3);
  FxlmsSimulationOptions wiring;
  SmallLoop() {
    wiring.reference_inputs = {0};
    wiring.error_outputs = {0};
  }
  FxlmsController controller(FxlmsOptions options = {}) const {
    return FxlmsController({basis}, Eigen::MatrixXd::Constant(1, 1, shat), n_filter, std::move(options));
  }
};

TEST(ControlFxlms, TooLargeAStepSizeDivergesWithANumericalError) {
  const SmallLoop loop;
  // mu(n) x'^T x' ~ mu x'^T x' / (eps + x'^T x'): with mu = 50 the update overshoots by far (stable
  // NLMS needs < 2, and the delay of N and S lowers that bound further); the weights grow
  // geometrically and pass the limit 1e6 within the second.
  FxlmsOptions options;
  options.step_size = 50.0;
  FxlmsController controller = loop.controller(options);
  try {
    simulate_fxlms(loop.plant, loop.disturbance, controller, loop.wiring);
    ADD_FAILURE() << "no NumericalError";
  } catch (const NumericalError& error) {
    EXPECT_TRUE(contains(error.what(), "diverged")) << error.what();
    EXPECT_TRUE(contains(error.what(), "smaller step size mu")) << error.what();
  }
  // The thesis' mu = 0.01 on the same loop stays bounded and finite.
  FxlmsController stable = loop.controller();
  const FxlmsSimulationResult result = simulate_fxlms(loop.plant, loop.disturbance, stable, loop.wiring);
  EXPECT_TRUE(result.outputs.array().isFinite().all());
  EXPECT_LT(stable.weights().norm(), 0.1);
  // A tighter weight limit catches the same run (the converging weights reach |w| ~ 0.01).
  FxlmsOptions tight;
  tight.weight_limit = 1e-3;
  FxlmsController limited = loop.controller(tight);
  EXPECT_THROW(simulate_fxlms(loop.plant, loop.disturbance, limited, loop.wiring), NumericalError);
  // Frozen weights and an unstable basis filter (pole 1.5): the command overflows after ~1750 samples
  // and is reported, not returned.
  FxlmsOptions frozen;
  frozen.adapt = false;
  frozen.initial_weights = Eigen::VectorXd::Ones(1);
  // The first order basis filter runs the staged kernel, the second order one (pole 1.5 and 0) the
  // fused SISO kernel; both report it.
  for (const TransferFunction& filter :
       {TransferFunction({1.0}, {1.0, -1.5}, kT), TransferFunction({1.0}, {1.0, -1.5, 0.0}, kT)}) {
    FxlmsController unstable({{filter}}, Eigen::MatrixXd::Ones(1, 1), loop.n_filter, frozen);
    const double one = 1.0;
    double f = 0.0;
    try {
      for (int k = 0; k < 5000; ++k)
        unstable.step(&one, &one, &f);
      ADD_FAILURE() << "no NumericalError";
    } catch (const NumericalError& error) {
      EXPECT_TRUE(contains(error.what(), "commands are not finite")) << error.what();
      EXPECT_GT(unstable.samples(), 1000);
    }
  }
}

TEST(ControlFxlms, FrozenWeightsResetNoiseAndHistory) {
  const SmallLoop loop;
  // Frozen at zero weights: no commands, the plant's own response (lti simulate with zero actuator).
  FxlmsOptions frozen;
  frozen.adapt = false;
  FxlmsController off = loop.controller(frozen);
  const FxlmsSimulationResult open = simulate_fxlms(loop.plant, loop.disturbance, off, loop.wiring);
  Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(loop.disturbance.rows(), 2);
  inputs.col(0) = loop.disturbance.col(0);
  const Eigen::MatrixXd expected = simulate(loop.plant, inputs, Eigen::VectorXd::Zero(loop.plant.states()));
  // The same recursion in another order of summation: round-off ~ 1e-15 of the signal (~0.05).
  EXPECT_LE((open.outputs - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(open.commands.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(off.weights(), Eigen::VectorXd::Zero(3));
  EXPECT_EQ(off.samples(), 10000);

  // Adapting, with the weight history every 1000 samples: 10 rows, the last one the final weights.
  FxlmsSimulationOptions wiring = loop.wiring;
  wiring.history_interval = 1000;
  FxlmsController on = loop.controller();
  const FxlmsSimulationResult adapted = simulate_fxlms(loop.plant, loop.disturbance, on, wiring);
  ASSERT_EQ(adapted.weight_history.rows(), 10);
  ASSERT_EQ(adapted.weight_history.cols(), 3);
  EXPECT_EQ(adapted.weight_history.row(9).transpose(), on.weights());
  EXPECT_GT((adapted.weight_history.row(9) - adapted.weight_history.row(0)).norm(), 0.0);
  // reset() restores the initial state: the same run again gives bit-identical weights.
  const Eigen::VectorXd first = on.weights();
  on.reset();
  EXPECT_EQ(on.samples(), 0);
  EXPECT_EQ(on.weights(), Eigen::VectorXd::Zero(3));
  simulate_fxlms(loop.plant, loop.disturbance, on, wiring);
  EXPECT_EQ(on.weights(), first);
  // Continuing in chunks is the same as one run (state and controller carry over).
  FxlmsController chunked = loop.controller();
  FxlmsSimulationOptions chunk = loop.wiring;
  const FxlmsSimulationResult part1 =
      simulate_fxlms(loop.plant, loop.disturbance.topRows(4000), chunked, chunk);
  chunk.initial_state = part1.final_state;
  const FxlmsSimulationResult part2 =
      simulate_fxlms(loop.plant, loop.disturbance.bottomRows(6000), chunked, chunk);
  EXPECT_EQ(chunked.weights(), first);
  EXPECT_EQ(part2.outputs.bottomRows(1), adapted.outputs.bottomRows(1));

  // Error-sensor noise changes what the controller sees, not the recorded outputs when frozen; with
  // adaptation it changes the weights. Reference noise changes the commands of a frozen controller.
  FxlmsSimulationOptions noisy = loop.wiring;
  noisy.error_noise = 1e-3 * flat_psd_multisine(10000, kT, 100.0, 300.0, 1.0, 9);
  FxlmsOptions fixed_nonzero;
  fixed_nonzero.adapt = false;
  fixed_nonzero.initial_weights = first;
  FxlmsController fixed_a = loop.controller(fixed_nonzero), fixed_b = loop.controller(fixed_nonzero);
  const FxlmsSimulationResult clean = simulate_fxlms(loop.plant, loop.disturbance, fixed_a, loop.wiring);
  const FxlmsSimulationResult with_noise = simulate_fxlms(loop.plant, loop.disturbance, fixed_b, noisy);
  EXPECT_EQ(clean.outputs, with_noise.outputs);
  FxlmsController adapting = loop.controller();
  simulate_fxlms(loop.plant, loop.disturbance, adapting, noisy);
  EXPECT_NE(adapting.weights(), first);
  FxlmsSimulationOptions reference_noise = loop.wiring;
  reference_noise.reference_noise = noisy.error_noise;
  FxlmsController fixed_c = loop.controller(fixed_nonzero);
  const FxlmsSimulationResult shifted =
      simulate_fxlms(loop.plant, loop.disturbance, fixed_c, reference_noise);
  EXPECT_GT((shifted.commands - clean.commands).norm(), 1e-6 * clean.commands.norm());

  // step through Eigen::Ref equals step through pointers; set_weights and weight(i, j, l).
  FxlmsController by_pointer = loop.controller(), by_ref = loop.controller();
  double f_pointer = 0.0;
  Eigen::VectorXd f_ref(1);
  for (Eigen::Index k = 0; k < 200; ++k) {
    const double r = loop.disturbance(k, 0), e = 0.3 * loop.disturbance(k, 0);
    by_pointer.step(&r, &e, &f_pointer);
    by_ref.step(Eigen::VectorXd::Constant(1, r), Eigen::VectorXd::Constant(1, e), f_ref);
    ASSERT_EQ(f_pointer, f_ref[0]);
  }
  by_ref.set_weights(Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(by_ref.weight(0, 0, 1), 2.0);
  const std::vector<Eigen::MatrixXcd> c = by_ref.response({175.0});
  const std::vector<Complex> expected_c =
      feedforward_response(loop.basis, Eigen::Vector3d(1.0, 2.0, 3.0), {175.0});
  EXPECT_LE(std::abs(c[0](0, 0) - expected_c[0]), 1e-15 * std::abs(expected_c[0]));
}

// FxLMS written out as in the header, one DiscreteFilter per signal and nothing shared: N applied
// to every x_il (not commuted into N r_i), the gradient summed over k explicitly. The library's
// kernels reorder all of this (lanes, N once per reference, the norm of x' from ||Shat||_F).
class NaiveFxlms {
 public:
  NaiveFxlms(const std::vector<std::vector<TransferFunction>>& bases, Eigen::MatrixXd shat,
             const std::vector<TransferFunction>& n_sections, double mu, double eps)
      : shat_(std::move(shat)), mu_(mu), eps_(eps) {
    const auto cascade = [&] { return Cascade(n_sections.begin(), n_sections.end()); };
    for (std::size_t i = 0; i < bases.size(); ++i)
      for (const TransferFunction& f : bases[i]) {
        reference_.push_back(i);
        basis_.emplace_back(f);
        n_of_x_.push_back(cascade());
      }
    for (Eigen::Index k = 0; k < shat_.cols(); ++k)
      n_of_e_.push_back(cascade());
    weights_ = Eigen::MatrixXd::Zero(shat_.rows(), static_cast<Eigen::Index>(basis_.size()));
  }
  // Weights actuator-major, like FxlmsController::weights().
  Eigen::VectorXd weights() const {
    const Eigen::MatrixXd transposed = weights_.transpose();
    return Eigen::Map<const Eigen::VectorXd>(transposed.data(), transposed.size());
  }
  void step(const std::vector<double>& r, const std::vector<double>& e, std::vector<double>& f) {
    const auto count = static_cast<Eigen::Index>(basis_.size());
    Eigen::VectorXd x(count), nx(count), ne(shat_.cols());
    for (Eigen::Index m = 0; m < count; ++m) {
      x[m] = basis_[static_cast<std::size_t>(m)].step(r[reference_[static_cast<std::size_t>(m)]]);
      nx[m] = run(n_of_x_[static_cast<std::size_t>(m)], x[m]);
    }
    for (Eigen::Index k = 0; k < shat_.cols(); ++k)
      ne[k] = run(n_of_e_[static_cast<std::size_t>(k)], e[static_cast<std::size_t>(k)]);
    double power = 0.0;  // sum_ijkl x'_ijkl^2, x'_ijkl = Shat_jk N x_il
    for (Eigen::Index j = 0; j < shat_.rows(); ++j)
      for (Eigen::Index k = 0; k < shat_.cols(); ++k)
        for (Eigen::Index m = 0; m < count; ++m)
          power += std::pow(shat_(j, k) * nx[m], 2);
    const double step = mu_ / (eps_ + power);
    for (Eigen::Index j = 0; j < shat_.rows(); ++j) {
      f[static_cast<std::size_t>(j)] = weights_.row(j).dot(x);
      for (Eigen::Index m = 0; m < count; ++m) {
        double gradient = 0.0;
        for (Eigen::Index k = 0; k < shat_.cols(); ++k)
          gradient += shat_(j, k) * nx[m] * ne[k];
        weights_(j, m) -= step * gradient;
      }
    }
  }

 private:
  using Cascade = std::vector<DiscreteFilter>;  // N section by section
  static double run(Cascade& cascade, double input) {
    for (DiscreteFilter& section : cascade)
      input = section.step(input);
    return input;
  }
  Eigen::MatrixXd shat_;
  double mu_, eps_;
  std::vector<std::size_t> reference_;
  std::vector<DiscreteFilter> basis_;
  std::vector<Cascade> n_of_x_, n_of_e_;
  Eigen::MatrixXd weights_;
};

// Runs the library and the naive FxLMS on the same random references and errors (open loop: the
// errors do not depend on the commands) and returns the largest difference of the commands and of
// the final weights, each relative to the largest value.
std::pair<double, double> difference_to_naive(const std::vector<std::vector<TransferFunction>>& bases,
                                              const Eigen::MatrixXd& shat,
                                              const std::vector<TransferFunction>& n_sections,
                                              FxlmsKernel kernel, int samples) {
  FxlmsOptions options;
  options.kernel = kernel;
  options.step_size = 0.05;
  FxlmsController controller(bases, shat, n_sections, options);
  EXPECT_EQ(controller.kernel(), kernel);
  NaiveFxlms naive(bases, shat, n_sections, options.step_size, options.regularisation);
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto references = static_cast<std::size_t>(bases.size());
  const auto errors = static_cast<std::size_t>(shat.cols()),
             actuators = static_cast<std::size_t>(shat.rows());
  std::vector<double> r(references), e(errors), f(actuators), f_naive(actuators);
  double command_difference = 0.0, largest_command = 0.0;
  for (int n = 0; n < samples; ++n) {
    for (double& value : r)
      value = normal(random);
    for (double& value : e)
      value = 0.3 * normal(random);
    controller.step(r.data(), e.data(), f.data());
    naive.step(r, e, f_naive);
    for (std::size_t j = 0; j < actuators; ++j) {
      command_difference = std::max(command_difference, std::abs(f[j] - f_naive[j]));
      largest_command = std::max(largest_command, std::abs(f_naive[j]));
    }
  }
  const Eigen::VectorXd w = controller.weights(), w_naive = naive.weights();
  EXPECT_GT(w_naive.norm(), 0.0);
  return {command_difference / largest_command,
          (w - w_naive).cwiseAbs().maxCoeff() / w_naive.cwiseAbs().maxCoeff()};
}

TEST(ControlFxlms, EveryKernelComputesTheFxlmsRecursionOfTheHeader) {
  // Every code path of the kernels: the fused whole-sample functions for the thesis' yz case (2
  // references with 3 + 2 basis filters, 3 actuators, 1 error, N of order 6) and for SISO (N of
  // order 4); the staged unrolled stages (1 reference, 2 actuators, 2 errors); 4 references
  // with 5 + 1 + 3 + 2 filters (one of order 5), 6 actuators, 5 errors and N of order 10 (the
  // run-time loops); and N as sections, on the yz case (fused, 5 sections of the narrow band
  // 150-200 Hz) and on the run-time path (3 second-order sections and a first-order one).
  // N is a wide band-pass (1-3 kHz) here: a narrow one of high order in one direct-form section is
  // ill-conditioned, and the two orders of evaluation (N F r against F N r) then differ by its
  // amplified round-off, not by a mistake (150-200 Hz: 7e-9 of the largest value at order 6, 6e-6
  // at order 8, 5e-3 at order 10; 1-3 kHz: 4e-14 at order 10).
  const TransferFunction n6 = butterworth_band_pass(3, 1000.0, 3000.0, kT);
  const std::vector<std::vector<TransferFunction>> yz = {tame_integrator_basis(kT, 10.0, kCentreHz),
                                                         z_disturbance_basis(kT, 500.0, kCentreHz)};
  Eigen::MatrixXd shat_yz(3, 1);
  shat_yz << 0.8, -0.5, 0.3;

  std::vector<TransferFunction> five = tame_integrator_basis(kT, 10.0, kCentreHz);
  const std::vector<TransferFunction> z = z_disturbance_basis(kT, 500.0, kCentreHz);
  five.insert(five.end(), z.begin(), z.end());
  // (z - 0.9)^5 / z^5 scaled: a stable 5th-order filter (binomial coefficients of (1 - 0.9 z^-1)^5).
  const TransferFunction fifth({1e-3}, {1.0, -4.5, 8.1, -7.29, 3.2805, -0.59049}, kT);
  const std::vector<std::vector<TransferFunction>> odd = {
      five, {fifth}, {z[0], z[1], TransferFunction({0.2, 0.1}, {1.0, -0.5}, kT)}, z};
  const TransferFunction n10 = butterworth_band_pass(5, 1000.0, 3000.0, kT);
  const Eigen::MatrixXd shat_odd = Eigen::MatrixXd::NullaryExpr(
      6, 5, [](Eigen::Index j, Eigen::Index k) { return std::cos(1.0 + 0.7 * j + 1.3 * k) / 5.0; });

  const TransferFunction n4 = butterworth_band_pass(2, 1000.0, 3000.0, kT);
  const std::vector<std::vector<TransferFunction>> siso = {tame_integrator_basis(kT, 10.0, kCentreHz)};
  const Eigen::MatrixXd shat_siso = Eigen::MatrixXd::Constant(1, 1, 0.7);
  Eigen::MatrixXd shat_two(2, 2);
  shat_two << 0.6, -0.2, 0.3, 0.5;

  const auto one = [](const TransferFunction& filter) { return std::vector<TransferFunction>{filter}; };
  // As sections, even a narrow band of order 10 is well-conditioned (as one polynomial it is
  // refused: butterworth_band_pass's test).
  const std::vector<TransferFunction> narrow_sections = butterworth_band_pass_sections(5, 150.0, 200.0, kT);
  // The run-time path's N: three sections and a first-order one (padded to the second order).
  std::vector<TransferFunction> wide_sections = butterworth_band_pass_sections(3, 1000.0, 3000.0, kT);
  wide_sections.emplace_back(std::vector<double>{0.5, 0.5}, std::vector<double>{1.0, -0.2}, kT);

  std::vector<FxlmsKernel> kernels = {FxlmsKernel::portable};
  if (fxlms_kernel_available(FxlmsKernel::avx2_fma))
    kernels.push_back(FxlmsKernel::avx2_fma);
  else
    std::printf("[ kernels  ] avx2_fma is not available here: only the portable kernel is checked\n");
  for (FxlmsKernel kernel : kernels) {
    // Both evaluations round at ~1e-16 per operation; the filters amplify that by their condition
    // (~1e2 for these poles) and the adaptation is a contraction, so 1e-11 of the largest value
    // leaves a margin of ~100 over the 4e-14 measured, while a wrong index or a missing term gives
    // differences of order 1.
    for (const auto& [bases, shat, n_filter] :
         {std::tuple{yz, shat_yz, one(n6)}, std::tuple{siso, shat_siso, one(n4)},
          std::tuple{siso, shat_two, one(n6)}, std::tuple{odd, shat_odd, one(n10)},
          std::tuple{yz, shat_yz, narrow_sections}, std::tuple{odd, shat_odd, wide_sections}}) {
      const auto [commands, weights] = difference_to_naive(bases, shat, n_filter, kernel, 3000);
      std::printf(
          "[ kernels  ] %s, %zu references, %lld actuators, %lld errors, N in %zu sections: commands %.2g, "
          "weights %.2g\n",
          kernel == FxlmsKernel::portable ? "portable" : "avx2_fma", bases.size(),
          static_cast<long long>(shat.rows()), static_cast<long long>(shat.cols()), n_filter.size(), commands,
          weights);
      EXPECT_LE(commands, 1e-11);
      EXPECT_LE(weights, 1e-11);
    }
  }
  // automatic picks the fastest available; a copy runs on its own arrays.
  FxlmsController automatic(yz, shat_yz, n6);
  EXPECT_EQ(automatic.kernel(), kernels.back());
  FxlmsController copy = automatic;
  const double r[2] = {1.0, -0.5}, e = 0.2;
  double f_original[3], f_copy[3];
  for (int n = 0; n < 50; ++n) {
    automatic.step(r, &e, f_original);
    copy.step(r, &e, f_copy);
    ASSERT_EQ(std::vector<double>(f_original, f_original + 3), std::vector<double>(f_copy, f_copy + 3));
  }
  copy = FxlmsController(yz, shat_yz, n6);  // assignment resets the copy only
  EXPECT_EQ(copy.samples(), 0);
  EXPECT_EQ(automatic.samples(), 50);
  // A non-finite input leaves the controller as it was: the run continues as if it had not happened.
  FxlmsController clean(yz, shat_yz, n6), interrupted(yz, shat_yz, n6);
  const double bad[2] = {1.0, std::nan("")};
  for (int n = 0; n < 20; ++n) {
    if (n == 10) {
      EXPECT_TRUE(contains(input_error_of([&] { interrupted.step(bad, &e, f_copy); }), "reference 1"));
    }
    clean.step(r, &e, f_original);
    interrupted.step(r, &e, f_copy);
  }
  EXPECT_EQ(clean.weights(), interrupted.weights());
  if (!fxlms_kernel_available(FxlmsKernel::avx2_fma)) {
    FxlmsOptions avx;
    avx.kernel = FxlmsKernel::avx2_fma;
    EXPECT_TRUE(contains(input_error_of([&] { FxlmsController(yz, shat_yz, n6, avx); }), "not available"));
  }
}

TEST(ControlFxlms, EveryInvalidArgumentIsAnInputError) {
  const SmallLoop loop;
  const TransferFunction continuous_tf({1.0}, {1.0, 1.0});
  const TransferFunction improper({1.0, 0.0, 0.0}, {1.0, -0.5}, kT);
  const Eigen::MatrixXd shat = Eigen::MatrixXd::Constant(1, 1, loop.shat);
  // DiscreteFilter.
  EXPECT_TRUE(contains(input_error_of([&] { DiscreteFilter f(continuous_tf); }), "continuous"));
  EXPECT_TRUE(contains(input_error_of([&] { DiscreteFilter f(improper); }), "improper"));
  // Bases.
  for (const auto& make : {tame_integrator_basis, z_disturbance_basis}) {
    EXPECT_TRUE(contains(input_error_of([&] { make(0.0, 10.0, 175.0); }), "sample time"));
    EXPECT_TRUE(contains(input_error_of([&] { make(kT, -1.0, 175.0); }), "not > 0"));
    EXPECT_TRUE(contains(input_error_of([&] { make(kT, 10.0, 0.0); }), "scale_hz"));
    EXPECT_TRUE(contains(input_error_of([&] { make(kT, 4000.0, 175.0); }), "unit circle"));  // a T = 2.5
    EXPECT_TRUE(contains(input_error_of([&] { make(kT, std::nan(""), 175.0); }), "not > 0"));
  }
  // feedforward_response.
  const Eigen::Vector3d w3(1.0, 1.0, 1.0);
  EXPECT_TRUE(
      contains(input_error_of([&] { feedforward_response({}, Eigen::VectorXd(), {1.0}); }), "no filters"));
  EXPECT_TRUE(contains(input_error_of([&] { feedforward_response({continuous_tf}, w3.head(1), {1.0}); }),
                       "continuous"));
  EXPECT_TRUE(contains(
      input_error_of([&] {
        feedforward_response({loop.basis[0], TransferFunction({1.0}, {1.0}, 2 * kT)}, w3.head(2), {1.0});
      }),
      "different sample times"));
  EXPECT_TRUE(
      contains(input_error_of([&] { feedforward_response(loop.basis, w3.head(2), {1.0}); }), "weights"));
  EXPECT_TRUE(contains(input_error_of([&] {
                         feedforward_response(loop.basis, Eigen::Vector3d(1.0, std::nan(""), 1.0), {1.0});
                       }),
                       "not finite"));
  EXPECT_TRUE(
      contains(input_error_of([&] { feedforward_response(loop.basis, w3, {INFINITY}); }), "not finite"));
  EXPECT_TRUE(contains(input_error_of([&] {
                         feedforward_response({TransferFunction({1.0}, {1.0, -1.0}, kT)}, w3.head(1), {0.0});
                       }),
                       "on a pole"));
  // The controller.
  const auto make = [&](std::vector<std::vector<TransferFunction>> bases, Eigen::MatrixXd s,
                        TransferFunction n, FxlmsOptions options = {}) {
    FxlmsController c(std::move(bases), std::move(s), n, std::move(options));
  };
  // N as sections: none, one continuous or improper, or two sample times.
  const auto make_sections = [&](std::vector<TransferFunction> sections) {
    FxlmsController c({loop.basis}, shat, sections);
  };
  const std::vector<TransferFunction> sections = butterworth_band_pass_sections(2, 150.0, 200.0, kT);
  EXPECT_TRUE(contains(input_error_of([&] { make_sections({}); }), "no sections"));
  EXPECT_TRUE(contains(input_error_of([&] { make_sections({sections[0], continuous_tf}); }), "section 1"));
  EXPECT_TRUE(contains(input_error_of([&] { make_sections({sections[0], improper}); }), "improper"));
  EXPECT_TRUE(
      contains(input_error_of([&] {
                 make_sections({sections[0], butterworth_band_pass_sections(1, 150.0, 200.0, 2 * kT)[0]});
               }),
               "sample time"));
  EXPECT_TRUE(contains(input_error_of([&] { make({}, shat, loop.n_filter); }), "no references"));
  EXPECT_TRUE(contains(input_error_of([&] { make({{}}, shat, loop.n_filter); }), "no filters"));
  EXPECT_TRUE(contains(input_error_of([&] { make({loop.basis}, shat, continuous_tf); }), "continuous"));
  EXPECT_TRUE(contains(input_error_of([&] { make({loop.basis}, shat, improper); }), "improper"));
  EXPECT_TRUE(contains(input_error_of([&] { make({{improper}}, shat, loop.n_filter); }), "improper"));
  EXPECT_TRUE(contains(input_error_of([&] { make({{continuous_tf}}, shat, loop.n_filter); }), "continuous"));
  EXPECT_TRUE(
      contains(input_error_of([&] { make({{TransferFunction({1.0}, {1.0}, 2 * kT)}}, shat, loop.n_filter); }),
               "sample time"));
  EXPECT_TRUE(
      contains(input_error_of([&] { make({loop.basis}, Eigen::MatrixXd(0, 1), loop.n_filter); }), "0 x 1"));
  EXPECT_TRUE(contains(input_error_of([&] {
                         make({loop.basis}, Eigen::MatrixXd::Constant(1, 1, std::nan("")), loop.n_filter);
                       }),
                       "non-finite"));
  EXPECT_TRUE(contains(
      input_error_of([&] { make({loop.basis}, Eigen::MatrixXd::Zero(2, 1), loop.n_filter); }), "zero"));
  FxlmsOptions bad;
  bad.step_size = 0.0;
  EXPECT_TRUE(contains(input_error_of([&] { make({loop.basis}, shat, loop.n_filter, bad); }), "step size"));
  bad = FxlmsOptions();
  bad.regularisation = -1.0;
  EXPECT_TRUE(
      contains(input_error_of([&] { make({loop.basis}, shat, loop.n_filter, bad); }), "regularisation"));
  bad = FxlmsOptions();
  bad.weight_limit = std::nan("");
  EXPECT_TRUE(
      contains(input_error_of([&] { make({loop.basis}, shat, loop.n_filter, bad); }), "weight limit"));
  bad = FxlmsOptions();
  bad.initial_weights = Eigen::VectorXd::Zero(2);
  EXPECT_TRUE(
      contains(input_error_of([&] { make({loop.basis}, shat, loop.n_filter, bad); }), "initial weights"));
  bad.initial_weights = Eigen::Vector3d(0.0, INFINITY, 0.0);
  EXPECT_TRUE(contains(input_error_of([&] { make({loop.basis}, shat, loop.n_filter, bad); }), "not finite"));
  // Its methods.
  FxlmsController controller = loop.controller();
  const double one = 1.0, nan = std::nan("");
  double f = 0.0;
  EXPECT_TRUE(
      contains(input_error_of([&] { controller.step(&nan, &one, &f); }), "reference 0 is not finite"));
  EXPECT_TRUE(
      contains(input_error_of([&] { controller.step(&one, &nan, &f); }), "error signal 0 is not finite"));
  Eigen::VectorXd commands(2);
  EXPECT_TRUE(contains(
      input_error_of([&] { controller.step(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), commands); }),
      "room for 2 commands"));
  EXPECT_TRUE(contains(input_error_of([&] { controller.weights_per_reference(1); }), "does not exist"));
  EXPECT_TRUE(contains(input_error_of([&] { controller.weight_index(0, 1, 0); }), "does not exist"));
  EXPECT_TRUE(contains(input_error_of([&] { controller.weight_index(0, 0, 3); }), "does not exist"));
  EXPECT_TRUE(
      contains(input_error_of([&] { controller.set_weights(Eigen::VectorXd::Zero(4)); }), "4 weights"));
  EXPECT_TRUE(
      contains(input_error_of([&] { controller.set_weights(Eigen::Vector3d(nan, 0, 0)); }), "not finite"));
  EXPECT_TRUE(contains(input_error_of([&] { controller.set_step_size(-0.1); }), "step size"));

  // The simulation.
  const auto run = [&](const StateSpaceModel& plant, const Eigen::MatrixXd& d,
                       const FxlmsSimulationOptions& o) {
    FxlmsController c = loop.controller();
    simulate_fxlms(plant, d, c, o);
  };
  const Eigen::MatrixXd d = loop.disturbance.topRows(100);
  StateSpaceModel continuous_plant =
      parallel(on_input(primary_path(), 0, 2), on_input(secondary_path(kWind), 1, 2));
  EXPECT_TRUE(contains(input_error_of([&] { run(continuous_plant, d, loop.wiring); }), "continuous"));
  EXPECT_TRUE(contains(input_error_of([&] {
                         run(c2d(continuous_plant, 2 * kT, DiscretisationMethod::zero_order_hold), d,
                             loop.wiring);
                       }),
                       "sample time"));
  StateSpaceModel no_disturbance = loop.plant;
  no_disturbance.B = loop.plant.B.rightCols(1);
  no_disturbance.D = loop.plant.D.rightCols(1);
  EXPECT_TRUE(
      contains(input_error_of([&] { run(no_disturbance, d, loop.wiring); }), "no disturbance inputs"));
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, Eigen::MatrixXd::Zero(100, 2), loop.wiring); }),
                       "disturbance inputs"));
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, Eigen::MatrixXd::Zero(0, 1), loop.wiring); }),
                       "samples (>= 1)"));
  Eigen::MatrixXd d_nan = d;
  d_nan(50, 0) = nan;
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d_nan, loop.wiring); }), "not finite"));
  FxlmsSimulationOptions wiring = loop.wiring;
  wiring.reference_inputs = {0, 0};
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "2 reference inputs"));
  wiring = loop.wiring;
  wiring.reference_inputs = {1};  // the actuator input
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "not a disturbance input"));
  wiring = loop.wiring;
  wiring.error_outputs = {1};
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "does not exist"));
  StateSpaceModel feedthrough = loop.plant;
  feedthrough.D(0, 1) = 1e-9;
  EXPECT_TRUE(contains(input_error_of([&] { run(feedthrough, d, loop.wiring); }), "algebraic"));
  feedthrough = loop.plant;
  feedthrough.D(0, 0) = 0.5;  // disturbance feedthrough is allowed
  EXPECT_NO_THROW(run(feedthrough, d, loop.wiring));
  wiring = loop.wiring;
  wiring.error_noise = Eigen::MatrixXd::Zero(99, 1);
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "error noise is 99 x 1"));
  wiring = loop.wiring;
  wiring.reference_noise = Eigen::MatrixXd::Constant(100, 1, nan);
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "reference noise sample"));
  wiring = loop.wiring;
  wiring.history_interval = -1;
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "history_interval"));
  wiring = loop.wiring;
  wiring.initial_state = Eigen::VectorXd::Zero(2);
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "initial state has 2"));
  wiring.initial_state = Eigen::VectorXd::Constant(loop.plant.states(), nan);
  EXPECT_TRUE(contains(input_error_of([&] { run(loop.plant, d, wiring); }), "initial state is not finite"));

  // The multisine.
  EXPECT_TRUE(contains(input_error_of([] { flat_psd_multisine(1, kT, 5.0, 500.0, 1.0); }), "samples = 1"));
  EXPECT_TRUE(contains(input_error_of([] { flat_psd_multisine(100, 0.0, 5.0, 500.0, 1.0); }), "sample time"));
  EXPECT_TRUE(contains(input_error_of([] { flat_psd_multisine(100, kT, 5.0, 500.0, 0.0); }), "PSD"));
  EXPECT_TRUE(contains(input_error_of([] { flat_psd_multisine(100, kT, 0.0, 500.0, 1.0); }), "band"));
  EXPECT_TRUE(contains(input_error_of([] { flat_psd_multisine(100, kT, 600.0, 500.0, 1.0); }), "band"));
  EXPECT_TRUE(contains(input_error_of([] { flat_psd_multisine(100, kT, 5.0, 5000.0, 1.0); }), "Nyquist"));
  // Bins 100 Hz apart: none in [10, 20] Hz.
  EXPECT_TRUE(
      contains(input_error_of([] { flat_psd_multisine(100, kT, 10.0, 20.0, 1.0); }), "no frequency bin"));
}

}  // namespace
}  // namespace cmfm::control
