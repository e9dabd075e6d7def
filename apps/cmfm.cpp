// cmfm: model builds from model files, undamped modes and matrix export.
//
//   cmfm check  MODEL [--set NAME=VALUE]... [--strict] [--json]
//   cmfm modes  MODEL [--count N] [--flow PHI] [--json]
//   cmfm export MODEL --matrices DIR [--format mtx] [--json]
//
// Exit status: 0 success, 2 bad input (with file:line:column), 1 numerical failure.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>

#include "cmfm/cmfm.hpp"

namespace {

using json = nlohmann::json;

constexpr int kExitBadInput = 2;
constexpr int kExitNumerical = 1;
const char* kAxes[6] = {"x", "y", "z", "Rx", "Ry", "Rz"};

// Progress on a terminal only (stderr), so that pipes and files stay clean: a stage message for
// short steps, a bar for steps that report their fraction (assembly), and a running count with the
// elapsed time for steps of unknown length (eigensolver iterations).
class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  Progress() : enabled_(isatty(STDERR_FILENO) != 0) {}
  void stage(const std::string& what) {
    stage_ = what;
    stage_start_ = Clock::now();
    last_draw_ = {};
    last_step_.clear();
    if (!enabled_)
      return;
    std::fprintf(stderr, "\r\033[K[cmfm] %s...", what.c_str());
    std::fflush(stderr);
  }
  /// For AssemblyOptions::progress and ModalOptions::progress; null when not on a terminal.
  cmfm::ProgressCallback callback() {
    if (!enabled_)
      return {};
    return [this](const char* step, double done, double total) { draw(step, done, total); };
  }
  ~Progress() {
    if (enabled_)
      std::fprintf(stderr, "\r\033[K");
  }

 private:
  void draw(const char* step, double done, double total) {
    const Clock::time_point now = Clock::now();
    // At most 10 redraws per second, but a new step is always shown.
    if (step == last_step_ && now - last_draw_ < std::chrono::milliseconds(100))
      return;
    last_draw_ = now;
    last_step_ = step;
    const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
    if (total > 0) {
      constexpr int width = 30;
      const double fraction = std::clamp(done / total, 0.0, 1.0);
      const int filled = static_cast<int>(fraction * width);
      std::fprintf(stderr, "\r\033[K[cmfm] %s: %s [%s%s] %3.0f%% %.1f s", stage_.c_str(), step,
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), 100 * fraction,
                   elapsed);
    } else if (done > 0) {
      std::fprintf(stderr, "\r\033[K[cmfm] %s: %s, %.0f solves, %.1f s", stage_.c_str(), step, done, elapsed);
    } else {
      std::fprintf(stderr, "\r\033[K[cmfm] %s: %s..., %.1f s", stage_.c_str(), step, elapsed);
    }
    std::fflush(stderr);
  }

  bool enabled_;
  std::string stage_, last_step_;
  Clock::time_point stage_start_ = Clock::now(), last_draw_;
};

struct Common {
  std::string model_path;
  std::vector<std::string> settings;
  bool strict = false;
  bool json = false;
};

cmfm::LoadOptions load_options(const Common& common) {
  cmfm::LoadOptions options;
  options.strict = common.strict;
  for (const std::string& setting : common.settings) {
    const auto equals = setting.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw cmfm::InputError("--set " + setting, "expected NAME=VALUE", "write for example --set L=0.05");
    }
    const std::string value = setting.substr(equals + 1);
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(number)) {
      throw cmfm::InputError("--set " + setting, "'" + value + "' is not a finite number",
                             "give a number in SI units");
    }
    options.parameter_overrides[setting.substr(0, equals)] = number;
  }
  return options;
}

void print_warnings(const cmfm::ModelFile& file) {
  for (const auto& warning : file.warnings) {
    std::fprintf(stderr, "%s: warning: %s\n", warning.location.str().c_str(), warning.message.c_str());
  }
}

// The rigid-body mass matrix of everything that moves with the casing motion x0:
// R^T M11 R + R^T M12 + M12^T R + M22 (its (0,0) entry is the total mass).
cmfm::Matrix6 rigid_mass(const cmfm::System& system) {
  const Eigen::MatrixXd m12(system.mass.casing);
  const Eigen::MatrixXd r = system.rigid_influence;
  const Eigen::MatrixXd mr = system.mass.free * r;
  cmfm::Matrix6 out = r.transpose() * mr + r.transpose() * m12 + m12.transpose() * r;
  out += system.mass.casing_casing;
  return out;
}

// Loads the model file (printing its warnings) and assembles it.
std::pair<cmfm::ModelFile, cmfm::System> load_and_assemble(const Common& common, Progress& progress) {
  progress.stage("loading " + common.model_path);
  cmfm::ModelFile file = cmfm::load_model_file(common.model_path, load_options(common));
  print_warnings(file);
  progress.stage("assembling");
  cmfm::System system = cmfm::assemble(file.model, {}, progress.callback());
  return {std::move(file), std::move(system)};
}

int run_check(const Common& common) {
  Progress progress;
  const auto [file, system] = load_and_assemble(common, progress);
  progress.stage("checking for mechanisms");
  cmfm::check_mechanisms(system);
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
      {"warnings", file.warnings.size()}};
  json actuators = json::array(), sensors = json::array();
  for (const auto& a : model.actuators())
    actuators.push_back(a.name);
  for (const auto& s : model.sensors())
    sensors.push_back(s.name);
  out["actuators"] = actuators;
  out["sensors"] = sensors;
  progress.stage("done");
  if (common.json) {
    std::cout << out.dump(2) << "\n";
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
  std::printf("  actuators: %s\n", actuators.empty() ? "none" : actuators.dump().c_str());
  std::printf("  sensors:   %s\n", sensors.empty() ? "none" : sensors.dump().c_str());
  return 0;
}

int run_modes(const Common& common, int count, std::optional<double> flow) {
  Progress progress;
  const auto [file, system] = load_and_assemble(common, progress);
  cmfm::ModalOptions options;
  options.count = std::min<int>(count, static_cast<int>(system.size()) - 1);
  options.mass_flow = flow ? *flow : file.operating_point.mass_flow;
  options.pressure = file.operating_point.pressure;
  progress.stage("solving for " + std::to_string(options.count) + " modes");
  const cmfm::ModalBasis modes = cmfm::undamped_modes(system, options, progress.callback());
  // Effective modal mass per casing direction, as a share of the rigid-body mass / inertia.
  const Eigen::MatrixXd gamma = modes.shapes.transpose() * (system.mass.free * system.rigid_influence +
                                                            Eigen::MatrixXd(system.mass.casing));
  const cmfm::Matrix6 rigid = rigid_mass(system);
  json list = json::array();
  for (int i = 0; i < modes.count(); ++i) {
    json effective;
    int dominant = 0;
    double best = -1;
    for (int d = 0; d < 6; ++d) {
      const double value = gamma(i, d) * gamma(i, d);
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
                    {"effective_mass", effective},
                    {"dominant_direction", best > 1e-12 ? kAxes[dominant] : "none"},
                    {"dominant_share", best}});
  }
  progress.stage("done");
  if (common.json) {
    std::cout << json{{"model", common.model_path},
                      {"mass_flow_kg_s", options.mass_flow},
                      {"pressure_pa", options.pressure},
                      {"modes", list}}
                     .dump(2)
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
    std::printf("\n");
  }
  return 0;
}

int run_export(const Common& common, const std::string& directory, const std::string& format) {
  if (format != "mtx")
    throw cmfm::InputError("--format " + format, "is not a supported matrix format",
                           "use --format mtx (MatrixMarket)");
  Progress progress;
  const auto [file, system] = load_and_assemble(common, progress);
  progress.stage("writing " + directory);
  cmfm::export_matrix_market(system, directory);
  progress.stage("done");
  const json files = {"M.mtx",   "D.mtx",   "K.mtx",     "C1.mtx",    "N2.mtx",    "Np.mtx", "M12.mtx",
                      "D12.mtx", "K12.mtx", "C1_12.mtx", "N2_12.mtx", "Np_12.mtx", "R.mtx",  "dofs.csv"};
  if (common.json) {
    std::cout << json{{"model", common.model_path},
                      {"directory", directory},
                      {"dofs", system.size()},
                      {"files", files}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("%s: wrote %zu files (%zu DOFs) to %s\n", common.model_path.c_str(), files.size(),
                system.size(), directory.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cmfm: finite-element models of Coriolis mass-flow meters"};
  app.require_subcommand(1);
  Common common;
  auto add_common = [&](CLI::App* command) {
    command->add_option("MODEL", common.model_path, "model file (YAML, docs/model-format.md)")->required();
    command->add_option("--set", common.settings, "override a parameter: --set NAME=VALUE (repeatable)");
    command->add_flag("--strict", common.strict, "treat warnings about implausible values as errors");
    command->add_flag("--json", common.json, "print one JSON document instead of a table");
  };
  CLI::App* check = app.add_subcommand("check", "validate a model and print a summary");
  add_common(check);
  CLI::App* modes = app.add_subcommand("modes", "undamped modes: frequencies and effective modal masses");
  add_common(modes);
  int count = 10;
  std::optional<double> flow;
  modes->add_option("--count", count, "number of modes")->check(CLI::PositiveNumber);
  modes->add_option("--flow", flow, "mass flow [kg/s] (default: the model's operating point)");
  CLI::App* export_command = app.add_subcommand("export", "write M, D, K, C1, N2, Np and the DOF map");
  add_common(export_command);
  std::string directory, format = "mtx";
  export_command->add_option("--matrices", directory, "output directory")->required();
  export_command->add_option("--format", format, "matrix format (mtx)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int status = app.exit(error);
    return status == 0 ? 0 : kExitBadInput;
  }
  try {
    if (*check)
      return run_check(common);
    if (*modes)
      return run_modes(common, count, flow);
    return run_export(common, directory, format);
  } catch (const cmfm::MechanismError& error) {
    // A mechanism is bad input: point at the first node that moves.
    std::string where = common.model_path;
    if (!error.free_dofs().empty()) {
      try {
        const cmfm::ModelFile file = cmfm::load_model_file(common.model_path, load_options(common));
        const std::string& label = error.free_dofs().front();
        where = file.location_of_node(label.substr(0, label.rfind('.'))).str();
      } catch (const cmfm::Error&) {
      }
    }
    std::fprintf(stderr, "%s: error: %s. %s\n", where.c_str(), error.problem().c_str(), error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::ModelFileError& error) {
    std::fprintf(stderr, "%s: error: %s. %s\n", error.where().c_str(), error.problem().c_str(),
                 error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::InputError& error) {
    // Library errors name an entity ("node 'n3'"): point at the node's definition when known.
    const std::string& entity = error.where();
    std::string where = common.model_path + ":1:1";
    const std::string prefix = "node '";
    if (entity.rfind(prefix, 0) == 0 && entity.back() == '\'') {
      try {
        const cmfm::ModelFile file = cmfm::load_model_file(common.model_path, load_options(common));
        where = file.location_of_node(entity.substr(prefix.size(), entity.size() - prefix.size() - 1)).str();
      } catch (const cmfm::Error&) {
      }
    }
    std::fprintf(stderr, "%s: error: %s%s. %s\n", where.c_str(),
                 entity.empty() ? "" : (entity + ": ").c_str(), error.problem().c_str(), error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::Error& error) {
    std::fprintf(stderr, "%s: numerical failure: %s\n", common.model_path.c_str(), error.what());
    return kExitNumerical;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: numerical failure: out of memory\n", common.model_path.c_str());
    return kExitNumerical;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s: internal error: %s\n", common.model_path.c_str(), error.what());
    return kExitNumerical;
  }
}
