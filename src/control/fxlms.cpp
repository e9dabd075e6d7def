#include "cmfm/control/fxlms.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <unsupported/Eigen/FFT>
#include <utility>

#include "../format.hpp"
#include "cmfm/error.hpp"
#include "fxlms_kernel.hpp"

namespace cmfm::control {

namespace {

using Complex = std::complex<double>;
using detail::format_number;

std::string index_text(Eigen::Index value) {
  return std::to_string(static_cast<long long>(value));
}

void check_positive(double value, const std::string& what, const std::string& where, const std::string& fix) {
  if (!(std::isfinite(value) && value > 0.0))
    throw InputError(where, what + " = " + format_number(value) + " is not > 0 and finite", fix);
}

void check_discrete(const TransferFunction& transfer_function, const std::string& where) {
  if (!(transfer_function.sample_time() > 0.0)) {
    throw InputError(where, "the transfer function is continuous (sample time 0)",
                     "discretise it (give the sample time T > 0 of its z-domain coefficients)");
  }
}

bool same_sample_time(double first, double second) {
  return std::abs(first - second) <= 1e-9 * std::max(std::abs(first), std::abs(second));
}

// Horner evaluation of descending coefficients.
Complex polynomial(const std::vector<double>& coefficients, Complex x) {
  Complex value = 0.0;
  for (double c : coefficients)
    value = value * x + c;
  return value;
}

// The pole 1 - a T of the tame integrators and the low-pass, with its validation.
double tame_pole(double sample_time, double corner_hz, double scale_hz, const std::string& where,
                 const std::string& corner_name) {
  check_positive(sample_time, "the sample time", where, "give the period T > 0 [s]");
  check_positive(corner_hz, corner_name, where, "give the corner frequency [Hz] of the roll-off (> 0)");
  check_positive(scale_hz, "scale_hz", where, "give the centre frequency [Hz] of the band of N (> 0)");
  const double a_t = 2 * M_PI * corner_hz * sample_time;
  if (!(a_t < 2.0)) {
    throw InputError(where,
                     "the pole 1 - a T = " + format_number(1.0 - a_t) + " (" + corner_name + " = " +
                         format_number(corner_hz) + " Hz, T = " + format_number(sample_time) +
                         " s) is not inside the unit circle",
                     "lower the corner frequency below 1 / (pi T) or sample faster");
  }
  return 1.0 - a_t;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// DiscreteFilter

DiscreteFilter::DiscreteFilter(const TransferFunction& transfer_function) {
  check_discrete(transfer_function, "discrete filter");
  const std::vector<double>& numerator = transfer_function.numerator();
  const std::vector<double>& denominator = transfer_function.denominator();
  if (numerator.size() > denominator.size()) {
    throw InputError("discrete filter",
                     "the transfer function is improper (numerator degree " +
                         std::to_string(numerator.size() - 1) + " > denominator degree " +
                         std::to_string(denominator.size() - 1) + "): it needs future inputs",
                     "add poles (e.g. at z = 0, a delay) until deg num <= deg den");
  }
  order_ = denominator.size() - 1;
  sample_time_ = transfer_function.sample_time();
  const double leading = denominator[0];
  denominator_.resize(order_ + 1);
  numerator_.assign(order_ + 1, 0.0);
  for (std::size_t i = 0; i <= order_; ++i)
    denominator_[i] = denominator[i] / leading;
  const std::size_t offset = order_ + 1 - numerator.size();
  for (std::size_t i = 0; i < numerator.size(); ++i)
    numerator_[offset + i] = numerator[i] / leading;
  state_.assign(order_, 0.0);
}

void DiscreteFilter::reset() noexcept {
  std::fill(state_.begin(), state_.end(), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Bases

std::vector<TransferFunction> tame_integrator_basis(double sample_time, double alpha_hz, double scale_hz) {
  const double pole = tame_pole(sample_time, alpha_hz, scale_hz, "tame-integrator basis", "alpha_hz");
  const double g = 2 * M_PI * scale_hz * sample_time;  // wx T
  return {TransferFunction({g * g}, {1.0, -2.0 * pole, pole * pole}, sample_time),
          TransferFunction({g}, {1.0, -pole}, sample_time), TransferFunction({1.0}, {1.0}, sample_time)};
}

std::vector<TransferFunction> z_disturbance_basis(double sample_time, double alpha2_hz, double scale_hz) {
  const double pole = tame_pole(sample_time, alpha2_hz, scale_hz, "z-disturbance basis", "alpha2_hz");
  const double a_t = 1.0 - pole;                                        // a2 T
  const double difference = 1.0 / (2 * M_PI * scale_hz * sample_time);  // 1 / (wx T)
  const std::vector<double> denominator{1.0, -2.0 * pole, pole * pole};
  return {TransferFunction({a_t * a_t}, denominator, sample_time),
          TransferFunction({a_t * a_t * difference, -a_t * a_t * difference}, denominator, sample_time)};
}

std::vector<Complex> feedforward_response(const std::vector<TransferFunction>& basis,
                                          const Eigen::VectorXd& weights,
                                          const std::vector<double>& frequencies_hz) {
  const std::string where = "feed-forward response";
  if (basis.empty())
    throw InputError(where, "the basis has no filters", "give at least one basis filter F_l");
  for (const TransferFunction& filter : basis) {
    check_discrete(filter, where);
    if (!same_sample_time(filter.sample_time(), basis[0].sample_time())) {
      throw InputError(where, "the basis filters have different sample times",
                       "discretise every F_l with the same period");
    }
  }
  if (weights.size() != static_cast<Eigen::Index>(basis.size())) {
    throw InputError(
        where, index_text(weights.size()) + " weights for " + std::to_string(basis.size()) + " basis filters",
        "give one weight per basis filter");
  }
  if (!weights.array().isFinite().all())
    throw InputError(where, "a weight is not finite", "give finite weights");
  const double sample_time = basis[0].sample_time();
  std::vector<Complex> out;
  out.reserve(frequencies_hz.size());
  for (double frequency : frequencies_hz) {
    if (!std::isfinite(frequency))
      throw InputError(where, "a frequency is not finite", "give finite frequencies [Hz]");
    const Complex z = std::exp(Complex(0.0, 2 * M_PI * frequency * sample_time));
    Complex sum = 0.0;
    for (std::size_t l = 0; l < basis.size(); ++l)
      sum += weights[static_cast<Eigen::Index>(l)] * polynomial(basis[l].numerator(), z) /
             polynomial(basis[l].denominator(), z);
    if (!(std::isfinite(sum.real()) && std::isfinite(sum.imag()))) {
      throw InputError(where,
                       "the frequency " + format_number(frequency) + " Hz is on a pole of a basis filter",
                       "leave that frequency out (the response is infinite there)");
    }
    out.push_back(sum);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// FxlmsController

FxlmsController::FxlmsController(std::vector<std::vector<TransferFunction>> bases,
                                 Eigen::MatrixXd secondary_path_estimate,
                                 const TransferFunction& error_filter, FxlmsOptions options)
    : FxlmsController(std::move(bases), std::move(secondary_path_estimate),
                      std::vector<TransferFunction>{error_filter}, std::move(options)) {}

FxlmsController::FxlmsController(std::vector<std::vector<TransferFunction>> bases,
                                 Eigen::MatrixXd secondary_path_estimate,
                                 const std::vector<TransferFunction>& error_filter_sections,
                                 FxlmsOptions options)
    : bases_(std::move(bases)),
      secondary_path_estimate_(std::move(secondary_path_estimate)),
      options_(std::move(options)) {
  const std::string where = "FxLMS controller";
  if (bases_.empty())
    throw InputError(where, "there are no references (no bases)",
                     "give one basis (list of F_il) per reference");
  if (error_filter_sections.empty())
    throw InputError(where, "the error filter N has no sections", "give N as one transfer function or more");
  std::vector<DiscreteFilter> n_sections;
  std::size_t n_order = 0;
  sample_time_ = error_filter_sections.front().sample_time();
  for (std::size_t s = 0; s < error_filter_sections.size(); ++s) {
    const std::string which = where + ": error filter N" +
                              (error_filter_sections.size() > 1 ? ", section " + std::to_string(s) : "");
    check_discrete(error_filter_sections[s], which);
    if (!same_sample_time(error_filter_sections[s].sample_time(), sample_time_)) {
      throw InputError(which,
                       "has the sample time " + format_number(error_filter_sections[s].sample_time()) +
                           " s, section 0 " + format_number(sample_time_) + " s",
                       "discretise every section with the controller's period");
    }
    n_sections.emplace_back(error_filter_sections[s]);  // validates and normalises (InputError when improper)
    n_order = std::max(n_order, n_sections.back().order());
  }
  std::vector<DiscreteFilter> basis;
  std::vector<std::size_t> basis_reference;
  std::size_t basis_order = 0;
  offsets_.assign(1, 0);
  for (std::size_t i = 0; i < bases_.size(); ++i) {
    const std::string which = where + ": basis of reference " + std::to_string(i);
    if (bases_[i].empty())
      throw InputError(which, "has no filters", "give at least one basis filter F_il per reference");
    for (const TransferFunction& filter : bases_[i]) {
      check_discrete(filter, which);
      if (!same_sample_time(filter.sample_time(), sample_time_)) {
        throw InputError(which,
                         "a filter has the sample time " + format_number(filter.sample_time()) +
                             " s, the error filter N " + format_number(sample_time_) + " s",
                         "discretise every filter with the controller's period");
      }
      basis.emplace_back(filter);  // InputError when improper
      basis_reference.push_back(i);
      basis_order = std::max(basis_order, basis.back().order());
    }
    offsets_.push_back(offsets_.back() + static_cast<Eigen::Index>(bases_[i].size()));
  }
  const Eigen::MatrixXd& shat = secondary_path_estimate_;
  if (shat.rows() < 1 || shat.cols() < 1) {
    throw InputError(
        where, "the secondary-path estimate is " + index_text(shat.rows()) + " x " + index_text(shat.cols()),
        "give Shat as a J x K matrix (actuators x error sensors), J, K >= 1");
  }
  if (!shat.array().isFinite().all())
    throw InputError(where, "the secondary-path estimate has a non-finite entry", "give a finite Shat");
  if (!(shat.squaredNorm() > 0.0)) {
    throw InputError(where, "the secondary-path estimate is zero: the weights would never adapt",
                     "give the real gain of S from each actuator to each error sensor in the band of N");
  }
  check_positive(options_.step_size, "the step size mu", where, "give 0 < mu (the thesis uses 0.01)");
  check_positive(options_.regularisation, "the regularisation eps", where,
                 "give 0 < eps (the thesis uses 1)");
  check_positive(options_.weight_limit, "the weight limit", where, "give a bound > 0 on |w| (default 1e6)");
  const Eigen::Index total = offsets_.back() * actuators();
  if (options_.initial_weights.size() == 0) {
    options_.initial_weights = Eigen::VectorXd::Zero(total);
  } else if (options_.initial_weights.size() != total) {
    throw InputError(where,
                     index_text(options_.initial_weights.size()) + " initial weights for " +
                         index_text(total) + " weights (J x sum L_i)",
                     "give one initial weight per w_ijl, or none (zeros)");
  }
  if (!options_.initial_weights.array().isFinite().all())
    throw InputError(where, "an initial weight is not finite", "give finite initial weights");

  // The kernel and its arrays (see src/control/fxlms_kernel.hpp).
  kernel_ = options_.kernel;
  if (kernel_ == FxlmsKernel::automatic)
    kernel_ = fxlms_kernel_available(FxlmsKernel::avx2_fma) ? FxlmsKernel::avx2_fma : FxlmsKernel::portable;
  if (!fxlms_kernel_available(kernel_)) {
    throw InputError(where, "the avx2_fma kernel is not available (this build or CPU has no AVX2 and FMA)",
                     "use the automatic or the portable kernel");
  }
#ifdef CMFM_FXLMS_AVX2_KERNEL
  const std::size_t lanes = kernel_ == FxlmsKernel::avx2_fma ? cmfm::detail::fxlms_avx2_fma::kLanes
                                                             : cmfm::detail::fxlms_portable::kLanes;
#else
  const std::size_t lanes = cmfm::detail::fxlms_portable::kLanes;
#endif
  const auto vectors_for = [lanes](std::size_t count) { return (count + lanes - 1) / lanes; };
  state_ = std::make_unique<cmfm::detail::FxlmsKernelState>();
  cmfm::detail::FxlmsKernelState::Arrays& arrays = state_->arrays;
  cmfm::detail::FxlmsKernelData& data = state_->data;
  data.lanes = lanes;
  data.references = bases_.size();
  data.error_sensors = static_cast<std::size_t>(error_sensors());
  data.actuators = static_cast<std::size_t>(actuators());
  data.error_sections = n_sections.size();
  data.error_order = n_order;
  data.channel_vectors = vectors_for(data.references + data.error_sensors);
  for (const DiscreteFilter& section : n_sections) {
    for (std::size_t q = 0; q <= n_order; ++q) {  // a lower order padded with zero coefficients
      const bool own = q <= section.order();
      arrays.error_numerator.insert(arrays.error_numerator.end(), lanes, own ? section.numerator()[q] : 0.0);
      arrays.error_denominator.insert(arrays.error_denominator.end(), lanes,
                                      own ? section.denominator()[q] : 0.0);
    }
  }
  arrays.error_state.assign(lanes * n_order * n_sections.size() * data.channel_vectors, 0.0);
  arrays.bank_inputs.assign(2 * lanes * data.channel_vectors, 0.0);
  // The bank: reference i's filters in their own vectors (one input per vector), first on r, then on
  // N r.
  const std::size_t order = basis_order;
  std::vector<std::size_t> first_vector;  // of reference i
  for (const std::vector<TransferFunction>& filters : bases_) {
    first_vector.push_back(data.raw_vectors);
    data.raw_vectors += vectors_for(filters.size());
  }
  data.basis_order = order;
  const std::size_t raw = data.raw_vectors;
  arrays.bank_input.resize(2 * raw);
  arrays.bank_numerator.assign(2 * raw * lanes * (order + 1), 0.0);
  arrays.bank_denominator = arrays.bank_numerator;
  for (std::size_t m = 0; m < basis.size(); ++m) {
    const std::size_t i = basis_reference[m], l = static_cast<std::size_t>(m - offsets_[i]);
    const std::size_t lane = (first_vector[i] + l / lanes) * lanes + l % lanes;  // in x
    arrays.basis_lane.push_back(lane);
    for (std::size_t half = 0; half < 2; ++half) {
      const std::size_t v = half * raw + lane / lanes;
      arrays.bank_input[v] = i + half * lanes * data.channel_vectors;
      for (std::size_t q = 0; q <= basis[m].order(); ++q) {
        const std::size_t at = (v * (order + 1) + q) * lanes + lane % lanes;
        arrays.bank_numerator[at] = basis[m].numerator()[q];
        arrays.bank_denominator[at] = basis[m].denominator()[q];
      }
    }
  }
  arrays.bank_state.assign(2 * raw * lanes * order, 0.0);
  arrays.bank_outputs.assign(2 * raw * lanes, 0.0);
  arrays.weights.assign(data.actuators * raw * lanes, 0.0);
  arrays.secondary_path_estimate.assign(shat.data(), shat.data() + shat.size());
  data.shat_norm2 = shat.squaredNorm();
  data.step_size = options_.step_size;
  data.regularisation = options_.regularisation;
  data.adapt = options_.adapt;
  data.weight_limit2 = options_.weight_limit * options_.weight_limit;
  state_->point();
#ifdef CMFM_FXLMS_AVX2_KERNEL
  if (kernel_ == FxlmsKernel::avx2_fma)
    cmfm::detail::fxlms_avx2_fma::fxlms_bind(data);
  else
#endif
    cmfm::detail::fxlms_portable::fxlms_bind(data);
  set_kernel_weights(options_.initial_weights);
}

FxlmsController::FxlmsController(const FxlmsController& other)
    : bases_(other.bases_),
      secondary_path_estimate_(other.secondary_path_estimate_),
      options_(other.options_),
      kernel_(other.kernel_),
      sample_time_(other.sample_time_),
      offsets_(other.offsets_),
      state_(std::make_unique<cmfm::detail::FxlmsKernelState>(*other.state_)),
      samples_(other.samples_) {}

FxlmsController& FxlmsController::operator=(const FxlmsController& other) {
  if (this != &other) {
    FxlmsController copy(other);
    *this = std::move(copy);
  }
  return *this;
}

FxlmsController::FxlmsController(FxlmsController&&) noexcept = default;
FxlmsController& FxlmsController::operator=(FxlmsController&&) noexcept = default;
FxlmsController::~FxlmsController() = default;

bool fxlms_kernel_available(FxlmsKernel kernel) {
  if (kernel != FxlmsKernel::avx2_fma)
    return true;
#ifdef CMFM_FXLMS_AVX2_KERNEL
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

// w_ijl of actuator j at the lane of basis filter m = L_0 + ... + L_(i-1) + l in row j of the
// kernel's weights.
std::size_t FxlmsController::kernel_weight_index(Eigen::Index actuator, Eigen::Index m) const {
  const cmfm::detail::FxlmsKernelData& data = state_->data;
  return static_cast<std::size_t>(actuator) * data.raw_vectors * data.lanes +
         state_->arrays.basis_lane[static_cast<std::size_t>(m)];
}

void FxlmsController::set_kernel_weights(const Eigen::VectorXd& weights) {
  const Eigen::Index count = offsets_.back();
  for (Eigen::Index j = 0; j < actuators(); ++j)
    for (Eigen::Index m = 0; m < count; ++m)
      state_->arrays.weights[kernel_weight_index(j, m)] = weights[j * count + m];
}

Eigen::VectorXd FxlmsController::weights() const {
  const Eigen::Index count = offsets_.back();
  Eigen::VectorXd out(actuators() * count);
  for (Eigen::Index j = 0; j < actuators(); ++j)
    for (Eigen::Index m = 0; m < count; ++m)
      out[j * count + m] = state_->arrays.weights[kernel_weight_index(j, m)];
  return out;
}

double FxlmsController::weight(Eigen::Index reference, Eigen::Index actuator, Eigen::Index basis) const {
  const Eigen::Index m = weight_index(reference, actuator, basis) - actuator * offsets_.back();
  return state_->arrays.weights[kernel_weight_index(actuator, m)];
}

Eigen::Index FxlmsController::weights_per_reference(Eigen::Index reference) const {
  if (reference < 0 || reference >= references()) {
    throw InputError("FxLMS controller", "reference " + index_text(reference) + " does not exist",
                     "give 0 <= i < " + index_text(references()));
  }
  return offsets_[static_cast<std::size_t>(reference) + 1] - offsets_[static_cast<std::size_t>(reference)];
}

Eigen::Index FxlmsController::weight_index(Eigen::Index reference, Eigen::Index actuator,
                                           Eigen::Index basis) const {
  const Eigen::Index count = weights_per_reference(reference);
  if (actuator < 0 || actuator >= actuators() || basis < 0 || basis >= count) {
    throw InputError("FxLMS controller",
                     "weight (i, j, l) = (" + index_text(reference) + ", " + index_text(actuator) + ", " +
                         index_text(basis) + ") does not exist",
                     "give 0 <= j < " + index_text(actuators()) + " and 0 <= l < " + index_text(count));
  }
  return actuator * offsets_.back() + offsets_[static_cast<std::size_t>(reference)] + basis;
}

void FxlmsController::step(const double* references, const double* errors, double* commands) {
  const cmfm::detail::FxlmsKernelData& data = state_->data;
  // The kernel checks the inputs, the commands and |w(n+1)|; the report is out of line, so that the
  // per-sample path stays a call and a test.
  if (!data.step(data, references, errors, commands))
    report_step_failure(references, errors, commands);
  ++samples_;
}

[[gnu::cold, gnu::noinline]] void FxlmsController::report_step_failure(const double* references,
                                                                       const double* errors,
                                                                       const double* commands) const {
  const Eigen::Index n_ref = this->references(), n_err = error_sensors();
  for (Eigen::Index i = 0; i < n_ref + n_err; ++i) {  // the kernel did nothing: find the culprit
    const bool reference = i < n_ref;
    if (!std::isfinite(reference ? references[i] : errors[i - n_ref])) {
      throw InputError("FxLMS controller",
                       std::string(reference ? "reference " : "error signal ") +
                           index_text(reference ? i : i - n_ref) + " is not finite at sample " +
                           std::to_string(samples_),
                       "give finite reference and error signals");
    }
  }
  // Then the weights (not finite or too large: a NaN fails the comparison) or the commands; finite
  // commands mean the kernel found |w(n+1)|^2 > limit^2 (this norm may round the other way).
  const double norm = weights().norm();
  const bool commands_finite = Eigen::Map<const Eigen::VectorXd>(commands, actuators()).allFinite();
  if (options_.adapt && (!(norm <= options_.weight_limit) || commands_finite)) {
    throw NumericalError(
        "FxLMS controller",
        "the adaptation diverged at sample " + std::to_string(samples_) + " (|w| = " + format_number(norm) +
            " exceeds the limit " + format_number(options_.weight_limit) + "; mu = " +
            format_number(options_.step_size) + ", eps = " + format_number(options_.regularisation) + ")",
        "use a smaller step size mu (mu(n) x'^T x' must stay well below 2), check that "
        "the phase of Shat is within 90 deg of the secondary path in the band of N, or "
        "raise weight_limit if such weights are expected");
  }
  // A filter that blows up (an unstable basis filter or N) gives NaN or inf.
  throw NumericalError("FxLMS controller",
                       "the commands are not finite at sample " + std::to_string(samples_),
                       "check that the basis filters and N are stable (poles inside the unit circle)");
}

void FxlmsController::step(const Eigen::Ref<const Eigen::VectorXd>& references,
                           const Eigen::Ref<const Eigen::VectorXd>& errors,
                           Eigen::Ref<Eigen::VectorXd> commands) {
  if (references.size() != this->references() || errors.size() != error_sensors() ||
      commands.size() != actuators()) {
    throw InputError(
        "FxLMS controller",
        "step got " + index_text(references.size()) + " references, " + index_text(errors.size()) +
            " errors and room for " + index_text(commands.size()) + " commands",
        "give " + index_text(this->references()) + " references, " + index_text(error_sensors()) +
            " errors and " + index_text(actuators()) + " commands");
  }
  step(references.data(), errors.data(), commands.data());
}

void FxlmsController::set_weights(const Eigen::VectorXd& weights) {
  if (weights.size() != weight_count()) {
    throw InputError("FxLMS controller",
                     index_text(weights.size()) + " weights for " + index_text(weight_count()),
                     "give one value per w_ijl");
  }
  if (!weights.array().isFinite().all())
    throw InputError("FxLMS controller", "a weight is not finite", "give finite weights");
  set_kernel_weights(weights);
}

void FxlmsController::set_step_size(double step_size) {
  check_positive(step_size, "the step size mu", "FxLMS controller", "give 0 < mu");
  options_.step_size = step_size;
  state_->data.step_size = step_size;
}

void FxlmsController::set_adaptation(bool adapt) {
  options_.adapt = adapt;
  state_->data.adapt = adapt;
}

void FxlmsController::reset() {
  cmfm::detail::FxlmsKernelState::Arrays& arrays = state_->arrays;
  for (cmfm::detail::AlignedDoubles* state : {&arrays.error_state, &arrays.bank_state})
    std::fill(state->begin(), state->end(), 0.0);
  set_kernel_weights(options_.initial_weights);
  samples_ = 0;
}

std::vector<Eigen::MatrixXcd> FxlmsController::response(const std::vector<double>& frequencies_hz) const {
  const Eigen::VectorXd weights = this->weights();
  std::vector<Eigen::MatrixXcd> out(frequencies_hz.size(), Eigen::MatrixXcd::Zero(actuators(), references()));
  for (Eigen::Index i = 0; i < references(); ++i) {
    const Eigen::Index count = weights_per_reference(i);
    for (Eigen::Index j = 0; j < actuators(); ++j) {
      const std::vector<Complex> values = feedforward_response(
          bases_[static_cast<std::size_t>(i)], weights.segment(weight_index(i, j, 0), count), frequencies_hz);
      for (std::size_t f = 0; f < values.size(); ++f)
        out[f](j, i) = values[f];
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Simulation

FxlmsSimulationResult simulate_fxlms(const StateSpaceModel& plant, const Eigen::MatrixXd& disturbances,
                                     FxlmsController& controller, const FxlmsSimulationOptions& options) {
  const std::string where = "FxLMS simulation";
  validate(plant, where + ": plant");
  if (!plant.is_discrete()) {
    throw InputError(where, "the plant is continuous",
                     "discretise it with the controller's period (c2d, zero-order hold)");
  }
  if (!same_sample_time(plant.sample_time, controller.sample_time())) {
    throw InputError(where,
                     "the plant's sample time " + format_number(plant.sample_time) +
                         " s is not the controller's " + format_number(controller.sample_time()) + " s",
                     "discretise the plant with the controller's period");
  }
  const Eigen::Index n = plant.states(), p = plant.outputs(), n_act = controller.actuators();
  const Eigen::Index n_dist = plant.inputs() - n_act;
  const Eigen::Index n_ref = controller.references(), n_err = controller.error_sensors();
  if (n_dist < 1) {
    throw InputError(where,
                     "the plant has " + index_text(plant.inputs()) + " inputs, the controller " +
                         index_text(n_act) + " actuators: no disturbance inputs are left",
                     "give the plant inputs [disturbances..., actuators (J)]");
  }
  const Eigen::Index samples = disturbances.rows();
  if (disturbances.cols() != n_dist || samples < 1) {
    throw InputError(where,
                     "the disturbances are " + index_text(samples) + " x " + index_text(disturbances.cols()) +
                         ", the plant has " + index_text(n_dist) + " disturbance inputs",
                     "give samples (>= 1) x " + index_text(n_dist) + " disturbances");
  }
  if (!disturbances.array().isFinite().all())
    throw InputError(where, "a disturbance sample is not finite", "give finite disturbances");
  if (static_cast<Eigen::Index>(options.reference_inputs.size()) != n_ref ||
      static_cast<Eigen::Index>(options.error_outputs.size()) != n_err) {
    throw InputError(where,
                     std::to_string(options.reference_inputs.size()) + " reference inputs and " +
                         std::to_string(options.error_outputs.size()) +
                         " error outputs for a controller with " + index_text(n_ref) + " references and " +
                         index_text(n_err) + " error sensors",
                     "name one disturbance input per reference and one output per error sensor");
  }
  for (Eigen::Index index : options.reference_inputs) {
    if (index < 0 || index >= n_dist) {
      throw InputError(where, "reference input " + index_text(index) + " is not a disturbance input",
                       "give indices 0 <= index < " + index_text(n_dist) + " (the actuators come last)");
    }
  }
  for (Eigen::Index index : options.error_outputs) {
    if (index < 0 || index >= p)
      throw InputError(where, "error output " + index_text(index) + " does not exist",
                       "give indices 0 <= index < " + index_text(p));
    if (!(plant.D.row(index).tail(n_act).array() == 0.0).all()) {
      throw InputError(
          where,
          "output " + index_text(index) +
              " has a direct feedthrough from the actuators (D != 0): the loop would be algebraic",
          "model the actuator and sensor dynamics (at least one sample of delay) so that D_ef = 0");
    }
  }
  const auto check_noise = [&](const Eigen::MatrixXd& noise, Eigen::Index columns, const std::string& what) {
    if (noise.size() == 0)
      return;
    if (noise.rows() != samples || noise.cols() != columns) {
      throw InputError(
          where, "the " + what + " noise is " + index_text(noise.rows()) + " x " + index_text(noise.cols()),
          "give samples x " + index_text(columns) + " noise, or none");
    }
    if (!noise.array().isFinite().all())
      throw InputError(where, "a " + what + " noise sample is not finite", "give finite noise");
  };
  check_noise(options.reference_noise, n_ref, "reference");
  check_noise(options.error_noise, n_err, "error");
  if (options.history_interval < 0) {
    throw InputError(where, "history_interval = " + index_text(options.history_interval) + " < 0",
                     "give 0 (no history) or the number of samples between snapshots");
  }
  Eigen::VectorXd state = Eigen::VectorXd::Zero(n);
  if (options.initial_state.size() != 0) {
    if (options.initial_state.size() != n) {
      throw InputError(where,
                       "the initial state has " + index_text(options.initial_state.size()) +
                           " entries, the plant " + index_text(n) + " states",
                       "give one value per state, or none (zeros)");
    }
    if (!options.initial_state.array().isFinite().all())
      throw InputError(where, "the initial state is not finite", "give a finite initial state");
    state = options.initial_state;
  }

  // v = [x[k]; d[k]; f[k]]; y[k] = [C D] v, x[k+1] = [A B] v, as compressed rows without the exact
  // zeros (state spaces from parallel/series and c2d are block structured; a dense product would do
  // 2-3x the work, and Eigen's general matrix-vector product has a fixed cost that dominates here).
  const Eigen::Index width = n + n_dist + n_act;
  struct Rows {
    std::vector<Eigen::Index> start{0}, column;
    std::vector<double> value;
    void add(const Eigen::MatrixXd& matrix, Eigen::Index row, Eigen::Index first, Eigen::Index count,
             Eigen::Index offset) {
      for (Eigen::Index c = first; c < first + count; ++c) {
        if (matrix(row, c) != 0.0) {
          column.push_back(offset + c - first);
          value.push_back(matrix(row, c));
        }
      }
    }
    void close() { start.push_back(static_cast<Eigen::Index>(column.size())); }
    double product(std::size_t row, const double* v) const {
      double sum = 0.0;
      for (Eigen::Index e = start[row]; e < start[row + 1]; ++e)
        sum += value[static_cast<std::size_t>(e)] * v[column[static_cast<std::size_t>(e)]];
      return sum;
    }
  };
  Rows outputs_before, outputs_actuators, states;  // [C D_d], D_f, [A B]
  for (Eigen::Index o = 0; o < p; ++o) {
    outputs_before.add(plant.C, o, 0, n, 0);
    outputs_before.add(plant.D, o, 0, n_dist, n);
    outputs_before.close();
    outputs_actuators.add(plant.D, o, n_dist, n_act, 0);
    outputs_actuators.close();
  }
  for (Eigen::Index r = 0; r < n; ++r) {
    states.add(plant.A, r, 0, n, 0);
    states.add(plant.B, r, 0, n_dist + n_act, n);
    states.close();
  }
  FxlmsSimulationResult result;
  Eigen::MatrixXd outputs_t(p, samples), commands_t(n_act, samples);
  const Eigen::Index snapshots = options.history_interval > 0 ? samples / options.history_interval : 0;
  result.weight_history.resize(snapshots, controller.weight_count());
  Eigen::VectorXd v(width), next(n), reference(n_ref), error(n_err);
  v.head(n) = state;
  double* const d = v.data() + n;
  double* const command = v.data() + n + n_dist;
  for (Eigen::Index k = 0; k < samples; ++k) {
    for (Eigen::Index i = 0; i < n_dist; ++i)
      d[i] = disturbances(k, i);
    // Outputs without the actuators first: the errors must not depend on f[k].
    double* y = outputs_t.col(k).data();
    for (Eigen::Index o = 0; o < p; ++o)
      y[o] = outputs_before.product(static_cast<std::size_t>(o), v.data());
    for (Eigen::Index i = 0; i < n_ref; ++i) {
      reference[i] = d[options.reference_inputs[static_cast<std::size_t>(i)]];
      if (options.reference_noise.size() != 0)
        reference[i] += options.reference_noise(k, i);
    }
    for (Eigen::Index e = 0; e < n_err; ++e) {
      error[e] = y[options.error_outputs[static_cast<std::size_t>(e)]];
      if (options.error_noise.size() != 0)
        error[e] += options.error_noise(k, e);
    }
    controller.step(reference.data(), error.data(), command);
    for (Eigen::Index o = 0; o < p; ++o)  // zero on the error outputs (checked above)
      y[o] += outputs_actuators.product(static_cast<std::size_t>(o), command);
    for (Eigen::Index j = 0; j < n_act; ++j)
      commands_t(j, k) = command[j];
    for (Eigen::Index r = 0; r < n; ++r)
      next[r] = states.product(static_cast<std::size_t>(r), v.data());
    v.head(n) = next;
    if (options.history_interval > 0 && (k + 1) % options.history_interval == 0)
      result.weight_history.row((k + 1) / options.history_interval - 1) = controller.weights().transpose();
  }
  state = v.head(n);
  result.outputs = outputs_t.transpose();
  result.commands = commands_t.transpose();
  result.final_state = std::move(state);
  return result;
}

Eigen::VectorXd flat_psd_multisine(Eigen::Index samples, double sample_time, double f_lo_hz, double f_hi_hz,
                                   double psd, std::uint64_t seed) {
  const std::string where = "multisine";
  if (samples < 2)
    throw InputError(where, "samples = " + index_text(samples) + " < 2",
                     "give at least 2 samples (one period)");
  check_positive(sample_time, "the sample time", where, "give the period T > 0 [s]");
  check_positive(psd, "the PSD level", where, "give the one-sided PSD [units^2/Hz] (> 0)");
  const double nyquist = 0.5 / sample_time;
  if (!(std::isfinite(f_lo_hz) && std::isfinite(f_hi_hz) && f_lo_hz > 0.0 && f_lo_hz <= f_hi_hz &&
        f_hi_hz < nyquist)) {
    throw InputError(where,
                     "the band [" + format_number(f_lo_hz) + ", " + format_number(f_hi_hz) +
                         "] Hz is not 0 < f_lo <= f_hi < Nyquist (" + format_number(nyquist) + " Hz)",
                     "give a band between 0 and half the sample rate");
  }
  const double resolution = 1.0 / (static_cast<double>(samples) * sample_time);
  const auto first = static_cast<Eigen::Index>(std::ceil(f_lo_hz / resolution - 1e-9));
  const auto last = static_cast<Eigen::Index>(std::floor(f_hi_hz / resolution + 1e-9));
  if (first > last || first < 1) {
    throw InputError(where,
                     "no frequency bin (spacing 1 / (samples T) = " + format_number(resolution) +
                         " Hz) lies in [" + format_number(f_lo_hz) + ", " + format_number(f_hi_hz) + "] Hz",
                     "widen the band or take more samples");
  }
  // d[n] = Re sum_m A e^{i phi_m} e^{2 pi i m n / N} = N Re(ifft(X)) with X_m = A e^{i phi_m}.
  const double amplitude = std::sqrt(2.0 * psd * resolution);
  std::mt19937_64 generator(seed);
  std::vector<Complex> spectrum(static_cast<std::size_t>(samples), 0.0), signal;
  for (Eigen::Index m = first; m <= last; ++m) {
    // 53 random bits -> [0, 1): the same on every platform (std::uniform_real_distribution is not).
    const double unit = static_cast<double>(generator() >> 11) * 0x1.0p-53;
    spectrum[static_cast<std::size_t>(m)] = std::polar(amplitude, 2 * M_PI * unit);
  }
  Eigen::FFT<double> fft;
  fft.inv(signal, spectrum);
  Eigen::VectorXd out(samples);
  for (Eigen::Index k = 0; k < samples; ++k)
    out[k] = static_cast<double>(samples) * signal[static_cast<std::size_t>(k)].real();
  return out;
}

}  // namespace cmfm::control
