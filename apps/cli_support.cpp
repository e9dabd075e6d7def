#include "cli_support.hpp"

#include <cmath>
#include <cstdlib>

namespace cli {

cmfm::LoadOptions load_options(const Common& common) {
  cmfm::LoadOptions options;
  options.strict = common.strict;
  for (const std::string& setting : common.settings) {
    const auto equals = setting.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw cmfm::InputError("--set " + setting, "expected NAME=VALUE", "write for example --set L=0.05");
    }
    // The value is an expression of the model's parameters, evaluated by the loader where the
    // file defines the parameter (--set L=2*W).
    const std::string value = setting.substr(equals + 1);
    if (value.find_first_not_of(" \t") == std::string::npos)
      throw cmfm::InputError("--set " + setting, "gives no value",
                             "write for example --set L=0.05 or --set L=2*W");
    options.parameter_expressions[setting.substr(0, equals)] = value;
  }
  return options;
}

void print_warnings(const cmfm::ModelFile& file) {
  for (const auto& warning : file.warnings) {
    std::fprintf(stderr, "%s: warning: %s\n", warning.location.str().c_str(), warning.message.c_str());
  }
}

std::pair<cmfm::ModelFile, cmfm::System> load_and_assemble(const Common& common, Progress& progress) {
  progress.stage("loading " + common.model_path);
  cmfm::ModelFile file = cmfm::load_model_file(common.model_path, load_options(common));
  print_warnings(file);
  common.loaded->files = file.files;
  common.loaded->locations = file.locations;
  if (common.fluid_forces == "combined") {
    file.assembly.fluid_forces = cmfm::FluidForceModel::combined;
  } else if (common.fluid_forces == "conventional") {
    file.assembly.fluid_forces = cmfm::FluidForceModel::conventional;
  } else if (!common.fluid_forces.empty()) {
    throw cmfm::InputError("--fluid-forces " + common.fluid_forces, "is not a fluid-force model",
                           "give combined (the default) or conventional (for comparison only)");
  }
  progress.stage("assembling");
  cmfm::System system = cmfm::assemble(file.model, file.assembly, progress.callback());
  return {std::move(file), std::move(system)};
}

int largest_mode_count(const cmfm::System& system) {
  return std::max(0, std::min<int>(kMaxModes, static_cast<int>(system.size()) - 1));
}

std::string mode_bound_reason(const cmfm::System& system) {
  return "the model has " + std::to_string(system.size()) +
         " free DOFs (at most one fewer modes) and the eigensolver handles at most " +
         std::to_string(kMaxModes) + " modes in seconds";
}

void check_at_least(const std::string& option, int value, int smallest, const std::string& fix) {
  if (value < smallest) {
    throw cmfm::InputError(option + " " + std::to_string(value),
                           "must be at least " + std::to_string(smallest), fix);
  }
}

void refuse_duplicates(const std::string& option, const std::string& list,
                       const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (std::find(names.begin() + static_cast<std::ptrdiff_t>(i) + 1, names.end(), names[i]) != names.end())
      throw cmfm::InputError(option + " " + list, "names '" + names[i] + "' twice", "give each name once");
}

void check_at_most(const std::string& option, int value, int largest, const std::string& why) {
  if (value > largest) {
    throw cmfm::InputError(option + " " + std::to_string(value),
                           "is more than this model allows: " + why + "; the largest allowed value is " +
                               std::to_string(largest),
                           "give " + option + " " + std::to_string(largest) + " or less");
  }
}

Reduced reduce_model(const cmfm::System& system, double pressure, const BasisArgs& args, int wanted,
                     Progress& progress) {
  check_at_least(args.modes_option, args.modes, 0, "give a number of modes, or 0 for the default");
  check_at_least("--correction", args.correction.value_or(0), 0, "give a number of modes, or 0 for none");
  const int largest = largest_mode_count(system);
  check_at_most(args.modes_option, args.modes, largest, mode_bound_reason(system));
  cmfm::ModalOptions options;
  options.count = args.modes > 0 ? args.modes : std::min(largest, std::max(20, 2 * wanted));
  if (args.correction) {
    check_at_most("--correction", *args.correction, options.count,
                  "it corrects the first N of the " + std::to_string(options.count) + " basis modes");
  }
  const int corrected = args.correction ? *args.correction : std::min(options.count, wanted + 1);
  options.pressure = pressure;
  options.coriolis_correction = corrected;
  options.coriolis_correction_terms = args.correction_terms;
  progress.stage("solving for " + std::to_string(options.count) + " undamped modes");
  Reduced out;
  out.modes = cmfm::undamped_modes(system, options, progress.callback());
  progress.stage("projecting");
  const Eigen::MatrixXd basis =
      cmfm::coriolis_corrected_basis(system, out.modes, corrected, progress.callback());
  out.corrected_modes = corrected;
  out.correction_vectors = static_cast<int>(basis.cols()) - out.modes.count();
  out.model = cmfm::reduce(system, basis);
  return out;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& matrix) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < matrix.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < matrix.cols(); ++j)
      row.push_back(matrix(i, j));
    rows.push_back(row);
  }
  return rows;
}

std::vector<double> parse_range(const std::string& option, const std::string& text, int max_count) {
  const auto first = text.find(':'), second = first == std::string::npos ? first : text.find(':', first + 1);
  auto number = [&](const std::string& part, bool whole) {
    char* end = nullptr;
    const double value = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(value) || (whole && value != std::floor(value))) {
      throw cmfm::InputError(option + " " + text,
                             "'" + part + "' is not a " + (whole ? "whole number" : "finite number"),
                             "write START:STOP:COUNT, for example " + option + " 0:0.01:21");
    }
    return value;
  };
  if (second == std::string::npos || text.find(':', second + 1) != std::string::npos) {
    throw cmfm::InputError(option + " " + text, "is not START:STOP:COUNT",
                           "write for example " + option + " 0:0.01:21");
  }
  const double start = number(text.substr(0, first), false),
               stop = number(text.substr(first + 1, second - first - 1), false);
  const double count = number(text.substr(second + 1), true);
  if (count < 2 || count > max_count || start == stop) {
    throw cmfm::InputError(option + " " + text,
                           "needs 2 to " + std::to_string(max_count) + " steps between two different values",
                           "write for example " + option + " 0:0.01:21");
  }
  std::vector<double> values(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < values.size(); ++i)
    values[i] = start + (stop - start) * static_cast<double>(i) / (count - 1);
  return values;
}

}  // namespace cli
