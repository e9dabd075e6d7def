// Shared by the cmfm commands: options every command takes, loading.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cmfm/cmfm.hpp"
#include "progress_display.hpp"

namespace cli {

constexpr int kExitBadInput = 2;
constexpr int kExitNumerical = 1;

struct Common {
  std::string model_path;
  std::vector<std::string> settings;
  bool strict = false;
  bool json = false;
  std::string fluid_forces;  ///< --fluid-forces: replaces the model file's fluid_forces when given
  /// The files and the locations of the model file once load_and_assemble has loaded it (not its
  /// model): the error handlers at main place an error's entity() through it. Shared, since the
  /// commands take Common const; empty files when the loading did not get that far.
  std::shared_ptr<cmfm::ModelFile> loaded = std::make_shared<cmfm::ModelFile>();
};

cmfm::LoadOptions load_options(const Common& common);
void print_warnings(const cmfm::ModelFile& file);
/// Loads the model file (printing its warnings, keeping its locations in common.loaded) and
/// assembles it.
std::pair<cmfm::ModelFile, cmfm::System> load_and_assemble(const Common& common, Progress& progress);
/// The most undamped modes (and Coriolis modes) a command computes. The restarted Lanczos method
/// works on 2 count + 1 vectors and its dense steps grow like count^3: 200 modes of the window
/// example (984 DOFs) take a few seconds, 600 more than a minute; the projection's dense
/// eigensolve of the 2m x 2m companion is small beside it.
constexpr int kMaxModes = 100;

/// min(kMaxModes, free DOFs - 1): the largest --mode, --count or --basis a model allows.
int largest_mode_count(const cmfm::System& system);
/// Throws InputError naming `option VALUE` and the largest allowed value when value > largest;
/// `why` says where the bound comes from.
void check_at_most(const std::string& option, int value, int largest, const std::string& why);
/// Throws InputError naming `option VALUE` when value < smallest (counts and 1-based indices).
void check_at_least(const std::string& option, int value, int smallest, const std::string& fix);
/// Runs `look_up`, the library's look-up of names the user gave with an option, and rethrows its
/// InputError (which names the entity, "output 'zz'") as a command-line error naming the option
/// and its value, `option_and_value`.
template <class LookUp>
auto named_by_option(const std::string& option_and_value, const LookUp& look_up) {
  try {
    return look_up();
  } catch (const cmfm::InputError& error) {
    throw cmfm::InputError(option_and_value, error.where() + " " + error.problem(), error.fix());
  }
}
/// Throws InputError naming `option list` when a name of `names` (the items of list) repeats.
void refuse_duplicates(const std::string& option, const std::string& list,
                       const std::vector<std::string>& names);
/// The bound of largest_mode_count, explained for check_at_most.
std::string mode_bound_reason(const cmfm::System& system);

/// Correction vectors per corrected mode: (K - sigma M)^-1 C1 v_i and (K - sigma M)^-1 M of it.
/// One term leaves (omega_i / omega_(m+1))^2 of the distortion the truncated modes carry out of
/// the basis (3e-6 in the time lag of the window example's 6th mode with 20 modes); two leave
/// its square.
constexpr int kCorrectionTerms = 2;

/// How the projection basis is built (coriolis, sweep).
struct BasisArgs {
  int modes = 0;  ///< undamped modes in the basis (0: max(20, 2 x the modes asked for))
  /// Modes i whose Coriolis distortion is added as correction vectors (kCorrectionTerms each,
  /// ModalOptions::coriolis_correction_terms); unset: the modes asked for plus one (a degenerate
  /// partner), so that the default time lag matches the full sparse solve (docs/formulation.md).
  std::optional<int> correction;
  bool modal_damping = false;  ///< add the file's modal damping (Q or zeta) to every basis mode
  int correction_terms =
      kCorrectionTerms;  ///< vectors per corrected mode (ModalOptions::coriolis_correction_terms)
  std::string modes_option = "--basis";  ///< the option that sets `modes`, for messages
};

/// The undamped modes at zero flow and the operating pressure, optionally with static-correction
/// vectors, and the model projected on them.
using Reduced = cmfm::ReducedBasis;
/// Throws InputError for a --basis or --correction beyond the model (naming the option).
Reduced reduce_model(const cmfm::System& system, double pressure, const BasisArgs& args, int wanted,
                     Progress& progress);

/// A matrix as JSON rows [[a11, a12, ...], ...].
nlohmann::json matrix_json(const Eigen::MatrixXd& matrix);

/// The most steps of a flow sweep (--flow): each step solves the projected quadratic eigenproblem;
/// 2000 steps of the window example take 6.5 s (with --mode and --sensors 6.3 s), within 20 s.
constexpr int kMaxFlowSteps = 2000;
/// The most steps of a density sweep (--density): each step re-assembles the model and solves for
/// its undamped modes; 2000 steps of the window example take 61 s, 500 take 10.8 s.
constexpr int kMaxDensitySteps = 500;
/// The most frequencies of cmfm frf: each is a sparse complex solve with --method full (5000
/// points of the window example take 7.6 s).
constexpr int kMaxFrfPoints = 5000;

/// "A:B:N": N values from A to B inclusive, evenly spaced, 2 <= N <= max_count. Throws InputError
/// naming the option.
std::vector<double> parse_range(const std::string& option, const std::string& text, int max_count);

}  // namespace cli
