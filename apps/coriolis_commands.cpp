#include "coriolis_commands.hpp"

#include "stability_output.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "output.hpp"

namespace cli {

namespace {

using json = nlohmann::json;
using cli::matrix_json;
using Complex = std::complex<double>;

// Modes listed (coriolis) or followed (sweep) without --count, if the model has that many.
constexpr int kDefaultCount = 6;

json complex_json(Complex value) {
  return json{{"re", value.real()}, {"im", value.imag()}};
}

double modal_damping_ratio(const cmfm::ModelFile& file, const BasisArgs& args) {
  if (!args.modal_damping)
    return 0.0;
  if (const std::optional<double> ratio = file.modal_damping.ratio())
    return *ratio;
  throw cmfm::InputError("--modal-damping", "the model file has no damping: {modal: ...}",
                         "add 'damping: {modal: {Q: 1000}}' to the model, or leave out --modal-damping");
}

struct SensorRows {
  std::string names[2];
  Eigen::RowVectorXd rows[2];
};

SensorRows sensor_rows(const cmfm::ModelFile& file, const cmfm::System& system, const std::string& list) {
  const auto comma = list.find(',');
  if (comma == std::string::npos || list.find(',', comma + 1) != std::string::npos || comma == 0 ||
      comma + 1 == list.size()) {
    throw cmfm::InputError("--sensors " + list, "expected two output names separated by a comma",
                           "write for example --sensors s1,s2");
  }
  const cmfm::TransducerMatrices transducers = cmfm::transducer_matrices(file.model, system);
  SensorRows out;
  out.names[0] = list.substr(0, comma);
  out.names[1] = list.substr(comma + 1);
  // The same sensor twice has a phase difference of 0 by construction, not a measurement.
  refuse_duplicates("--sensors", list, {out.names[0], out.names[1]});
  // The phase difference is between two physical sensors: an output such as y_act = (s1 - s2)/2
  // is already a combination of both, and two of them give -pi/2 or a meaningless number.
  std::string sensor_list;
  for (const cmfm::Sensor& sensor : file.model.sensors())
    sensor_list += (sensor_list.empty() ? "" : ", ") + sensor.name;
  for (const std::string& name : out.names) {
    bool is_sensor = false;
    for (const cmfm::Sensor& sensor : file.model.sensors())
      is_sensor = is_sensor || sensor.name == name;
    if (is_sensor)
      continue;
    bool is_output = false;
    for (const cmfm::Combination& output : file.model.outputs())
      is_output = is_output || output.name == name;
    if (!is_output)
      continue;  // an unknown name: the look-up below says so and suggests the nearest
    throw cmfm::InputError("--sensors " + list,
                           "'" + name +
                               "' is a named output (a combination of sensors), not a sensor; the phase "
                               "difference is taken between two sensors, and the model's sensors are: " +
                               sensor_list,
                           "name two sensors, for example --sensors s1,s2");
  }
  for (int k = 0; k < 2; ++k)
    out.rows[k] = transducers.output_free.row(
        named_by_option("--sensors " + list, [&] { return transducers.output(out.names[k]); }));
  return out;
}

// Above this ratio of the second singular value to the first (ObservedMode), the sensors see two
// independent combinations of a degenerate cluster: the phase then depends on which combination
// the excitation drives, not on the model. Sensors in the same direction give round-off (1e-16);
// 1e-6 leaves room for a cluster that is degenerate only to the 1e-8 tolerance.
constexpr double kSecondCombinationTolerance = 1e-6;

// A warning for a degenerate mode whose phase is not defined by the model and the sensors alone,
// or an empty string. Under --strict it is an error (exit 2): it is a property of the model and
// the sensors chosen, not a numerical failure.
std::string degenerate_warning(const cmfm::ObservedMode& observed, const SensorRows& sensors, int mode,
                               bool strict) {
  if (observed.multiplicity < 2 || !(observed.second_combination_ratio > kSecondCombinationTolerance))
    return "";
  const std::string what =
      "mode " + std::to_string(mode) + " is degenerate (" + std::to_string(observed.multiplicity) +
      " modes at " + std::to_string(observed.mode.frequency_hz()) + " Hz within 1e-8) and the sensors " +
      sensors.names[0] + ", " + sensors.names[1] +
      " see two independent combinations of it (second singular value " +
      std::to_string(observed.second_combination_ratio) +
      " of the first), so its phase difference depends on which combination the excitation drives";
  const std::string fix =
      "use sensors in the same direction, or break the symmetry (a non-circular "
      "section, supports or masses)";
  if (strict)
    throw cmfm::InputError("--sensors " + sensors.names[0] + "," + sensors.names[1], what,
                           fix + " (--strict)");
  return what + "; " + fix;
}

using PhaseResult = cmfm::ModeReading;

json phase_json(const PhaseResult& result) {
  const cmfm::PhaseDifference& p = result.phase;
  const cmfm::PhaseDifference& s = result.sensitivity_phase;
  return json{
      {"frequency_hz", result.observed.mode.frequency_hz()},
      {"degenerate",
       {{"multiplicity", result.observed.multiplicity},
        {"second_combination_ratio", result.observed.second_combination_ratio}}},
      {"sensor_amplitudes", json::array({complex_json(p.first), complex_json(p.second)})},
      {"antiphase", p.antiphase},
      {"y_act", complex_json(p.actuation)},
      {"y_cor", complex_json(p.coriolis)},
      {"phase_difference_rad", p.exact},
      {"phase_difference_approximations_rad",
       {{"eq_2_14_ratio", p.ratio_approximation}, {"eq_2_17_common_mode", p.common_mode_approximation}}},
      {"time_lag_s", p.time_lag},
      {"sensitivity_flow_kg_s", result.sensitivity_flow},
      {"sensitivity_rad_s_per_kg", s.sensitivity},
      {"sensitivity_s_per_kg_s", s.time_lag_sensitivity}};
}

// --mode beyond the modes a solve found: a command-line error at any operating point.
class TooFewModes : public cmfm::InputError {
 public:
  using cmfm::InputError::InputError;
};

// The library's reading of the mode that `pick` chooses; where it has no phase difference at an
// unstable point, the mode has diverged: said so (exit 1), not that the input asked for a mode
// without frequency.
PhaseResult analyse(const cmfm::CoriolisModeSolve& solve, const cmfm::CoriolisModePick& pick, double flow,
                    const SensorRows& sensors, const cmfm::SparseMatrix& mass,
                    const StabilityReport& stability, int mode) {
  try {
    return cmfm::read_mode(solve, pick, flow, sensors.rows[0], sensors.rows[1], mass);
  } catch (const TooFewModes&) {
    throw;  // the command line asked for more modes than the solve has, stable or not
  } catch (const cmfm::ModeWithoutFrequency& error) {
    require_stable_for(stability, "mode " + std::to_string(mode) + " " + error.problem());
    throw;
  } catch (const cmfm::InputError& error) {
    require_stable_for(stability,
                       "mode " + std::to_string(mode) + " has no phase difference there: " + error.problem());
    throw;
  }
}

json modes_json(const std::vector<cmfm::CoriolisMode>& modes) {
  json list = json::array();
  for (std::size_t i = 0; i < modes.size(); ++i) {
    list.push_back({{"index", i + 1},
                    {"frequency_hz", modes[i].frequency_hz()},
                    {"growth_rate_1_s", modes[i].growth_rate()},
                    {"damping_ratio", modes[i].damping_ratio()},
                    {"residual", modes[i].residual}});
  }
  return list;
}

json basis_json(const Reduced& reduced) {
  return {{"undamped_modes", reduced.modes.count()},
          {"corrected_modes", reduced.corrected_modes},
          {"correction_terms", reduced.modes.coriolis_correction_terms},
          {"correction_vectors", reduced.correction_vectors},
          {"size", reduced.model.size()}};
}

// "20 undamped modes + 14 correction vectors (K^-1 C1 v_i, K^-1 M K^-1 C1 v_i for modes 1-7)".
std::string basis_text(const Reduced& reduced) {
  std::string text = std::to_string(reduced.modes.count()) + " undamped modes + " +
                     std::to_string(reduced.correction_vectors) + " correction vectors";
  if (reduced.corrected_modes > 0) {
    text +=
        std::string(" (") +
        (reduced.modes.coriolis_correction_terms > 1 ? "K^-1 C1 v_i, K^-1 M K^-1 C1 v_i" : "K^-1 C1 v_i") +
        " for modes 1-" + std::to_string(reduced.corrected_modes) + ")";
  }
  return text;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void print_phase(const char* title, const PhaseResult& r, const SensorRows& sensors) {
  const cmfm::PhaseDifference& p = r.phase;
  std::printf("%s\n", title);
  std::printf("  mode at %.9g Hz%s\n", r.observed.mode.frequency_hz(),
              r.observed.multiplicity > 1
                  ? (" (degenerate x" + std::to_string(r.observed.multiplicity) +
                     ": the combination the sensors see; second combination seen at " +
                     std::to_string(r.observed.second_combination_ratio) + ")")
                        .c_str()
                  : "");
  std::printf("  %s = %.6e %+.6ei, %s = %.6e %+.6ei (%s)\n", sensors.names[0].c_str(), p.first.real(),
              p.first.imag(), sensors.names[1].c_str(), p.second.real(), p.second.imag(),
              p.antiphase ? "antiphase" : "in phase");
  std::printf("  phase difference %.9e rad (Eq. 2.14 approx. %.9e, Eq. 2.17 approx. %.9e)\n", p.exact,
              p.ratio_approximation, p.common_mode_approximation);
  std::printf("  time lag %.9e s\n", p.time_lag);
  std::printf("  sensitivity %.9e rad s/kg, %.9e s per kg/s (at %.3g kg/s)\n",
              r.sensitivity_phase.sensitivity, r.sensitivity_phase.time_lag_sensitivity, r.sensitivity_flow);
}

}  // namespace

int run_coriolis(const Common& common, const CoriolisArgs& args) {
  if (args.method != "projection" && args.method != "sparse" && args.method != "both") {
    throw cmfm::InputError("--method " + args.method, "is not a method", "use projection, sparse or both");
  }
  // An index is checked before the model is loaded; drive and near:HZ once its modes are known.
  int mode = is_signed_index(args.mode) ? std::stoi(args.mode) : 0;
  if (is_signed_index(args.mode))
    check_at_least("--mode", mode, 1, "count modes from 1");
  check_at_least("--count", args.count.value_or(1), 1, "count modes from 1");
  if (!args.reduced_directory.empty())
    cmfm::check_output_directory(args.reduced_directory, "--reduced " + args.reduced_directory);
  Progress progress;
  // Named members, not a structured binding: a lambda below captures the system (C++17 lambdas
  // cannot capture structured bindings).
  const std::pair<cmfm::ModelFile, cmfm::System> loaded = load_and_assemble(common, progress);
  const cmfm::ModelFile& file = loaded.first;
  const cmfm::System& system = loaded.second;
  const SensorRows sensors = sensor_rows(file, system, args.sensors);
  const double flow = args.flow ? *args.flow : file.operating_point.mass_flow;
  const double pressure = file.operating_point.pressure;
  if (!std::isfinite(flow))
    throw cmfm::InputError("--flow", "is not finite", "give a mass flow in kg/s");
  const int largest = largest_mode_count(system);
  check_at_most("--mode", mode, largest, mode_bound_reason(system));
  check_at_most("--count", args.count.value_or(0), largest, mode_bound_reason(system));
  const ResolvedMode resolved =
      resolve_mode(common, file, system, args.mode, "--mode", {sensors.names[0], sensors.names[1]}, progress);
  mode = resolved.mode;
  const int count = std::max(args.count.value_or(std::min(kDefaultCount, largest)), mode);
  const int index = mode - 1;

  json out{{"model", common.model_path},
           {"mass_flow_kg_s", flow},
           {"pressure_pa", pressure},
           {"method", args.method},
           {"mode", mode},
           {"sensors", {sensors.names[0], sensors.names[1]}}};
  out["mode_choice"] = resolved_json(resolved);
  std::optional<PhaseResult> projected, sparse;
  std::vector<cmfm::CoriolisMode> projected_modes, sparse_modes;
  double projection_seconds = 0, sparse_seconds = 0;
  std::optional<Reduced> reduced;
  // Stability of the whole projected problem (all its eigenvalues, not only the listed modes),
  // before the phase analysis: with --strict an unstable point fails as such.
  std::optional<StabilityReport> stability;
  if (args.method != "sparse" || !args.reduced_directory.empty()) {
    const auto start = std::chrono::steady_clock::now();
    reduced = reduce_model(system, pressure, args.basis, count, progress);
    stability = cmfm::assess_operating_point(
        system, reduced->model, {flow, pressure}, modal_damping_ratio(file, args.basis),
        "projected quadratic problem on " + std::to_string(reduced->modes.count()) + " undamped modes + " +
            std::to_string(reduced->correction_vectors) + " correction vectors" +
            (args.basis.modal_damping ? ", with modal damping" : ""));
    require_stability(common, *stability);
    cmfm::CoriolisModeOptions options;
    options.count = std::min<int>(count, static_cast<int>(2 * reduced->model.size()));
    options.modal_damping_ratio = modal_damping_ratio(file, args.basis);
    progress.stage("solving the quadratic eigenproblem (projection)");
    if (args.method != "sparse") {
      auto pick = [&](const std::vector<cmfm::CoriolisMode>& modes) {
        if (index >= static_cast<int>(modes.size())) {
          throw TooFewModes("--mode " + args.mode,
                            "only " + std::to_string(modes.size()) + " modes were found",
                            "ask for a lower mode or a larger basis (--basis)");
        }
        return index;
      };
      projected = analyse(
          [&](double phi) {
            return cmfm::coriolis_modes(reduced->model, {phi, pressure}, options);
          },
          pick, flow, sensors, system.mass.free, *stability, mode);
      projected_modes = projected->modes;
    }
    projection_seconds = seconds_since(start);
    out["basis"] = basis_json(*reduced);
    if (!args.reduced_directory.empty()) {
      progress.stage("writing " + args.reduced_directory);
      cmfm::export_reduced_model(*reduced, file.model.casing_reference(), args.reduced_directory);
      out["reduced_directory"] = args.reduced_directory;
    }
  }
  if (args.method != "projection") {
    const auto start = std::chrono::steady_clock::now();
    cmfm::CoriolisModeOptions options;
    options.count = count;
    // Target the mode's undamped frequency so that the shift-invert finds it and its neighbours
    // (the projection's basis has it already).
    cmfm::ModalBasis targets;
    if (reduced) {
      targets = reduced->modes;
    } else {
      cmfm::ModalOptions undamped;
      undamped.count = std::min<int>(count, static_cast<int>(system.size()) - 1);
      undamped.pressure = pressure;
      progress.stage("solving for the target frequency");
      targets = cmfm::undamped_modes(system, undamped, progress.callback());
      stability = cmfm::assess_operating_point(
          system, cmfm::reduce(system, targets.shapes), {flow, pressure}, 0.0,
          "projected quadratic problem on the " + std::to_string(targets.count()) +
              " undamped modes the sparse solve targets");
      require_stability(common, *stability);
    }
    options.target_hz = targets.frequency_hz(std::min(index, targets.count() - 1));
    options.count = std::min<int>(count, static_cast<int>(system.size()) - 1);
    progress.stage("solving the quadratic eigenproblem (sparse)");
    // The sparse solve returns the modes nearest the target: mode k is the one nearest the k-th
    // undamped frequency.
    auto pick = [&](const std::vector<cmfm::CoriolisMode>& modes) {
      return cmfm::nearest_mode(modes, options.target_hz);
    };
    sparse = analyse(
        [&](double phi) {
          return cmfm::coriolis_modes_sparse(system, {phi, pressure}, options, progress.callback());
        },
        pick, flow, sensors, system.mass.free, *stability, mode);
    sparse_modes = sparse->modes;
    sparse_seconds = seconds_since(start);
  }
  out["stable"] = stability->stability.stable;
  out["stability"] = stability_json(*stability);
  progress.stage("done");

  // A degenerate mode seen in two independent combinations (both solves see the same model).
  const std::string warning =
      degenerate_warning((projected ? *projected : *sparse).observed, sensors, mode, common.strict);
  if (!warning.empty()) {
    std::fprintf(stderr, "%s: warning: %s\n", common.model_path.c_str(), warning.c_str());
    out["warnings"] = json::array({warning});
  }

  if (projected) {
    out["modes"] = modes_json(projected_modes);
    out.update(phase_json(*projected));
    out["seconds"] = projection_seconds;
    // Modal participation of y_act and y_cor (Eq. 2.18-2.19) over the basis vectors.
    const auto [act, cor] =
        cmfm::actuation_and_coriolis_rows(sensors.rows[0], sensors.rows[1], projected->phase.antiphase);
    const Eigen::RowVectorXd act_modal = act * reduced->model.basis, cor_modal = cor * reduced->model.basis;
    out["participation"] = {
        {"y_act", std::vector<double>(act_modal.data(), act_modal.data() + act_modal.size())},
        {"y_cor", std::vector<double>(cor_modal.data(), cor_modal.data() + cor_modal.size())}};
  }
  if (sparse) {
    json check = phase_json(*sparse);
    check["modes"] = modes_json(sparse_modes);
    check["seconds"] = sparse_seconds;
    if (projected) {
      check["frequency_relative_difference"] =
          std::abs(sparse->observed.mode.frequency_hz() / projected->observed.mode.frequency_hz() - 1.0);
      check["time_lag_relative_difference"] =
          std::abs(sparse->sensitivity_phase.time_lag / projected->sensitivity_phase.time_lag - 1.0);
      out["sparse"] = check;
    } else {
      out.update(check);
    }
  }

  if (common.json) {
    std::cout << json_text(out) << "\n";
    return 0;
  }
  std::printf("%s: Coriolis modes at mass flow %.6g kg/s, pressure %.6g Pa\n", common.model_path.c_str(),
              flow, pressure);
  if (reduced)
    std::printf("projection on %s (%.3f s)\n", basis_text(*reduced).c_str(), projection_seconds);
  print_stability(*stability);
  std::printf("mode %d: %s, %.6g Hz undamped%s%s\n", mode, resolved.choice.how.c_str(), resolved.frequency_hz,
              resolved.label.empty() ? "" : ", ", resolved.label.c_str());
  const std::vector<cmfm::CoriolisMode>& listed = projected ? projected_modes : sparse_modes;
  std::printf("%5s %16s %14s %12s %10s\n", "mode", "f [Hz]", "growth [1/s]", "zeta", "residual");
  for (std::size_t i = 0; i < listed.size(); ++i) {
    std::printf("%5zu %16.9f %14.6e %12.4e %10.2e\n", i + 1, listed[i].frequency_hz(),
                listed[i].growth_rate(), listed[i].damping_ratio(), listed[i].residual);
  }
  if (projected)
    print_phase(("mode " + std::to_string(mode) + ", projection:").c_str(), *projected, sensors);
  if (sparse) {
    print_phase(
        ("mode " + std::to_string(mode) + ", full sparse solve (" + std::to_string(sparse_seconds) + " s):")
            .c_str(),
        *sparse, sensors);
    if (projected) {
      std::printf("  projection vs sparse: frequency %.2e, time lag %.2e (relative)\n",
                  out["sparse"]["frequency_relative_difference"].get<double>(),
                  out["sparse"]["time_lag_relative_difference"].get<double>());
    }
  }
  return 0;
}

namespace {

std::string csv_number(double value) {
  if (!std::isfinite(value))
    return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", value);
  return text;
}

}  // namespace

int run_sweep(const Common& common, const SweepArgs& args) {
  if (args.flow_range.empty() && args.density_range.empty()) {
    throw cmfm::InputError("--flow / --density", "sweep needs --flow or --density",
                           "write --flow 0:0.01:21 or --density 1.2:998:5");
  }
  // With --density, --flow is the one mass flow the density sweep runs at (default: the operating
  // point's).
  std::optional<double> density_sweep_flow;
  if (!args.density_range.empty() && !args.flow_range.empty()) {
    char* end = nullptr;
    const double value = std::strtod(args.flow_range.c_str(), &end);
    if (args.flow_range.find(':') != std::string::npos || *end != '\0' || !std::isfinite(value))
      throw cmfm::InputError("--flow " + args.flow_range,
                             "with --density is the one mass flow the sweep runs at",
                             "give one number in kg/s, e.g. --density 1.2:998:5 --flow 0.01");
    density_sweep_flow = value;
  }
  check_at_least("--count", args.count.value_or(1), 1, "count modes from 1");
  if (args.mode.empty() != args.sensors.empty()) {
    throw cmfm::InputError("--mode / --sensors", "go together",
                           "give both to follow a phase difference through the sweep");
  }
  if (!args.csv.empty())
    check_output("--csv", args.csv, common.json);
  const bool by_flow = args.density_range.empty();
  const std::vector<double> values = by_flow ? parse_range("--flow", args.flow_range, kMaxFlowSteps)
                                             : parse_range("--density", args.density_range, kMaxDensitySteps);
  for (const double density : values)
    if (!by_flow && density <= 0)
      throw cmfm::InputError("--density " + args.density_range, "has a density of " + std::to_string(density),
                             "give densities above 0 kg/m^3");
  Progress progress;
  auto [file, system] = load_and_assemble(common, progress);
  const int largest = largest_mode_count(system);
  check_at_most("--count", args.count.value_or(0), largest, mode_bound_reason(system));
  const double pressure = file.operating_point.pressure;
  std::optional<SensorRows> sensors;
  std::optional<ResolvedMode> resolved;
  if (!args.sensors.empty()) {
    sensors = sensor_rows(file, system, args.sensors);
    if (is_signed_index(args.mode)) {
      check_at_least("--mode", std::stoi(args.mode), 1, "count modes from 1");
      check_at_most("--mode", std::stoi(args.mode), largest, mode_bound_reason(system));
    }
    // Chosen once, on the model at the sweep's start (before a density sweep changes it).
    resolved = resolve_mode(common, file, system, args.mode, "--mode", {sensors->names[0], sensors->names[1]},
                            progress);
  }
  const int mode = resolved ? resolved->mode : 0;
  cmfm::SweepOptions options;
  options.modes.count = std::max(args.count.value_or(std::min(kDefaultCount, largest)), mode);
  options.modes.modal_damping_ratio = modal_damping_ratio(file, args.basis);

  // The followed mode's phase difference, in modal coordinates: a sensor reads g V z, and
  // V^T M V = I makes the identity the mass of z.
  const int followed = mode - 1;
  std::string degenerate_sweep_warning;  // the first step's degenerate-mode warning, if any
  auto modal_phase = [&](const std::vector<cmfm::CoriolisMode>& modes, const cmfm::ReducedModel& reduced,
                         double flow) -> std::optional<cmfm::PhaseDifference> {
    if (!sensors || followed >= static_cast<int>(modes.size()))
      return std::nullopt;
    std::vector<cmfm::CoriolisMode> in_modal = modes;
    for (cmfm::CoriolisMode& mode : in_modal)
      mode.shape = mode.modal;
    const Eigen::RowVectorXd first = sensors->rows[0] * reduced.basis,
                             second = sensors->rows[1] * reduced.basis;
    cmfm::SparseMatrix identity(reduced.size(), reduced.size());
    identity.setIdentity();
    std::optional<cmfm::ObservedMode> observed;
    std::optional<cmfm::PhaseDifference> phase;
    try {
      observed = cmfm::observe_mode(in_modal, followed, first, second, identity);
      phase = cmfm::phase_difference(observed->mode, first, second, flow);
    } catch (const cmfm::InputError&) {
      return std::nullopt;  // the sensors do not see the mode at this step (it has become real, say)
    }
    // As coriolis: a degenerate pair seen in two combinations has no phase of its own; warned once
    // for the sweep (the first step that shows it), refused under --strict.
    if (degenerate_sweep_warning.empty())
      degenerate_sweep_warning = degenerate_warning(*observed, *sensors, mode, common.strict);
    return phase;
  };

  cmfm::FlowSweep sweep;
  std::vector<double> densities;
  std::vector<std::optional<cmfm::PhaseDifference>> phases;
  if (by_flow) {
    const Reduced reduced = reduce_model(system, pressure, args.basis, options.modes.count, progress);
    options.modes.count = std::min<int>(options.modes.count, static_cast<int>(2 * reduced.model.size()));
    progress.stage("sweeping " + std::to_string(values.size()) + " flows");
    sweep = cmfm::sweep_flow(reduced.model, values, pressure, options);
    for (const cmfm::FlowSweepStep& step : sweep.steps)
      phases.push_back(modal_phase(step.modes, reduced.model, step.mass_flow));
  } else {
    // Every step re-assembles: the fluid mass is in M and N2 scales with 1 / rho_f.
    std::vector<std::size_t> swept;
    for (std::size_t f = 0; f < file.model.fluids().size(); ++f)
      if (args.fluid.empty() || file.model.fluids()[f].name == args.fluid)
        swept.push_back(f);
    if (swept.empty()) {
      throw cmfm::InputError("--fluid " + args.fluid, "is not a fluid of the model",
                             "give the name of one of its fluids");
    }
    cmfm::Model model = file.model;
    for (std::size_t i = 0; i < values.size(); ++i) {
      for (const std::size_t f : swept)
        model.set_fluid_density(f, values[i]);
      progress.stage("density step " + std::to_string(i + 1) + " of " + std::to_string(values.size()));
      const cmfm::System step_system = cmfm::assemble(model, file.assembly);
      const Reduced reduced = reduce_model(step_system, pressure, args.basis, options.modes.count, progress);
      cmfm::SweepOptions step_options = options;
      step_options.modes.count =
          std::min<int>(options.modes.count, static_cast<int>(2 * reduced.model.size()));
      const double flow = density_sweep_flow.value_or(file.operating_point.mass_flow);
      cmfm::FlowSweep one = cmfm::sweep_flow(reduced.model, {flow}, pressure, step_options);
      cmfm::FlowSweepStep step = std::move(one.steps.front());
      phases.push_back(modal_phase(step.modes, reduced.model, flow));
      // Different bases per step: track on the full shapes.
      for (cmfm::CoriolisMode& mode : step.modes) {
        mode.shape = reduced.model.basis.cast<std::complex<double>>() * mode.modal;
        mode.modal.resize(0);
      }
      if (!sweep.steps.empty())
        step.mac = cmfm::track_modes(sweep.steps.back().modes, step.modes);
      sweep.steps.push_back(std::move(step));
      densities.push_back(values[i]);
    }
  }
  progress.stage("done");
  if (!degenerate_sweep_warning.empty())
    std::fprintf(stderr, "%s: warning: %s\n", common.model_path.c_str(), degenerate_sweep_warning.c_str());

  json steps = json::array();
  std::ostringstream csv;
  csv << "step," << (by_flow ? "mass_flow_kg_s" : "fluid_density_kg_m3")
      << ",track,frequency_hz,growth_rate_1_s,damping_ratio,mac,stable"
      << (sensors ? ",phase_difference_rad,time_lag_s" : "") << "\n";
  for (std::size_t i = 0; i < sweep.steps.size(); ++i) {
    const cmfm::FlowSweepStep& step = sweep.steps[i];
    json modes = json::array();
    for (std::size_t j = 0; j < step.modes.size(); ++j) {
      const cmfm::CoriolisMode& mode = step.modes[j];
      modes.push_back({{"track", j + 1},
                       {"frequency_hz", mode.frequency_hz()},
                       {"growth_rate_1_s", mode.growth_rate()},
                       {"damping_ratio", mode.damping_ratio()},
                       {"mac", step.mac[j]}});
      csv << i + 1 << ',' << csv_number(by_flow ? step.mass_flow : densities[i]) << ',' << j + 1 << ','
          << csv_number(mode.frequency_hz()) << ',' << csv_number(mode.growth_rate()) << ','
          << csv_number(mode.damping_ratio()) << ',' << csv_number(step.mac[j]) << ','
          << (step.stable ? 1 : 0);
      if (sensors) {
        const bool is_followed = static_cast<int>(j) == followed && phases[i];
        csv << ',' << (is_followed ? csv_number(phases[i]->exact) : "") << ','
            << (is_followed ? csv_number(phases[i]->time_lag) : "");
      }
      csv << '\n';
    }
    json entry{{"mass_flow_kg_s", step.mass_flow},
               {"stable", step.stable},
               {"max_growth_rate_1_s", step.max_growth_rate},
               {"unstable_eigenvalues", unstable_eigenvalues_json(step.unstable)},
               {"negative_stiffness_eigenvalues", step.negative_stiffness},
               {"modes", modes}};
    if (!by_flow)
      entry["fluid_density_kg_m3"] = densities[i];
    if (phases[i]) {
      entry["phase_difference_rad"] = phases[i]->exact;
      entry["time_lag_s"] = phases[i]->time_lag;
    }
    steps.push_back(entry);
  }
  json critical = nullptr;
  if (sweep.critical) {
    critical = {
        {"kind", sweep.critical->kind == cmfm::CriticalFlow::Kind::divergence ? "divergence" : "flutter"},
        {"mass_flow_kg_s", sweep.critical->mass_flow},
        {"frequency_hz", sweep.critical->frequency_hz},
        {"bisection_steps", sweep.critical->bisection_steps},
        {"starts_unstable", sweep.critical->starts_unstable},
        {"inside_step", sweep.critical->inside_step}};
  } else if (!by_flow) {
    // A density sweep runs at one flow: report the first unstable density, without bisection.
    for (std::size_t i = 0; i < sweep.steps.size() && critical.is_null(); ++i) {
      if (!sweep.steps[i].stable)
        critical = {{"kind", "unstable"}, {"fluid_density_kg_m3", densities[i]}, {"starts_unstable", i == 0}};
    }
  }
  // What the grid can miss (flow_sweep.hpp): a window between two steps is found when a stiffness
  // eigenvalue goes through zero inside the step (a divergence); flutter that starts and stops
  // within one step is not.
  const double spacing = values.size() > 1 ? std::abs(values[1] - values[0]) : 0.0;
  const std::string resolution =
      by_flow ? "every step checked on all eigenvalues of the projected problem; between steps, divergence "
                "windows are found from the stiffness' negative eigenvalue count; a flutter window narrower "
                "than the step (" +
                    csv_number(spacing) + " kg/s) can be missed"
              : "every step checked on all eigenvalues of its projected problem; nothing between steps (" +
                    csv_number(spacing) + " kg/m^3)";
  if (!args.csv.empty())
    write_output(args.csv, csv.str());
  if (is_standard_output(args.csv))
    return 0;  // the CSV is the output

  if (common.json) {
    json document{{"model", common.model_path}, {"sweep", by_flow ? "mass_flow" : "fluid_density"},
                  {"pressure_pa", pressure},    {"steps", steps},
                  {"critical", critical},       {"resolution", resolution}};
    if (!by_flow)
      document["mass_flow_kg_s"] = density_sweep_flow.value_or(file.operating_point.mass_flow);
    if (resolved) {
      document["mode_choice"] = resolved_json(*resolved);
      document["mode_choice"]["mode"] = resolved->mode;
    }
    if (!degenerate_sweep_warning.empty())
      document["warnings"] = json::array({degenerate_sweep_warning});
    std::cout << json_text(document) << "\n";
    return 0;
  }
  if (by_flow)
    std::printf("%s: %zu steps over mass flow\n", common.model_path.c_str(), sweep.steps.size());
  else
    std::printf("%s: %zu steps over fluid density at mass flow %.6g kg/s\n", common.model_path.c_str(),
                sweep.steps.size(), density_sweep_flow.value_or(file.operating_point.mass_flow));
  if (resolved)
    std::printf("followed: mode %d (%s, %.6g Hz undamped%s%s) seen by %s, %s\n", resolved->mode,
                resolved->choice.how.c_str(), resolved->frequency_hz, resolved->label.empty() ? "" : ", ",
                resolved->label.c_str(), sensors->names[0].c_str(), sensors->names[1].c_str());
  std::printf("%5s %14s %6s", "step", by_flow ? "Phi [kg/s]" : "rho_f [kg/m3]", "stable");
  for (std::size_t j = 0; j < sweep.steps.front().modes.size(); ++j)
    std::printf("   f%-2zu [Hz]", j + 1);
  if (sensors)
    std::printf(" %16s %16s", ("dphi" + std::to_string(mode) + " [rad]").c_str(),
                ("dt" + std::to_string(mode) + " [s]").c_str());
  std::printf("\n");
  for (std::size_t i = 0; i < sweep.steps.size(); ++i) {
    const auto& step = sweep.steps[i];
    std::printf("%5zu %14.6g %6s", i + 1, by_flow ? step.mass_flow : densities[i],
                step.stable ? "yes" : "NO");
    for (const auto& step_mode : step.modes)
      std::printf(" %10.4f", step_mode.frequency_hz());
    // The followed mode's phase difference and time lag ("-": the sensors do not see it there).
    if (sensors && phases[i])
      std::printf(" %16.9e %16.9e", phases[i]->exact, phases[i]->time_lag);
    else if (sensors)
      std::printf(" %16s %16s", "-", "-");
    std::printf("\n");
  }
  if (sweep.critical) {
    const cmfm::CriticalFlow& c = *sweep.critical;
    const char* kind = c.kind == cmfm::CriticalFlow::Kind::divergence ? "divergence" : "flutter";
    const std::string frequency =
        c.kind == cmfm::CriticalFlow::Kind::flutter ? " (" + csv_number(c.frequency_hz) + " Hz)" : "";
    if (c.starts_unstable) {
      std::printf(
          "critical: the sweep starts unstable (%s%s at its first flow, %.9g kg/s): the loss of\n"
          "  stability is below the swept range; start the sweep at a lower flow to locate it\n",
          kind, frequency.c_str(), c.mass_flow);
    } else {
      std::printf("critical: %s at %.9g kg/s%s%s\n", kind, c.mass_flow, frequency.c_str(),
                  c.inside_step ? " (inside a step whose ends are both stable: a window the grid steps over, "
                                  "found where a stiffness eigenvalue goes through zero)"
                                : "");
    }
  } else if (!critical.is_null()) {
    std::printf(
        "critical: unstable at fluid density %.9g kg/m^3%s\n", critical["fluid_density_kg_m3"].get<double>(),
        critical["starts_unstable"].get<bool>() ? " (the first step: the sweep starts unstable)" : "");
  } else {
    std::printf("critical: none in the swept range\n");
  }
  std::printf("resolution: %s\n", resolution.c_str());
  if (!args.csv.empty())
    std::printf("wrote %s\n", args.csv.c_str());
  return 0;
}

}  // namespace cli
