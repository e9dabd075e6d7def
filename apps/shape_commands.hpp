// cmfm shapes, and choosing modes by what they are (issue 15; docs/mode-shapes.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace cli {

struct ShapesArgs {
  std::string modes;           ///< "1,2,drive,near:60" (default: the first six)
  std::optional<double> flow;  ///< default: the operating point; at a flow the Coriolis modes are drawn
  std::string vtu;             ///< write the ParaView files (.vtu per mode, modes.pvd) to this directory
  std::string png;             ///< draw a picture per mode into this directory (scripts/plot_shapes.py)
  bool gif = false;            ///< with png: also an animation of one period per mode
  double phase_degrees = 0;    ///< the phase of a Coriolis mode written as its displacement
  int ring_points = 16;        ///< points around each tube surface ring
  bool centre_lines = false;   ///< no tube surfaces
  BasisArgs basis;
};

int run_shapes(const Common& common, const ShapesArgs& args);

/// The identification of `modes` with the model file's transducers and drive.
cmfm::ModeIdentification identify(const cmfm::ModelFile& file, const cmfm::System& system,
                                  const cmfm::ModalBasis& modes);

/// cmfm::choose_mode for the option `option`, its doubts printed as warnings; with --strict a doubt
/// is an error naming the option.
cmfm::ModeChoice choose_reported(const Common& common, const std::string& specification,
                                 const std::string& option, const cmfm::ModeIdentification& identification,
                                 const cmfm::ModalBasis& modes,
                                 const std::vector<Eigen::Index>& outputs = {});

/// Whether a --mode value is a plain index ("3") rather than drive or near:HZ.
bool is_mode_index(const std::string& specification);
/// Whether it is a whole number with an optional sign ("-1": an index to be refused as below 1).
bool is_signed_index(const std::string& specification);

/// A --mode value resolved to a 1-based undamped mode.
struct ResolvedMode {
  int mode = 0;               ///< 1-based
  cmfm::ModeChoice choice;    ///< how it was chosen, and the doubts
  std::string label;          ///< what the mode is (cmfm::ModeIdentity::label)
  double frequency_hz = 0.0;  ///< its undamped frequency at zero flow
};

/// Resolves a --mode value (an index, drive or near:HZ) among the first min(20, largest, index)
/// undamped modes at zero flow and the operating pressure (a solve of its own: a drive or near
/// choice must be made before the basis of the command is built around it). The doubts are
/// printed as warnings (errors with --strict); `outputs` are the sensors the command reads.
ResolvedMode resolve_mode(const Common& common, const cmfm::ModelFile& file, const cmfm::System& system,
                          const std::string& specification, const std::string& option,
                          const std::vector<std::string>& outputs, Progress& progress);

/// The JSON of a resolved --mode: {"how", "label", "undamped_frequency_hz", "doubts"}.
nlohmann::json resolved_json(const ResolvedMode& resolved);

/// The JSON of a choice: {"index": 1-based, "how", "label", "frequency_hz", "doubts"}.
nlohmann::json choice_json(const cmfm::ModeChoice& choice, const cmfm::ModeIdentification& identification,
                           const cmfm::ModalBasis& modes);

}  // namespace cli
