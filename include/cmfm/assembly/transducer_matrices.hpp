// cmfm/assembly/transducer_matrices.hpp: actuators and sensors as matrices on the free DOFs q and the
// casing DOFs x0 of an assembled System (thesis Eq. 2.6-2.7: the input vector of M_act and the
// output rows Gamma_s1, Gamma_s2; Eq. 2.15-2.16 for the combinations y_act, y_cor).
//
// A point P = node + offset moves as u_P = u_node + theta_node x offset (small rotations); the
// node's motion is its free DOFs (independent node), its master's through the rigid links
// (slave), or the casing motion x0 (casing node). A point without a node is a point of the
// casing. So a reading d . (u_P - u_Q) is a row on q plus a row on x0, and a force F d at P and
// -F d at Q is, by reciprocity, the transposes of the same rows.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm {

struct TransducerMatrices {
  /// The actuators (unit force [N]), then the model's named inputs (combinations of them).
  std::vector<std::string> input_names;
  Eigen::MatrixXd input_free;    ///< n x inputs: generalised force on q per unit input
  Eigen::MatrixXd input_casing;  ///< 6 x inputs: generalised force on x0 (the reactions)

  /// The sensors, then the model's named outputs (combinations of them).
  std::vector<std::string> output_names;
  /// Per output: true for an accelerometer (or a combination of them), whose rows act on the
  /// accelerations q'' and a0; false for a relative-displacement reading [m] on q and x0.
  std::vector<bool> output_is_acceleration;
  Eigen::MatrixXd output_free;    ///< outputs x n
  Eigen::MatrixXd output_casing;  ///< outputs x 6

  /// Index of a named input / output. Throws InputError naming the known ones (with a
  /// did-you-mean suggestion) for an unknown name.
  Eigen::Index input(const std::string& name) const;
  Eigen::Index output(const std::string& name) const;
};

/// Builds the matrices of every actuator, sensor, input and output of `model` on `system`'s DOF
/// numbering. Throws InputError for a transducer on a node that no element uses (it has no
/// DOFs) and for an output that mixes displacement sensors and accelerometers.
TransducerMatrices transducer_matrices(const Model& model, const System& system);

}  // namespace cmfm
