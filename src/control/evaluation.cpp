#include "cmfm/control/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <utility>

#include "../format.hpp"
#include "cmfm/control/blocks.hpp"
#include "cmfm/control/frequency_response.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {

namespace {

using Complex = std::complex<double>;

// The evaluation's grid is refined at every resonance: many frequencies.
constexpr std::size_t kManyFrequencies = FrequencyResponse::kManyFrequencies;

// A strategy with its loops closed: the continuous system (decomposed once for its poles and all
// its frequency responses) and the discrete feed-forward paths.
struct ClosedStrategy {
  NamedSystem system;
  std::shared_ptr<const FrequencyResponse> response;
  std::vector<FeedforwardSpec> discrete;  // with final weights
  StrategyResult result;
};

// sum_l w_l F_l(e^{i w T}) at each frequency.
std::vector<Complex> basis_response(const std::vector<TransferFunction>& basis,
                                    const std::vector<double>& weights,
                                    const std::vector<double>& frequencies_hz) {
  return feedforward_response(
      basis, Eigen::Map<const Eigen::VectorXd>(weights.data(), static_cast<Eigen::Index>(weights.size())),
      frequencies_hz);
}

// Where every value of a response is computed to its full precision (FrequencyResponse::channel):
// the region of interest and the actuation frequency, whose ratios to a reference are reported.
struct PreciseBand {
  double from_hz = 0.0, to_hz = std::numeric_limits<double>::infinity();
};

Eigen::VectorXcd channel_response(const ClosedStrategy& strategy, const std::string& input,
                                  const std::string& output, const std::vector<double>& frequencies_hz,
                                  const PreciseBand& precise) {
  const Eigen::Index input_index = strategy.system.input(input),
                     output_index = strategy.system.output(output);
  const Eigen::VectorXcd values =
      strategy.response->channel(frequencies_hz, output_index, input_index, precise.from_hz, precise.to_hz);
  for (std::size_t k = 0; k < frequencies_hz.size(); ++k) {
    if (!std::isfinite(values(static_cast<Eigen::Index>(k)).real()) ||
        !std::isfinite(values(static_cast<Eigen::Index>(k)).imag())) {
      throw InputError(
          "frequency response",
          "the frequency " + detail::format_number(frequencies_hz[k]) + " Hz is on a pole of the model",
          "leave that frequency out (the response is infinite there)");
    }
  }
  return values;
}

// The transmissibility input -> output including the discrete feed-forward paths.
Eigen::VectorXcd transmissibility(const ClosedStrategy& strategy, const std::string& input,
                                  const std::string& output, const std::vector<double>& frequencies_hz,
                                  const PreciseBand& precise = {}) {
  Eigen::VectorXcd values = channel_response(strategy, input, output, frequencies_hz, precise);
  for (const auto& path : strategy.discrete) {
    if (path.reference != input && path.noise != input)
      continue;
    const Eigen::VectorXcd actuator =
        channel_response(strategy, path.actuated, output, frequencies_hz, precise);
    const auto controller = basis_response(path.basis, path.weights, frequencies_hz);
    for (Eigen::Index k = 0; k < values.size(); ++k)
      values(k) += actuator(k) * controller[static_cast<std::size_t>(k)];
  }
  return values;
}

// Runs FxLMS on the closed-loop plant and returns the adapted weights.
std::vector<double> adapt_weights(const NamedSystem& system, const FeedforwardSpec& path) {
  const FxlmsRun& run = *path.adapt;
  const double sample_time = path.basis.front().sample_time();
  if (!(sample_time > 0.0))
    throw InputError("", "the feed-forward basis is not discrete", "give a sample rate for the IIR basis");
  // The plant seen by the algorithm: inputs [reference, actuator], output the error sensor.
  StateSpaceModel continuous;
  const Eigen::Index reference = system.input(path.reference), actuator = system.input(path.actuated);
  const Eigen::Index error = system.output(run.error);
  continuous.A = system.model.A;
  continuous.B.resize(system.model.states(), 2);
  continuous.B << system.model.B.col(reference), system.model.B.col(actuator);
  continuous.C = system.model.C.row(error);
  continuous.D.resize(1, 2);
  continuous.D << system.model.D(error, reference), system.model.D(error, actuator);
  const StateSpaceModel discrete = c2d(continuous, sample_time, DiscretisationMethod::zero_order_hold);

  double secondary = run.secondary_gain;
  if (secondary == 0.0) {
    // Re S at the band's centre: a real estimate whose phase error stays below 90 deg there.
    StateSpaceModel path_model = continuous;
    path_model.B = continuous.B.col(1);
    path_model.D = continuous.D.col(1);
    secondary =
        frequency_response(path_model, {std::sqrt(run.band_low_hz * run.band_high_hz)})[0](0, 0).real();
  }
  FxlmsOptions options;
  options.step_size = run.step_size;
  options.regularisation = run.regularisation;
  options.initial_weights =
      Eigen::Map<const Eigen::VectorXd>(path.weights.data(), static_cast<Eigen::Index>(path.weights.size()));
  FxlmsController controller(
      {path.basis}, Eigen::MatrixXd::Constant(1, 1, secondary),
      butterworth_band_pass_sections(run.band_order, run.band_low_hz, run.band_high_hz, sample_time),
      options);
  const auto samples = static_cast<Eigen::Index>(std::llround(run.duration_s / sample_time));
  const Eigen::MatrixXd disturbance = flat_psd_multisine(
      samples, sample_time, run.disturbance_low_hz, run.disturbance_high_hz, run.disturbance_level, run.seed);
  FxlmsSimulationOptions wiring;
  wiring.reference_inputs = {0};
  wiring.error_outputs = {0};
  // Adapt over the first 90 % and report the mean over the last 10 %: the weights ripple at O(mu)
  // with the disturbance, and their mean is the fixed point of the averaged update.
  const Eigen::Index settling = samples - std::max<Eigen::Index>(1, samples / 10);
  const FxlmsSimulationResult first =
      simulate_fxlms(discrete, disturbance.topRows(settling), controller, wiring);
  wiring.initial_state = first.final_state;
  wiring.history_interval = 1;
  const FxlmsSimulationResult last =
      simulate_fxlms(discrete, disturbance.bottomRows(samples - settling), controller, wiring);
  const Eigen::VectorXd mean = last.weight_history.colwise().mean().transpose();
  return std::vector<double>(mean.data(), mean.data() + mean.size());
}

// Runs `call` for strategy `s` (or its loop or path `index`): an InputError or NumericalError from it
// becomes a StrategyError or StrategyNumericalError that says where, with the strategy's (and the
// loop's or path's) name in front.
template <typename Call>
auto in_strategy(std::size_t s, StrategyPart part, std::size_t index, const std::string& where, Call&& call)
    -> decltype(call()) {
  const auto named = [&](const Error& error) {
    return where + (error.where().empty() ? "" : ": " + error.where());
  };
  try {
    return call();
  } catch (const StrategyError&) {
    throw;
  } catch (const StrategyNumericalError&) {
    throw;
  } catch (const InputError& error) {
    throw StrategyError(InputError(named(error), error.problem(), error.fix()), s, part, index);
  } catch (const NumericalError& error) {
    throw StrategyNumericalError(NumericalError(named(error), error.problem(), error.fix()), s, part, index);
  }
}

}  // namespace

EvaluationResult evaluate(const EvaluationSpec& spec) {
  if (spec.strategies.empty())
    throw InputError("evaluation", "there are no strategies", "list at least one strategy");
  std::map<std::string, std::size_t> index;
  for (std::size_t s = 0; s < spec.strategies.size(); ++s) {
    if (!index.emplace(spec.strategies[s].name, s).second)
      throw InputError("strategy '" + spec.strategies[s].name + "'", "the name is used twice", "rename one");
  }

  std::vector<ClosedStrategy> closed;
  Eigen::VectorXcd all_poles(0);
  const auto report = [&](const char* step, std::size_t done) {
    if (spec.progress)
      spec.progress(step, static_cast<double>(done), static_cast<double>(spec.strategies.size()));
  };
  for (std::size_t s = 0; s < spec.strategies.size(); ++s) {
    report("closing strategies", s);
    const StrategySpec& strategy = spec.strategies[s];
    const std::string where = "strategy '" + strategy.name + "'";
    in_strategy(s, StrategyPart::strategy, 0, where, [&] {
      if (!strategy.reference.empty() && strategy.reference != unity_reference &&
          !index.count(strategy.reference)) {
        throw InputError("", "the reference strategy '" + strategy.reference + "' does not exist",
                         "name one of the strategies of the evaluation");
      }
      ClosedStrategy state;
      state.result.name = strategy.name;
      NamedSystem system = strategy.plant;
      if (strategy.mount)
        system = add_compliant_sensor_mount(system, *strategy.mount, strategy.mount_casing_input,
                                            strategy.mount_sensor_output);
      std::shared_ptr<const FrequencyResponse> response;
      for (std::size_t l = 0; l < strategy.loops.size(); ++l) {
        const FeedbackLoopSpec& loop = strategy.loops[l];
        in_strategy(s, StrategyPart::feedback, l, where + ", loop " + loop.label, [&] {
          const std::string measured =
              loop.noise.empty() ? loop.measured : add_measurement_noise(system, loop.measured, loop.noise);
          LoopReport report;
          report.label = loop.label;
          report.margins = margins_of(loop_transfer(system, loop.controller, measured, loop.actuated));
          system = close_loop(system, loop.controller, measured, loop.actuated);
          // The decomposition of the closed loop, kept for the strategy's responses when nothing
          // follows that changes the system.
          response = std::make_shared<const FrequencyResponse>(system.model, kManyFrequencies);
          report.stability = stability_of(system.model, response->poles());
          state.result.loops.push_back(report);
        });
      }
      for (std::size_t f = 0; f < strategy.feedforward.size(); ++f) {
        const FeedforwardSpec& path = strategy.feedforward[f];
        in_strategy(s, StrategyPart::feedforward, f, where + ", feed-forward " + path.label, [&] {
          response.reset();
          if (path.continuous) {
            system = add_feedforward(system, *path.continuous, path.reference, path.actuated, path.noise);
            state.result.feedforward_weights.push_back({});
            return;
          }
          FeedforwardSpec adapted = path;
          if (!path.noise.empty()) {
            // The reference noise enters only through C_FF (applied in the frequency domain): a
            // zero input column gives it a name in the continuous system.
            system.model.B.conservativeResize(Eigen::NoChange, system.model.inputs() + 1);
            system.model.B.rightCols(1).setZero();
            system.model.D.conservativeResize(Eigen::NoChange, system.model.D.cols() + 1);
            system.model.D.rightCols(1).setZero();
            system.input_names.push_back(path.noise);
          }
          if (path.adapt)
            adapted.weights = adapt_weights(system, path);
          state.result.feedforward_weights.push_back(adapted.weights);
          state.discrete.push_back(adapted);
        });
      }
      state.system = system;
      state.response =
          response ? response : std::make_shared<const FrequencyResponse>(system.model, kManyFrequencies);
      const Eigen::VectorXcd& p = state.response->poles();
      state.result.stability = stability_of(system.model, p);
      for (Eigen::Index i = 0; i < p.size(); ++i) {
        if (-p(i).real() <= 1e-9 * std::max(1.0, std::abs(p(i))))
          state.result.critical_poles.push_back(p(i));
      }
      Eigen::VectorXcd merged(all_poles.size() + p.size());
      merged << all_poles, p;
      all_poles = merged;
      closed.push_back(std::move(state));
    });
  }

  // One grid for all: the ROI, the demodulation bands and every strategy's resonances resolved.
  std::vector<FrequencyBand> bands{
      {0.5 * (spec.roi_low_hz + spec.roi_high_hz), 0.5 * (spec.roi_high_hz - spec.roi_low_hz)}};
  for (const auto& strategy : spec.strategies) {
    if (strategy.roi_high_hz > strategy.roi_low_hz)
      bands.push_back({0.5 * (strategy.roi_low_hz + strategy.roi_high_hz),
                       0.5 * (strategy.roi_high_hz - strategy.roi_low_hz)});
    const double half_width = spec.error ? 10 * spec.error->filter_half_width_hz : 0.0;
    if (half_width > 0.0)
      bands.push_back({strategy.actuation_hz, half_width});
  }
  const std::vector<double> grid =
      frequency_grid(spec.min_frequency_hz, spec.max_frequency_hz, spec.points_per_decade, bands, all_poles);

  EvaluationResult result;
  result.frequencies_hz = grid;
  if (spec.error)
    result.spectrum_psd = spec.error->spectrum.values(grid);
  for (std::size_t s = 0; s < closed.size(); ++s) {
    report("responses", s);
    StrategyResult& out = closed[s].result;
    out.frequencies_hz = grid;
    if (out.stability == Stability::unstable)
      continue;  // no transmissibility, no attenuation: the loop is unstable
    const StrategySpec& strategy = spec.strategies[s];
    const auto [roi_low, roi_high] = region_of_interest(spec, strategy);
    // The grid points next to the actuation frequency too: attenuation() interpolates between them.
    const PreciseBand precise{std::min(roi_low, 0.99 * strategy.actuation_hz),
                              std::max(roi_high, 1.01 * strategy.actuation_hz)};
    in_strategy(s, StrategyPart::strategy, 0, "strategy '" + out.name + "'", [&] {
      out.transmissibility = transmissibility(closed[s], spec.input, spec.output, grid, precise);
    });
    Eigen::Index largest = 0;
    out.transmissibility.cwiseAbs().maxCoeff(&largest);
    out.peak_db = magnitude_db(out.transmissibility(largest));
    out.peak_hz = grid[static_cast<std::size_t>(largest)];
  }
  for (std::size_t s = 0; s < closed.size(); ++s) {
    const StrategySpec& strategy = spec.strategies[s];
    StrategyResult& out = closed[s].result;
    if (out.stability == Stability::unstable)
      continue;
    in_strategy(s, StrategyPart::strategy, 0, "strategy '" + out.name + "'", [&] {
      const auto [roi_low, roi_high] = region_of_interest(spec, strategy);
      if (strategy.reference == unity_reference) {
        out.attenuation =
            attenuation(grid, out.transmissibility, Eigen::VectorXcd::Ones(out.transmissibility.size()),
                        strategy.actuation_hz, roi_low, roi_high);
      } else if (!strategy.reference.empty()) {
        const StrategyResult& reference = closed[index.at(strategy.reference)].result;
        if (reference.stability != Stability::unstable)
          out.attenuation = attenuation(grid, out.transmissibility, reference.transmissibility,
                                        strategy.actuation_hz, roi_low, roi_high);
      }
      if (spec.error) {
        std::vector<double> weight(grid.size());
        for (std::size_t k = 0; k < grid.size(); ++k)
          weight[k] = spec.error->filter_weight_squared(grid[k], strategy.actuation_hz);
        out.cumulative_mean_square =
            cumulative_mean_square(grid, out.transmissibility, weight, result.spectrum_psd);
        out.rms_filtered_output = std::sqrt(out.cumulative_mean_square.back());
        if (spec.error->actuation_amplitude > 0.0) {
          out.rms_phase_error_rad =
              2.0 * *out.rms_filtered_output / spec.error->actuation_amplitude;  // Eq. 3.7
          if (spec.error->flow_sensitivity_s_per_kg_s)
            out.rms_flow_error_kg_s = *out.rms_phase_error_rad / (2 * M_PI * strategy.actuation_hz *
                                                                  *spec.error->flow_sensitivity_s_per_kg_s);
        }
      }
      if (spec.noise) {
        for (const auto& noise : spec.noise->inputs) {
          if (std::find(closed[s].system.input_names.begin(), closed[s].system.input_names.end(), noise) ==
              closed[s].system.input_names.end())
            continue;  // this strategy has no such sensor
          NoiseReport report;
          report.input = noise;
          report.gain_to_output =
              std::abs(transmissibility(closed[s], noise, spec.noise->output, {strategy.actuation_hz})(0));
          if (!spec.noise->acceleration_output.empty())
            report.gain_to_acceleration = std::abs(transmissibility(
                closed[s], noise, spec.noise->acceleration_output, {strategy.actuation_hz})(0));
          report.allowed_noise = spec.noise->displacement_noise / report.gain_to_output;
          out.noise.push_back(report);
        }
      }
      if (!spec.singular_value_inputs.empty()) {
        std::vector<Eigen::MatrixXcd> matrices(
            grid.size(),
            Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(spec.singular_value_outputs.size()),
                                   static_cast<Eigen::Index>(spec.singular_value_inputs.size())));
        for (std::size_t o = 0; o < spec.singular_value_outputs.size(); ++o) {
          for (std::size_t i = 0; i < spec.singular_value_inputs.size(); ++i) {
            const Eigen::VectorXcd values = transmissibility(closed[s], spec.singular_value_inputs[i],
                                                             spec.singular_value_outputs[o], grid);
            for (std::size_t k = 0; k < grid.size(); ++k)
              matrices[k](static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(i)) =
                  values(static_cast<Eigen::Index>(k));
          }
        }
        out.largest_singular_value = largest_singular_values(matrices);
        double peak = 0.0, in_band = 0.0;
        for (std::size_t k = 0; k < grid.size(); ++k) {
          peak = std::max(peak, out.largest_singular_value[k]);
          if (grid[k] >= roi_low && grid[k] <= roi_high)
            in_band = std::max(in_band, out.largest_singular_value[k]);
        }
        out.singular_value_peak_db = 20 * std::log10(peak);
        out.singular_value_worst_in_band_db = 20 * std::log10(in_band);
      }
    });
  }
  // RMS relative to the reference: its own, or that of the unfiltered input (T = 1) for unity.
  if (spec.error) {
    for (std::size_t s = 0; s < closed.size(); ++s) {
      StrategyResult& out = closed[s].result;
      const std::string& reference = spec.strategies[s].reference;
      if (!out.rms_filtered_output || reference.empty())
        continue;
      double reference_rms = 0.0;
      if (reference == unity_reference) {
        std::vector<double> weight(grid.size());
        for (std::size_t k = 0; k < grid.size(); ++k)
          weight[k] = spec.error->filter_weight_squared(grid[k], spec.strategies[s].actuation_hz);
        reference_rms = rms_response(grid, Eigen::VectorXcd::Ones(static_cast<Eigen::Index>(grid.size())),
                                     weight, result.spectrum_psd);
      } else if (const auto& other = closed[index.at(reference)].result; other.rms_filtered_output) {
        reference_rms = *other.rms_filtered_output;
      }
      if (reference_rms > 0.0)
        out.rms_relative_db = 20 * std::log10(*out.rms_filtered_output / reference_rms);
    }
  }
  for (auto& strategy : closed)
    result.strategies.push_back(std::move(strategy.result));
  return result;
}

std::pair<double, double> region_of_interest(const EvaluationSpec& spec, const StrategySpec& strategy) {
  if (strategy.roi_high_hz > strategy.roi_low_hz)
    return {strategy.roi_low_hz, strategy.roi_high_hz};
  return {spec.roi_low_hz, spec.roi_high_hz};
}

}  // namespace cmfm::control
