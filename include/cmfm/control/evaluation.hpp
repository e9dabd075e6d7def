// cmfm/control/evaluation.hpp: one comparison of isolation strategies on a plant (the work of
// cmfm-control; the thesis' Fig. 3.6, 3.8, 4.9-4.11, 5.5-5.7 and Tables 3.2, 4.1 are such comparisons).
//
// Each strategy is a plant (continuous NamedSystem, optionally with a compliantly mounted sensor),
// feedback loops closed in order (u = r + C y, loops.hpp), and feed-forward paths. A continuous
// feed-forward controller is part of the state space; a discrete one (the IIR basis of Eq. 4.17 with
// fixed or FxLMS-adapted weights) is applied in the frequency domain, T = G_{a0,y} + G_{u,y} C_FF(e^{i w T}),
// as thesis Fig. 4.6 and 4.9 do (the sampled-data effects of the hold are not modelled there).
// For every strategy the evaluation reports the stability of the closed loop (with the unstable or
// marginal poles) and each loop's margins with the earlier loops closed (Eq. 3.20); metrics are only
// computed for a stable or marginally stable strategy: an unstable one has none.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cmfm/control/fxlms.hpp"
#include "cmfm/control/loops.hpp"
#include "cmfm/control/lumped.hpp"
#include "cmfm/control/metrics.hpp"
#include "cmfm/control/vibration_spectra.hpp"
#include "cmfm/error.hpp"
#include "cmfm/progress.hpp"

namespace cmfm::control {

struct FeedbackLoopSpec {
  std::string label;               ///< for reports ("C2", "Ccor")
  std::string measured, actuated;  ///< output and input names of the plant
  std::string noise;               ///< optional: a sensor-noise input on the measured signal
  StateSpaceModel controller;      ///< continuous SISO, u = r + C y
};

/// FxLMS adaptation of the weights of a discrete IIR feed-forward (Eq. 4.11-4.17), simulated on the
/// strategy's plant with its feedback loops closed, discretised by ZOH at the basis' sample time.
struct FxlmsRun {
  std::string error;  ///< the error-sensor output (a1)
  double step_size = 0.01, regularisation = 1.0;
  double band_low_hz = 0.0, band_high_hz = 0.0;  ///< the residual-noise band-pass N
  int band_order = 3;                            ///< its Butterworth order (butterworth_band_pass)
  double duration_s = 10.0;
  double secondary_gain = 0.0;  ///< S-hat (real); 0: Re S at the band's centre
  /// The simulated disturbance on the reference input: a random-phase multisine with a flat PSD
  /// [input units^2 / Hz] between two frequencies (the thesis identifies with 5-500 Hz multisines).
  double disturbance_level = 1e-5, disturbance_low_hz = 5.0, disturbance_high_hz = 500.0;
  unsigned seed = 1;
};

struct FeedforwardSpec {
  std::string label;
  std::string reference, actuated;  ///< the measured plant input (a0) and the actuator input (U)
  std::string noise;                ///< optional: a reference-sensor-noise input (n0)
  /// Continuous (ideal Eq. 4.9) controller, or a discrete basis with weights (Eq. 4.10, 4.17).
  std::optional<StateSpaceModel> continuous;
  std::vector<TransferFunction> basis;
  std::vector<double> weights;
  std::optional<FxlmsRun> adapt;  ///< adapt the weights first (the given ones are the start)
};

/// The reference name meaning T = 1 (no isolation of an acceleration: a1 = a0).
inline const std::string unity_reference = "unity";

struct StrategySpec {
  std::string name;
  NamedSystem plant;
  double actuation_hz = 0.0;
  std::optional<CompliantSensorMount> mount;  ///< added to the plant before the loops
  std::string mount_casing_input, mount_sensor_output;
  std::vector<FeedbackLoopSpec> loops;
  std::vector<FeedforwardSpec> feedforward;
  /// This strategy's region of interest [Hz] when it differs from the evaluation's (another fluid
  /// moves the actuation frequency); both 0: the evaluation's.
  double roi_low_hz = 0.0, roi_high_hz = 0.0;
  /// The strategy the attenuation and the relative RMS are relative to: "" for none, or
  /// `unity_reference` for |T| = 1 (a meter on the floor, for a transmissibility a0 -> a1).
  std::string reference;
};

/// The RMS phase / flow error of Eq. 3.7 / 6.22 from a disturbance PSD.
struct ErrorSpec {
  AccelerationPsd spectrum;
  /// |F(f)|^2 of the demodulation band-pass at f [Hz] given the actuation frequency [Hz].
  std::function<double(double f_hz, double actuation_hz)> filter_weight_squared;
  double filter_half_width_hz = 5.0;                  ///< for the frequency grid
  double actuation_amplitude = 0.0;                   ///< |y_act| [m], 0: report sigma_ycor,filt only
  std::optional<double> flow_sensitivity_s_per_kg_s;  ///< S = dt / Phi: also report sigma_Phi
};

/// Sensor-noise budget (Eq. 4.19-4.22): for each noise input, the transfer to the measured output at
/// the actuation frequency and the noise level that adds as much as the displacement sensor's noise.
struct NoiseSpec {
  std::vector<std::string> inputs;  ///< noise inputs (n0, n1, ...)
  std::string output;               ///< the Coriolis displacement (ycor)
  std::string acceleration_output;  ///< optional: also report the sensitivity to this output (a1)
  double displacement_noise = 0.0;  ///< [m / sqrt(Hz)] of the Coriolis displacement sensor
};

struct EvaluationSpec {
  std::string title;
  std::vector<StrategySpec> strategies;
  std::string input, output;  ///< the transmissibility shown and used by every metric
  double roi_low_hz = 0.0, roi_high_hz = 0.0;
  double min_frequency_hz = 1.0, max_frequency_hz = 1000.0;
  int points_per_decade = 400;
  std::optional<ErrorSpec> error;
  std::optional<NoiseSpec> noise;
  /// Largest singular value of the transmissibility from these inputs to these outputs (MIMO).
  std::vector<std::string> singular_value_inputs, singular_value_outputs;
  /// Called with "closing strategies" and then "responses" (done / total strategies).
  ProgressCallback progress;
};

struct LoopReport {
  std::string label;
  Stability stability = Stability::stable;  ///< of the loop closed on the plant with the earlier loops
  StabilityMargins margins;
};

struct NoiseReport {
  std::string input;
  double gain_to_output = 0.0;        ///< |T_output,noise(f_act)| [m per (m/s^2)]
  double gain_to_acceleration = 0.0;  ///< |a1 / noise|(f_act), when asked
  double allowed_noise = 0.0;         ///< displacement noise / gain [(m/s^2)/sqrt(Hz)]
};

struct StrategyResult {
  std::string name;
  Stability stability = Stability::stable;
  std::vector<std::complex<double>> critical_poles;  ///< poles on or right of the axis [rad/s]
  std::vector<LoopReport> loops;
  std::vector<std::vector<double>> feedforward_weights;  ///< per path (adapted or given)
  std::vector<double> frequencies_hz;
  Eigen::VectorXcd transmissibility;  ///< empty for an unstable strategy
  std::optional<Attenuation> attenuation;
  double peak_db = 0.0, peak_hz = 0.0;  ///< the largest |T| on the grid and where it is
  std::optional<double> rms_filtered_output, rms_phase_error_rad, rms_flow_error_kg_s;
  std::optional<double> rms_relative_db;       ///< 20 log10 of the RMS over the reference's (Table 3.2, 4.1)
  std::vector<double> cumulative_mean_square;  ///< of the filtered output over frequencies_hz
  std::vector<NoiseReport> noise;
  std::vector<double> largest_singular_value;  ///< of T(f) over the singular-value signals, per grid point
  /// The worst direction (thesis Fig. 4.15, 4.21): 20 log10 of the largest singular value's peak over
  /// the grid and of its largest value in the region of interest; unset without singular values.
  std::optional<double> singular_value_peak_db, singular_value_worst_in_band_db;
};

/// The strategy's own region of interest [Hz], or the evaluation's when it has none.
std::pair<double, double> region_of_interest(const EvaluationSpec& spec, const StrategySpec& strategy);

struct EvaluationResult {
  std::vector<StrategyResult> strategies;
  std::vector<double> spectrum_psd;    ///< the disturbance PSD on the common grid, if any
  std::vector<double> frequencies_hz;  ///< the common grid
};

/// Which part of a strategy an error comes from.
enum class StrategyPart { strategy, feedback, feedforward };

/// An error raised while one strategy is built or evaluated (Base = InputError: a loop that is not
/// well posed, a frequency on a pole, an unknown signal; Base = NumericalError: an FxLMS adaptation
/// that diverges): which strategy (its index in EvaluationSpec::strategies) and which of its
/// feedback loops or feed-forward paths, so that the caller can point at its input. where() names
/// them too.
template <class Base>
class StrategyFailure : public Base {
 public:
  using Part = StrategyPart;
  StrategyFailure(const Base& error, std::size_t strategy, Part part, std::size_t index)
      : Base(error), strategy_(strategy), part_(part), index_(index) {}
  std::size_t strategy() const noexcept { return strategy_; }
  Part part() const noexcept { return part_; }
  std::size_t index() const noexcept { return index_; }  ///< of the loop or path (Part::strategy: 0)

 private:
  std::size_t strategy_;
  Part part_;
  std::size_t index_;
};
using StrategyError = StrategyFailure<InputError>;
using StrategyNumericalError = StrategyFailure<NumericalError>;

/// Builds and evaluates every strategy. Throws InputError for no or repeated strategies,
/// StrategyError for bad input in one and StrategyNumericalError when an FxLMS adaptation diverges.
EvaluationResult evaluate(const EvaluationSpec& spec);

}  // namespace cmfm::control
