// Shared by the cmfm commands: options every command takes, progress on a terminal, loading.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cmfm/cmfm.hpp"

namespace cli {

constexpr int kExitBadInput = 2;
constexpr int kExitNumerical = 1;

// Progress on stderr. On a terminal: a stage message for short steps, a bar for steps that
// report their fraction (assembly), and a running count with the elapsed time for steps of unknown
// length (eigensolver iterations), redrawn in place. Not on a terminal (a pipe, a log file, a test
// harness): plain lines, and only for a long job, once a stage has run for 5 s and then every 5 s,
// so that short runs leave stderr empty and a long one is seen to be alive.
// CMFM_PROGRESS_SECONDS=S sets that interval (its tests use 0: every step).
class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  Progress() : terminal_(isatty(STDERR_FILENO) != 0), log_interval_(log_interval()) {}
  void stage(const std::string& what) {
    stage_ = what;
    stage_start_ = Clock::now();
    last_draw_ = {};
    last_step_.clear();
    if (!terminal_)
      return;
    std::fprintf(stderr, "\r\033[K[cmfm] %s...", what.c_str());
    std::fflush(stderr);
  }
  /// For AssemblyOptions::progress and ModalOptions::progress.
  cmfm::ProgressCallback callback() {
    return [this](const char* step, double done, double total) { draw(step, done, total); };
  }
  ~Progress() {
    if (terminal_)
      std::fprintf(stderr, "\r\033[K");
  }

 private:
  static std::chrono::duration<double> log_interval() {
    const char* text = std::getenv("CMFM_PROGRESS_SECONDS");
    char* end = nullptr;
    const double seconds = text ? std::strtod(text, &end) : 5.0;
    return std::chrono::duration<double>(text && end != text && seconds >= 0 ? seconds : 5.0);
  }

  void draw(const char* step, double done, double total) {
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
    if (!terminal_) {
      if (now - stage_start_ < log_interval_ ||
          (last_draw_ != Clock::time_point{} && now - last_draw_ < log_interval_))
        return;
      last_draw_ = now;
      if (total > 0)
        std::fprintf(stderr, "[cmfm] %s: %s %.0f%%, %.1f s\n", stage_.c_str(), step,
                     100 * std::clamp(done / total, 0.0, 1.0), elapsed);
      else if (done > 0)
        std::fprintf(stderr, "[cmfm] %s: %s, %.0f solves, %.1f s\n", stage_.c_str(), step, done, elapsed);
      else
        std::fprintf(stderr, "[cmfm] %s: %s, %.1f s\n", stage_.c_str(), step, elapsed);
      std::fflush(stderr);
      return;
    }
    // At most 10 redraws per second, but a new step is always shown.
    if (step == last_step_ && now - last_draw_ < std::chrono::milliseconds(100))
      return;
    last_draw_ = now;
    last_step_ = step;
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

  bool terminal_;
  std::chrono::duration<double> log_interval_;
  std::string stage_, last_step_;
  Clock::time_point stage_start_ = Clock::now(), last_draw_;
};

struct Common {
  std::string model_path;
  std::vector<std::string> settings;
  bool strict = false;
  bool json = false;
};

cmfm::LoadOptions load_options(const Common& common);
void print_warnings(const cmfm::ModelFile& file);
/// The rigid-body mass matrix of everything that moves with the casing motion x0.
cmfm::Matrix6 rigid_mass(const cmfm::System& system);
/// Loads the model file (printing its warnings) and assembles it.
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
struct Reduced {
  cmfm::ModalBasis modes;
  cmfm::ReducedModel model;
  int corrected_modes = 0;     ///< modes with correction vectors
  int correction_vectors = 0;  ///< vectors kept after orthogonalisation
};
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
