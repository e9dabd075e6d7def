#include "cmfm/control/lti.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unsupported/Eigen/MatrixFunctions>

#include "../balancing.hpp"
#include "../format.hpp"
#include "cmfm/control/frequency_response.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {

namespace {

using Complex = std::complex<double>;
using detail::format_number;

std::string size_text(const Eigen::MatrixXd& matrix) {
  return std::to_string(matrix.rows()) + " x " + std::to_string(matrix.cols());
}

void check_sample_time(double sample_time, const std::string& where) {
  if (!(std::isfinite(sample_time) && sample_time >= 0.0)) {
    throw InputError(where, "the sample time " + format_number(sample_time) + " s is not >= 0 and finite",
                     "give 0 for a continuous model or the period T > 0 [s] of a discrete one");
  }
}

void check_same_sample_time(const StateSpaceModel& first, const StateSpaceModel& second,
                            const std::string& where) {
  if (first.sample_time != second.sample_time) {
    throw InputError(where,
                     "the sample times differ (" + format_number(first.sample_time) + " s and " +
                         format_number(second.sample_time) + " s)",
                     "discretise both with the same period (c2d), or connect continuous models only");
  }
}

Eigen::MatrixXd block_diagonal(const Eigen::MatrixXd& first, const Eigen::MatrixXd& second) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(first.rows() + second.rows(), first.cols() + second.cols());
  out.topLeftCorner(first.rows(), first.cols()) = first;
  out.bottomRightCorner(second.rows(), second.cols()) = second;
  return out;
}

// prod(x - roots) in descending powers. Conjugate pairs give real coefficients up to round-off,
// whose imaginary parts are dropped (the pairing was checked before).
std::vector<double> polynomial_from_roots(const std::vector<Complex>& roots) {
  std::vector<Complex> coefficients{1.0};
  for (const Complex& root : roots) {
    coefficients.push_back(0.0);
    for (std::size_t i = coefficients.size() - 1; i > 0; --i)
      coefficients[i] -= root * coefficients[i - 1];
  }
  std::vector<double> out;
  for (const Complex& c : coefficients)
    out.push_back(c.real());
  return out;
}

void check_conjugate_pairs(const std::vector<Complex>& roots, const std::string& what) {
  std::vector<bool> matched(roots.size(), false);
  for (std::size_t i = 0; i < roots.size(); ++i) {
    const Complex& root = roots[i];
    if (!(std::isfinite(root.real()) && std::isfinite(root.imag()))) {
      throw InputError("transfer function", "a " + what + " is not finite", "give finite " + what + "s");
    }
    const double tolerance = 1e-9 * std::abs(root);
    if (matched[i] || std::abs(root.imag()) <= tolerance)
      continue;
    bool found = false;
    for (std::size_t j = i + 1; j < roots.size() && !found; ++j) {
      if (!matched[j] && std::abs(roots[j] - std::conj(root)) <= tolerance) {
        matched[j] = found = true;
      }
    }
    if (!found) {
      const std::string text = format_number(root.real()) + (root.imag() < 0 ? " - " : " + ") +
                               format_number(std::abs(root.imag())) + "i";
      throw InputError("transfer function", "the complex " + what + " " + text + " has no conjugate partner",
                       "add its conjugate so that the coefficients are real");
    }
  }
}

std::vector<double> strip_leading_zeros(std::vector<double> coefficients) {
  const auto first =
      std::find_if(coefficients.begin(), coefficients.end(), [](double c) { return c != 0.0; });
  if (first == coefficients.end())
    return {0.0};
  coefficients.erase(coefficients.begin(), first);
  return coefficients;
}

void check_coefficients(const std::vector<double>& coefficients, const std::string& what) {
  if (coefficients.empty())
    throw InputError("transfer function", "the " + what + " has no coefficients", "give at least one");
  for (double c : coefficients) {
    if (!std::isfinite(c))
      throw InputError("transfer function", "a " + what + " coefficient is not finite", "give finite values");
  }
}

// Bisection in log f of a sign change of `value` between f_low and f_high, to a relative width of
// 1e-12: about 33 halvings of a step of the 200-per-decade grid (log2(0.0116 / 1e-12)).
template <typename Function>
double bisect_log(Function value, double f_low, double f_high) {
  const bool low_positive = value(f_low) > 0.0;
  while (f_high - f_low > 1e-12 * f_high) {
    const double middle = std::sqrt(f_low * f_high);
    if ((value(middle) > 0.0) == low_positive) {
      f_low = middle;
    } else {
      f_high = middle;
    }
  }
  return std::sqrt(f_low * f_high);
}

}  // namespace

void validate(const StateSpaceModel& model, const std::string& where) {
  const Eigen::Index n = model.A.rows(), m = model.B.cols(), p = model.C.rows();
  const std::string sizes = " (A " + size_text(model.A) + ", B " + size_text(model.B) + ", C " +
                            size_text(model.C) + ", D " + size_text(model.D) + ")";
  if (model.A.cols() != n || model.B.rows() != n || model.C.cols() != n || model.D.rows() != p ||
      model.D.cols() != m) {
    throw InputError(where, "the matrix dimensions do not fit" + sizes,
                     "give A n x n, B n x inputs, C outputs x n and D outputs x inputs");
  }
  const auto finite = [](const Eigen::MatrixXd& matrix) { return matrix.array().isFinite().all(); };
  if (!(finite(model.A) && finite(model.B) && finite(model.C) && finite(model.D))) {
    throw InputError(where, "a matrix has a non-finite entry (NaN or inf)", "give finite matrices");
  }
  check_sample_time(model.sample_time, where);
}

TransferFunction::TransferFunction(std::vector<double> numerator, std::vector<double> denominator,
                                   double sample_time)
    : sample_time_(sample_time) {
  check_coefficients(numerator, "numerator");
  check_coefficients(denominator, "denominator");
  check_sample_time(sample_time, "transfer function");
  numerator_ = strip_leading_zeros(std::move(numerator));
  denominator_ = strip_leading_zeros(std::move(denominator));
  if (denominator_.size() == 1 && denominator_[0] == 0.0) {
    throw InputError("transfer function", "the denominator is zero", "give a non-zero denominator");
  }
}

TransferFunction TransferFunction::from_zeros_poles_gain(const std::vector<Complex>& zeros,
                                                         const std::vector<Complex>& poles, double gain,
                                                         double sample_time) {
  if (!std::isfinite(gain))
    throw InputError("transfer function", "the gain is not finite", "give a finite gain");
  check_conjugate_pairs(zeros, "zero");
  check_conjugate_pairs(poles, "pole");
  std::vector<double> numerator = polynomial_from_roots(zeros);
  for (double& c : numerator)
    c *= gain;
  return TransferFunction(std::move(numerator), polynomial_from_roots(poles), sample_time);
}

StateSpaceModel to_state_space(const TransferFunction& transfer_function) {
  const std::vector<double>& numerator = transfer_function.numerator();
  const std::vector<double>& denominator = transfer_function.denominator();
  const Eigen::Index n = static_cast<Eigen::Index>(denominator.size()) - 1;
  if (static_cast<Eigen::Index>(numerator.size()) - 1 > n) {
    throw InputError("transfer function",
                     "is improper (numerator degree " + std::to_string(numerator.size() - 1) +
                         " > denominator degree " + std::to_string(n) + ") and has no state space",
                     "add poles (e.g. a roll-off far above the band of interest) to make it proper");
  }
  // Monic denominator x^n + a1 x^(n-1) + ... + an; numerator b0 x^n + ... + bn padded in front.
  const double leading = denominator[0];
  Eigen::VectorXd a(n + 1), b = Eigen::VectorXd::Zero(n + 1);
  for (Eigen::Index i = 0; i <= n; ++i)
    a[i] = denominator[static_cast<std::size_t>(i)] / leading;
  const Eigen::Index offset = n + 1 - static_cast<Eigen::Index>(numerator.size());
  for (std::size_t i = 0; i < numerator.size(); ++i)
    b[offset + static_cast<Eigen::Index>(i)] = numerator[i] / leading;

  StateSpaceModel out;
  out.sample_time = transfer_function.sample_time();
  out.A = Eigen::MatrixXd::Zero(n, n);
  out.B = Eigen::MatrixXd::Zero(n, 1);
  out.C = Eigen::MatrixXd::Zero(1, n);
  out.D = Eigen::MatrixXd::Constant(1, 1, b[0]);
  if (n > 0) {
    out.A.row(0) = -a.tail(n).transpose();
    out.A.bottomLeftCorner(n - 1, n - 1).setIdentity();
    out.B(0, 0) = 1.0;
    // Strictly proper remainder: (b - b0 a) without its leading term.
    out.C.row(0) = (b.tail(n) - b[0] * a.tail(n)).transpose();
  }
  return out;
}

StateSpaceModel series(const StateSpaceModel& first, const StateSpaceModel& second) {
  validate(first, "series: first model");
  validate(second, "series: second model");
  check_same_sample_time(first, second, "series");
  if (first.outputs() != second.inputs()) {
    throw InputError("series",
                     "the first model has " + std::to_string(first.outputs()) + " outputs, the second " +
                         std::to_string(second.inputs()) + " inputs",
                     "connect models whose sizes match (y1 = u2)");
  }
  // x1' = A1 x1 + B1 u, x2' = A2 x2 + B2 (C1 x1 + D1 u), y = C2 x2 + D2 (C1 x1 + D1 u).
  StateSpaceModel out;
  out.sample_time = first.sample_time;
  out.A = block_diagonal(first.A, second.A);
  out.A.bottomLeftCorner(second.states(), first.states()) = second.B * first.C;
  out.B.resize(first.states() + second.states(), first.inputs());
  out.B << first.B, second.B * first.D;
  out.C.resize(second.outputs(), first.states() + second.states());
  out.C << second.D * first.C, second.C;
  out.D = second.D * first.D;
  return out;
}

StateSpaceModel parallel(const StateSpaceModel& first, const StateSpaceModel& second) {
  validate(first, "parallel: first model");
  validate(second, "parallel: second model");
  check_same_sample_time(first, second, "parallel");
  if (first.inputs() != second.inputs() || first.outputs() != second.outputs()) {
    throw InputError("parallel",
                     "the models have different sizes (" + std::to_string(first.outputs()) + " x " +
                         std::to_string(first.inputs()) + " and " + std::to_string(second.outputs()) + " x " +
                         std::to_string(second.inputs()) + " outputs x inputs)",
                     "add models with the same inputs and outputs");
  }
  StateSpaceModel out;
  out.sample_time = first.sample_time;
  out.A = block_diagonal(first.A, second.A);
  out.B.resize(first.states() + second.states(), first.inputs());
  out.B << first.B, second.B;
  out.C.resize(first.outputs(), first.states() + second.states());
  out.C << first.C, second.C;
  out.D = first.D + second.D;
  return out;
}

StateSpaceModel feedback(const StateSpaceModel& plant, const StateSpaceModel& controller, FeedbackSign sign) {
  validate(plant, "feedback: plant");
  validate(controller, "feedback: controller");
  check_same_sample_time(plant, controller, "feedback");
  if (controller.inputs() != plant.outputs() || controller.outputs() != plant.inputs()) {
    throw InputError("feedback",
                     "the controller is " + std::to_string(controller.outputs()) + " x " +
                         std::to_string(controller.inputs()) + " (outputs x inputs), the plant " +
                         std::to_string(plant.outputs()) + " x " + std::to_string(plant.inputs()),
                     "give a controller with the plant's outputs as inputs and its inputs as outputs");
  }
  const double sigma = sign == FeedbackSign::negative ? -1.0 : 1.0;  // u = r + sigma K y
  const Eigen::Index n = plant.states(), nk = controller.states(), p = plant.outputs(), m = plant.inputs();
  // y = C x + D (r + sigma (Ck xk + Dk y))  =>  (I - sigma D Dk) y = C x + sigma D Ck xk + D r.
  const Eigen::MatrixXd loop = Eigen::MatrixXd::Identity(p, p) - sigma * plant.D * controller.D;
  const Eigen::PartialPivLU<Eigen::MatrixXd> loop_lu(loop);
  // Singular within the round-off of the terms it is formed from (Rohn's componentwise distance
  // to singularity): with E = I + |D Dk| the entrywise size of those terms, a relative
  // perturbation eta of them makes the matrix singular iff eta rho(|loop^-1| E) >= 1. Round-off
  // is taken as eta = 1e-12 (a margin over eps for the products that formed D Dk). A norm- or
  // singular-value test is wrong both ways: the LU's rcond is 1 for any non-zero 1 x 1 matrix,
  // so 1 - 1 = 2e-16 passed, and [[1, 0], [c, 1]] (a large gain on a triangular loop, determinant
  // 1) has a smallest singular value 1/c and was refused.
  double growth = std::numeric_limits<double>::infinity();
  if (p > 0) {
    const Eigen::MatrixXd sizes = Eigen::MatrixXd::Identity(p, p) + (plant.D * controller.D).cwiseAbs();
    const Eigen::MatrixXd amplified = loop_lu.inverse().cwiseAbs() * sizes;
    if (amplified.allFinite())
      growth = amplified.eigenvalues().cwiseAbs().maxCoeff();
  }
  if (p > 0 && !(1e-12 * growth < 1.0)) {
    throw InputError("feedback",
                     "the loop is not well posed: I " + std::string(sigma < 0 ? "+" : "-") +
                         " D_plant D_controller is singular within round-off (componentwise distance " +
                         format_number(1.0 / growth) + ")",
                     "remove the direct feedthrough of the plant or of the controller");
  }
  Eigen::MatrixXd output_on_states(p, n + nk);
  output_on_states << plant.C, sigma * plant.D * controller.C;
  // y = Cy X + Dy r. (Eigen's triangular solve reads element (0, 0) of an empty right-hand
  // side, undefined behaviour that UBSan reports: static gains have no states.)
  const Eigen::MatrixXd output_states =
      n + nk > 0 ? Eigen::MatrixXd(loop_lu.solve(output_on_states)) : Eigen::MatrixXd(p, 0);
  const Eigen::MatrixXd output_reference = loop_lu.solve(plant.D);
  // u = r + sigma (Ck xk + Dk y).
  Eigen::MatrixXd input_states = sigma * controller.D * output_states;
  input_states.rightCols(nk) += sigma * controller.C;
  const Eigen::MatrixXd input_reference =
      Eigen::MatrixXd::Identity(m, m) + sigma * controller.D * output_reference;

  StateSpaceModel out;
  out.sample_time = plant.sample_time;
  out.A = block_diagonal(plant.A, controller.A);
  out.A.topRows(n) += plant.B * input_states;
  out.A.bottomRows(nk) += controller.B * output_states;
  out.B.resize(n + nk, m);
  out.B << plant.B * input_reference, controller.B * output_reference;
  out.C = output_states;
  out.D = output_reference;
  return out;
}

std::vector<Eigen::MatrixXcd> frequency_response(const StateSpaceModel& model,
                                                 const std::vector<double>& frequencies_hz) {
  validate(model, "frequency response");
  std::vector<Eigen::MatrixXcd> out;
  out.reserve(frequencies_hz.size());
  for (double frequency : frequencies_hz) {
    if (!std::isfinite(frequency)) {
      throw InputError("frequency response", "a frequency is not finite", "give finite frequencies [Hz]");
    }
  }
  const FrequencyResponse response(model, frequencies_hz.size());
  for (double frequency : frequencies_hz) {
    out.push_back(response.at(frequency));
    if (!out.back().array().isFinite().all()) {
      throw InputError("frequency response",
                       "the frequency " + format_number(frequency) + " Hz is on a pole of the model",
                       "leave that frequency out (the response is infinite there)");
    }
  }
  return out;
}

namespace {

// S^-1 A S with the exact power-of-2 scaling of detail::balancing: the same eigenvalues, and the
// eigensolver's backward error n eps |A_b| is relative to the balanced norm, which for lumped
// models (omega^2 beside 1 in A) is orders of magnitude below |A|.
Eigen::MatrixXd balanced(const Eigen::MatrixXd& a) {
  const Eigen::VectorXd scale = detail::balancing(a);
  return scale.cwiseInverse().asDiagonal() * a * scale.asDiagonal();
}

}  // namespace

Eigen::VectorXcd poles(const StateSpaceModel& model) {
  validate(model, "poles");
  if (model.states() == 0)
    return Eigen::VectorXcd();
  return Eigen::EigenSolver<Eigen::MatrixXd>(balanced(model.A), false).eigenvalues();
}

bool is_stable(const StateSpaceModel& model, double tolerance) {
  if (!(std::isfinite(tolerance) && tolerance >= 0.0)) {
    throw InputError("stability", "the tolerance " + format_number(tolerance) + " is not >= 0 and finite",
                     "give a small non-negative tolerance (default 1e-9)");
  }
  const Eigen::VectorXcd p = poles(model);
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const bool inside = model.is_discrete() ? std::abs(p[i]) < 1.0 - tolerance : p[i].real() < -tolerance;
    if (!inside)
      return false;
  }
  return true;
}

namespace {

// The distance of a pole into the stable region, relative to its size (at least 1 rad/s or 1).
double stability_margin(const StateSpaceModel& model, Complex pole) {
  return model.is_discrete() ? 1.0 - std::abs(pole) : -pole.real() / std::max(1.0, std::abs(pole));
}

// Whether pole i of p is one of a cluster of k >= 2 poles that round-off has split from one
// multiple pole on the boundary: their mean is on it (within the tolerance) and they lie within
// |A_b|_F (n eps)^(1/k) of the mean, A_b the balanced A that poles() decomposes. The eigenvalues of
// a k-fold defective eigenvalue move by O((|E| / |A|)^(1/k)) |A| under a perturbation E
// (Wilkinson, The Algebraic Eigenvalue Problem, 1965, Sec. 2.11), and the QR algorithm's backward
// error is |E| <= n eps |A_b|: the ideal feed-forward's double pole at 0 (Eq. 4.9) on the Ch. 4
// stage comes out as +-4.6e-6i rad/s; split along the real axis by as much it is 10 times inside
// the bound, 5.5e-5 rad/s there. Their mean, the trace of the cluster, is accurate to O(eps |A_b|).
bool split_boundary_pole(const StateSpaceModel& model, const Eigen::VectorXcd& p, Eigen::Index i,
                         double tolerance) {
  const Eigen::Index n = p.size();
  const double relative_error = static_cast<double>(n) * std::numeric_limits<double>::epsilon();
  const double scale = balanced(model.A).norm();
  std::vector<Eigen::Index> nearest(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j)
    nearest[static_cast<std::size_t>(j)] = j;
  std::sort(nearest.begin(), nearest.end(),
            [&](Eigen::Index a, Eigen::Index b) { return std::abs(p[a] - p[i]) < std::abs(p[b] - p[i]); });
  Complex sum = 0.0;
  for (Eigen::Index k = 1; k <= n; ++k) {
    sum += p[nearest[static_cast<std::size_t>(k - 1)]];
    if (k < 2)
      continue;
    const Complex mean = sum / static_cast<double>(k);
    double spread = 0.0;
    for (Eigen::Index j = 0; j < k; ++j)
      spread = std::max(spread, std::abs(p[nearest[static_cast<std::size_t>(j)]] - mean));
    const double bound = scale * std::pow(relative_error, 1.0 / static_cast<double>(k));
    if (spread <= bound && stability_margin(model, mean) >= -tolerance)
      return true;
  }
  return false;
}

}  // namespace

Stability stability_of(const StateSpaceModel& model, double tolerance) {
  return stability_of(model, poles(model), tolerance);
}

Stability stability_of(const StateSpaceModel& model, const Eigen::VectorXcd& p, double tolerance) {
  if (!(std::isfinite(tolerance) && tolerance >= 0.0)) {
    throw InputError("stability", "the tolerance " + format_number(tolerance) + " is not >= 0 and finite",
                     "give a small non-negative tolerance (default 1e-9)");
  }
  Stability result = Stability::stable;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const double margin = stability_margin(model, p[i]);
    if (margin < -tolerance && !split_boundary_pole(model, p, i, tolerance))
      return Stability::unstable;
    if (margin <= tolerance)
      result = Stability::marginal;
  }
  return result;
}

StabilityMargins margins_of(const StateSpaceModel& loop, const MarginOptions& options) {
  validate(loop, "margins");
  if (loop.inputs() != 1 || loop.outputs() != 1) {
    throw InputError("margins",
                     "the loop transfer is " + std::to_string(loop.outputs()) + " x " +
                         std::to_string(loop.inputs()) + ", not SISO",
                     "give one loop transfer L (break the loop at one signal)");
  }
  if (options.points_per_decade < 10) {
    throw InputError("margins", "points_per_decade = " + std::to_string(options.points_per_decade) + " < 10",
                     "use at least 10 (default 200) so that close crossovers are not missed");
  }
  // Default range from the poles' magnitudes as continuous frequencies (|ln z| / T for z).
  double smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
  // One decomposition for the poles, the grid and the bisections (a grid of at least 10 points
  // per decade over the poles' range and 6 decades around it: many frequencies).
  const FrequencyResponse response(loop, FrequencyResponse::kManyFrequencies);
  const Eigen::VectorXcd& p = response.poles();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (loop.is_discrete() && p[i] == 0.0)
      continue;  // a pure delay z = 0 has no continuous frequency
    const double radians = loop.is_discrete() ? std::abs(std::log(p[i])) / loop.sample_time : std::abs(p[i]);
    if (radians > 1e-12) {
      smallest = std::min(smallest, radians / (2 * M_PI));
      largest = std::max(largest, radians / (2 * M_PI));
    }
  }
  const bool any_pole = largest > 0.0;
  double f_min = options.min_frequency_hz.value_or(any_pole ? 1e-3 * smallest : 1e-3);
  double f_max = options.max_frequency_hz.value_or(any_pole ? 1e3 * largest : 1e3);
  if (loop.is_discrete())
    f_max = std::min(f_max, 0.5 / loop.sample_time);
  if (!(std::isfinite(f_min) && std::isfinite(f_max) && f_min > 0.0 && f_min < f_max)) {
    throw InputError("margins",
                     "the frequency range [" + format_number(f_min) + ", " + format_number(f_max) +
                         "] Hz is not 0 < min < max",
                     "give 0 < min_frequency_hz < max_frequency_hz (below Nyquist for a discrete loop)");
  }

  const int points =
      std::max(2, static_cast<int>(std::ceil(options.points_per_decade * std::log10(f_max / f_min))) + 1);
  const auto loop_at = [&](double f) { return response.at(f, 0, 0); };
  const auto imaginary = [&](double f) { return loop_at(f).imag(); };
  const auto log_magnitude = [&](double f) { return std::log(std::abs(loop_at(f))); };
  std::vector<double> grid(static_cast<std::size_t>(points));
  for (int k = 0; k < points; ++k) {
    grid[static_cast<std::size_t>(k)] =
        f_min * std::pow(f_max / f_min, static_cast<double>(k) / (points - 1));
  }
  // The grid at the modal sum's speed (a value far below round-off stays as it is: such a |L| is
  // not near 1, and its sign changes are checked again by the bisection's precise values).
  const Eigen::VectorXcd values = response.channel(grid, 0, 0);

  StabilityMargins out;
  out.gain_margin = out.gain_margin_db = out.phase_margin_deg = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < grid.size(); ++k) {
    const Complex here = values(static_cast<Eigen::Index>(k));
    const Complex next = values(static_cast<Eigen::Index>(k + 1));
    // Phase crossover: Im L changes sign where Re L < 0 (angle L = -180 deg mod 360).
    if ((here.imag() > 0.0) != (next.imag() > 0.0) && (here.real() < 0.0 || next.real() < 0.0)) {
      const double f = bisect_log(imaginary, grid[k], grid[k + 1]);
      const Complex at_root = loop_at(f);
      // A jump of Im L through a pole on the axis is not a crossover: require Im L ~ 0 there.
      if (at_root.real() < 0.0 && std::abs(at_root.imag()) <= 1e-6 * std::abs(at_root)) {
        const double margin_db = -20.0 * std::log10(std::abs(at_root));
        out.phase_crossovers.push_back({f, margin_db});
        if (std::abs(margin_db) < std::abs(out.gain_margin_db)) {
          out.gain_margin_db = margin_db;
          out.gain_margin = 1.0 / std::abs(at_root);
          out.phase_crossover_hz = f;
        }
      }
    }
    // Gain crossover: |L| - 1 changes sign.
    if ((std::abs(here) > 1.0) != (std::abs(next) > 1.0)) {
      const double f = bisect_log(log_magnitude, grid[k], grid[k + 1]);
      // (angle L mod 360) - 180 (python-control's sign): the lag (> 0) or lead (< 0) that would put
      // L on -1.
      const double margin = std::fmod(std::arg(loop_at(f)) * 180.0 / M_PI + 360.0, 360.0) - 180.0;
      out.gain_crossovers.push_back({f, margin});
      if (std::abs(margin) < std::abs(out.phase_margin_deg)) {
        out.phase_margin_deg = margin;
        out.gain_crossover_hz = f;
      }
    }
  }
  return out;
}

StateSpaceModel c2d(const StateSpaceModel& model, double sample_time, DiscretisationMethod method,
                    std::optional<double> prewarp_frequency_hz) {
  validate(model, "c2d");
  if (model.is_discrete()) {
    throw InputError("c2d", "the model is already discrete (T = " + format_number(model.sample_time) + " s)",
                     "discretise the continuous model");
  }
  if (!(std::isfinite(sample_time) && sample_time > 0.0)) {
    throw InputError("c2d", "the sample time " + format_number(sample_time) + " s is not > 0 and finite",
                     "give the period T > 0 [s]");
  }
  const Eigen::Index n = model.states(), m = model.inputs();
  StateSpaceModel out = model;
  out.sample_time = sample_time;
  if (method == DiscretisationMethod::zero_order_hold) {
    if (prewarp_frequency_hz) {
      throw InputError("c2d", "a prewarping frequency was given with the zero-order hold",
                       "prewarp with Tustin only (ZOH is exact for held inputs)");
    }
    Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
    augmented.topLeftCorner(n, n) = model.A * sample_time;
    augmented.topRightCorner(n, m) = model.B * sample_time;
    const Eigen::MatrixXd exponential = augmented.exp();
    out.A = exponential.topLeftCorner(n, n);
    out.B = exponential.topRightCorner(n, m);
    return out;
  }
  double scale = 2.0 / sample_time;  // w of s = w (z - 1) / (z + 1)
  if (prewarp_frequency_hz) {
    const double f = *prewarp_frequency_hz;
    if (!(f > 0.0 && f < 0.5 / sample_time)) {
      throw InputError("c2d",
                       "the prewarping frequency " + format_number(f) + " Hz is not in (0, " +
                           format_number(0.5 / sample_time) + ") Hz",
                       "give a frequency between 0 and the Nyquist frequency 1 / (2 T)");
    }
    scale = 2 * M_PI * f / std::tan(M_PI * f * sample_time);
  }
  if (n == 0)
    return out;  // a static gain is the same in discrete time (and empty solves are UB in Eigen)
  const double h = 2.0 / scale;
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(identity - 0.5 * h * model.A);
  if (n > 0 && !(lu.rcond() > 1e-12)) {
    throw InputError("c2d",
                     "the model has a pole at s = " + format_number(scale) +
                         " rad/s, which the Tustin map sends to z = infinity",
                     "use the zero-order hold, or another sample time or prewarping frequency");
  }
  out.A = lu.solve(identity + 0.5 * h * model.A);
  out.B = lu.solve(h * model.B);
  // C (I - h A / 2)^-1 = ((I - h A / 2)^-T C^T)^T.
  const Eigen::MatrixXd output_transposed = lu.transpose().solve(model.C.transpose());
  out.C = output_transposed.transpose();
  out.D = model.D + 0.5 * out.C * (h * model.B);
  return out;
}

Eigen::MatrixXd simulate(const StateSpaceModel& model, const Eigen::MatrixXd& inputs,
                         const Eigen::VectorXd& initial_state) {
  validate(model, "simulate");
  if (!model.is_discrete()) {
    throw InputError("simulate", "the model is continuous",
                     "discretise it first (c2d with the zero-order hold for sampled inputs)");
  }
  if (inputs.cols() != model.inputs() || initial_state.size() != model.states()) {
    throw InputError("simulate",
                     "the inputs are " + size_text(inputs) + " and the initial state has " +
                         std::to_string(initial_state.size()) + " entries; the model has " +
                         std::to_string(model.inputs()) + " inputs and " + std::to_string(model.states()) +
                         " states",
                     "give inputs as samples x inputs and one initial value per state");
  }
  if (!(inputs.array().isFinite().all() && initial_state.array().isFinite().all())) {
    throw InputError("simulate", "an input or initial state is not finite", "give finite values");
  }
  Eigen::MatrixXd outputs(inputs.rows(), model.outputs());
  Eigen::VectorXd state = initial_state;
  for (Eigen::Index k = 0; k < inputs.rows(); ++k) {
    const Eigen::VectorXd input = inputs.row(k).transpose();
    outputs.row(k) = (model.C * state + model.D * input).transpose();
    state = model.A * state + model.B * input;
  }
  return outputs;
}

}  // namespace cmfm::control
