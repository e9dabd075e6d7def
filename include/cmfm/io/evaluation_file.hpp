// cmfm/io/evaluation_file.hpp: control-evaluation files (docs/control-format.md) and the state-space
// files cmfm-control reads as plants.
//
// An evaluation file names plants (lumped, modal, or a state-space file written by
// `cmfm statespace -o model.json`, read with control::read_state_space), the strategies built on them, and
// the metrics. Bad input gets a InputFileError at file:line:column, like a model file.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cmfm/control/evaluation.hpp"
#include "cmfm/error.hpp"
#include "cmfm/progress.hpp"

namespace cmfm {

/// A number the thesis prints, shown beside the computed value of the same quantity.
struct PrintedValue {
  std::string strategy;  ///< "" for a quantity of the whole evaluation
  std::string quantity;  ///< a key of the JSON report, e.g. "attenuation_at_actuation_db"
  double value = 0.0;
  std::string source;  ///< "Eq. 3.17", "Table 3.2", ...
  std::string note;    ///< why it differs, when it does
};

/// A value derived while reading the file (Ka, Kv of Eq. 3.15-3.16, w_CMS of Eq. 5.16, ...).
struct DerivedValue {
  std::string strategy, name;
  double value = 0.0;
  std::string unit, source;
};

struct EvaluationFile {
  control::EvaluationSpec spec;
  std::vector<PrintedValue> printed;
  std::vector<DerivedValue> derived;
  std::string file;
  /// Where each strategy of spec.strategies starts in the file, and each of its feedback loops and
  /// feed-forward paths (same order as in the spec), for errors raised while evaluating them.
  std::vector<SourceLocation> strategy_locations;
  std::vector<std::vector<SourceLocation>> feedback_locations, feedforward_locations;
};

/// control::evaluate(file.spec) with the errors of a strategy as errors at the strategy, loop or
/// path of the file that caused them: control::StrategyError as InputFileError,
/// control::StrategyNumericalError as NumericalError whose where() is that file:line:column.
control::EvaluationResult evaluate_file(const EvaluationFile& file, const ProgressCallback& progress = {});

/// The part of a file name that stands for a strategy (cmfm-control --csv writes
/// transmissibility_<slug>.csv): the name in lower case with every character other than a letter or
/// a digit replaced by '_'. Two strategies of one file never have the same slug (InputFileError).
std::string strategy_slug(const std::string& name);

/// Reads an evaluation file; relative paths in it (state-space files, CSV spectra) are relative to
/// the file's folder. `overrides` replace the values of parameters the file defines (cmfm-control
/// --set name=expression): each expression is read like the file's own value at that place, so it
/// may use the parameters defined above it. An override of a parameter the file does not define, or
/// one that cannot be evaluated, is an InputError whose where() is "--set name=expression".
EvaluationFile load_evaluation_file(const std::string& path,
                                    const std::map<std::string, std::string>& overrides = {});

/// The same from a text; `name` stands for the file in messages and relative paths.
EvaluationFile parse_evaluation_text(const std::string& text, const std::string& name,
                                     const std::map<std::string, std::string>& overrides = {});

}  // namespace cmfm
