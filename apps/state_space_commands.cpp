#include "state_space_commands.hpp"

#include "shape_commands.hpp"

#include "stability_output.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "output.hpp"

namespace cli {

namespace {

using json = nlohmann::json;
using cli::matrix_json;
using Complex = std::complex<double>;

// The damping of cmfm::full_frequency_response, whatever --damping says (modal damping exists
// only in a reduced model).
constexpr const char* kFullModelDamping = "assembled (Rayleigh and dampers) only";

std::vector<std::string> split(const std::string& option, const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty())
      throw cmfm::InputError(option + " " + list, "has an empty name", "separate names by single commas");
    out.push_back(item);
  }
  if (out.empty())
    throw cmfm::InputError(option, "names nothing", "give one or more names separated by commas");
  return out;
}

Eigen::Vector3d parse_point(const std::string& option, const std::string& text) {
  const std::vector<std::string> parts = split(option, text);
  Eigen::Vector3d point = Eigen::Vector3d::Constant(NAN);
  for (std::size_t i = 0; parts.size() == 3 && i < 3; ++i) {
    char* end = nullptr;
    const double value = std::strtod(parts[i].c_str(), &end);
    if (*end == '\0')
      point[static_cast<Eigen::Index>(i)] = value;
  }
  if (!point.allFinite()) {
    throw cmfm::InputError(option + " " + text, "is not a point x,y,z",
                           "write for example " + option + " 0,0,0.02");
  }
  return point;
}

// --damping: Q=..., zeta=..., rayleigh; default: the file's modal damping, else the assembled one.
std::optional<double> damping_ratio(const cmfm::ModelFile& file, const std::string& text,
                                    std::string& described) {
  if (text.empty()) {
    const cmfm::ModalDamping& modal = file.modal_damping;
    if (modal.ratio()) {
      described = (modal.damping_ratio ? "modal, zeta = " + std::to_string(*modal.damping_ratio)
                                       : "modal, Q = " + std::to_string(*modal.quality_factor)) +
                  " (model file)";
    } else {
      described = "assembled (Rayleigh and dampers), projected";
    }
    return modal.ratio();
  }
  if (text == "rayleigh") {
    described = "assembled (Rayleigh and dampers), projected";
    return std::nullopt;
  }
  const auto equals = text.find('=');
  const std::string key = text.substr(0, equals == std::string::npos ? 0 : equals);
  char* end = nullptr;
  const double value = equals == std::string::npos ? NAN : std::strtod(text.c_str() + equals + 1, &end);
  if ((key != "Q" && key != "zeta") || !std::isfinite(value) || *end != '\0' ||
      (key == "Q" ? value <= 0 : value < 0)) {
    throw cmfm::InputError("--damping " + text, "is not Q=VALUE (> 0), zeta=VALUE (>= 0) or rayleigh",
                           "write for example --damping Q=1000");
  }
  described = "modal, " + text;
  return key == "Q" ? 1.0 / (2.0 * value) : value;
}

struct Setup {
  cmfm::ModelFile file;
  cmfm::System system;
  Reduced reduced;
  cmfm::StateSpaceOptions options;
  std::string damping;
};

Setup setup(const Common& common, const ReductionArgs& args, Progress& progress) {
  auto [file, system] = load_and_assemble(common, progress);
  Setup out{std::move(file), std::move(system), {}, {}, {}};
  out.options.mass_flow = args.flow ? *args.flow : out.file.operating_point.mass_flow;
  out.options.pressure = out.file.operating_point.pressure;
  out.options.modal_damping_ratio = damping_ratio(out.file, args.damping, out.damping);
  if (!args.reference.empty())
    out.options.reference_point = parse_point("--reference", args.reference);
  check_at_least("--modes", args.modes, 1, "give the number of modes to keep");
  BasisArgs basis;
  basis.modes = args.modes;
  basis.correction = args.correction;
  basis.correction_terms = 1;  // K^-1 C1 v_i only, as documented for --correction
  basis.modes_option = "--modes";
  out.reduced = reduce_model(out.system, out.options.pressure, basis, args.modes, progress);
  return out;
}

// What the stability block of these commands checked: the basis and the damping.
std::string basis_description(const Setup& s) {
  return std::to_string(s.reduced.modes.count()) + " undamped modes + " +
         std::to_string(s.reduced.correction_vectors) + " correction vectors, damping " + s.damping;
}

// The names given with --inputs / --in and --outputs / --out, looked up in the model so that an
// unknown one is a command-line error naming the option (the library's look-up names "input 'zz'").
// a0, a0.x ... a0.Rz, coriolis and modal are the state space's own inputs and output.
void check_names(const Setup& s, const std::string& inputs_option, const std::string& outputs_option) {
  const cmfm::TransducerMatrices transducers = cmfm::transducer_matrices(s.file.model, s.system);
  for (const std::string& name : s.options.inputs)
    if (name != "coriolis" && name != "a0" && name.rfind("a0.", 0) != 0)
      named_by_option(inputs_option, [&] { return transducers.input(name); });
  for (const std::string& name : s.options.outputs)
    if (name != "modal")
      named_by_option(outputs_option, [&] { return transducers.output(name); });
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

int run_statespace(const Common& common, const StateSpaceArgs& args) {
  // "-o -": the JSON document on standard output, in place of the summary.
  if (!is_standard_output(args.file) && !ends_with(args.file, ".mat") && !ends_with(args.file, ".json")) {
    throw cmfm::InputError("-o " + args.file, "is neither a .mat nor a .json file",
                           "write -o model.mat or -o model.json (or -o - for JSON on standard output)");
  }
  check_output("-o", args.file);
  if (!args.matrices.empty())
    cmfm::check_output_directory(args.matrices, "--matrices " + args.matrices);
  Progress progress;
  Setup s = setup(common, args.reduction, progress);
  s.options.inputs = split("--inputs", args.inputs);
  s.options.outputs = split("--outputs", args.outputs);
  refuse_duplicates("--inputs", args.inputs, s.options.inputs);
  refuse_duplicates("--outputs", args.outputs, s.options.outputs);
  check_names(s, "--inputs " + args.inputs, "--outputs " + args.outputs);
  s.options.static_correction = args.static_correction;
  s.options.coriolis_mode = args.coriolis_mode - 1;
  // The Coriolis input is the force pattern of one basis vector's modal velocity: which one is the
  // user's choice (the actuation mode), never a default.
  const bool coriolis_input =
      std::find(s.options.inputs.begin(), s.options.inputs.end(), "coriolis") != s.options.inputs.end();
  const int basis_size = static_cast<int>(s.reduced.model.size());
  if (coriolis_input && (args.coriolis_mode < 1 || args.coriolis_mode > basis_size)) {
    throw cmfm::InputError(args.coriolis_mode == 0 ? std::string("--inputs coriolis")
                                                   : "--coriolis-mode " + std::to_string(args.coriolis_mode),
                           args.coriolis_mode == 0
                               ? "needs the basis vector whose modal velocity makes the force"
                               : "is not a vector of the basis",
                           "give --coriolis-mode N, N from 1 to " + std::to_string(basis_size) +
                               " (the actuation mode, usually)");
  }
  progress.stage("building the state space");
  cmfm::StateSpace model = cmfm::state_space(s.file.model, s.system, s.reduced.model, s.options);
  const StabilityReport stability = cmfm::assess_state_matrix(
      s.system, s.reduced.model, model.system.model.A, {s.options.mass_flow, s.options.pressure},
      "eigenvalues of the state matrix A on " + basis_description(s));
  require_stability(common, stability);
  model.damping = s.damping;
  model.model = common.model_path;
  model.description += " (cmfm statespace)";
  model.stability = cmfm::stability_record(stability);
  progress.stage("writing " + args.file);
  if (is_standard_output(args.file))
    write_standard_output(cmfm::control::state_space_json_text(model));
  else
    cmfm::control::write_state_space(args.file, model);
  if (!args.matrices.empty())
    cmfm::export_matrix_market(s.system, args.matrices);
  progress.stage("done");
  if (is_standard_output(args.file))
    return 0;
  const json summary{{"model", common.model_path},
                     {"file", args.file},
                     {"states", model.system.model.states()},
                     {"inputs", model.system.input_names},
                     {"outputs", model.system.output_names},
                     {"mass_flow_kg_s", model.mass_flow_kg_s},
                     {"damping", s.damping},
                     {"stable", stability.stability.stable},
                     {"stability", stability_json(stability)}};
  if (common.json) {
    std::cout << json_text(summary) << "\n";
  } else {
    std::printf("%s: wrote %s: %ld states, inputs %s, outputs %s, mass flow %.6g kg/s, damping %s\n",
                common.model_path.c_str(), args.file.c_str(), static_cast<long>(model.system.model.states()),
                json_text(summary["inputs"], -1).c_str(), json_text(summary["outputs"], -1).c_str(),
                model.mass_flow_kg_s, s.damping.c_str());
    print_stability(stability);
  }
  return 0;
}

int run_frf(const Common& common, const FrfArgs& args) {
  if (args.method != "reduced" && args.method != "full" && args.method != "both") {
    throw cmfm::InputError("--method " + args.method, "is not a method", "use reduced, full or both");
  }
  if (!args.csv.empty())
    check_output("--csv", args.csv, common.json);
  const std::vector<double> frequencies = parse_range("--f", args.frequencies, kMaxFrfPoints);
  for (const double f : frequencies)
    if (f < 0)
      throw cmfm::InputError("--f " + args.frequencies, "has a negative frequency",
                             "give frequencies >= 0 Hz");
  Progress progress;
  Setup s = setup(common, args.reduction, progress);
  s.options.inputs = {args.input};
  s.options.outputs = {args.output};
  check_names(s, "--in " + args.input, "--out " + args.output);
  s.options.static_correction = args.static_correction;
  std::vector<Eigen::MatrixXcd> reduced, full;
  // The reduced response's own A, or for the full one (assembled damping only) the projected
  // quadratic problem with that damping: a response at an unstable point is no steady state.
  std::optional<StabilityReport> stability;
  if (args.method != "full") {
    progress.stage("reduced frequency response");
    const cmfm::StateSpace model = cmfm::state_space(s.file.model, s.system, s.reduced.model, s.options);
    stability = cmfm::assess_state_matrix(s.system, s.reduced.model, model.system.model.A,
                                          {s.options.mass_flow, s.options.pressure},
                                          "eigenvalues of the reduced model's A on " + basis_description(s));
    require_stability(common, *stability);
    reduced = cmfm::frequency_response(model, frequencies);
  } else {
    stability = cmfm::assess_operating_point(
        s.system, s.reduced.model, {s.options.mass_flow, s.options.pressure}, 0.0,
        "projected quadratic problem on " + std::to_string(s.reduced.modes.count()) + " undamped modes + " +
            std::to_string(s.reduced.correction_vectors) +
            " correction vectors, assembled damping only (as the full model)");
    require_stability(common, *stability);
  }
  if (args.method != "reduced") {
    progress.stage("full frequency response");
    full = cmfm::full_frequency_response(s.file.model, s.system, s.options, frequencies);
  }
  progress.stage("done");
  if (reduced.size() > 1 && reduced.front().cols() != 1) {
    throw cmfm::InputError("--in " + args.input, "names several inputs (a0)", "give one input, e.g. a0.y");
  }
  json points = json::array();
  std::ostringstream csv;
  csv << "frequency_hz" << (reduced.empty() ? "" : ",reduced_re,reduced_im,reduced_abs")
      << (full.empty() ? "" : ",full_re,full_im,full_abs") << "\n";
  for (std::size_t k = 0; k < frequencies.size(); ++k) {
    json point{{"frequency_hz", frequencies[k]}};
    csv << frequencies[k];
    auto add = [&](const char* name, const Eigen::MatrixXcd& g) {
      const Complex value = g(0, 0);
      point[name] = {{"re", value.real()},
                     {"im", value.imag()},
                     {"abs", std::abs(value)},
                     {"phase_rad", std::arg(value)}};
      char text[96];
      std::snprintf(text, sizeof text, ",%.12g,%.12g,%.12g", value.real(), value.imag(), std::abs(value));
      csv << text;
    };
    if (!reduced.empty())
      add("reduced", reduced[k]);
    if (!full.empty())
      add("full", full[k]);
    csv << "\n";
    points.push_back(point);
  }
  if (!args.csv.empty())
    write_output(args.csv, csv.str());
  if (is_standard_output(args.csv))
    return 0;  // the CSV is the output
  if (common.json) {
    // Each response labelled with its own damping: the full model has only the assembled one.
    json damping;
    if (!reduced.empty())
      damping["reduced"] = s.damping;
    if (!full.empty())
      damping["full"] = kFullModelDamping;
    std::cout << json_text(json{{"model", common.model_path},
                                {"input", args.input},
                                {"output", args.output},
                                {"mass_flow_kg_s", s.options.mass_flow},
                                {"damping", damping},
                                {"static_correction", args.static_correction},
                                {"stable", stability->stability.stable},
                                {"stability", stability_json(*stability)},
                                {"points", points}})
              << "\n";
    return 0;
  }
  std::printf("%s: %s -> %s at mass flow %.6g kg/s, damping %s\n", common.model_path.c_str(),
              args.input.c_str(), args.output.c_str(), s.options.mass_flow,
              args.method == "full"      ? kFullModelDamping
              : args.method == "reduced" ? s.damping.c_str()
                                         : (s.damping + " (full model: " + kFullModelDamping + ")").c_str());
  print_stability(*stability);
  std::printf("%14s %16s %12s %16s %12s\n", "f [Hz]", "|G| reduced", "phase [deg]", "|G| full",
              "phase [deg]");
  for (std::size_t k = 0; k < frequencies.size(); ++k) {
    std::printf("%14.6g", frequencies[k]);
    for (const auto* g : {reduced.empty() ? nullptr : &reduced[k], full.empty() ? nullptr : &full[k]}) {
      if (g) {
        std::printf(" %16.6e %12.4f", std::abs((*g)(0, 0)), std::arg((*g)(0, 0)) * 180 / M_PI);
      } else {
        std::printf(" %16s %12s", "-", "-");
      }
    }
    std::printf("\n");
  }
  if (!args.csv.empty())
    std::printf("wrote %s\n", args.csv.c_str());
  return 0;
}

int run_percussion(const Common& common, const PercussionArgs& args) {
  const std::string axes = "xyz";
  if (args.axis.size() != 1 || axes.find(args.axis) == std::string::npos) {
    throw cmfm::InputError("--axis " + args.axis, "is not x, y or z",
                           "give the casing rotation axis, e.g. --axis x");
  }
  const int axis = static_cast<int>(axes.find(args.axis));
  Eigen::Vector3d direction;
  if (args.direction.size() == 1 && axes.find(args.direction) != std::string::npos) {
    direction = Eigen::Vector3d::Unit(static_cast<Eigen::Index>(axes.find(args.direction)));
  } else {
    direction = parse_point("--direction", args.direction);
    if (!(direction.norm() > 0))
      throw cmfm::InputError("--direction", "is zero", "give a direction, e.g. z");
    direction.normalize();
  }
  Progress progress;
  Setup s = setup(common, args.reduction, progress);
  const cmfm::ModeIdentification identification = identify(s.file, s.system, s.reduced.modes);
  if (is_mode_index(args.mode) && (args.mode.size() > 9 || std::stoi(args.mode) > s.reduced.modes.count()))
    throw cmfm::InputError("--mode " + args.mode, "is not one of the computed modes",
                           "give a mode from 1 to --modes");
  const cmfm::ModeChoice choice =
      choose_reported(common, args.mode, "--mode", identification, s.reduced.modes);
  const int mode = choice.index;
  const std::string& label = identification.modes[static_cast<std::size_t>(mode)].label;
  const StabilityReport stability = cmfm::assess_operating_point(
      s.system, s.reduced.model, {s.options.mass_flow, s.options.pressure},
      s.options.modal_damping_ratio.value_or(0.0),
      "projected quadratic problem on " + basis_description(s) +
          (s.options.modal_damping_ratio ? " added to the assembled damping" : ""));
  require_stability(common, stability);
  // A mode that a casing rotation about this axis does not excite at all (a balanced mode of a
  // symmetric meter): both its rotation and its translation coupling (F_dis) are round-off, and
  // the percussion point would be a quotient of two round-off numbers.
  const auto& coupling = s.reduced.model.casing_inertia;
  const Eigen::Vector3d lever = direction.cross(Eigen::Vector3d::Unit(axis));
  const double rotation = std::abs(coupling(mode, 3 + axis));
  const double translation = std::abs(coupling.row(mode).head<3>().dot(lever.transpose()));
  if (rotation <= 1e-9 * coupling.rightCols<3>().cwiseAbs().maxCoeff() &&
      translation <= 1e-9 * coupling.leftCols<3>().cwiseAbs().maxCoeff())
    throw cmfm::InputError(
        "--mode " + args.mode,
        "mode " + std::to_string(mode + 1) + " (" + (label.empty() ? "-" : label) +
            ") is not excited by casing rotations about " + args.axis +
            " at all (its coupling to them is round-off): it has no percussion point",
        "choose a mode that such a rotation excites (cmfm modes lists the effective masses), "
        "or another --axis");
  const double height = cmfm::percussion_height(s.reduced.model, mode, axis, direction);
  const Eigen::Vector3d point = s.file.model.casing_reference() + height * direction;
  progress.stage("done");
  const json out{{"model", common.model_path},
                 {"mode", mode + 1},
                 {"mode_choice", choice_json(choice, identification, s.reduced.modes)},
                 {"frequency_hz", s.reduced.modes.frequency_hz(mode)},
                 {"rotation_axis", args.axis},
                 {"direction", {direction.x(), direction.y(), direction.z()}},
                 {"height_m", height},
                 {"percussion_point_m", {point.x(), point.y(), point.z()}},
                 {"F_dis_row", matrix_json(s.reduced.model.casing_inertia.row(mode))[0]},
                 {"mass_flow_kg_s", s.options.mass_flow},
                 {"stable", stability.stability.stable},
                 {"stability", stability_json(stability)}};
  if (common.json) {
    std::cout << json_text(out) << "\n";
    return 0;
  }
  std::printf(
      "%s: mode %d (%.6f Hz, %s; %s): a casing rotation about %s excites it not at all when taken about\n"
      "  the point %.6g m along (%.3g, %.3g, %.3g) from the casing reference: (%.6g, %.6g, %.6g) m\n",
      common.model_path.c_str(), mode + 1, s.reduced.modes.frequency_hz(mode), choice.how.c_str(),
      label.empty() ? "-" : label.c_str(), args.axis.c_str(), height, direction.x(), direction.y(),
      direction.z(), point.x(), point.y(), point.z());
  print_stability(stability);
  return 0;
}

}  // namespace cli
