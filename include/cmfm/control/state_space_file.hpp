// cmfm/control/state_space_file.hpp: the state-space file both programs share (docs/state-space-file.md).
//
// `cmfm statespace -o FILE` writes it, `cmfm-control` reads it as a plant, and a library user
// writes and reads it with the two functions below. One schema, the same keys in both formats:
//   .json  an object, matrices as lists of rows, strings as strings, booleans as true/false;
//   .mat   MATLAB v5 variables, matrices as real matrices, strings as char rows, name lists as
//          cells, booleans as 1x1 doubles (0 or 1).
// The matrices are those of x' = A x + B u, y = C x + D u; every input, output and state has a
// name and a unit. Only A, B, C, D, input_names and output_names are required when reading, so
// that a state space saved by MATLAB, Octave or python-control can be read too; a discrete-time
// one (a sample time dt, Ts, ... other than 0) is refused.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "cmfm/control/loops.hpp"

namespace cmfm::control {

/// What was checked about the stability of the operating point the model was built at.
struct StabilityRecord {
  bool stable = true;
  std::string checked;                      ///< which spectrum, on which basis, with which damping
  int eigenvalues_checked = 0;              ///< how many eigenvalues were classified
  double max_growth_rate_1_s = 0.0;         ///< max Re s [1/s] over them
  bool stiffness_positive_definite = true;  ///< the full K + N (a Cholesky test)
  /// The full stiffness is indefinite while the basis holds no diverged direction: unstable from
  /// the stiffness test alone.
  bool divergence_outside_basis = false;
  /// The eigenvalues with Re s > 0 [rad/s], largest growth first.
  std::vector<std::complex<double>> unstable_eigenvalues;
};

/// A state space with a unit for every signal and state, and what it describes.
struct StateSpaceFile {
  NamedSystem system;                    ///< A, B, C, D with input and output names
  std::vector<std::string> state_names;  ///< one per state ("z1", ..., "dz1", ...)
  std::vector<std::string> state_units;  ///< one per state; "" where unknown
  std::vector<std::string> input_units;  ///< one per input ("N", "m/s^2", ...); "" where unknown
  std::vector<std::string> output_units;
  double mass_flow_kg_s = 0.0;  ///< the operating point the model was linearised at
  double pressure_pa = 0.0;
  double fluid_density_kg_m3 = 0.0;          ///< of the first fluid; 0 without one
  std::vector<double> modal_frequencies_hz;  ///< sqrt(K_red,ii) / 2 pi of the basis vectors
  Eigen::Vector3d reference_point_m = Eigen::Vector3d::Zero();  ///< of the casing accelerations a0
  std::string damping;                                          ///< how the model is damped, in words
  bool static_correction = false;            ///< D holds the residual flexibility of displacement outputs
  std::optional<StabilityRecord> stability;  ///< unset: not checked
  std::string model;                         ///< the model file it was built from ("" if none)
  std::string description;                   ///< free text
};

/// The file format's name and version, written as `format` and `format_version`.
inline constexpr const char* kStateSpaceFormat = "cmfm state space";
inline constexpr int kStateSpaceFormatVersion = 1;

/// Checks every list against the system's sizes and the operating point for finite values. Throws
/// InputError naming `where` for a list of the wrong length or a value that is not finite, and what
/// control::validate(NamedSystem) throws.
void validate(const StateSpaceFile& file, const std::string& where = "state space");

/// Writes `file` to `path`, a .json or a .mat file by its ending, atomically (a failure leaves no
/// partial file and an old file intact). Throws InputError for another ending, an invalid
/// StateSpaceFile (validate), or an output that is in the way (a directory, a device); IoError
/// when the write fails.
void write_state_space(const std::string& path, const StateSpaceFile& file);

/// The JSON text of the file (what write_state_space writes to a .json file), for `-o -`.
std::string state_space_json_text(const StateSpaceFile& file);

/// Reads a .json or .mat state-space file (by its ending; anything else is read as JSON). What the
/// file leaves out reads as unknown: units "", state names "x1", "x2", ..., the operating point 0,
/// no stability record. Throws InputFileError at the file (JSON: the line and column of the
/// offending key) for a missing or malformed matrix or list, sizes that do not fit, another
/// format or format_version, or a discrete-time model; IoError when it cannot be read.
StateSpaceFile read_state_space(const std::string& path);

}  // namespace cmfm::control
