#include "shape_commands.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include "cmfm/constants.hpp"
#include "cmfm/model/element_lines.hpp"
#include "output.hpp"
#include "python_script.hpp"
#include "stability_output.hpp"

namespace cli {

using json = nlohmann::json;

bool is_mode_index(const std::string& specification) {
  return !specification.empty() && std::all_of(specification.begin(), specification.end(),
                                               [](unsigned char c) { return std::isdigit(c); });
}

bool is_signed_index(const std::string& specification) {
  const bool sign = !specification.empty() && (specification[0] == '-' || specification[0] == '+');
  return is_mode_index(sign ? specification.substr(1) : specification);
}

cmfm::ModeIdentification identify(const cmfm::ModelFile& file, const cmfm::System& system,
                                  const cmfm::ModalBasis& modes) {
  const cmfm::TransducerMatrices transducers = cmfm::transducer_matrices(file.model, system);
  return cmfm::identify_modes(file.model, system, transducers, modes, file.drive);
}

cmfm::ModeChoice choose_reported(const Common& common, const std::string& specification,
                                 const std::string& option, const cmfm::ModeIdentification& identification,
                                 const cmfm::ModalBasis& modes, const std::vector<Eigen::Index>& outputs) {
  cmfm::ModeChoice choice = cmfm::choose_mode(specification, option, identification, modes, outputs);
  for (const std::string& doubt : choice.doubts) {
    if (common.strict)
      throw cmfm::InputError(option + " " + specification, doubt + " (--strict)",
                             "choose the mode by another index, near:HZ or a drive that excites it alone");
    std::fprintf(stderr, "warning: %s %s: %s\n", option.c_str(), specification.c_str(), doubt.c_str());
  }
  return choice;
}

json resolved_json(const ResolvedMode& resolved) {
  return {{"how", resolved.choice.how},
          {"label", resolved.label},
          {"undamped_frequency_hz", resolved.frequency_hz},
          {"doubts", resolved.choice.doubts}};
}

json choice_json(const cmfm::ModeChoice& choice, const cmfm::ModeIdentification& identification,
                 const cmfm::ModalBasis& modes) {
  return {{"index", choice.index + 1},
          {"how", choice.how},
          {"label", identification.modes[static_cast<std::size_t>(choice.index)].label},
          {"frequency_hz", modes.frequency_hz(choice.index)},
          {"doubts", choice.doubts}};
}

ResolvedMode resolve_mode(const Common& common, const cmfm::ModelFile& file, const cmfm::System& system,
                          const std::string& specification, const std::string& option,
                          const std::vector<std::string>& outputs, Progress& progress) {
  const int largest = largest_mode_count(system);
  int count = std::min(20, largest);
  if (is_mode_index(specification) && specification.size() < 10) {
    check_at_most(option, std::stoi(specification), largest, mode_bound_reason(system));
    count = std::max(count, std::stoi(specification));
  }
  cmfm::ModalOptions options;
  options.count = count;
  options.pressure = file.operating_point.pressure;
  progress.stage("solving for " + std::to_string(count) + " undamped modes to choose " + option + " " +
                 specification);
  const cmfm::ModalBasis modes = cmfm::undamped_modes(system, options, progress.callback());
  const cmfm::TransducerMatrices transducers = cmfm::transducer_matrices(file.model, system);
  const cmfm::ModeIdentification identification =
      cmfm::identify_modes(file.model, system, transducers, modes, file.drive);
  std::vector<Eigen::Index> rows;
  for (const std::string& name : outputs)
    rows.push_back(transducers.output(name));
  ResolvedMode resolved;
  resolved.choice = choose_reported(common, specification, option, identification, modes, rows);
  resolved.mode = resolved.choice.index + 1;
  resolved.label = identification.modes[static_cast<std::size_t>(resolved.choice.index)].label;
  resolved.frequency_hz = modes.frequency_hz(resolved.choice.index);
  return resolved;
}

namespace {

/// The items of a comma-separated --modes list (empty items refused).
std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string item =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty())
      throw cmfm::InputError("--modes " + list, "has an empty item",
                             "write for example --modes 1,2,drive,near:60");
    items.push_back(item);
    if (comma == std::string::npos)
      return items;
    start = comma + 1;
  }
}

}  // namespace

namespace {

/// Where an attachment is at rest [m]: its node plus the offset, or the casing point.
Eigen::Vector3d position_of(const cmfm::Model& model, const cmfm::Attachment& attachment) {
  return attachment.node ? Eigen::Vector3d(model.nodes()[*attachment.node].position + attachment.offset)
                         : attachment.offset;
}

json vector_json(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

/// The figure spec of scripts/plot_shapes.py: the nodes, the element lines, the transducers and
/// named points, and per shape its title and its displacement (real and imaginary parts).
json shapes_plot_spec(const cmfm::ModelFile& file, const std::vector<cmfm::ModeShape>& shapes, bool gif) {
  const cmfm::Model& model = file.model;
  json nodes = json::array(), lines = json::array(), marks = json::array();
  for (const cmfm::Node& node : model.nodes())
    nodes.push_back(vector_json(node.position));
  for (const cmfm::ElementLine& element : cmfm::element_lines(model))
    if (element.second >= 0)
      lines.push_back({element.first, element.second});
  for (const auto& actuator : model.actuators())
    marks.push_back({{"kind", "actuator"},
                     {"name", actuator.name},
                     {"position", vector_json(position_of(model, actuator.on))}});
  for (const auto& sensor : model.sensors())
    marks.push_back({{"kind", "sensor"},
                     {"name", sensor.name},
                     {"position", vector_json(position_of(model, sensor.point))}});
  for (const auto& [name, node] : file.named_points)
    marks.push_back(
        {{"kind", "point"}, {"name", name}, {"position", vector_json(model.nodes()[node].position)}});
  json list = json::array();
  for (const cmfm::ModeShape& shape : shapes) {
    json real = json::array(), imaginary = json::array();
    for (Eigen::Index i = 0; i < shape.node_motion.rows(); ++i) {
      const Eigen::Vector3cd u = shape.node_motion.row(i).leftCols<3>().transpose();
      real.push_back(vector_json(u.real()));
      imaginary.push_back(vector_json(u.imag()));
    }
    char frequency[64];
    std::snprintf(frequency, sizeof frequency, "%.6g Hz", shape.frequency_hz);
    list.push_back(
        {{"file", cmfm::vtu_file_stem(shape)},
         {"title", shape.name + ": " + frequency + (shape.label.empty() ? "" : ", " + shape.label)},
         {"complex", shape.complex},
         {"displacement_real", real},
         {"displacement_imaginary", imaginary}});
  }
  return {{"model", file.files.empty() ? "" : file.files.front()},
          {"nodes", nodes},
          {"lines", lines},
          {"marks", marks},
          {"gif", gif},
          {"shapes", list}};
}

}  // namespace

int run_shapes(const Common& common, const ShapesArgs& args) {
  if (args.vtu.empty() && args.png.empty())
    throw cmfm::InputError("--vtu / --png", "neither is given",
                           "give a directory for the ParaView files (--vtu DIR) or the pictures (--png DIR)");
  if (args.gif && args.png.empty())
    throw cmfm::InputError("--gif", "needs --png", "give --png DIR: the animations go beside the pictures");
  if (!args.vtu.empty() && !args.png.empty() &&
      std::filesystem::absolute(args.vtu).lexically_normal() ==
          std::filesystem::absolute(args.png).lexically_normal())
    throw cmfm::InputError("--vtu " + args.vtu, "is also the --png directory", "give two directories");
  check_at_least("--ring-points", args.ring_points, 3,
                 "give 16 (the default) or another count from 3 to 256");
  check_at_most("--ring-points", args.ring_points, 256, "a ring of 256 points is smooth at any zoom");
  if (!std::isfinite(args.phase_degrees))
    throw cmfm::InputError("--phase", "is not finite", "give the phase in degrees");
  const std::vector<std::string> specifications =
      args.modes.empty() ? std::vector<std::string>{} : split_list(args.modes);
  refuse_duplicates("--modes", args.modes, specifications);
  int highest = 6;  // the default list: the first six modes
  for (const std::string& specification : specifications)
    if (is_mode_index(specification) && specification.size() < 10)
      highest = std::max(highest, std::stoi(specification));
  if (!args.vtu.empty())
    cmfm::check_output_directory(args.vtu, "--vtu " + args.vtu);
  if (!args.png.empty())
    cmfm::check_output_directory(args.png, "--png " + args.png);
  Progress progress;
  const auto [file, system] = load_and_assemble(common, progress);
  const int largest = largest_mode_count(system);
  for (const std::string& specification : specifications)
    if (is_mode_index(specification))
      check_at_most("--modes", specification.size() < 10 ? std::stoi(specification) : INT_MAX, largest,
                    mode_bound_reason(system));
  const double flow = args.flow ? *args.flow : file.operating_point.mass_flow;
  const double pressure = file.operating_point.pressure;
  const Reduced reduced = reduce_model(system, pressure, args.basis, std::min(highest, largest), progress);
  const cmfm::ModeIdentification identification = identify(file, system, reduced.modes);

  std::vector<cmfm::ModeChoice> choices;
  if (specifications.empty()) {
    for (int i = 0; i < std::min(6, reduced.modes.count()); ++i)
      choices.push_back(cmfm::choose_mode(std::to_string(i + 1), "--modes", identification, reduced.modes));
  }
  for (const std::string& specification : specifications)
    choices.push_back(choose_reported(common, specification, "--modes", identification, reduced.modes));
  std::set<int> chosen;
  for (std::size_t i = 0; i < choices.size(); ++i)
    if (!chosen.insert(choices[i].index).second)
      throw cmfm::InputError("--modes " + args.modes,
                             specifications[i] + " is mode " + std::to_string(choices[i].index + 1) +
                                 ", which the list already has",
                             "list each mode once");

  std::vector<cmfm::ModeShape> shapes;
  std::optional<StabilityReport> stability;
  if (flow != 0) {
    // At a flow the modes are the Coriolis modes of the projection: each chosen undamped mode's
    // continuation is the complex mode nearest its frequency.
    stability = cmfm::assess_operating_point(
        system, reduced.model, {flow, pressure}, 0.0,
        "projected quadratic problem on " + std::to_string(reduced.modes.count()) + " undamped modes + " +
            std::to_string(reduced.correction_vectors) + " correction vectors");
    require_stability(common, *stability);
    cmfm::CoriolisModeOptions options;
    options.count = std::min<int>(reduced.modes.count(), static_cast<int>(2 * reduced.model.size()));
    progress.stage("solving the quadratic eigenproblem");
    const std::vector<cmfm::CoriolisMode> modes =
        cmfm::coriolis_modes(reduced.model, {flow, pressure}, options);
    for (const cmfm::ModeChoice& choice : choices) {
      const int nearest = cmfm::nearest_mode(modes, reduced.modes.frequency_hz(choice.index));
      shapes.push_back(cmfm::mode_shape(file.model, system, modes[static_cast<std::size_t>(nearest)],
                                        "Coriolis mode " + std::to_string(choice.index + 1),
                                        identification.modes[static_cast<std::size_t>(choice.index)].label));
    }
  } else {
    for (const cmfm::ModeChoice& choice : choices)
      shapes.push_back(cmfm::mode_shape(file.model, system, reduced.modes, choice.index,
                                        identification.modes[static_cast<std::size_t>(choice.index)].label));
  }
  cmfm::VtuOptions options;
  options.ring_points = args.ring_points;
  options.surfaces = !args.centre_lines;
  options.phase = args.phase_degrees * cmfm::pi / 180;
  if (!args.vtu.empty()) {
    progress.stage("writing " + args.vtu);
    cmfm::write_mode_shapes_vtu(file.model, shapes, args.vtu, options);
  }
  if (!args.png.empty()) {
    progress.stage("drawing " + args.png);
    const std::string script =
        find_script("CMFM_SHAPES_SCRIPT", CMFM_SOURCE_SHAPES_SCRIPT, CMFM_INSTALLED_SHAPES_SCRIPT, "--png");
    const json spec = shapes_plot_spec(file, shapes, args.gif);
    cmfm::write_directory_atomically(args.png, [&](const std::string& folder) {
      const std::string spec_path = std::filesystem::absolute(folder + "/shapes.plot.json").string();
      cmfm::write_file_atomically(spec_path, json_text(spec, -1) + "\n");
      run_python_script(python_interpreter(CMFM_PYTHON_EXECUTABLE), script, spec_path, "--png " + args.png);
      std::filesystem::remove(spec_path);  // an intermediate: the set is the pictures
    });
  }
  progress.stage("done");

  json list = json::array();
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    json entry = choice_json(choices[i], identification, reduced.modes);
    entry["name"] = shapes[i].name;
    entry["file"] = cmfm::vtu_file_stem(shapes[i]) + ".vtu";
    entry["frequency_hz"] = shapes[i].frequency_hz;
    entry["growth_rate_per_s"] = shapes[i].growth_rate;
    list.push_back(entry);
  }
  if (common.json) {
    json out{{"model", common.model_path}, {"mass_flow_kg_s", flow},    {"pressure_pa", pressure},
             {"vtu_directory", args.vtu},  {"collection", "modes.pvd"}, {"shapes", list}};
    if (stability) {
      out["stable"] = stability->stability.stable;
      out["stability"] = stability_json(*stability);
    }
    std::cout << json_text(out) << "\n";
    return 0;
  }
  std::printf("%s: %zu mode shapes at mass flow %.6g kg/s", common.model_path.c_str(), shapes.size(), flow);
  if (!args.vtu.empty())
    std::printf(" written to %s (open modes.pvd in ParaView)", args.vtu.c_str());
  if (!args.png.empty())
    std::printf("%s drawn in %s", args.vtu.empty() ? "" : ";", args.png.c_str());
  std::printf("\n");
  std::printf("%5s %14s  %-26s %s\n", "mode", "f [Hz]", "file", "what it is");
  for (std::size_t i = 0; i < shapes.size(); ++i)
    std::printf("%5d %14.6f  %-26s %s\n", choices[i].index + 1, shapes[i].frequency_hz,
                list[i]["file"].get<std::string>().c_str(),
                shapes[i].label.empty() ? "-" : shapes[i].label.c_str());
  if (stability)
    print_stability(*stability);
  return 0;
}

}  // namespace cli
