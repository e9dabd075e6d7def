// cmfm: model builds from model files, undamped modes and matrix export.
//
//   cmfm check  MODEL [--set NAME=VALUE]... [--strict] [--json]
//   cmfm modes  MODEL [--count N] [--flow PHI] [--json]
//   cmfm export MODEL --matrices DIR [--format mtx] [--json]
//   cmfm coriolis MODEL --mode K --sensors S1,S2 [--flow PHI] [--method projection|sparse|both]
//   cmfm sweep MODEL --flow A:B:N | --density A:B:N [--csv FILE] [--json]
//   cmfm statespace MODEL --inputs ... --outputs ... [--modes N] [--damping Q=1000] -o FILE.mat|.json
//   cmfm frf MODEL --in NAME --out NAME --f A:B:N [--method reduced|full|both] [--csv FILE]
//   cmfm percussion MODEL [--mode K] [--axis x] [--direction z]
//   cmfm shapes MODEL [--modes 1,2,drive,near:HZ] [--flow PHI] [--vtu DIR] [--png DIR [--gif]]
//
// Exit status: 0 success, 2 bad input (with file:line:column, or naming the option), 1 numerical
// failure (with --strict, also an unstable operating point; or an exception that is not cmfm's,
// such as out of memory), 3 an I/O failure (a full disk, a missing permission, a failed rename).
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>

#include "cli_support.hpp"
#include "cmfm/cmfm.hpp"
#include "coriolis_commands.hpp"
#include "output.hpp"
#include "shape_commands.hpp"
#include "stability_output.hpp"
#include "state_space_commands.hpp"

namespace {

using json = nlohmann::json;

using cli::Common;
using cli::kExitBadInput;
using cli::kExitNumerical;
using cli::load_and_assemble;
using cli::Progress;
const char* kAxes[6] = {"x", "y", "z", "Rx", "Ry", "Rz"};

// CLI11 converts option values itself and reports a failure as "Could not convert: --mode = abc"
// with no fix; these checks run before its conversion and throw the command-line error in the
// form `error: --option VALUE: problem. fix` (caught around App::parse).

/// A whole number in the range of int (counts, 1-based mode indices); the range checks of the
/// commands follow (check_at_least, check_at_most).
CLI::Option* whole_number(CLI::Option* option) {
  const std::string name = option->get_name();
  option->check(CLI::Validator(
      [name](std::string& text) {
        errno = 0;
        char* end = nullptr;
        const long long value = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0')
          throw cmfm::InputError(name + " " + text, "is not a whole number",
                                 "give for example " + name + " 6");
        if (errno == ERANGE || value > INT_MAX || value < INT_MIN)
          throw cmfm::InputError(name + " " + text, "is far too large", "give for example " + name + " 6");
        return std::string();
      },
      ""));
  return option;
}

/// A --mode value: a whole number (as whole_number), drive, or near:HZ (checked when the modes are
/// known, cmfm::choose_mode).
CLI::Option* mode_value(CLI::Option* option) {
  const std::string name = option->get_name();
  option->check(CLI::Validator(
      [name](std::string& text) {
        if (text == "drive" || text.rfind("near:", 0) == 0)
          return std::string();
        errno = 0;
        char* end = nullptr;
        const long long value = std::strtoll(text.c_str(), &end, 10);
        const std::string fix = "give an index (" + name + " 3, 1 for the lowest mode), drive or near:HZ";
        if (text.empty() || *end != '\0')
          throw cmfm::InputError(name + " " + text, "is not a whole number, drive or near:HZ", fix);
        if (errno == ERANGE || value > INT_MAX || value < INT_MIN)
          throw cmfm::InputError(name + " " + text, "is far too large", fix);
        return std::string();
      },
      ""));
  return option;
}

/// A finite number (mass flows): strtod's whole text, not nan, inf or a
/// value beyond double (1e400), and not empty (CLI11 would leave the default in place).
CLI::Option* finite_number(CLI::Option* option, const std::string& fix) {
  const std::string name = option->get_name();
  option->check(CLI::Validator(
      [name, fix](std::string& text) {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(value))
          throw cmfm::InputError(name + " " + text, "is not a finite number", fix);
        return std::string();
      },
      ""));
  return option;
}

/// A file name that is not empty (an empty --csv would otherwise mean "no CSV" in silence).
CLI::Option* non_empty(CLI::Option* option) {
  const std::string name = option->get_name();
  option->check(CLI::Validator(
      [name](std::string& text) {
        if (text.empty())
          throw cmfm::InputError(name + " ''", "is an empty file name",
                                 "give a file name, or - for standard output");
        return std::string();
      },
      ""));
  return option;
}

/// CLI11's remaining parse errors (an unknown option, an extra argument, a missing one) in the
/// form of every other command-line error; exit 2 with a pointer to the command's --help.
std::string failure_message(const CLI::App* app, const CLI::Error& error) {
  const auto subcommands = app->get_subcommands();
  const std::string help =
      std::string("cmfm ") + (subcommands.empty() ? "" : subcommands.front()->get_name() + " ") + "--help";
  std::string what = error.what();
  const std::string required = " is required";
  if (what.size() > required.size() &&
      what.compare(what.size() - required.size(), required.size(), required) == 0)
    return "error: " + what.substr(0, what.size() - required.size()) + ": is missing. give it (" + help +
           " lists the options)\n";
  for (const std::string prefix :
       {"The following argument was not expected: ", "The following arguments were not expected: "}) {
    if (what.rfind(prefix, 0) == 0)
      return "error: " + what.substr(prefix.size()) +
             ": not expected (an unknown option or an extra argument). " + help + " lists the options\n";
  }
  return "error: " + what + ". " + help + " lists the options\n";
}

int run_check(const Common& common) {
  Progress progress;
  const auto [file, system] = load_and_assemble(common, progress);
  progress.stage("checking for mechanisms");
  cmfm::check_mechanisms(system, progress.callback());
  // The operating point's stability on the default basis of cmfm coriolis (20 undamped modes).
  // A model with fewer than two free DOFs has no modes to solve for: with nothing that moves (or
  // one DOF that the mechanism check found held by a spring) there is nothing that can diverge.
  const cmfm::OperatingConditions conditions{file.operating_point.mass_flow, file.operating_point.pressure};
  cli::StabilityReport stability;
  if (system.size() < 2) {
    stability.conditions = conditions;
    stability.checked = "nothing: " + std::to_string(system.size()) + " free DOFs";
  } else {
    const cli::Reduced reduced =
        cli::reduce_model(system, conditions.pressure, cli::BasisArgs{}, 1, progress);
    stability = cmfm::assess_operating_point(system, reduced.model, conditions, 0.0,
                                             "projected quadratic problem on " +
                                                 std::to_string(reduced.modes.count()) +
                                                 " undamped modes, assembled damping");
  }
  cli::require_stability(common, stability);
  const cmfm::Model& model = file.model;
  Eigen::Vector3d low = model.nodes().front().position, high = low;
  for (const auto& node : model.nodes()) {
    low = low.cwiseMin(node.position);
    high = high.cwiseMax(node.position);
  }
  const std::size_t elements = model.beams().size() + model.tubes().size() + model.trusses().size() +
                               model.bushings().size() + model.rigid_bodies().size() +
                               model.rigid_links().size();
  const double fluid = model.fluid_mass();
  const double total_mass = model.structural_mass() + fluid;
  json out{
      {"model", common.model_path},
      {"nodes", model.nodes().size()},
      {"elements", elements},
      {"tube_elements", model.tubes().size()},
      {"dofs", system.size()},
      {"total_mass_kg", total_mass},
      {"fluid_mass_kg", fluid},
      {"bounding_box_m", {{"min", {low.x(), low.y(), low.z()}}, {"max", {high.x(), high.y(), high.z()}}}},
      {"mass_flow_kg_s", file.operating_point.mass_flow},
      {"pressure_pa", file.operating_point.pressure},
      {"fluid_forces",
       file.assembly.fluid_forces == cmfm::FluidForceModel::conventional ? "conventional" : "combined"},
      {"warnings", file.warnings.size()},
      {"stable", stability.stability.stable},
      {"stability", cli::stability_json(stability)}};
  json actuators = json::array(), sensors = json::array();
  for (const auto& a : model.actuators())
    actuators.push_back(a.name);
  for (const auto& s : model.sensors())
    sensors.push_back(s.name);
  out["actuators"] = actuators;
  out["sensors"] = sensors;
  progress.stage("done");
  if (common.json) {
    std::cout << cli::json_text(out) << "\n";
    return 0;
  }
  std::printf("%s: valid\n", common.model_path.c_str());
  std::printf("  nodes %zu, elements %zu (%zu tube elements), free DOFs %zu\n", model.nodes().size(),
              elements, model.tubes().size(), system.size());
  std::printf("  total mass %.6g kg, of which fluid %.6g kg\n", total_mass, fluid);
  std::printf("  bounding box [%.6g, %.6g, %.6g] to [%.6g, %.6g, %.6g] m\n", low.x(), low.y(), low.z(),
              high.x(), high.y(), high.z());
  std::printf("  operating point: mass flow %.6g kg/s, pressure %.6g Pa\n", file.operating_point.mass_flow,
              file.operating_point.pressure);
  if (file.assembly.fluid_forces == cmfm::FluidForceModel::conventional)
    std::printf("  fluid forces: conventional (without the steady axial force: for comparison only)\n");
  std::printf("  actuators: %s\n", actuators.empty() ? "none" : cli::json_text(actuators, -1).c_str());
  std::printf("  sensors:   %s\n", sensors.empty() ? "none" : cli::json_text(sensors, -1).c_str());
  cli::print_stability(stability);
  return 0;
}

int run_modes(const Common& common, int count, std::optional<double> flow) {
  // The eigensolver's bound holds for every model: refused at once, before the model is loaded.
  cli::check_at_least("--count", count, 1, "count modes from 1");
  cli::check_at_most(
      "--count", count, cli::kMaxModes,
      "the eigensolver handles at most " + std::to_string(cli::kMaxModes) + " modes in seconds");
  Progress progress;
  const auto [file, system] = load_and_assemble(common, progress);
  cmfm::ModalOptions options;
  options.count = std::min<int>(count, static_cast<int>(system.size()) - 1);
  options.mass_flow = flow ? *flow : file.operating_point.mass_flow;
  options.pressure = file.operating_point.pressure;
  progress.stage("solving for " + std::to_string(options.count) + " modes");
  const cmfm::ModalBasis modes = cmfm::undamped_modes(system, options, progress.callback());
  // Effective modal mass per casing direction, as a share of the rigid-body mass / inertia.
  const Eigen::Matrix<double, Eigen::Dynamic, 6> effective_masses =
      cmfm::effective_modal_masses(system, modes);
  const cmfm::Matrix6 rigid = cmfm::rigid_body_mass(system);
  const cmfm::ModeIdentification identification = cli::identify(file, system, modes);
  // The undamped modes leave out the Coriolis coupling: stability needs the quadratic problem,
  // here projected on the modes just found.
  const cli::StabilityReport stability = cmfm::assess_operating_point(
      system, cmfm::reduce(system, modes.shapes), {options.mass_flow, options.pressure}, 0.0,
      "projected quadratic problem on the " + std::to_string(modes.count()) +
          " undamped modes listed, assembled damping");
  cli::require_stability(common, stability);
  json list = json::array();
  for (int i = 0; i < modes.count(); ++i) {
    const cmfm::ModeIdentity& identity = identification.modes[static_cast<std::size_t>(i)];
    json participation = json::object(), observation = json::object();
    for (std::size_t k = 0; k < identification.input_names.size(); ++k)
      participation[identification.input_names[k]] =
          identity.input_participation(static_cast<Eigen::Index>(k));
    for (std::size_t k = 0; k < identification.output_names.size(); ++k)
      observation[identification.output_names[k]] = identity.output_observation(static_cast<Eigen::Index>(k));
    json effective;
    int dominant = 0;
    double best = -1;
    for (int d = 0; d < 6; ++d) {
      const double value = effective_masses(i, d);
      effective[kAxes[d]] = value;
      const double share = rigid(d, d) > 0 ? value / rigid(d, d) : 0;
      if (share > best) {
        best = share;
        dominant = d;
      }
    }
    list.push_back({{"index", i + 1},
                    {"frequency_hz", modes.frequency_hz(i)},
                    {"omega_squared", modes.eigenvalues[i]},
                    {"diverged", modes.eigenvalues[i] < 0},
                    {"effective_mass", effective},
                    {"dominant_direction", best > 1e-12 ? kAxes[dominant] : "none"},
                    {"dominant_share", best},
                    {"label", identity.label},
                    {"input_participation", participation},
                    {"output_observation", observation}});
    if (identity.out_of_plane)
      list.back()["out_of_plane_share"] = *identity.out_of_plane;
  }
  json symmetry = json::array();
  for (const cmfm::MirrorPlane& mirror : identification.symmetry.mirrors)
    symmetry.push_back({{"mirror", mirror.describe()}, {"contains_all_nodes", mirror.contains_all_nodes}});
  progress.stage("done");
  if (common.json) {
    std::cout << cli::json_text(json{{"model", common.model_path},
                                     {"mass_flow_kg_s", options.mass_flow},
                                     {"pressure_pa", options.pressure},
                                     {"stable", stability.stability.stable},
                                     {"stability", cli::stability_json(stability)},
                                     {"drive", identification.drive},
                                     {"symmetry", symmetry},
                                     {"modes", list}})
              << "\n";
    return 0;
  }
  std::printf("%s: %d undamped modes at mass flow %.6g kg/s, pressure %.6g Pa\n", common.model_path.c_str(),
              modes.count(), options.mass_flow, options.pressure);
  std::printf("%5s %14s  %-9s %s\n", "mode", "f [Hz]", "dominant",
              "effective modal mass [kg] / inertia [kg m^2] for x y z Rx Ry Rz");
  for (const auto& mode : list) {
    std::printf("%5d %14.6f  %-4s %3.0f%% ", mode["index"].get<int>(), mode["frequency_hz"].get<double>(),
                mode["dominant_direction"].get<std::string>().c_str(),
                100 * mode["dominant_share"].get<double>());
    for (const char* axis : kAxes)
      std::printf(" %10.3e", mode["effective_mass"][axis].get<double>());
    // A negative f is -sqrt(-omega^2): the mode's stiffness has gone through zero.
    std::printf("%s%s%s\n", mode["diverged"].get<bool>() ? "  diverged (omega^2 < 0)" : "",
                mode["label"].get<std::string>().empty() ? "" : "  ",
                mode["label"].get<std::string>().c_str());
  }
  // What each input excites and each output sees, as a share of the mode it does most.
  if (!identification.input_names.empty() || !identification.output_names.empty()) {
    std::printf("%5s  %s\n", "mode",
                "participation |phi^T b| of the inputs, observation |c phi| of the outputs");
    for (const auto& mode : list) {
      std::printf("%5d ", mode["index"].get<int>());
      for (const auto& [name, share] : mode["input_participation"].items())
        std::printf(" %s %.2f", name.c_str(), share.get<double>());
      std::printf("  |");
      for (const auto& [name, share] : mode["output_observation"].items())
        std::printf(" %s %.2f", name.c_str(), share.get<double>());
      std::printf("\n");
    }
  }
  cli::print_stability(stability);
  return 0;
}

int run_export(const Common& common, const std::string& directory, const std::string& format) {
  if (format != "mtx")
    throw cmfm::InputError("--format " + format, "is not a supported matrix format",
                           "use --format mtx (MatrixMarket)");
  cmfm::check_output_directory(directory, "--matrices " + directory);
  Progress progress;
  const auto [file, system] = load_and_assemble(common, progress);
  progress.stage("writing " + directory);
  cmfm::ExportDescription description;
  description.named_points = file.named_points;
  description.mass_flow = file.operating_point.mass_flow;
  description.pressure = file.operating_point.pressure;
  description.modal_damping_ratio = file.modal_damping.ratio();
  description.source = common.model_path;
  cmfm::export_model(file.model, system, description, directory);
  progress.stage("done");
  const json matrices = {"M.mtx",   "D.mtx",    "K.mtx",     "C1.mtx",           "N2.mtx",       "Np.mtx",
                         "M12.mtx", "D12.mtx",  "K12.mtx",   "C1_12.mtx",        "N2_12.mtx",    "Np_12.mtx",
                         "R.mtx",   "dofs.csv", "nodes.csv", "named_points.csv", "elements.csv", "B.mtx",
                         "B12.mtx", "C.mtx",    "C12.mtx",   "model.json"};
  if (common.json) {
    json files = matrices;
    files.push_back(cmfm::kManifestName);
    std::cout << cli::json_text(json{{"model", common.model_path},
                                     {"directory", directory},
                                     {"dofs", system.size()},
                                     {"files", files}})
              << "\n";
  } else {
    std::printf("%s: wrote %zu files (%zu DOFs) and their list %s to %s\n", common.model_path.c_str(),
                matrices.size(), system.size(), cmfm::kManifestName, directory.c_str());
  }
  return 0;
}

// Whether the error names a part of the model and the model file was loaded, so that
// common.loaded places it (at its definition, which may be in an included file).
bool placed(const Common& common, const cmfm::Error& error) {
  return error.entity().kind != cmfm::Entity::Kind::none && !common.loaded->files.empty();
}

int run_program(int argc, char** argv) {
  CLI::App app{"cmfm: finite-element models of Coriolis mass-flow meters"};
  app.require_subcommand(1);
  Common common;
  auto add_common = [&](CLI::App* command) {
    command->add_option("MODEL", common.model_path, "model file (YAML, docs/model-format.md)")->required();
    command->add_option("--set", common.settings, "override a parameter: --set NAME=VALUE (repeatable)");
    command->add_flag("--strict", common.strict,
                      "treat warnings about implausible values, and an unstable operating point, as errors");
    command->add_flag("--json", common.json, "print one JSON document instead of a table");
    command->add_option("--fluid-forces", common.fluid_forces,
                        "steady fluid forces: combined (default) or conventional (without the steady axial "
                        "force, for comparison); replaces the model file's fluid_forces");
  };
  CLI::App* check = app.add_subcommand("check", "validate a model and print a summary");
  add_common(check);
  CLI::App* modes = app.add_subcommand("modes", "undamped modes: frequencies and effective modal masses");
  add_common(modes);
  int count = 10;
  std::optional<double> flow;
  whole_number(modes->add_option("--count", count, "number of modes (1 to 100)"));
  finite_number(modes->add_option("--flow", flow, "mass flow [kg/s] (default: the model's operating point)"),
                "give a mass flow in kg/s");
  CLI::App* export_command = app.add_subcommand("export", "write M, D, K, C1, N2, Np and the DOF map");
  add_common(export_command);
  std::string directory, format = "mtx";
  export_command
      ->add_option("--matrices", directory,
                   "output directory, replaced as one set (new, empty or an earlier cmfm export)")
      ->required();
  export_command->add_option("--format", format, "matrix format (mtx)");

  auto add_basis = [](CLI::App* command, cli::BasisArgs& basis) {
    whole_number(command->add_option("--basis", basis.modes,
                                     "undamped modes in the projection basis (default max(20, 2 x modes))"));
    whole_number(command->add_option(
        "--correction", basis.correction,
        "correction vectors K^-1 C1 v_i and K^-1 M K^-1 C1 v_i for the first N basis modes "
        "(default: the modes asked for + 1; 0: none)"));
    command->add_flag("--modal-damping", basis.modal_damping,
                      "add the model file's modal damping (Q or zeta) to every mode");
  };
  CLI::App* coriolis = app.add_subcommand(
      "coriolis", "Coriolis modes: the quadratic eigenproblem and the sensor phase difference");
  add_common(coriolis);
  cli::CoriolisArgs coriolis_args;
  mode_value(coriolis->add_option("--mode", coriolis_args.mode,
                                  "the actuation mode: 1-based index by frequency, drive, or near:HZ"))
      ->required();
  coriolis->add_option("--sensors", coriolis_args.sensors, "two sensors or outputs, e.g. s1,s2")->required();
  finite_number(coriolis->add_option("--flow", coriolis_args.flow,
                                     "mass flow [kg/s] (default: the model's operating point)"),
                "give a mass flow in kg/s");
  whole_number(coriolis->add_option("--count", coriolis_args.count, "complex modes listed (default 6)"));
  coriolis->add_option("--method", coriolis_args.method,
                       "projection (fast), sparse (full problem) or both (the check)");
  coriolis->add_option(
      "--reduced", coriolis_args.reduced_directory,
      "write K_red, D_red, C_red, N2_red, Np_red, F_dis (MatrixMarket and reduced.json) to DIR, one set");
  add_basis(coriolis, coriolis_args.basis);
  CLI::App* sweep =
      app.add_subcommand("sweep", "modes against mass flow or fluid density; divergence and flutter");
  add_common(sweep);
  cli::SweepArgs sweep_args;
  sweep->add_option("--flow", sweep_args.flow_range,
                    "mass flows START:STOP:COUNT [kg/s] (COUNT: 2 to " + std::to_string(cli::kMaxFlowSteps) +
                        "); with --density the one mass flow it runs at");
  sweep->add_option("--density", sweep_args.density_range,
                    "fluid densities START:STOP:COUNT [kg/m^3] (COUNT: 2 to " +
                        std::to_string(cli::kMaxDensitySteps) + ")");
  sweep->add_option("--fluid", sweep_args.fluid, "the fluid whose density is swept (default: all)");
  whole_number(sweep->add_option("--count", sweep_args.count, "modes followed (default 6)"));
  mode_value(sweep->add_option("--mode", sweep_args.mode,
                               "with --sensors: follow this mode's phase difference and time lag"));
  sweep->add_option("--sensors", sweep_args.sensors, "two sensors or outputs, e.g. s1,s2");
  non_empty(
      sweep->add_option("--csv", sweep_args.csv,
                        "write every mode of every step as CSV (a Campbell diagram); - for standard output"));
  add_basis(sweep, sweep_args.basis);

  auto add_reduction = [](CLI::App* command, cli::ReductionArgs& reduction) {
    whole_number(command->add_option("--modes", reduction.modes, "undamped modes in the reduced model"));
    whole_number(command->add_option("--correction", reduction.correction,
                                     "add static-correction vectors K^-1 C1 v_i for the first N modes"));
    command->add_option("--damping", reduction.damping,
                        "Q=VALUE, zeta=VALUE or rayleigh (default: the file's modal damping, else rayleigh)");
    finite_number(command->add_option("--flow", reduction.flow,
                                      "mass flow [kg/s] (default: the model's operating point)"),
                  "give a mass flow in kg/s");
    command->add_option("--reference", reduction.reference,
                        "reference point x,y,z [m] of the casing accelerations");
  };
  CLI::App* statespace =
      app.add_subcommand("statespace", "reduced state-space model to a .mat or .json file");
  add_common(statespace);
  cli::StateSpaceArgs statespace_args;
  add_reduction(statespace, statespace_args.reduction);
  statespace
      ->add_option("--inputs", statespace_args.inputs, "actuators, inputs, a0 (or a0.x ... a0.Rz), coriolis")
      ->required();
  statespace->add_option("--outputs", statespace_args.outputs, "sensors, outputs, modal")->required();
  statespace->add_flag("--static-correction", statespace_args.static_correction,
                       "add the residual flexibility so that the static gain is the full model's");
  whole_number(statespace->add_option("--coriolis-mode", statespace_args.coriolis_mode,
                                      "basis mode of the 'coriolis' input (1-based)"));
  statespace
      ->add_option("-o,--output", statespace_args.file,
                   "the file to write: .mat (MATLAB v5) or .json; - for JSON on standard output")
      ->required();
  statespace->add_option("--matrices", statespace_args.matrices,
                         "also write the full matrices (MatrixMarket) to DIR, one set");
  CLI::App* frf = app.add_subcommand("frf", "frequency response from the reduced and/or the full model");
  add_common(frf);
  cli::FrfArgs frf_args;
  add_reduction(frf, frf_args.reduction);
  frf->add_option("--in", frf_args.input, "input: an actuator, an input or a0.x ... a0.Rz")->required();
  frf->add_option("--out", frf_args.output, "output: a sensor or an output")->required();
  frf->add_option(
         "--f", frf_args.frequencies,
         "frequencies START:STOP:COUNT [Hz] (COUNT: 2 to " + std::to_string(cli::kMaxFrfPoints) + ")")
      ->required();
  frf->add_option("--method", frf_args.method, "reduced, full or both");
  frf->add_flag("--static-correction", frf_args.static_correction, "static correction of the reduced model");
  non_empty(frf->add_option("--csv", frf_args.csv, "write the response as CSV; - for standard output"));
  CLI::App* percussion =
      app.add_subcommand("percussion", "the reference point where a casing rotation stops exciting a mode");
  add_common(percussion);
  cli::PercussionArgs percussion_args;
  add_reduction(percussion, percussion_args.reduction);
  mode_value(percussion->add_option("--mode", percussion_args.mode,
                                    "the mode (1-based; default 1, the first Coriolis mode)"));
  percussion->add_option("--axis", percussion_args.axis, "the casing rotation axis: x, y or z");
  percussion->add_option("--direction", percussion_args.direction,
                         "the direction the reference point moves: x, y, z or dx,dy,dz");

  CLI::App* shapes = app.add_subcommand("shapes", "mode shapes as ParaView files (.vtu per mode, modes.pvd)");
  add_common(shapes);
  cli::ShapesArgs shapes_args;
  shapes->add_option("--modes", shapes_args.modes,
                     "modes to draw: indices, drive, near:HZ, comma-separated (default: the first six)");
  finite_number(shapes->add_option("--flow", shapes_args.flow,
                                   "mass flow [kg/s] (default: the model's operating point); at a flow the "
                                   "Coriolis modes are drawn"),
                "give a mass flow in kg/s");
  non_empty(
      shapes->add_option("--vtu", shapes_args.vtu, "directory of the ParaView files, replaced as one set"));
  non_empty(
      shapes->add_option("--png", shapes_args.png,
                         "directory of a picture per mode (matplotlib; Python: $CMFM_PYTHON), one set"));
  shapes->add_flag("--gif", shapes_args.gif, "with --png: also an animation of one period per mode");
  finite_number(shapes->add_option("--phase", shapes_args.phase_degrees,
                                   "phase [deg] of a Coriolis mode written as its displacement (default 0)"),
                "give a phase in degrees");
  whole_number(shapes->add_option("--ring-points", shapes_args.ring_points,
                                  "points around each tube surface ring (3 to 256, default 16)"));
  shapes->add_flag("--centre-lines", shapes_args.centre_lines,
                   "draw the centre lines only (no tube surfaces)");
  add_basis(shapes, shapes_args.basis);

  app.failure_message(failure_message);
  // An unknown command would otherwise be taken for an extra argument ("A subcommand is required").
  if (argc > 1 && argv[1][0] != '-') {
    std::string commands;
    bool known = false;
    for (const CLI::App* command : app.get_subcommands({})) {
      known = known || command->get_name() == argv[1];
      commands += (commands.empty() ? "" : ", ") + command->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "error: %s: is not a command. use one of %s (cmfm --help describes them)\n",
                   argv[1], commands.c_str());
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int status = app.exit(error);
    return status == 0 ? 0 : kExitBadInput;
  } catch (const cmfm::InputError& error) {  // from whole_number and finite_number
    cli::print_command_line_error(error);
    return kExitBadInput;
  }
  try {
    const int status = *check        ? run_check(common)
                       : *modes      ? run_modes(common, count, flow)
                       : *coriolis   ? cli::run_coriolis(common, coriolis_args)
                       : *sweep      ? cli::run_sweep(common, sweep_args)
                       : *statespace ? cli::run_statespace(common, statespace_args)
                       : *frf        ? cli::run_frf(common, frf_args)
                       : *percussion ? cli::run_percussion(common, percussion_args)
                       : *shapes     ? cli::run_shapes(common, shapes_args)
                                     : run_export(common, directory, format);
    cli::finish_standard_output();
    return status;
  } catch (const cmfm::MechanismError& error) {
    // A mechanism is bad input: point at the first node that moves.
    const std::string where =
        placed(common, error) ? common.loaded->location_of(error.entity()).str() : common.model_path;
    std::fprintf(stderr, "%s: error: %s. %s\n", where.c_str(), error.problem().c_str(), error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::InputFileError& error) {
    std::fprintf(stderr, "%s: error: %s. %s\n", error.where().c_str(), error.problem().c_str(),
                 error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::InputError& error) {
    if (cli::print_command_line_error(error))  // an option, a --set value, an output path
      return kExitBadInput;
    // Library errors name an entity ("node 'n3'"): point at its definition when known.
    const std::string where =
        placed(common, error) ? common.loaded->location_of(error.entity()).str() : common.model_path + ":1:1";
    const std::string& entity = error.where();
    std::fprintf(stderr, "%s: error: %s%s. %s\n", where.c_str(),
                 entity.empty() ? "" : (entity + ": ").c_str(), error.problem().c_str(), error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::IoError& error) {
    return cli::report_io_error(error);
  } catch (const cmfm::Error& error) {
    std::fprintf(stderr, "%s: numerical failure: %s\n", common.model_path.c_str(), error.what());
    return kExitNumerical;
  }
}

}  // namespace

// Everything is caught (cli::run_main): an exception that is not cmfm's is a message and exit
// status 1, never an abort.
int main(int argc, char** argv) {
  return cli::run_main("cmfm", run_program, argc, argv);
}
