// Control-evaluation files (docs/control-format.md): plants, strategies and metrics for
// cmfm-control, with the schema checks and file:line:column errors of the model files.
#include "cmfm/io/evaluation_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "../format.hpp"
#include "../input_file.hpp"
#include "cmfm/control/blocks.hpp"
#include "cmfm/control/state_space_file.hpp"
#include "yaml_reader.hpp"

namespace cmfm {

namespace {

using control::NamedSystem;
using control::TransferFunction;
using detail::Located;

constexpr int kFormatVersion = 1;
// Regular files up to 64 MiB: a device (/dev/zero) or a huge file would read without end.
constexpr std::size_t kMaxInputBytes = 64u << 20;
constexpr double kStandardGravity = 9.80665;   // [m/s^2], for PSDs given in g^2/Hz
constexpr double kMaxGridPoints = 1e5;         // the base frequency grid (before refinement)
constexpr std::size_t kMaxStrategyName = 100;  // characters

struct PlantEntry {
  NamedSystem system;
  std::vector<control::ModalMode> modes;  // for a modal plant (Eq. 5.16 needs them)
};

class EvaluationLoader : private detail::YamlReader {
 public:
  explicit EvaluationLoader(std::map<std::string, std::string> overrides)
      : detail::YamlReader(parameters_, "docs/control-format.md"), overrides_(std::move(overrides)) {}

  EvaluationFile load(const std::string& path) {
    return parse(detail::read_input_text(path, kMaxInputBytes, "the file"), path);
  }

  // `path` names the text in messages; relative paths in it are relative to its folder.
  EvaluationFile parse(const std::string& source, const std::string& path) {
    result_.file = path;
    folder_ = std::filesystem::path(path).parent_path();
    const YAML::Node root = detail::load_one_document(
        detail::with_newlines(source), path, "start it with 'cmfm_control: 1' (see docs/control-format.md)");
    const Located doc{root, path};
    if (!root.IsMap())
      fail(doc, "the evaluation file is not a mapping of keys",
           "start it with 'cmfm_control: 1' (see docs/control-format.md)");
    check_keys(doc, "the evaluation file",
               {"cmfm_control", "title", "parameters", "actuation_hz", "plants", "strategies",
                "transmissibility", "region_of_interest_hz", "frequency_range_hz", "points_per_decade",
                "error", "noise", "singular_value", "thesis"},
               {"cmfm_control", "plants", "strategies", "transmissibility", "region_of_interest_hz"});
    const int version = whole_number(child(doc, "cmfm_control"), "cmfm_control", 1, 1000);
    if (version != kFormatVersion)
      fail(child(doc, "cmfm_control"), "format version " + std::to_string(version) + " is not supported",
           "write 'cmfm_control: 1'");
    control::EvaluationSpec& spec = result_.spec;
    if (has(doc, "title"))
      spec.title = text(child(doc, "title"), "title");
    if (has(doc, "parameters"))
      read_parameters(child(doc, "parameters"));
    for (const auto& entry : overrides_) {
      if (!parameters_.count(entry.first)) {
        std::vector<std::string> known;
        for (const auto& parameter : parameters_)
          known.push_back(parameter.first);
        throw InputError(
            "--set " + entry.first + "=" + entry.second, "the file has no parameter '" + entry.first + "'",
            known.empty() ? "the file defines no parameters" : detail::choose_from(entry.first, known));
      }
    }
    if (has(doc, "actuation_hz"))
      default_actuation_ = positive(child(doc, "actuation_hz"), "actuation_hz");
    read_plants(child(doc, "plants"));

    const Located transmissibility = child(doc, "transmissibility");
    check_keys(transmissibility, "transmissibility", {"input", "output"}, {"input", "output"});
    spec.input = text(child(transmissibility, "input"), "transmissibility input");
    spec.output = text(child(transmissibility, "output"), "transmissibility output");
    const auto roi = pair(child(doc, "region_of_interest_hz"), "region_of_interest_hz");
    spec.roi_low_hz = roi.first;
    spec.roi_high_hz = roi.second;
    if (has(doc, "frequency_range_hz")) {
      const auto range = pair(child(doc, "frequency_range_hz"), "frequency_range_hz");
      spec.min_frequency_hz = range.first;
      spec.max_frequency_hz = range.second;
    }
    if (has(doc, "points_per_decade")) {
      spec.points_per_decade = whole_number(child(doc, "points_per_decade"), "points_per_decade", 10, 100000);
      // The grid's size bounds the work (a frequency response per point and strategy): 1e5 base
      // points evaluate within seconds on the 600-state plants, 1.2e6 (12 decades at 1e5) took a
      // minute.
      const double decades = std::log10(spec.max_frequency_hz / spec.min_frequency_hz);
      if (decades * spec.points_per_decade > kMaxGridPoints) {
        fail(child(doc, "points_per_decade"),
             "the grid would have " + detail::format_number(decades * spec.points_per_decade, 3) +
                 " points (" + detail::format_number(decades, 3) + " decades), more than " +
                 detail::format_number(kMaxGridPoints, 3),
             "give fewer points_per_decade or a narrower frequency_range_hz");
      }
    }
    if (spec.max_frequency_hz > 1e12 * spec.min_frequency_hz)
      fail(child(doc, "frequency_range_hz"), "the frequency range spans more than 12 decades",
           "give a range of a few decades around the actuation frequency");
    if (!(spec.roi_low_hz >= spec.min_frequency_hz && spec.roi_high_hz <= spec.max_frequency_hz))
      fail(child(doc, "region_of_interest_hz"), "the region of interest lies outside the frequency range",
           "widen frequency_range_hz or move the region");

    read_strategies(child(doc, "strategies"));
    if (has(doc, "error"))
      read_error(child(doc, "error"));
    if (has(doc, "noise"))
      read_noise(child(doc, "noise"));
    if (has(doc, "singular_value")) {
      const Located singular = child(doc, "singular_value");
      check_keys(singular, "singular_value", {"inputs", "outputs"}, {"inputs", "outputs"});
      spec.singular_value_inputs = names(child(singular, "inputs"), "singular_value inputs");
      spec.singular_value_outputs = names(child(singular, "outputs"), "singular_value outputs");
    }
    if (has(doc, "thesis"))
      read_printed(child(doc, "thesis"));
    check_signals();
    return result_;
  }

 private:
  std::map<std::string, double> parameters_;
  std::map<std::string, std::string> overrides_;  // --set NAME=EXPRESSION
  EvaluationFile result_;
  std::filesystem::path folder_;
  std::optional<double> default_actuation_;
  std::map<std::string, PlantEntry> plants_;
  std::map<std::string, Located> strategy_nodes_;
  std::map<std::string, std::pair<std::string, int>> strategy_slugs_;  // slug -> name and line

  std::string resolve(const std::string& relative) const {
    const std::filesystem::path path(relative);
    return (path.is_absolute() ? path : folder_ / path).string();
  }

  std::pair<double, double> pair(const Located& value, const std::string& what) const {
    if (!value.node.IsSequence() || value.node.size() != 2)
      fail(value, what + " must be a list of two numbers", "write it as [low, high] in Hz");
    const double low = positive({value.node[0], value.file}, what + " low");
    const double high = positive({value.node[1], value.file}, what + " high");
    if (!(high > low))
      fail(value, what + " must be [low, high] with low < high", "swap or correct the two values");
    return {low, high};
  }

  std::vector<std::string> names(const Located& value, const std::string& what) const {
    require_sequence(value, what);
    std::vector<std::string> out;
    for (const auto& item : value.node)
      out.push_back(text({item, value.file}, what));
    return out;
  }

  // A frequency that may be 'actuation' (the strategy's actuation frequency).
  double frequency(const Located& value, const std::string& what, double actuation_hz) const {
    if (value.node.IsScalar() && value.node.Scalar() == "actuation")
      return actuation_hz;
    return positive(value, what);
  }

  void read_parameters(const Located& value) {
    require_map(value, "parameters");
    for (const auto& entry : value.node) {
      const std::string name = entry.first.Scalar();
      if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') ||
          !std::all_of(name.begin(), name.end(),
                       [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }) ||
          name == "pi")
        fail({entry.first, value.file}, "'" + name + "' is not a valid parameter name",
             "use letters, digits and _, starting with a letter or _ (not 'pi')");
      if (parameters_.count(name))
        fail({entry.first, value.file}, "the parameter '" + name + "' is defined twice", "keep one of them");
      const auto given = overrides_.find(name);
      parameters_[name] = given != overrides_.end()
                              ? override_value(name, given->second)
                              : number({entry.second, value.file}, "parameter '" + name + "'");
    }
  }

  // A --set expression, read where the file's value would be: it may use the parameters above
  // this one, as the file's own value may. Its errors name the option (it has no file position).
  double override_value(const std::string& name, const std::string& expression) const {
    try {
      return number({YAML::Node(expression), "--set"}, "parameter '" + name + "'");
    } catch (const InputFileError& error) {
      throw InputError("--set " + name + "=" + expression, error.problem(), error.fix());
    }
  }

  // ---- plants ------------------------------------------------------------------------------
  void read_plants(const Located& value) {
    require_map(value, "plants");
    for (const auto& entry : value.node) {
      const std::string name = entry.first.Scalar();
      const Located plant{entry.second, value.file};
      const std::string what = "plant '" + name + "'";
      check_keys(plant, what, {"lumped", "modal", "state_space", "rename"});
      const int kinds = has(plant, "lumped") + has(plant, "modal") + has(plant, "state_space");
      if (kinds != 1)
        fail(plant, what + " must be exactly one of lumped, modal or state_space", "keep one of them");
      PlantEntry entry_out;
      if (has(plant, "lumped"))
        entry_out.system = lumped(child(plant, "lumped"), what);
      else if (has(plant, "modal"))
        entry_out = modal(child(plant, "modal"), what);
      else
        entry_out.system = state_space(child(plant, "state_space"), what);
      if (has(plant, "rename"))
        rename(child(plant, "rename"), what, entry_out.system);
      at(plant, [&] { control::validate(entry_out.system, what); });
      plants_.emplace(name, entry_out);
    }
    if (plants_.empty())
      fail(value, "there are no plants", "define at least one plant");
  }

  NamedSystem lumped(const Located& value, const std::string& what) {
    check_keys(value, what, {"bodies", "springs", "forces", "outputs", "floor_input"},
               {"bodies", "springs", "outputs"});
    control::LumpedModel model;
    const Located bodies = child(value, "bodies");
    require_map(bodies, what + " bodies");
    for (const auto& body : bodies.node)
      model.bodies.push_back(
          {body.first.Scalar(), positive({body.second, value.file}, "mass of " + body.first.Scalar())});
    const Located springs = child(value, "springs");
    require_sequence(springs, what + " springs");
    for (const auto& item : springs.node) {
      const Located spring{item, value.file};
      check_keys(spring, what + " spring", {"between", "stiffness", "damping"}, {"between", "stiffness"});
      const Located between = child(spring, "between");
      if (!between.node.IsSequence() || between.node.size() != 2)
        fail(between, "between must name two bodies", "write [floor, casing] or [casing, tube]");
      model.springs.push_back(
          {text({between.node[0], value.file}, "body"), text({between.node[1], value.file}, "body"),
           positive(child(spring, "stiffness"), "stiffness [N/m]", true),
           has(spring, "damping") ? positive(child(spring, "damping"), "damping [N s/m]", true) : 0.0});
    }
    if (has(value, "forces")) {
      const Located forces = child(value, "forces");
      require_map(forces, what + " forces");
      for (const auto& item : forces.node) {
        const Located force{item.second, value.file};
        const std::string name = item.first.Scalar();
        check_keys(force, "force '" + name + "'", {"on", "reaction", "actuator_pole_hz"}, {"on"});
        control::LumpedForce out{name, text(child(force, "on"), "body"), "", std::nullopt};
        if (has(force, "reaction"))
          out.reaction = text(child(force, "reaction"), "reaction body");
        if (has(force, "actuator_pole_hz"))
          out.actuator_pole_hz = positive(child(force, "actuator_pole_hz"), "actuator_pole_hz");
        model.forces.push_back(out);
      }
    }
    const Located outputs = child(value, "outputs");
    require_map(outputs, what + " outputs");
    for (const auto& item : outputs.node) {
      const Located output{item.second, value.file};
      const std::string name = item.first.Scalar();
      check_keys(output, "output '" + name + "'", {"acceleration", "displacement"});
      if (has(output, "acceleration")) {
        model.outputs.push_back({control::LumpedOutput::Kind::acceleration, name,
                                 text(child(output, "acceleration"), "body"), ""});
      } else if (has(output, "displacement")) {
        const Located pair_node = child(output, "displacement");
        if (!pair_node.node.IsSequence() || pair_node.node.size() != 2)
          fail(pair_node, "displacement must name two bodies", "write [tube, casing]: y_tube - y_casing");
        model.outputs.push_back({control::LumpedOutput::Kind::displacement, name,
                                 text({pair_node.node[0], value.file}, "body"),
                                 text({pair_node.node[1], value.file}, "body")});
      } else {
        fail(output, "output '" + name + "' is neither an acceleration nor a displacement",
             "write {acceleration: body} or {displacement: [body, reference]}");
      }
    }
    if (has(value, "floor_input"))
      model.floor_input = text(child(value, "floor_input"), "floor_input");
    return at(value, [&] { return control::build_lumped_plant(model); });
  }

  PlantEntry modal(const Located& value, const std::string& what) {
    check_keys(value, what, {"input", "output", "modes"}, {"input", "output", "modes"});
    PlantEntry out;
    const Located modes = child(value, "modes");
    require_sequence(modes, what + " modes");
    for (const auto& item : modes.node) {
      const Located mode{item, value.file};
      check_keys(mode, what + " mode", {"frequency_hz", "gain", "q"}, {"frequency_hz", "gain", "q"});
      out.modes.push_back({positive(child(mode, "frequency_hz"), "frequency_hz"),
                           number(child(mode, "gain"), "gain"), positive(child(mode, "q"), "q")});
    }
    out.system = at(value, [&] {
      return control::build_modal_plant(out.modes, text(child(value, "input"), "input"),
                                        text(child(value, "output"), "output"));
    });
    return out;
  }

  NamedSystem state_space(const Located& value, const std::string& what) {
    const std::string path = resolve(text(value, what + " state_space file"));
    try {
      return control::read_state_space(path).system;
    } catch (const InputError& error) {
      fail(value, "cannot use the state-space file: " + error.where() + ": " + error.problem(), error.fix());
    }
  }

  void rename(const Located& value, const std::string& what, NamedSystem& system) const {
    require_map(value, what + " rename");
    for (const auto& entry : value.node) {
      const std::string from = entry.first.Scalar(), to = text({entry.second, value.file}, "new name");
      bool found = false;
      for (auto* list : {&system.input_names, &system.output_names}) {
        for (auto& name : *list) {
          if (name == from) {
            name = to;
            found = true;
          }
        }
      }
      if (!found) {
        std::vector<std::string> all = system.input_names;
        all.insert(all.end(), system.output_names.begin(), system.output_names.end());
        fail({entry.first, value.file}, what + " has no signal '" + from + "'",
             detail::choose_from(from, all));
      }
    }
  }

  // ---- controllers -------------------------------------------------------------------------
  TransferFunction block(const Located& value, double actuation_hz, const std::string& strategy) {
    if (!value.node.IsMap() || value.node.size() != 1)
      fail(value, "a controller block is one 'kind: parameters' entry",
           "write e.g. '- high_pass: {frequency_hz: 1, damping_ratio: 0.7}'");
    const std::string kind = value.node.begin()->first.Scalar();
    const Located p{value.node.begin()->second, value.file};
    const std::string what = "block '" + kind + "'";
    auto f = [&](const std::string& key) { return frequency(child(p, key), what + " " + key, actuation_hz); };
    auto x = [&](const std::string& key) { return number(child(p, key), what + " " + key); };
    auto derive = [&](const std::string& name, double v, const std::string& unit, const std::string& source) {
      result_.derived.push_back({strategy, name, v, unit, source});
    };
    return at(p, [&]() -> TransferFunction {
      if (kind == "gain") {
        return TransferFunction({number(p, "gain")}, {1.0});
      } else if (kind == "transfer_function") {
        check_keys(p, what, {"numerator", "denominator"}, {"numerator", "denominator"});
        return TransferFunction(coefficients(child(p, "numerator")), coefficients(child(p, "denominator")));
      } else if (kind == "virtual_mass_skyhook") {
        check_keys(p, what, {"mass", "suspension_hz", "new_hz", "damping_ratio"},
                   {"mass", "suspension_hz", "new_hz", "damping_ratio"});
        const auto gains =
            control::virtual_mass_skyhook(x("mass"), f("suspension_hz"), f("new_hz"), x("damping_ratio"));
        derive("Ka", gains.added_mass, "kg", "Eq. 3.15 / 4.8");
        derive("Kv", gains.skyhook_damping, "N s/m", "Eq. 3.16 / 4.8");
        return control::pi_acceleration_feedback(gains);
      } else if (kind == "added_mass") {
        // Eq. 5.11-5.13: Ca1 = -ka, ka = m (f_passive^2 / f_active^2 - 1).
        check_keys(p, what, {"mass", "from_hz", "to_hz"}, {"mass", "from_hz", "to_hz"});
        const double ka = x("mass") * (std::pow(f("from_hz") / f("to_hz"), 2) - 1.0);
        derive("ka", ka, "kg", "Eq. 5.13");
        return TransferFunction({-ka}, {1.0});
      } else if (kind == "skyhook") {
        check_keys(p, what, {"damping", "high_pass_hz", "high_pass_damping_ratio"},
                   {"damping", "high_pass_hz", "high_pass_damping_ratio"});
        return control::skyhook_feedback(
            x("damping"), control::second_order_high_pass(f("high_pass_hz"), x("high_pass_damping_ratio")));
      } else if (kind == "high_pass" || kind == "low_pass") {
        check_keys(p, what, {"frequency_hz", "damping_ratio"}, {"frequency_hz", "damping_ratio"});
        return kind == "high_pass" ? control::second_order_high_pass(f("frequency_hz"), x("damping_ratio"))
                                   : control::second_order_low_pass(f("frequency_hz"), x("damping_ratio"));
      } else if (kind == "first_order_low_pass") {
        check_keys(p, what, {"frequency_hz"}, {"frequency_hz"});
        return control::first_order_low_pass(f("frequency_hz"));
      } else if (kind == "zero") {
        check_keys(p, what, {"frequency_hz"}, {"frequency_hz"});
        return control::zero_block(f("frequency_hz"));
      } else if (kind == "lead_lag") {
        check_keys(p, what, {"zero_hz", "pole_hz"}, {"zero_hz", "pole_hz"});
        return control::lead_lag(f("zero_hz"), f("pole_hz"));
      } else if (kind == "notch") {
        return notch(p, what, actuation_hz);
      } else if (kind == "coriolis_damping") {
        check_keys(p, what, {"gain", "frequency_hz", "damping_ratio", "notch"},
                   {"gain", "frequency_hz", "damping_ratio", "notch"});
        return control::coriolis_mode_damping(x("gain"), f("frequency_hz"), x("damping_ratio"),
                                              notch(child(p, "notch"), what + " notch", actuation_hz));
      } else if (kind == "cms_position_feedback") {
        check_keys(p, what, {"gain", "coriolis_hz", "actuation_hz"}, {"gain", "coriolis_hz", "actuation_hz"});
        return control::cms_position_feedback(x("gain"), f("coriolis_hz"), f("actuation_hz"));
      } else if (kind == "bessel_low_pass") {
        check_keys(p, what, {"order", "cutoff_hz"}, {"order", "cutoff_hz"});
        return control::bessel_low_pass(static_cast<int>(x("order")), f("cutoff_hz"));
      }
      const std::vector<std::string> kinds{
          "gain",      "transfer_function", "virtual_mass_skyhook",  "added_mass",     "skyhook",
          "high_pass", "low_pass",          "first_order_low_pass",  "zero",           "lead_lag",
          "notch",     "coriolis_damping",  "cms_position_feedback", "bessel_low_pass"};
      fail(value, "unknown controller block '" + kind + "'", detail::choose_from(kind, kinds));
    });
  }

  TransferFunction notch(const Located& p, const std::string& what, double actuation_hz) const {
    check_keys(p, what, {"frequency_hz", "zeta_zero", "zeta_pole"}, {"frequency_hz"});
    const double f = frequency(child(p, "frequency_hz"), what + " frequency_hz", actuation_hz);
    const double zeta_zero =
        has(p, "zeta_zero") ? positive(child(p, "zeta_zero"), what + " zeta_zero", true) : 5e-5;
    const double zeta_pole =
        has(p, "zeta_pole") ? positive(child(p, "zeta_pole"), what + " zeta_pole") : 0.05;
    return control::notch(f, zeta_zero, zeta_pole);
  }

  std::vector<double> coefficients(const Located& value) const {
    require_sequence(value, "coefficients");
    std::vector<double> out;
    for (const auto& item : value.node)
      out.push_back(number({item, value.file}, "coefficient"));
    return out;
  }

  control::StateSpaceModel controller(const Located& value, double actuation_hz,
                                      const std::string& strategy) {
    require_sequence(value, "controller");
    if (value.node.size() == 0)
      fail(value, "the controller has no blocks", "list its blocks, e.g. '- gain: 1'");
    TransferFunction total({1.0}, {1.0});
    for (const auto& item : value.node) {
      const TransferFunction next = block({item, value.file}, actuation_hz, strategy);
      total = at({item, value.file}, [&] { return control::product(total, next); });
    }
    return at(value, [&] { return control::to_state_space(total); });
  }

  // ---- strategies --------------------------------------------------------------------------
  void read_strategies(const Located& value) {
    require_sequence(value, "strategies");
    if (value.node.size() == 0)
      fail(value, "there are no strategies", "list at least one strategy");
    for (const auto& item : value.node) {
      const Located node{item, value.file};
      check_keys(node, "strategy",
                 {"name", "plant", "carried_by", "actuation_hz", "region_of_interest_hz", "reference",
                  "compliant_mount", "feedback", "feedforward"},
                 {"name", "plant"});
      control::StrategySpec strategy;
      strategy.name = text(child(node, "name"), "strategy name");
      const std::string what = "strategy '" + strategy.name + "'";
      // The name labels the report's rows and names the curves' files (transmissibility_NAME.csv:
      // a file name holds at most 255 bytes).
      if (strategy.name.empty() || strategy.name.size() > kMaxStrategyName) {
        fail(child(node, "name"),
             "a strategy name must have 1 to " + std::to_string(kMaxStrategyName) + " characters, not " +
                 std::to_string(strategy.name.size()),
             "give the strategy a short name");
      }
      if (!strategy_nodes_.emplace(strategy.name, node).second)
        fail(child(node, "name"), what + " is defined twice", "give every strategy its own name");
      // --csv and --plot name each curve's file after the strategy: names that differ only in case or
      // punctuation would write one file and lose a curve.
      const std::string file_name = strategy_slug(strategy.name);
      if (const auto first = strategy_slugs_.find(file_name); first != strategy_slugs_.end()) {
        fail(child(node, "name"),
             what + " has the same file name '" + file_name + "' for its curves as strategy '" +
                 first->second.first + "' (line " + std::to_string(first->second.second) + ")",
             "rename one: the names must differ in more than the case of letters or in the characters "
             "other than letters and digits");
      }
      strategy_slugs_.emplace(file_name, std::pair{strategy.name, where(child(node, "name")).line});
      result_.strategy_locations.push_back(where(node));
      result_.feedback_locations.emplace_back();
      result_.feedforward_locations.emplace_back();
      const Located plant_node = child(node, "plant");
      const std::string plant_name = text(plant_node, "plant name");
      const auto plant = plants_.find(plant_name);
      if (plant == plants_.end()) {
        std::vector<std::string> known;
        for (const auto& entry : plants_)
          known.push_back(entry.first);
        fail(plant_node, "there is no plant '" + plant_name + "'", detail::choose_from(plant_name, known));
      }
      strategy.plant = plant->second.system;
      if (has(node, "actuation_hz"))
        strategy.actuation_hz = positive(child(node, "actuation_hz"), "actuation_hz");
      else if (default_actuation_)
        strategy.actuation_hz = *default_actuation_;
      else
        fail(node, what + " has no actuation frequency",
             "give actuation_hz in the strategy or at the top level");
      if (has(node, "reference"))
        strategy.reference = text(child(node, "reference"), "reference strategy");
      if (has(node, "region_of_interest_hz")) {
        const auto roi = pair(child(node, "region_of_interest_hz"), "region_of_interest_hz");
        strategy.roi_low_hz = roi.first;
        strategy.roi_high_hz = roi.second;
      }
      if (has(node, "compliant_mount")) {
        // The mount goes on the meter before the meter goes on a carrier.
        read_mount(child(node, "compliant_mount"), what, plant->second, strategy);
        strategy.plant = control::add_compliant_sensor_mount(
            strategy.plant, *strategy.mount, strategy.mount_casing_input, strategy.mount_sensor_output);
        strategy.mount.reset();
      }
      if (has(node, "carried_by")) {
        // The meter on a platform (Fig. 3.3-3.4): the platform's output drives the meter's casing input.
        const Located carrier = child(node, "carried_by");
        check_keys(carrier, what + " carried_by", {"plant", "output", "input"}, {"plant", "output", "input"});
        const std::string carrier_name = text(child(carrier, "plant"), "carrier plant");
        const auto found = plants_.find(carrier_name);
        if (found == plants_.end())
          fail(child(carrier, "plant"), "there is no plant '" + carrier_name + "'", "name one of the plants");
        strategy.plant = at(carrier, [&] {
          return control::carry(found->second.system, text(child(carrier, "output"), "output"),
                                strategy.plant, text(child(carrier, "input"), "input"));
        });
      }

      if (has(node, "feedback")) {
        const Located loops = child(node, "feedback");
        require_sequence(loops, what + " feedback");
        for (const auto& loop_item : loops.node) {
          const Located loop{loop_item, value.file};
          check_keys(loop, what + " feedback loop", {"label", "measure", "actuate", "noise", "controller"},
                     {"measure", "actuate", "controller"});
          control::FeedbackLoopSpec spec;
          spec.measured = text(child(loop, "measure"), "measured output");
          spec.actuated = text(child(loop, "actuate"), "actuated input");
          spec.label = has(loop, "label") ? text(child(loop, "label"), "label")
                                          : spec.measured + " -> " + spec.actuated;
          if (has(loop, "noise"))
            spec.noise = text(child(loop, "noise"), "noise input");
          spec.controller = controller(child(loop, "controller"), strategy.actuation_hz, strategy.name);
          strategy.loops.push_back(spec);
          result_.feedback_locations.back().push_back(where(loop));
        }
      }
      if (has(node, "feedforward")) {
        const Located paths = child(node, "feedforward");
        require_sequence(paths, what + " feedforward");
        for (const auto& path_item : paths.node) {
          strategy.feedforward.push_back(feedforward({path_item, value.file}, what, strategy.actuation_hz));
          result_.feedforward_locations.back().push_back(where({path_item, value.file}));
        }
      }
      result_.spec.strategies.push_back(strategy);
    }
    // A reference may come later in the list: checked once all are read.
    for (const auto& strategy : result_.spec.strategies) {
      if (!strategy.reference.empty() && strategy.reference != control::unity_reference &&
          !strategy_nodes_.count(strategy.reference)) {
        const Located node = strategy_nodes_.at(strategy.name);
        std::vector<std::string> known;
        for (const auto& entry : strategy_nodes_)
          known.push_back(entry.first);
        fail(child(node, "reference"), "there is no strategy '" + strategy.reference + "'",
             detail::choose_from(strategy.reference, known));
      }
    }
  }

  void read_mount(const Located& value, const std::string& what, const PlantEntry& plant,
                  control::StrategySpec& strategy) {
    check_keys(value, what + " compliant_mount",
               {"mass", "frequency_hz", "damping_ratio", "casing_input", "sensor", "force", "acceleration"},
               {"frequency_hz", "damping_ratio", "casing_input", "sensor"});
    control::CompliantSensorMount mount;
    if (has(value, "mass"))
      mount.mass = positive(child(value, "mass"), "mass");
    const Located f = child(value, "frequency_hz");
    if (f.node.IsScalar() && f.node.Scalar() == "optimal") {
      // Eq. 5.16 for two modes; the same condition on the plant's own T(i w_act) otherwise.
      const std::string casing = text(child(value, "casing_input"), "casing_input");
      const std::string sensor = text(child(value, "sensor"), "sensor");
      const auto optimum =
          plant.modes.size() == 2
              ? control::optimal_cms_frequency_hz(plant.modes[0], plant.modes[1], strategy.actuation_hz)
              : at(value, [&] {
                  return control::optimal_cms_frequency_hz(plant.system, casing, sensor,
                                                           strategy.actuation_hz);
                });
      if (!optimum)
        fail(f, "no CMS frequency puts the zero of the transmissibility at the actuation frequency",
             "give the frequency in Hz");
      mount.frequency_hz = *optimum;
      result_.derived.push_back({strategy.name, "f_CMS", *optimum, "Hz",
                                 plant.modes.size() == 2 ? "Eq. 5.16" : "Eq. 5.16 (from T)"});
    } else {
      mount.frequency_hz = positive(f, "frequency_hz");
    }
    mount.damping_ratio = positive(child(value, "damping_ratio"), "damping_ratio", true);
    if (has(value, "force"))
      mount.force = text(child(value, "force"), "force");
    if (has(value, "acceleration"))
      mount.acceleration = text(child(value, "acceleration"), "acceleration");
    strategy.mount_casing_input = text(child(value, "casing_input"), "casing_input");
    strategy.mount_sensor_output = text(child(value, "sensor"), "sensor");
    strategy.mount = mount;
    // Check the names now, so that a wrong one points here.
    at(value, [&] {
      control::add_compliant_sensor_mount(strategy.plant, mount, strategy.mount_casing_input,
                                          strategy.mount_sensor_output);
    });
  }

  control::FeedforwardSpec feedforward(const Located& value, const std::string& what, double actuation_hz) {
    check_keys(value, what + " feedforward",
               {"label", "reference", "actuate", "noise", "ideal", "iir", "fxlms"}, {"reference", "actuate"});
    control::FeedforwardSpec path;
    path.reference = text(child(value, "reference"), "reference input");
    path.actuated = text(child(value, "actuate"), "actuated input");
    path.label =
        has(value, "label") ? text(child(value, "label"), "label") : path.reference + " -> " + path.actuated;
    if (has(value, "noise"))
      path.noise = text(child(value, "noise"), "noise input");
    // Eq. 4.9 / 4.10: CFF = -(d s + k) (s + w_ind) / (w_ind s^2) = [-k, -(d + k / w_ind), -d / w_ind] [1/s^2;
    // 1/s; 1].
    std::optional<std::array<double, 3>> ideal;
    if (has(value, "ideal")) {
      const Located p = child(value, "ideal");
      check_keys(p, "ideal feed-forward", {"stiffness", "damping", "actuator_pole_hz"},
                 {"stiffness", "damping", "actuator_pole_hz"});
      const double k = positive(child(p, "stiffness"), "stiffness", true),
                   d = positive(child(p, "damping"), "damping", true);
      const double w_ind = 2 * M_PI * positive(child(p, "actuator_pole_hz"), "actuator_pole_hz");
      ideal = std::array<double, 3>{-k, -(d + k / w_ind), -d / w_ind};
    }
    if (!has(value, "iir")) {
      if (!ideal)
        fail(value, what + ": the feed-forward has neither 'ideal' nor 'iir'", "give one of them");
      if (has(value, "fxlms"))
        fail(child(value, "fxlms"), "FxLMS adapts the weights of an 'iir' basis", "add iir: {...}");
      path.continuous = at(value, [&] {
        return control::to_state_space(
            TransferFunction({(*ideal)[2], (*ideal)[1], (*ideal)[0]}, {1.0, 0.0, 0.0}));
      });
      return path;
    }
    const Located iir = child(value, "iir");
    check_keys(iir, "iir", {"basis", "sample_rate_hz", "alpha_hz", "scale_hz", "weights"},
               {"basis", "sample_rate_hz", "scale_hz"});
    const double sample_time = 1.0 / positive(child(iir, "sample_rate_hz"), "sample_rate_hz");
    const double scale_hz = frequency(child(iir, "scale_hz"), "scale_hz", actuation_hz);
    const std::string basis = text(child(iir, "basis"), "basis");
    if (basis == "tame_integrators") {
      const double alpha = has(iir, "alpha_hz") ? positive(child(iir, "alpha_hz"), "alpha_hz") : 10.0;
      path.basis = at(iir, [&] { return control::tame_integrator_basis(sample_time, alpha, scale_hz); });
    } else if (basis == "z_disturbance") {
      const double alpha = has(iir, "alpha_hz") ? positive(child(iir, "alpha_hz"), "alpha_hz") : 500.0;
      path.basis = at(iir, [&] { return control::z_disturbance_basis(sample_time, alpha, scale_hz); });
    } else {
      fail(child(iir, "basis"), "unknown basis '" + basis + "'",
           "use tame_integrators (Eq. 4.17) or z_disturbance (Eq. 4.30)");
    }
    path.weights.assign(path.basis.size(), 0.0);
    if (has(iir, "weights")) {
      const Located weights = child(iir, "weights");
      if (weights.node.IsScalar() && weights.node.Scalar() == "ideal") {
        if (!ideal || basis != "tame_integrators")
          fail(weights, "'ideal' weights need the 'ideal' parameters and the tame_integrators basis",
               "add ideal: {stiffness, damping, actuator_pole_hz} or list the weights");
        // The basis is scaled by w_x^2 and w_x (Eq. 4.17): divide the ideal weights of Eq. 4.10 by them.
        const double wx = 2 * M_PI * scale_hz;
        path.weights = {(*ideal)[0] / (wx * wx), (*ideal)[1] / wx, (*ideal)[2]};
      } else {
        const std::vector<double> given = coefficients(weights);
        if (given.size() != path.basis.size())
          fail(weights,
               "the basis has " + std::to_string(path.basis.size()) + " filters but " +
                   std::to_string(given.size()) + " weights are given",
               "give one weight per basis filter");
        path.weights = given;
      }
    }
    if (has(value, "fxlms")) {
      const Located p = child(value, "fxlms");
      check_keys(p, "fxlms",
                 {"error", "step_size", "regularisation", "band_hz", "band_order", "duration_s",
                  "secondary_gain", "disturbance", "seed"},
                 {"error", "band_hz", "duration_s", "disturbance"});
      control::FxlmsRun run;
      run.error = text(child(p, "error"), "error output");
      if (has(p, "step_size"))
        run.step_size = positive(child(p, "step_size"), "step_size");
      if (has(p, "regularisation"))
        run.regularisation = positive(child(p, "regularisation"), "regularisation");
      const auto band = pair(child(p, "band_hz"), "band_hz");
      run.band_low_hz = band.first;
      run.band_high_hz = band.second;
      if (has(p, "band_order"))
        run.band_order = whole_number(child(p, "band_order"), "band_order", 1, 1000);
      run.duration_s = positive(child(p, "duration_s"), "duration_s");
      // The simulation keeps its histories (about 55 bytes per sample) and runs at a few hundred ns
      // per sample: 1e7 samples (1000 s at 10 kHz, ten times the thesis' settling) stay within a
      // few seconds and 1 GB; 1e8 needed 5.5 GB.
      if (run.duration_s / sample_time > 1e7)
        fail(child(p, "duration_s"), "the FxLMS run would simulate more than 1e7 samples",
             "give a shorter duration_s (the thesis' weights settle within about 100 s)");
      if (has(p, "secondary_gain"))
        run.secondary_gain = number(child(p, "secondary_gain"), "secondary_gain");
      const Located disturbance = child(p, "disturbance");
      check_keys(disturbance, "fxlms disturbance", {"level", "from_hz", "to_hz", "unit"},
                 {"level", "from_hz", "to_hz"});
      double scale = 1.0;
      if (has(disturbance, "unit")) {
        const std::string unit = text(child(disturbance, "unit"), "unit");
        if (unit == "g^2/Hz")
          scale = kStandardGravity * kStandardGravity;
        else if (unit != "(m/s^2)^2/Hz")
          fail(child(disturbance, "unit"), "unknown PSD unit '" + unit + "'", "use (m/s^2)^2/Hz or g^2/Hz");
      }
      run.disturbance_level = scale * positive(child(disturbance, "level"), "level");
      run.disturbance_low_hz = positive(child(disturbance, "from_hz"), "from_hz");
      run.disturbance_high_hz = positive(child(disturbance, "to_hz"), "to_hz");
      if (has(p, "seed"))
        run.seed = static_cast<unsigned>(positive(child(p, "seed"), "seed"));
      path.adapt = run;
    }
    return path;
  }

  // ---- metrics -----------------------------------------------------------------------------
  control::AccelerationPsd spectrum(const Located& value) {
    check_keys(value, "spectrum", {"flat", "criterion", "csv", "unit"});
    double scale = 1.0;
    if (has(value, "unit")) {
      const std::string unit = text(child(value, "unit"), "unit");
      if (unit == "g^2/Hz")
        scale = kStandardGravity * kStandardGravity;
      else if (unit != "(m/s^2)^2/Hz")
        fail(child(value, "unit"), "unknown PSD unit '" + unit + "'", "use (m/s^2)^2/Hz or g^2/Hz");
    }
    const int kinds = has(value, "flat") + has(value, "criterion") + has(value, "csv");
    if (kinds != 1)
      fail(value, "a spectrum is exactly one of flat, criterion or csv", "keep one of them");
    control::AccelerationPsd psd = [&] {
      if (has(value, "flat")) {
        const Located flat = child(value, "flat");
        check_keys(flat, "flat spectrum", {"level", "from_hz", "to_hz"}, {"level", "from_hz", "to_hz"});
        return at(flat, [&] {
          return control::flat_psd(positive(child(flat, "level"), "level"),
                                   positive(child(flat, "from_hz"), "from_hz"),
                                   positive(child(flat, "to_hz"), "to_hz"));
        });
      }
      if (has(value, "criterion"))
        return at(value,
                  [&] { return control::vibration_criterion(text(child(value, "criterion"), "criterion")); });
      const std::string path = resolve(text(child(value, "csv"), "csv file"));
      return at(child(value, "csv"), [&] { return control::read_psd_csv(path); });
    }();
    if (scale == 1.0)
      return psd;
    std::vector<double> scaled = psd.psd();
    for (double& v : scaled)
      v *= scale;
    return control::AccelerationPsd(psd.name(), psd.frequencies_hz(), scaled);
  }

  void read_error(const Located& value) {
    check_keys(value, "error",
               {"spectrum", "demodulation", "actuation_amplitude_m", "flow_sensitivity_s_per_kg_s"},
               {"spectrum", "demodulation"});
    const control::AccelerationPsd psd = spectrum(child(value, "spectrum"));
    const Located demodulation = child(value, "demodulation");
    check_keys(demodulation, "demodulation", {"cutoff_hz", "bessel_order"}, {"cutoff_hz"});
    const double cutoff = positive(child(demodulation, "cutoff_hz"), "cutoff_hz");
    const int order = has(demodulation, "bessel_order")
                          ? whole_number(child(demodulation, "bessel_order"), "bessel_order", 1, 1000)
                          : 4;
    // One low-pass for all; the filter object checks the order and the cut-off against each f_act.
    std::map<double, control::DemodulationFilter> filters;
    for (const auto& strategy : result_.spec.strategies) {
      if (!filters.count(strategy.actuation_hz))
        filters.emplace(strategy.actuation_hz, at(demodulation, [&] {
                          return control::DemodulationFilter(strategy.actuation_hz, cutoff, order);
                        }));
    }
    control::ErrorSpec error{psd, nullptr, cutoff, 0.0, std::nullopt};
    error.filter_weight_squared = [filters](double f_hz, double actuation_hz) {
      return std::norm(filters.at(actuation_hz).gain(f_hz));
    };
    if (has(value, "actuation_amplitude_m"))
      error.actuation_amplitude = positive(child(value, "actuation_amplitude_m"), "actuation_amplitude_m");
    if (has(value, "flow_sensitivity_s_per_kg_s")) {
      if (error.actuation_amplitude == 0.0)
        fail(child(value, "flow_sensitivity_s_per_kg_s"), "a flow error needs the actuation amplitude",
             "add actuation_amplitude_m");
      error.flow_sensitivity_s_per_kg_s =
          positive(child(value, "flow_sensitivity_s_per_kg_s"), "flow sensitivity");
    }
    result_.spec.error = error;
  }

  void read_noise(const Located& value) {
    check_keys(value, "noise",
               {"inputs", "output", "acceleration_output", "displacement_noise_m_per_sqrt_hz"},
               {"inputs", "output", "displacement_noise_m_per_sqrt_hz"});
    control::NoiseSpec noise;
    noise.inputs = names(child(value, "inputs"), "noise inputs");
    noise.output = text(child(value, "output"), "noise output");
    if (has(value, "acceleration_output"))
      noise.acceleration_output = text(child(value, "acceleration_output"), "acceleration_output");
    noise.displacement_noise =
        positive(child(value, "displacement_noise_m_per_sqrt_hz"), "displacement noise");
    result_.spec.noise = noise;
  }

  void read_printed(const Located& value) {
    require_sequence(value, "thesis");
    for (const auto& item : value.node) {
      const Located node{item, value.file};
      check_keys(node, "thesis value", {"strategy", "quantity", "value", "source", "note"},
                 {"quantity", "value", "source"});
      PrintedValue printed;
      if (has(node, "strategy")) {
        printed.strategy = text(child(node, "strategy"), "strategy");
        if (!strategy_nodes_.count(printed.strategy))
          fail(child(node, "strategy"), "there is no strategy '" + printed.strategy + "'",
               "name one of the strategies");
      }
      printed.quantity = text(child(node, "quantity"), "quantity");
      printed.value = number(child(node, "value"), "value");
      printed.source = text(child(node, "source"), "source");
      if (has(node, "note"))
        printed.note = text(child(node, "note"), "note");
      result_.printed.push_back(printed);
    }
  }

  // Every signal the metrics name must exist in every strategy's closed system (checked on the
  // plant with the mount and the noise inputs the loops add).
  void check_signals() {
    for (const auto& strategy : result_.spec.strategies) {
      const Located node = strategy_nodes_.at(strategy.name);
      NamedSystem system = strategy.plant;
      if (strategy.mount)
        system = control::add_compliant_sensor_mount(system, *strategy.mount, strategy.mount_casing_input,
                                                     strategy.mount_sensor_output);
      for (const auto& loop : strategy.loops) {
        at(node, [&] {
          system.output(loop.measured);
          system.input(loop.actuated);
          if (!loop.noise.empty())
            control::add_measurement_noise(system, loop.measured, loop.noise);
        });
      }
      for (const auto& path : strategy.feedforward) {
        at(node, [&] {
          system.input(path.reference);
          system.input(path.actuated);
          if (path.adapt)
            system.output(path.adapt->error);
        });
        if (!path.noise.empty())
          system.input_names.push_back(path.noise);
      }
      const std::string what = "strategy '" + strategy.name + "': ";
      auto check_input = [&](const std::string& name, const std::string& role) {
        if (std::find(system.input_names.begin(), system.input_names.end(), name) == system.input_names.end())
          fail(node, what + "the " + role + " '" + name + "' is not an input of this strategy's system",
               "use one of " + detail::join(system.input_names));
      };
      auto check_output = [&](const std::string& name, const std::string& role) {
        if (std::find(system.output_names.begin(), system.output_names.end(), name) ==
            system.output_names.end())
          fail(node, what + "the " + role + " '" + name + "' is not an output of this strategy's system",
               "use one of " + detail::join(system.output_names));
      };
      check_input(result_.spec.input, "transmissibility input");
      check_output(result_.spec.output, "transmissibility output");
      if (result_.spec.noise) {
        check_output(result_.spec.noise->output, "noise output");
        if (!result_.spec.noise->acceleration_output.empty())
          check_output(result_.spec.noise->acceleration_output, "noise acceleration_output");
      }
      for (const auto& name : result_.spec.singular_value_inputs)
        check_input(name, "singular-value input");
      for (const auto& name : result_.spec.singular_value_outputs)
        check_output(name, "singular-value output");
    }
  }
};

}  // namespace

namespace {

// Where in the file the strategy, loop or path of a StrategyFailure is.
template <class Failure>
SourceLocation location_of(const EvaluationFile& file, const Failure& error) {
  const std::size_t s = error.strategy();
  if (error.part() == control::StrategyPart::feedback)
    return file.feedback_locations.at(s).at(error.index());
  if (error.part() == control::StrategyPart::feedforward)
    return file.feedforward_locations.at(s).at(error.index());
  return file.strategy_locations.at(s);
}

}  // namespace

control::EvaluationResult evaluate_file(const EvaluationFile& file, const ProgressCallback& progress) {
  try {
    control::EvaluationSpec spec = file.spec;
    spec.progress = progress;
    return control::evaluate(spec);
  } catch (const control::StrategyError& error) {
    throw InputFileError(location_of(file, error), error.where() + ": " + error.problem(), error.fix());
  } catch (const control::StrategyNumericalError& error) {
    // Not bad input (exit status 1), but said at the strategy it comes from.
    throw NumericalError(location_of(file, error).str(), error.where() + ": " + error.problem(), error.fix());
  }
}

std::string strategy_slug(const std::string& name) {
  std::string out;
  for (char c : name)
    out += std::isalnum(static_cast<unsigned char>(c))
               ? static_cast<char>(std::tolower(static_cast<unsigned char>(c)))
               : '_';
  return out;
}

EvaluationFile load_evaluation_file(const std::string& path,
                                    const std::map<std::string, std::string>& overrides) {
  return EvaluationLoader(overrides).load(path);
}

EvaluationFile parse_evaluation_text(const std::string& text, const std::string& name,
                                     const std::map<std::string, std::string>& overrides) {
  return EvaluationLoader(overrides).parse(text, name);
}

}  // namespace cmfm
