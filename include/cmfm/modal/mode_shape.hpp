// cmfm/modal/mode_shape.hpp: a mode as the motion of the model's nodes, for pictures and viewers.
//
// A mode is a vector on the free DOFs q (undamped: real; Coriolis: complex). node_motion expands
// it to the six motions of every node with the casing at rest (x0 = 0): an independent node reads
// its free DOFs (0 where a support holds one), a slave follows its master through the rigid links
// (u = G u_master, DofMap::transfer), and casing and unused nodes stay at rest.
//
// mode_shape scales the motion for display: the largest node translation becomes
// kDisplayFraction of the model's largest dimension, so that a viewer's "warp by vector" with
// factor 1 shows a visible but small deformation (the mass-normalised shape of a 1 g tube is
// metres long). A complex shape is first turned in phase so that its largest translation
// component is real and positive: its real part is then the shape at phase 0 of the oscillation
// u(t) = Re(u e^(i omega t)), and its imaginary part the shape a quarter period earlier.
#pragma once

#include <Eigen/Core>
#include <string>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/modal/coriolis_modes.hpp"
#include "cmfm/modal/undamped_modes.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm {

/// The motion of every node (node_count x 6: ux uy uz [m] and rx ry rz [rad] per unit of `free`)
/// for the vector `free` on the free DOFs of `system`, with the casing at rest. Throws InputError
/// when `free` does not have system.size() entries.
Eigen::MatrixXcd node_motion(const System& system, const Eigen::Ref<const Eigen::VectorXcd>& free);

/// The largest node translation of a displayed mode shape, as a share of the model's largest
/// dimension (the diagonal of the nodes' bounding box).
inline constexpr double kDisplayFraction = 0.1;

/// One mode, ready for display.
struct ModeShape {
  std::string name;           ///< "mode 1", "Coriolis mode 2", ...
  std::string label;          ///< what the mode is ("out-of-plane swing", ...), may be empty
  double frequency_hz = 0.0;  ///< undamped frequency, or Im s / 2 pi of a Coriolis mode
  double growth_rate = 0.0;   ///< Re s [1/s] of a Coriolis mode (0 for an undamped one)
  bool complex = false;       ///< a Coriolis mode: node_motion has an imaginary part
  /// node_count x 6, scaled as described above (dimensionless multiples of the scaled shape).
  Eigen::MatrixXcd node_motion;
  /// The factor applied to the mass-normalised shape [kg^0.5]: node_motion = scale x V.
  double scale = 0.0;

  /// The real motion at phase angle `phase` [rad] of the oscillation: Re(u e^(i phase)).
  Eigen::MatrixXd at_phase(double phase) const;
};

/// The largest dimension of the model: the diagonal of its nodes' bounding box [m] (1 for a model
/// whose nodes all coincide).
double model_size(const Model& model);

/// Undamped mode i (0-based) of `modes` as a ModeShape named "mode i+1".
ModeShape mode_shape(const Model& model, const System& system, const ModalBasis& modes, int i,
                     const std::string& label = {});

/// A Coriolis mode (its full shape v on the free DOFs; Coriolis modes of the projection carry it
/// when CoriolisModeOptions::shapes is on) as a ModeShape named `name`. Throws InputError when the
/// mode carries no full shape.
ModeShape mode_shape(const Model& model, const System& system, const CoriolisMode& mode,
                     const std::string& name, const std::string& label = {});

}  // namespace cmfm
