// cmfm/io/model_file.hpp: YAML model files (format reference: docs/model-format.md).
//
// load_model_file() reads a file (and the files it includes), evaluates the parameters and the
// arithmetic in numeric fields (muparser), and builds a Model, its tube paths through
// add_tube_path (cmfm/model/tube_builder.hpp). Every error is an InputFileError whose where() is
// "file:line:column" of the offending YAML node.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/error.hpp"
#include "cmfm/model/model.hpp"
#include "cmfm/model/operating_conditions.hpp"

namespace cmfm {

struct ModelFileWarning {
  SourceLocation location;
  std::string message;
};

struct LoadOptions {
  /// Parameter values that replace the file's (command line --set NAME=VALUE).
  std::map<std::string, double> parameter_overrides;
  /// Parameter expressions that replace the file's (command line --set NAME=EXPRESSION): each is
  /// evaluated where the file defines NAME, as the file's own expression would be (it may use
  /// the parameters defined before it). A bad one is an InputError whose where() is
  /// "--set NAME=EXPRESSION" (no file position).
  std::map<std::string, std::string> parameter_expressions;
  /// Treat warnings about implausible values as errors.
  bool strict = false;
  /// Largest accepted size [bytes] of the model file and its includes together. yaml-cpp's tree
  /// takes up to about 270 bytes of memory and 1 us of CPU per byte of dense YAML ([0,0,0,...]):
  /// at 4 MiB that is 1.1 GB and 4.4 s CPU on the 2-core machine (docs/model-format.md §17).
  std::size_t max_file_size = 4u << 20;
  /// Largest number of elements of the model, explicit ones and those of tube paths together: a
  /// guard against a unit slip (mm for m) or YAML aliases of a tube that would exhaust memory.
  /// `cmfm check` of 2e5 elements (1.2e6 DOFs) peaked at 3.0 GB (docs/model-format.md §17). The
  /// loader's fuzz target lowers it so that it tests parsing, not large meshes.
  double max_elements = 2e5;
};

/// Modal damping for reduced models (`damping: {modal: {Q: ...}}` or `{zeta: ...}`): the same
/// quality factor Q, or damping ratio zeta = 1 / (2 Q), for every mode. The loader refuses both.
struct ModalDamping {
  std::optional<double> quality_factor;
  std::optional<double> damping_ratio;

  /// zeta of every mode: damping_ratio, or 1 / (2 quality_factor); unset when neither is given.
  std::optional<double> ratio() const {
    if (damping_ratio)
      return damping_ratio;
    if (quality_factor)
      return 1.0 / (2.0 * *quality_factor);
    return std::nullopt;
  }
};

/// A model file, loaded.
struct ModelFile {
  Model model;
  OperatingConditions operating_point;
  ModalDamping modal_damping;
  AssemblyOptions assembly;  ///< fluid_forces: combined | conventional
  /// The input or actuator that drives the actuation mode (`drive: NAME`; empty: none named).
  std::string drive;
  std::map<std::string, double> parameters;         ///< final parameter values
  std::map<std::string, std::size_t> named_points;  ///< "tube.point" -> node index
  /// Where each node, element, section, material, fluid, actuator, sensor, input and output was
  /// defined: at its name (the name of the tube path for the nodes and elements a path makes).
  std::map<std::pair<Entity::Kind, std::string>, SourceLocation> locations;
  std::vector<std::string> files;  ///< the file and everything it includes
  std::vector<ModelFileWarning> warnings;
  /// Where `entity` (an Error's entity()) was defined; line 1, column 1 of the file itself when
  /// the file does not define it (kind none, a name the file does not have).
  SourceLocation location_of(const Entity& entity) const;
  /// location_of({Entity::Kind::node, node}).
  SourceLocation location_of_node(const std::string& node) const;
};

/// Loads a model file. Throws InputFileError (bad syntax, unknown key with "did you mean",
/// wrong type, missing reference, bad value, duplicate name, include loop, ...) and, with
/// options.strict, for any warning.
ModelFile load_model_file(const std::string& path, const LoadOptions& options = {});

/// The same from text in memory (`name` stands for the file name in messages; includes are
/// resolved relative to the working directory).
ModelFile parse_model_text(const std::string& text, const std::string& name, const LoadOptions& options = {});

}  // namespace cmfm
