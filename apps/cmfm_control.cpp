// cmfm-control: compares vibration-isolation strategies on a plant (docs/control-format.md).
//
//   cmfm-control EVAL.yaml [--json] [--csv DIR] [--plot DIR]
//
// Prints a table (or JSON with --json) of each strategy's stability, loop margins, attenuation at the
// actuation frequency and in the region of interest, the RMS phase / flow error and the sensor-noise
// budget, with the thesis' printed values beside the computed ones. --csv writes one CSV per curve;
// --plot writes the CSVs and PNG / SVG plots (scripts/plot_curves.py, matplotlib). Each folder is
// written as one set (cmfm/io/atomic_file.hpp): swapped in whole, never mixed with an earlier run.
// Exit status: 0 done, 2 bad input (file:line:column, or naming the option), 1 numerical failure
// (or a failed plot, or an exception that is not cmfm's), 3 an I/O failure (a full disk, a missing
// permission, a failed rename).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "cmfm/error.hpp"
#include "cmfm/io/atomic_file.hpp"
#include "cmfm/io/evaluation_file.hpp"
#include "output.hpp"
#include "progress_display.hpp"
#include "python_script.hpp"

namespace {

using json = nlohmann::json;
using cmfm::control::Stability;

constexpr int kExitBadInput = 2;
constexpr int kExitNumerical = 1;
constexpr double kMicroG = 9.80665e-6;  // [m/s^2]

const char* stability_name(Stability stability) {
  switch (stability) {
    case Stability::stable:
      return "stable";
    case Stability::marginal:
      return "marginal";
    case Stability::unstable:
      return "UNSTABLE";
  }
  return "";
}

// The finite numbers of a result under flat keys, for JSON, the table and the thesis comparison.
std::map<std::string, double> quantities(const cmfm::control::StrategyResult& result,
                                         const std::vector<cmfm::DerivedValue>& derived) {
  std::map<std::string, double> values;
  for (const auto& value : derived) {
    if (value.strategy == result.name)
      values["derived." + value.name] = value.value;
  }
  for (const auto& loop : result.loops) {
    values["loops." + loop.label + ".gain_margin_db"] = loop.margins.gain_margin_db;
    values["loops." + loop.label + ".phase_margin_deg"] = loop.margins.phase_margin_deg;
    if (loop.margins.gain_crossover_hz)
      values["loops." + loop.label + ".gain_crossover_hz"] = *loop.margins.gain_crossover_hz;
  }
  if (result.attenuation) {
    values["attenuation_at_actuation_db"] = result.attenuation->at_actuation_db;
    values["worst_in_band_db"] = result.attenuation->worst_in_band_db;
    values["power_average_in_band_db"] = result.attenuation->power_average_in_band_db;
  }
  if (result.transmissibility.size() > 0) {
    values["peak_db"] = result.peak_db;
    values["peak_hz"] = result.peak_hz;
  }
  if (result.rms_filtered_output) {
    values["rms_filtered_output"] = *result.rms_filtered_output;
    if (result.rms_relative_db)
      values["rms_error_db"] = *result.rms_relative_db;
  }
  if (result.rms_phase_error_rad)
    values["rms_phase_error_rad"] = *result.rms_phase_error_rad;
  if (result.rms_flow_error_kg_s)
    values["rms_flow_error_kg_s"] = *result.rms_flow_error_kg_s;
  if (result.singular_value_peak_db)
    values["singular_value_peak_db"] = *result.singular_value_peak_db;
  if (result.singular_value_worst_in_band_db)
    values["singular_value_worst_in_band_db"] = *result.singular_value_worst_in_band_db;
  for (const auto& noise : result.noise) {
    values["noise." + noise.input + ".gain_to_output"] = noise.gain_to_output;
    values["noise." + noise.input + ".gain_to_acceleration"] = noise.gain_to_acceleration;
    values["noise." + noise.input + ".allowed_ug_per_sqrt_hz"] = noise.allowed_noise / kMicroG;
  }
  for (std::size_t p = 0; p < result.feedforward_weights.size(); ++p) {
    for (std::size_t l = 0; l < result.feedforward_weights[p].size(); ++l)
      values["feedforward." + std::to_string(p + 1) + ".w" + std::to_string(l + 1)] =
          result.feedforward_weights[p][l];
  }
  return values;
}

std::string number(double value, int digits = 4) {
  if (!std::isfinite(value))
    return value > 0 ? "inf" : (value < 0 ? "-inf" : "nan");
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

std::string csv_curve(const std::vector<double>& frequencies, const Eigen::VectorXcd& values) {
  std::ostringstream out;
  out.precision(10);
  out << "frequency_hz,magnitude_db,phase_deg,real,imag\n";
  for (std::size_t k = 0; k < frequencies.size(); ++k) {
    const auto v = values(static_cast<Eigen::Index>(k));
    out << frequencies[k] << ',' << 20 * std::log10(std::abs(v)) << ',' << std::arg(v) * 180 / M_PI << ','
        << v.real() << ',' << v.imag() << '\n';
  }
  return out.str();
}

// Runs scripts/plot_curves.py on the figure spec (apps/python_script.hpp).
void run_plot_script(const std::string& spec_path, const std::string& where) {
  cli::run_python_script(
      cli::python_interpreter(CMFM_PYTHON_EXECUTABLE),
      cli::find_script("CMFM_PLOT_SCRIPT", CMFM_SOURCE_PLOT_SCRIPT, CMFM_INSTALLED_PLOT_SCRIPT, "--plot"),
      spec_path, where);
}

struct Outputs {
  std::string csv_dir, plot_dir;
  bool json = false;
};

// Writes the curves (and with `plot` the figure spec and its PNG / SVG) as one set into `dir`.
void write_curves(const cmfm::EvaluationFile& file, const cmfm::control::EvaluationResult& result,
                  const std::string& dir, bool plot) {
  cmfm::write_directory_atomically(dir, [&](const std::string& folder) {
    const auto& spec = file.spec;
    json curves = json::array();
    for (const auto& strategy : result.strategies) {
      if (strategy.transmissibility.size() == 0)
        continue;  // unstable: no curve
      const std::string name = "transmissibility_" + cmfm::strategy_slug(strategy.name) + ".csv";
      cmfm::write_file_atomically(folder + "/" + name,
                                  csv_curve(strategy.frequencies_hz, strategy.transmissibility));
      curves.push_back({{"label", strategy.name}, {"csv", name}, {"y", "magnitude_db"}});
      if (!strategy.largest_singular_value.empty()) {
        std::ostringstream out;
        out.precision(10);
        out << "frequency_hz,largest_singular_value,largest_singular_value_db\n";
        for (std::size_t k = 0; k < strategy.frequencies_hz.size(); ++k)
          out << strategy.frequencies_hz[k] << ',' << strategy.largest_singular_value[k] << ','
              << 20 * std::log10(strategy.largest_singular_value[k]) << '\n';
        cmfm::write_file_atomically(folder + "/singular_value_" + cmfm::strategy_slug(strategy.name) + ".csv",
                                    out.str());
      }
    }
    if (!result.spectrum_psd.empty()) {
      std::ostringstream out;
      out.precision(10);
      out << "frequency_hz,psd\n";
      for (std::size_t k = 0; k < result.frequencies_hz.size(); ++k)
        out << result.frequencies_hz[k] << ',' << result.spectrum_psd[k] << '\n';
      cmfm::write_file_atomically(folder + "/spectrum.csv", out.str());
    }
    if (!plot)
      return;
    const json figure{
        {"title",
         spec.title.empty() ? "Transmissibility from " + spec.input + " to " + spec.output : spec.title},
        {"xlabel", "Frequency (Hz)"},
        {"ylabel", "Magnitude (dB), " + spec.output + " / " + spec.input},
        {"roi_hz", {spec.roi_low_hz, spec.roi_high_hz}},
        {"output", "transmissibility"},
        {"curves", curves}};
    const std::string spec_path = folder + "/transmissibility.plot.json";
    cmfm::write_file_atomically(spec_path, cli::json_text(figure) + "\n");
    run_plot_script(spec_path, "--plot " + dir);
  });
}

json report_json(const cmfm::EvaluationFile& file, const cmfm::control::EvaluationResult& result) {
  json out{{"file", file.file},
           {"title", file.spec.title},
           {"input", file.spec.input},
           {"output", file.spec.output},
           {"region_of_interest_hz", {file.spec.roi_low_hz, file.spec.roi_high_hz}}};
  json strategies = json::array();
  for (std::size_t s = 0; s < result.strategies.size(); ++s) {
    const auto& strategy = result.strategies[s];
    const auto& reference_name = file.spec.strategies[s].reference;
    json entry{{"name", strategy.name},
               {"actuation_hz", file.spec.strategies[s].actuation_hz},
               {"reference", reference_name},
               {"stability", stability_name(strategy.stability)}};
    json critical = json::array();
    for (const auto& pole : strategy.critical_poles)
      critical.push_back({{"re", pole.real()}, {"im", pole.imag()}});
    entry["critical_poles_rad_s"] = critical;
    json loops = json::array();
    for (const auto& loop : strategy.loops) {
      json item{{"label", loop.label}, {"stability", stability_name(loop.stability)}};
      if (std::isfinite(loop.margins.gain_margin_db))
        item["gain_margin_db"] = loop.margins.gain_margin_db;
      if (loop.margins.phase_crossover_hz)
        item["phase_crossover_hz"] = *loop.margins.phase_crossover_hz;
      if (std::isfinite(loop.margins.phase_margin_deg))
        item["phase_margin_deg"] = loop.margins.phase_margin_deg;
      if (loop.margins.gain_crossover_hz)
        item["gain_crossover_hz"] = *loop.margins.gain_crossover_hz;
      // Every crossover, not only the worst: a loop can cross twice (a lead at low and a lag at
      // high frequency).
      json phase_crossovers = json::array(), gain_crossovers = json::array();
      for (const auto& crossover : loop.margins.phase_crossovers)
        phase_crossovers.push_back(
            {{"frequency_hz", crossover.frequency_hz}, {"gain_margin_db", crossover.margin}});
      for (const auto& crossover : loop.margins.gain_crossovers)
        gain_crossovers.push_back(
            {{"frequency_hz", crossover.frequency_hz}, {"phase_margin_deg", crossover.margin}});
      item["phase_crossovers"] = phase_crossovers;
      item["gain_crossovers"] = gain_crossovers;
      loops.push_back(item);
    }
    entry["loops"] = loops;
    json values = json::object();
    for (const auto& [key, value] : quantities(strategy, file.derived)) {
      if (std::isfinite(value))
        values[key] = value;
    }
    entry["values"] = values;
    strategies.push_back(entry);
  }
  out["strategies"] = strategies;
  json printed = json::array();
  for (const auto& value : file.printed) {
    json item{{"strategy", value.strategy},
              {"quantity", value.quantity},
              {"thesis", value.value},
              {"source", value.source}};
    if (!value.note.empty())
      item["note"] = value.note;
    for (std::size_t s = 0; s < result.strategies.size(); ++s) {
      if (result.strategies[s].name != value.strategy)
        continue;
      const auto& values = out["strategies"][s]["values"];
      if (values.contains(value.quantity))
        item["computed"] = values[value.quantity];
    }
    printed.push_back(item);
  }
  out["thesis_comparison"] = printed;
  return out;
}

void print_table(const cmfm::EvaluationFile& file, const json& report) {
  std::printf("%s\n", file.spec.title.empty() ? file.file.c_str() : file.spec.title.c_str());
  std::printf("transmissibility %s -> %s, region of interest %s ... %s Hz\n\n", file.spec.input.c_str(),
              file.spec.output.c_str(), number(file.spec.roi_low_hz).c_str(),
              number(file.spec.roi_high_hz).c_str());
  std::printf("%-32s %-9s %12s %12s %12s %9s %8s %12s %12s\n", "strategy", "stability", "att@f_act dB",
              "ROI worst dB", "ROI mean dB", "peak dB", "at Hz", "rms filt", "rms rel dB");
  for (const auto& strategy : report["strategies"]) {
    const auto& v = strategy["values"];
    auto cell = [&](const char* key) {
      return v.contains(key) ? number(v[key].get<double>()) : std::string("-");
    };
    std::printf("%-32s %-9s %12s %12s %12s %9s %8s %12s %12s\n", strategy["name"].get<std::string>().c_str(),
                strategy["stability"].get<std::string>().c_str(), cell("attenuation_at_actuation_db").c_str(),
                cell("worst_in_band_db").c_str(), cell("power_average_in_band_db").c_str(),
                cell("peak_db").c_str(), cell("peak_hz").c_str(), cell("rms_filtered_output").c_str(),
                cell("rms_error_db").c_str());
  }
  for (const auto& strategy : report["strategies"]) {
    const std::string name = strategy["name"];
    if (!strategy["critical_poles_rad_s"].empty()) {
      std::printf("\n%s is %s; poles on or right of the imaginary axis [rad/s]:", name.c_str(),
                  strategy["stability"].get<std::string>().c_str());
      for (const auto& pole : strategy["critical_poles_rad_s"])
        std::printf(" %s%s%si", number(pole["re"].get<double>()).c_str(),
                    pole["im"].get<double>() < 0 ? "" : "+", number(pole["im"].get<double>()).c_str());
      std::printf("\n");
      if (strategy["stability"] == "UNSTABLE")
        std::printf("  no attenuation or error is reported for an unstable strategy\n");
    }
    for (const auto& loop : strategy["loops"]) {
      std::printf("\n%s, loop %s: %s", name.c_str(), loop["label"].get<std::string>().c_str(),
                  loop["stability"].get<std::string>().c_str());
      // The signed margins at every crossover, by frequency.
      const auto list = [&](const char* key, const char* margin, const char* unit, const char* title) {
        std::printf("; %s", title);
        if (loop[key].empty())
          std::printf(" +inf (no crossover)");
        const char* separator = " ";
        for (const auto& crossover : loop[key]) {
          std::printf("%s%s %s at %s Hz", separator, number(crossover[margin].get<double>()).c_str(), unit,
                      number(crossover["frequency_hz"].get<double>()).c_str());
          separator = ", ";
        }
      };
      list("phase_crossovers", "gain_margin_db", "dB", "gain margin");
      list("gain_crossovers", "phase_margin_deg", "deg", "phase margin");
    }
    if (!strategy["loops"].empty())
      std::printf("\n");
    for (const auto& [key, value] : strategy["values"].items()) {
      if (key.rfind("derived.", 0) == 0 || key.rfind("noise.", 0) == 0 || key.rfind("feedforward.", 0) == 0 ||
          key == "rms_phase_error_rad" || key == "rms_flow_error_kg_s")
        std::printf("  %s %s = %s\n", name.c_str(), key.c_str(), number(value.get<double>(), 6).c_str());
    }
  }
  if (!report["thesis_comparison"].empty()) {
    std::printf("\n%-22s %-36s %12s %12s  %s\n", "strategy", "quantity", "thesis", "computed", "source");
    for (const auto& item : report["thesis_comparison"]) {
      std::printf("%-32s %-36s %12s %12s  %s\n", item["strategy"].get<std::string>().c_str(),
                  item["quantity"].get<std::string>().c_str(), number(item["thesis"].get<double>()).c_str(),
                  item.contains("computed") ? number(item["computed"].get<double>()).c_str() : "-",
                  item["source"].get<std::string>().c_str());
      if (item.contains("note"))
        std::printf("%-32s   note: %s\n", "", item["note"].get<std::string>().c_str());
    }
  }
}

int run_program(int argc, char** argv) {
  CLI::App app{"cmfm-control: vibration-isolation strategies on a plant (docs/control-format.md)"};
  std::string path;
  Outputs outputs;
  app.add_option("evaluation", path, "the evaluation file (YAML)")->required();
  app.add_flag("--json", outputs.json, "print the report as JSON");
  app.add_option(
      "--csv", outputs.csv_dir,
      "write one CSV per curve into this folder, replaced as one set (new, empty or an earlier set)");
  app.add_option(
      "--plot", outputs.plot_dir,
      "write the CSVs and PNG / SVG plots into this folder, one set as --csv (Python: $CMFM_PYTHON)");
  std::vector<std::string> settings;
  app.add_option("--set", settings, "override a parameter of the file: --set name=value (repeatable)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0)
      return app.exit(error);  // --help
    // In the form of every other command-line error: "error: " and what is wrong with which option.
    std::fprintf(stderr, "error: %s. run 'cmfm-control --help' for the options\n", error.what());
    return kExitBadInput;
  }
  try {
    // An empty folder name would otherwise be silently ignored.
    if (app.count("--csv") && outputs.csv_dir.empty())
      throw cmfm::InputError("--csv ''", "is an empty folder name", "give the folder to write the CSVs into");
    if (app.count("--plot") && outputs.plot_dir.empty())
      throw cmfm::InputError("--plot ''", "is an empty folder name",
                             "give the folder to write the plots into");
    // NAME=EXPRESSION; the loader evaluates the expression as it would the file's value.
    std::map<std::string, std::string> overrides;
    for (const auto& setting : settings) {
      const auto equals = setting.find('=');
      if (equals == std::string::npos || equals == 0 || equals + 1 == setting.size())
        throw cmfm::InputError("--set " + setting, "is not name=number or name=expression",
                               "write e.g. --set w_ind_hz=148.5 or --set m1=2*m2");
      overrides[setting.substr(0, equals)] = setting.substr(equals + 1);
    }
    if (!outputs.csv_dir.empty())
      cmfm::check_output_directory(outputs.csv_dir, "--csv " + outputs.csv_dir);
    if (!outputs.plot_dir.empty())
      cmfm::check_output_directory(outputs.plot_dir, "--plot " + outputs.plot_dir);
    const cmfm::EvaluationFile file = cmfm::load_evaluation_file(path, overrides);
    cli::Progress progress;
    progress.stage("evaluating " + path);
    const cmfm::control::EvaluationResult result = cmfm::evaluate_file(file, progress.callback());
    const json report = report_json(file, result);
    // Everything is computed before anything is written: a failure leaves no partial output.
    if (!outputs.csv_dir.empty())
      write_curves(file, result, outputs.csv_dir, false);
    if (!outputs.plot_dir.empty())
      write_curves(file, result, outputs.plot_dir, true);
    if (outputs.json)
      std::cout << cli::json_text(report) << "\n";
    else
      print_table(file, report);
    cli::finish_standard_output();
    return 0;
  } catch (const cmfm::InputFileError& error) {
    std::fprintf(stderr, "%s: error: %s. %s\n", error.where().c_str(), error.problem().c_str(),
                 error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::InputError& error) {
    if (cli::print_command_line_error(error))
      return kExitBadInput;
    // A library error names the strategy or signal: say which file it came from.
    std::fprintf(stderr, "%s: error: %s%s. %s\n", path.c_str(),
                 error.where().empty() ? "" : (error.where() + ": ").c_str(), error.problem().c_str(),
                 error.fix().c_str());
    return kExitBadInput;
  } catch (const cmfm::IoError& error) {
    return cli::report_io_error(error);
  } catch (const cmfm::Error& error) {
    std::fprintf(stderr, "%s: error: %s. %s\n", error.where().c_str(), error.problem().c_str(),
                 error.fix().c_str());
    return kExitNumerical;
  }
}

}  // namespace

// Everything is caught (cli::run_main): an exception that is not cmfm's is a message and exit
// status 1, never an abort.
int main(int argc, char** argv) {
  return cli::run_main("cmfm-control", run_program, argc, argv);
}
