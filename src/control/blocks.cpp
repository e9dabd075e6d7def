#include "cmfm/control/blocks.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "../format.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {

namespace {

using Complex = std::complex<double>;
using Polynomial = std::vector<double>;  // descending powers
using detail::format_number;

constexpr int kMaxOrder = 10;

double radians(double frequency_hz) {
  return 2 * M_PI * frequency_hz;
}

void check_frequency(double frequency_hz, const std::string& where, const std::string& what = "frequency") {
  if (!(std::isfinite(frequency_hz) && frequency_hz > 0.0)) {
    throw InputError(where, "the " + what + " " + format_number(frequency_hz) + " Hz is not > 0 and finite",
                     "give a positive frequency [Hz]");
  }
}

void check_damping(double damping_ratio, const std::string& where, const std::string& what = "damping ratio",
                   bool zero_allowed = true) {
  const bool valid = zero_allowed ? damping_ratio >= 0.0 : damping_ratio > 0.0;
  if (!(std::isfinite(damping_ratio) && valid)) {
    throw InputError(where,
                     "the " + what + " " + format_number(damping_ratio) + " is not " +
                         (zero_allowed ? ">= 0" : "> 0") + " and finite",
                     zero_allowed ? "give a damping ratio >= 0 (0.7 for a flat filter)"
                                  : "give a positive damping ratio (it sets the width of the notch)");
  }
}

void check_finite(double value, const std::string& where, const std::string& what) {
  if (!std::isfinite(value))
    throw InputError(where, "the " + what + " is not finite", "give a finite " + what);
}

void check_order(int order, const std::string& where) {
  if (order < 1 || order > kMaxOrder) {
    throw InputError(where,
                     "the order " + std::to_string(order) + " is not in 1.." + std::to_string(kMaxOrder),
                     "give an order from 1 to " + std::to_string(kMaxOrder));
  }
}

void check_continuous(const TransferFunction& transfer_function, const std::string& where,
                      const std::string& what) {
  if (transfer_function.sample_time() != 0.0) {
    throw InputError(
        where, "the " + what + " is discrete (T = " + format_number(transfer_function.sample_time()) + " s)",
        "give a continuous transfer function (sample time 0)");
  }
}

void check_proper(const TransferFunction& transfer_function, const std::string& where,
                  const std::string& what) {
  const std::size_t numerator_degree = transfer_function.numerator().size() - 1;
  const std::size_t denominator_degree = transfer_function.denominator().size() - 1;
  if (numerator_degree > denominator_degree) {
    throw InputError(where,
                     "the " + what + " is improper (numerator degree " + std::to_string(numerator_degree) +
                         " > denominator degree " + std::to_string(denominator_degree) + ")",
                     "give a proper low-pass (at least as many poles as zeros)");
  }
}

Polynomial multiply(const Polynomial& first, const Polynomial& second) {
  Polynomial out(first.size() + second.size() - 1, 0.0);
  for (std::size_t i = 0; i < first.size(); ++i) {
    for (std::size_t j = 0; j < second.size(); ++j)
      out[i + j] += first[i] * second[j];
  }
  return out;
}

// sum += term, aligned at the constant coefficient (the end).
void add_to(Polynomial& sum, const Polynomial& term) {
  if (term.size() > sum.size())
    sum.insert(sum.begin(), term.size() - sum.size(), 0.0);
  const std::size_t offset = sum.size() - term.size();
  for (std::size_t i = 0; i < term.size(); ++i)
    sum[offset + i] += term[i];
}

Complex evaluate(const Polynomial& coefficients, Complex x) {
  Complex value = 0.0;
  for (double c : coefficients)
    value = value * x + c;
  return value;
}

// s^2 + 2 zeta w s + w^2, the denominator of the second-order filters.
Polynomial second_order_denominator(double w, double damping_ratio) {
  return {1.0, 2 * damping_ratio * w, w * w};
}

// The reverse Bessel polynomial theta_n in descending powers: a_k (of s^k) from a_n = 1 by
// a_k = a_(k+1) (2n - k)(k + 1) / (2 (n - k)), the ratio of the factorial formula's terms. Every
// a_k is an integer below 2^53 for n <= 10 (a_0 = 20! / (2^10 10!) = 654729075), so exact.
Polynomial reverse_bessel(int order) {
  Polynomial descending(static_cast<std::size_t>(order) + 1);
  double coefficient = 1.0;
  descending[0] = coefficient;
  for (int k = order - 1; k >= 0; --k) {
    coefficient = coefficient * (2.0 * order - k) * (k + 1.0) / (2.0 * (order - k));
    descending[static_cast<std::size_t>(order - k)] = coefficient;
  }
  return descending;
}

// The x > 0 with |theta(i x)|^2 = 2 theta(0)^2 by bisection: |theta(i x)|^2 is a polynomial in
// x^2 with positive coefficients for Bessel polynomials, so increasing and the root unique. The
// bracket doubles from [0, 1] until it holds the root; the halving stops when the midpoint no
// longer differs from an end (full double precision).
double bessel_half_power_frequency(const Polynomial& theta) {
  const double target = 2.0 * theta.back() * theta.back();
  const auto excess = [&](double x) { return std::norm(evaluate(theta, Complex(0.0, x))) - target; };
  double low = 0.0, high = 1.0;
  while (excess(high) < 0.0) {
    low = high;
    high *= 2.0;
  }
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double middle = 0.5 * (low + high);
    if (middle <= low || middle >= high)
      break;
    (excess(middle) < 0.0 ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

// H2 norm squared of a stable strictly proper model: C P C^T with A P + P A^T + B B^T = 0, solved
// as (I kron A + A kron I) vec(P) = -vec(B B^T).
double h2_norm_squared(const StateSpaceModel& model) {
  const Eigen::Index n = model.states();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd lyapunov(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j)
      lyapunov.block(i * n, j * n, n, n) = identity(i, j) * model.A + model.A(i, j) * identity;
  }
  const Eigen::MatrixXd forcing = -model.B * model.B.transpose();
  const Eigen::VectorXd gramian_vector =
      lyapunov.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(forcing.data(), n * n));
  const Eigen::Map<const Eigen::MatrixXd> gramian(gramian_vector.data(), n, n);
  return (model.C * gramian * model.C.transpose())(0, 0);
}

// The Bessel low-pass of a demodulation filter, with the filter's name in its errors (the
// delegating constructor builds it before the frequencies are checked).
TransferFunction demodulation_bessel(double cutoff_hz, int order) {
  check_frequency(cutoff_hz, "demodulation filter", "low-pass cut-off");
  check_order(order, "demodulation filter");
  return bessel_low_pass(order, cutoff_hz);
}

}  // namespace

TransferFunction product(const TransferFunction& first, const TransferFunction& second) {
  if (first.sample_time() != second.sample_time()) {
    throw InputError("transfer function product",
                     "the sample times differ (" + format_number(first.sample_time()) + " s and " +
                         format_number(second.sample_time()) + " s)",
                     "multiply transfer functions with the same sample time");
  }
  Polynomial numerator = multiply(first.numerator(), second.numerator());
  Polynomial denominator = multiply(first.denominator(), second.denominator());
  while (numerator.size() > 1 && denominator.size() > 1 && numerator.back() == 0.0 &&
         denominator.back() == 0.0) {
    numerator.pop_back();
    denominator.pop_back();
  }
  return TransferFunction(std::move(numerator), std::move(denominator), first.sample_time());
}

TransferFunction second_order_high_pass(double frequency_hz, double damping_ratio) {
  check_frequency(frequency_hz, "second-order high-pass");
  check_damping(damping_ratio, "second-order high-pass");
  const double w = radians(frequency_hz);
  return TransferFunction({1.0, 0.0, 0.0}, second_order_denominator(w, damping_ratio));
}

TransferFunction second_order_low_pass(double frequency_hz, double damping_ratio) {
  check_frequency(frequency_hz, "second-order low-pass");
  check_damping(damping_ratio, "second-order low-pass");
  const double w = radians(frequency_hz);
  return TransferFunction({w * w}, second_order_denominator(w, damping_ratio));
}

TransferFunction first_order_low_pass(double frequency_hz) {
  check_frequency(frequency_hz, "first-order low-pass");
  const double w = radians(frequency_hz);
  return TransferFunction({w}, {1.0, w});
}

TransferFunction zero_block(double frequency_hz) {
  check_frequency(frequency_hz, "zero block");
  const double w = radians(frequency_hz);
  return TransferFunction({1.0 / w, 1.0}, {1.0});
}

TransferFunction lead_lag(double zero_frequency_hz, double pole_frequency_hz) {
  check_frequency(zero_frequency_hz, "lead-lag", "zero frequency");
  check_frequency(pole_frequency_hz, "lead-lag", "pole frequency");
  return TransferFunction({1.0 / radians(zero_frequency_hz), 1.0}, {1.0 / radians(pole_frequency_hz), 1.0});
}

TransferFunction notch(double frequency_hz, double zero_damping_ratio, double pole_damping_ratio) {
  check_frequency(frequency_hz, "notch");
  check_damping(zero_damping_ratio, "notch", "zero damping ratio");
  check_damping(pole_damping_ratio, "notch", "pole damping ratio", false);
  const double w = radians(frequency_hz);
  return TransferFunction(second_order_denominator(w, zero_damping_ratio),
                          second_order_denominator(w, pole_damping_ratio));
}

VirtualMassSkyhook virtual_mass_skyhook(double mass_kg, double suspension_frequency_hz,
                                        double new_frequency_hz, double new_damping_ratio) {
  const std::string where = "virtual mass and skyhook";
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0)) {
    throw InputError(where, "the mass " + format_number(mass_kg) + " kg is not > 0 and finite",
                     "give the suspended mass [kg]");
  }
  check_frequency(suspension_frequency_hz, where, "suspension frequency");
  check_frequency(new_frequency_hz, where, "new suspension frequency");
  check_damping(new_damping_ratio, where, "new damping ratio");
  const double ratio = suspension_frequency_hz / new_frequency_hz;
  return {mass_kg * (ratio * ratio - 1.0),
          2 * new_damping_ratio * mass_kg * ratio * radians(suspension_frequency_hz)};
}

TransferFunction pi_acceleration_feedback(const VirtualMassSkyhook& gains) {
  check_finite(gains.added_mass, "PI acceleration feedback", "added mass Ka");
  check_finite(gains.skyhook_damping, "PI acceleration feedback", "skyhook damping Kv");
  return TransferFunction({-gains.added_mass, -gains.skyhook_damping}, {1.0, 0.0});
}

TransferFunction skyhook_feedback(double skyhook_damping, const TransferFunction& high_pass) {
  check_finite(skyhook_damping, "skyhook feedback", "skyhook damping Kv");
  check_continuous(high_pass, "skyhook feedback", "high-pass");
  return product(TransferFunction({-skyhook_damping}, {1.0, 0.0}), high_pass);
}

TransferFunction coriolis_mode_damping(double gain, double mode_frequency_hz, double damping_ratio,
                                       const TransferFunction& notch_at_actuation) {
  const std::string where = "Coriolis-mode damping";
  check_finite(gain, where, "gain kp");
  check_frequency(mode_frequency_hz, where, "mode frequency");
  check_damping(damping_ratio, where);
  check_continuous(notch_at_actuation, where, "notch");
  const double w = radians(mode_frequency_hz);
  const TransferFunction high_pass({gain, 0.0, 0.0}, second_order_denominator(w, damping_ratio));
  const TransferFunction roll_off({2 * w}, {1.0, 2 * w});
  return product(product(high_pass, roll_off), notch_at_actuation);
}

TransferFunction cms_position_feedback(double gain, double coriolis_frequency_hz,
                                       double actuation_frequency_hz) {
  const std::string where = "CMS position feedback";
  check_finite(gain, where, "gain kp");
  check_frequency(coriolis_frequency_hz, where, "Coriolis frequency");
  check_frequency(actuation_frequency_hz, where, "actuation frequency");
  const TransferFunction low_pass = second_order_low_pass(coriolis_frequency_hz, 0.005);  // 2 zeta = 0.01
  return product(TransferFunction({gain}, {1.0}),
                 product(low_pass, notch(actuation_frequency_hz, 5e-5, 0.05)));
}

TransferFunction bessel_low_pass(int order, double cutoff_hz) {
  check_order(order, "Bessel low-pass");
  check_frequency(cutoff_hz, "Bessel low-pass", "cut-off frequency");
  const Polynomial theta = reverse_bessel(order);
  // theta(s / a) with a = wc / x3; descending coefficient k (of s^(n-k)) times a^-(n-k), then the
  // whole scaled by a^n to make it monic: theta_k a^k.
  const double scale = radians(cutoff_hz) / bessel_half_power_frequency(theta);
  Polynomial denominator(theta.size());
  double power = 1.0;
  for (std::size_t k = 0; k < theta.size(); ++k) {
    denominator[k] = theta[k] * power;
    power *= scale;
  }
  const double dc_gain_numerator = denominator.back();  // read before the move below
  return TransferFunction({dc_gain_numerator}, std::move(denominator));
}

TransferFunction butterworth_low_pass(int order, double cutoff_hz) {
  check_order(order, "Butterworth low-pass");
  check_frequency(cutoff_hz, "Butterworth low-pass", "cut-off frequency");
  const double w = radians(cutoff_hz);
  std::vector<Complex> poles;
  for (int k = 0; k < order; ++k)
    poles.push_back(std::polar(w, M_PI * (2.0 * k + order + 1.0) / (2.0 * order)));
  return TransferFunction::from_zeros_poles_gain({}, poles, std::pow(w, order));
}

namespace {

// The discrete Butterworth band-pass: its poles in conjugate pairs (one pair per section; the zeros
// are at z = 1 (s = 0) and z = -1 (s = infinity), one of each per pair) and the prewarped centre.
struct ButterworthBandPass {
  std::vector<std::pair<Complex, Complex>> pole_pairs;
  double centre_hz = 0.0;  // sqrt(w1 w2) on the discrete frequency axis

  // |(z - 1)(z + 1) / ((z - p)(z - q))| of pair k at the centre, from the factors (no polynomial).
  double section_gain(std::size_t k, double sample_time) const {
    const Complex z = std::exp(Complex(0.0, 2 * M_PI * centre_hz * sample_time));
    return std::abs((z - 1.0) * (z + 1.0) / ((z - pole_pairs[k].first) * (z - pole_pairs[k].second)));
  }
};

// Validates the arguments. Prewarped edges; analogue band-pass poles from the low-pass prototype
// p_k by s^2 - p_k B s + w1 w2 = 0; then z = (1 + s T / 2) / (1 - s T / 2).
ButterworthBandPass butterworth_band_pass_design(int order, double f_low_hz, double f_high_hz,
                                                 double sample_time) {
  if (order < 1 || order > 10)
    throw InputError("Butterworth band-pass", "the order " + std::to_string(order) + " is not in 1 ... 10",
                     "give an order from 1 to 10");
  if (!(std::isfinite(sample_time) && sample_time > 0.0 && f_low_hz > 0.0 && f_high_hz > f_low_hz &&
        f_high_hz < 0.5 / sample_time)) {
    throw InputError("Butterworth band-pass",
                     "the band " + format_number(f_low_hz) + " ... " + format_number(f_high_hz) +
                         " Hz at T = " + format_number(sample_time) +
                         " s is empty or reaches the Nyquist frequency",
                     "give 0 < f_low < f_high < 1 / (2 T)");
  }
  const double w1 = 2 / sample_time * std::tan(M_PI * f_low_hz * sample_time);
  const double w2 = 2 / sample_time * std::tan(M_PI * f_high_hz * sample_time);
  const double width = w2 - w1, centre2 = w1 * w2;
  std::vector<Complex> upper, real;  // the poles above the real axis, the real ones
  for (int k = 0; k < order; ++k) {
    const Complex p = std::exp(Complex(0.0, M_PI * (2 * k + order + 1) / (2.0 * order)));
    const Complex root = std::sqrt(p * p * width * width - 4 * centre2);
    for (const Complex s : {(p * width + root) / 2.0, (p * width - root) / 2.0}) {
      const Complex z = (1.0 + s * sample_time / 2.0) / (1.0 - s * sample_time / 2.0);
      // The prototype's real pole (odd order) gives a real pair when the band is wider than its
      // centre; the others come as z and conj z from p_k and p_(n-1-k).
      if (std::abs(z.imag()) <= 1e-12 * std::abs(z))
        real.push_back(z.real());
      else if (z.imag() > 0.0)
        upper.push_back(z);
    }
  }
  ButterworthBandPass design;
  for (const Complex& z : upper)
    design.pole_pairs.emplace_back(z, std::conj(z));
  for (std::size_t r = 0; r + 1 < real.size(); r += 2)
    design.pole_pairs.emplace_back(real[r], real[r + 1]);
  design.centre_hz = std::atan(std::sqrt(centre2) * sample_time / 2) / (M_PI * sample_time);
  return design;
}

}  // namespace

std::vector<TransferFunction> butterworth_band_pass_sections(int order, double f_low_hz, double f_high_hz,
                                                             double sample_time) {
  const ButterworthBandPass design = butterworth_band_pass_design(order, f_low_hz, f_high_hz, sample_time);
  std::vector<TransferFunction> sections;
  for (std::size_t k = 0; k < design.pole_pairs.size(); ++k) {
    const auto& [pole, other] = design.pole_pairs[k];
    sections.push_back(TransferFunction::from_zeros_poles_gain(
        {1.0, -1.0}, {pole, other}, 1.0 / design.section_gain(k, sample_time), sample_time));
  }
  return sections;
}

TransferFunction butterworth_band_pass(int order, double f_low_hz, double f_high_hz, double sample_time) {
  const ButterworthBandPass design = butterworth_band_pass_design(order, f_low_hz, f_high_hz, sample_time);
  std::vector<Complex> zeros, poles;
  double gain = 1.0;
  for (std::size_t k = 0; k < design.pole_pairs.size(); ++k) {
    zeros.insert(zeros.end(), {1.0, -1.0});
    poles.insert(poles.end(), {design.pole_pairs[k].first, design.pole_pairs[k].second});
    gain /= design.section_gain(k, sample_time);
  }
  const TransferFunction filter = TransferFunction::from_zeros_poles_gain(zeros, poles, gain, sample_time);
  // The expanded denominator of a narrow band of high order no longer has the designed poles (at
  // 10 kHz, 150-200 Hz: order 5 moves them by 5e-3, twice their distance to the unit circle, and the
  // response is 16 % off; order 6 is unstable). Its roots (the eigenvalues of the companion matrix,
  // backward stable) must stay within 1 % of each designed pole's distance to the unit circle.
  const Eigen::VectorXcd roots = control::poles(to_state_space(filter));
  double worst = 0.0;
  for (const Complex& pole : poles)
    worst = std::max(worst, (roots.array() - pole).abs().minCoeff() / (1.0 - std::abs(pole)));
  if (!(worst <= 1e-2)) {
    throw InputError("Butterworth band-pass",
                     "order " + std::to_string(order) + " over " + format_number(f_low_hz) + " ... " +
                         format_number(f_high_hz) + " Hz at T = " + format_number(sample_time) +
                         " s is ill-conditioned as one polynomial ratio: its coefficients move a pole by " +
                         format_number(worst) + " times its distance to the unit circle",
                     "use butterworth_band_pass_sections (FxlmsController takes N as sections), or a "
                     "lower order or a wider band");
  }
  return filter;
}

TransferFunction low_pass_to_band_pass(const TransferFunction& low_pass, double centre_hz) {
  const std::string where = "low-pass to band-pass";
  check_frequency(centre_hz, where, "centre frequency");
  check_continuous(low_pass, where, "low-pass");
  check_proper(low_pass, where, "low-pass");
  const double w0 = radians(centre_hz);
  const Polynomial quadratic = {1.0, 0.0, w0 * w0}, doubled_s = {2.0, 0.0};
  const std::size_t n = low_pass.denominator().size() - 1;
  // p^(n - j) -> (s^2 + w0^2)^(n - j) (2 s)^j: powers of both factors up to n.
  std::vector<Polynomial> quadratic_power{{1.0}}, doubled_s_power{{1.0}};
  for (std::size_t k = 1; k <= n; ++k) {
    quadratic_power.push_back(multiply(quadratic_power.back(), quadratic));
    doubled_s_power.push_back(multiply(doubled_s_power.back(), doubled_s));
  }
  const auto substitute = [&](const Polynomial& coefficients) {
    const std::size_t degree = coefficients.size() - 1;
    Polynomial out{0.0};
    for (std::size_t j = 0; j <= degree; ++j) {
      Polynomial term = multiply(quadratic_power[degree - j], doubled_s_power[n - degree + j]);
      for (double& c : term)
        c *= coefficients[j];
      add_to(out, term);
    }
    return out;
  };
  return TransferFunction(substitute(low_pass.numerator()), substitute(low_pass.denominator()));
}

DemodulationFilter::DemodulationFilter(double actuation_frequency_hz, double cutoff_hz, int bessel_order)
    : DemodulationFilter(actuation_frequency_hz, cutoff_hz, demodulation_bessel(cutoff_hz, bessel_order)) {}

DemodulationFilter::DemodulationFilter(double actuation_frequency_hz, double cutoff_hz,
                                       TransferFunction low_pass)
    : actuation_frequency_hz_(actuation_frequency_hz), cutoff_hz_(cutoff_hz), low_pass_(std::move(low_pass)) {
  const std::string where = "demodulation filter";
  check_frequency(actuation_frequency_hz, where, "actuation frequency");
  check_frequency(cutoff_hz, where, "low-pass cut-off");
  if (!(cutoff_hz < actuation_frequency_hz)) {
    throw InputError(where,
                     "the low-pass cut-off " + format_number(cutoff_hz) +
                         " Hz is not below the actuation frequency " + format_number(actuation_frequency_hz) +
                         " Hz",
                     "give a cut-off well below the actuation frequency (the mixing's image at twice the "
                     "actuation frequency must be filtered out)");
  }
  check_continuous(low_pass_, where, "low-pass");
  check_proper(low_pass_, where, "low-pass");
}

std::complex<double> DemodulationFilter::gain(double frequency_hz) const {
  if (!(std::isfinite(frequency_hz) && frequency_hz >= 0.0)) {
    throw InputError("demodulation filter gain",
                     "the frequency " + format_number(frequency_hz) + " Hz is not >= 0 and finite",
                     "give a one-sided frequency f >= 0 [Hz]");
  }
  const Complex s(0.0, radians(frequency_hz - actuation_frequency_hz_));
  const Complex value = evaluate(low_pass_.numerator(), s) / evaluate(low_pass_.denominator(), s);
  if (!(std::isfinite(value.real()) && std::isfinite(value.imag()))) {
    throw InputError("demodulation filter gain",
                     "the low-pass has a pole at " + format_number(frequency_hz - actuation_frequency_hz_) +
                         " Hz, where " + format_number(frequency_hz) + " Hz mixes to",
                     "leave that frequency out or give a low-pass without poles on the imaginary axis");
  }
  return value;
}

TransferFunction DemodulationFilter::band_pass() const {
  return low_pass_to_band_pass(low_pass_, actuation_frequency_hz_);
}

double DemodulationFilter::noise_bandwidth_hz() const {
  const std::string where = "demodulation noise bandwidth";
  const Polynomial& numerator = low_pass_.numerator();
  const Polynomial& denominator = low_pass_.denominator();
  const std::size_t n = denominator.size() - 1;
  if (numerator.size() - 1 >= n) {
    throw InputError(
        where, "the low-pass is not strictly proper, so |F_LP|^2 does not decay and its integral diverges",
        "give a low-pass with more poles than zeros");
  }
  // G(p) = F_LP(wc p) with wc = 2 pi f_c: coefficients of order O(1) for a low-pass near f_c, which
  // keeps the Lyapunov solve well conditioned. Then the integral over nu [Hz] is wc ||G||_2^2.
  const double wc = radians(cutoff_hz_);
  const auto normalised = [&](const Polynomial& coefficients) {
    Polynomial out(coefficients.size());
    const std::size_t degree = coefficients.size() - 1;
    for (std::size_t k = 0; k <= degree; ++k)
      out[k] = coefficients[k] * std::pow(wc, static_cast<double>(degree - k) - static_cast<double>(n));
    return out;
  };
  const StateSpaceModel model =
      to_state_space(TransferFunction(normalised(numerator), normalised(denominator)));
  if (!is_stable(model)) {
    throw InputError(where, "the low-pass is not stable, so the integral of |F_LP|^2 diverges",
                     "give a low-pass with every pole in the left half-plane");
  }
  return wc * h2_norm_squared(model);
}

}  // namespace cmfm::control
