// cmfm/modal/mode_identification.hpp: what each undamped mode is, and choosing a mode by what it
// is rather than by its index.
//
// A mode is described by
//   - the participation of every input: |phi^T b| (the modal force of a unit input on the
//     mass-normalised mode), as a share of the largest over the modes identified;
//   - what every output sees: |c phi| (omega^2 |c phi| for an accelerometer), as a share of the
//     largest over the modes identified;
//   - its geometry: for a flat structure (the moving nodes spread much less along one axis, the
//     normal n, than along the others: the smallest variance below 1/4 of the middle one), the
//     share of its node translations sum |u . n|^2 / sum |u|^2 out of the plane; and its parity
//     under every mirror plane of the moving nodes (found among the planes through their centroid
//     normal to their principal axes and to x, y, z): u(S x) = +S u(x) symmetric, -S u(x)
//     antisymmetric (correlation above 0.9 in magnitude), S = I - 2 m m^T;
//   - its role: the drive mode is the one the named drive input excites most, the largest share
//     (phi^T b)^2 / omega^2 of the drive point's static compliance; the Coriolis mode
//     of the drive is the one the Coriolis forces of the drive mode excite most, by the first-order
//     modal participation |phi_j^T C1 phi_d| omega_d / |omega_j^2 - omega_d^2| (thesis Eq. 2.11:
//     the Coriolis distortion of the drive mode expanded in the undamped modes).
// The label puts these in words: "drive, out-of-plane twist", "Coriolis for drive, out-of-plane
// swing", "antiphase out-of-plane swing", "in-plane, antisymmetric" (docs/mode-shapes.md). For a
// mirror normal to the plane that maps one half of the nodes onto the other (two parallel tubes),
// a symmetric mode is "antiphase" (the tubes move against each other) and an antisymmetric one
// "in-phase". For a mirror in the plane an out-of-plane symmetric mode is a "swing", an
// antisymmetric one a "twist".
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/assembly/transducer_matrices.hpp"
#include "cmfm/modal/undamped_modes.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm {

/// A mirror plane of the moving (independent and slave) nodes.
struct MirrorPlane {
  Vector3 point = Vector3::Zero();    ///< a point of the plane (the nodes' centroid) [m]
  Vector3 normal = Vector3::UnitX();  ///< unit normal m
  bool contains_all_nodes = false;    ///< every moving node lies on it (the plane of a flat model)
  std::vector<long> image;            ///< per node: the node at its mirror image (-1 if not moving)
  std::string describe() const;       ///< "x = 0", "the plane through (..) normal to (..)"
};

/// The geometric symmetry of a model's moving nodes.
struct ModelSymmetry {
  /// The normal of a flat structure, if it is one (see above).
  std::optional<Vector3> plane_normal;
  std::vector<MirrorPlane> mirrors;
};

/// Finds the mirror planes and the plane of the moving nodes (see above). Nodes match their
/// images to 1e-6 of the model's size.
ModelSymmetry model_symmetry(const Model& model, const System& system);

struct ModeIdentity {
  Eigen::VectorXd input_participation;  ///< per input (TransducerMatrices order), share of the largest
  Eigen::VectorXd output_observation;   ///< per output, share of the largest
  std::optional<double> out_of_plane;   ///< share of the translations normal to the plane
  std::vector<int> mirror_parity;       ///< per mirror: +1 symmetric, -1 antisymmetric, 0 neither
  std::string label;
};

struct ModeIdentification {
  std::vector<std::string> input_names, output_names;
  ModelSymmetry symmetry;
  std::vector<ModeIdentity> modes;
  std::string drive;                 ///< the drive input's name (empty: none named)
  std::optional<int> drive_mode;     ///< 0-based index of the drive mode
  std::optional<int> coriolis_mode;  ///< 0-based index of the drive mode's Coriolis mode
  /// The share of the drive mode's compliance (phi^T b)^2 / omega^2 that the runner-up has (1: a tie).
  double drive_runner_up = 0.0;
};

/// Identifies every mode of `modes`. `drive` names an input or actuator of `transducers` (empty:
/// no drive). Throws InputError (with a did-you-mean) for an unknown drive.
ModeIdentification identify_modes(const Model& model, const System& system,
                                  const TransducerMatrices& transducers, const ModalBasis& modes,
                                  const std::string& drive = {});

/// A mode chosen from a specification: "3" (the third by frequency), "drive" (the drive mode),
/// "near:HZ" (the mode nearest HZ).
struct ModeChoice {
  int index = 0;    ///< 0-based
  std::string how;  ///< "mode 3", "the drive mode (input M_act)", "the mode nearest 60 Hz"
  /// Why the choice may not be what was meant: a runner-up within kAmbiguityShare (drive: of the
  /// participation; near: of the frequency), or the mode barely seen by the given outputs.
  std::vector<std::string> doubts;
};

/// Two candidates closer than this share are ambiguous.
inline constexpr double kAmbiguityShare = 0.05;
/// A mode whose outputs see less than this share of the best-seen mode is "barely seen".
inline constexpr double kBarelySeenShare = 0.01;

/// Resolves `specification` (the value of the option `option`, named in errors) against the
/// identified modes. `outputs` (indices into identification.output_names) are the outputs the
/// result is read from: a mode they barely see is a doubt. Throws InputError for a malformed
/// specification, an index beyond the modes, "drive" without a drive.
ModeChoice choose_mode(const std::string& specification, const std::string& option,
                       const ModeIdentification& identification, const ModalBasis& modes,
                       const std::vector<Eigen::Index>& outputs = {});

}  // namespace cmfm
