#include "cmfm/modal/mode_shape.hpp"

#include <cmath>
#include <complex>

#include "cmfm/error.hpp"

namespace cmfm {

Eigen::MatrixXcd node_motion(const System& system, const Eigen::Ref<const Eigen::VectorXcd>& free) {
  const DofMap& dofs = system.dofs;
  if (static_cast<std::size_t>(free.size()) != dofs.size())
    throw InputError("mode shape",
                     "has " + std::to_string(free.size()) + " entries, the model " +
                         std::to_string(dofs.size()) + " free DOFs",
                     "give a vector on the free DOFs of the same model");
  const std::size_t nodes = dofs.node_count();
  Eigen::MatrixXcd motion = Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(nodes), 6);
  // Independent nodes first: their DOFs are the free vector's (a held DOF stays 0).
  for (std::size_t node = 0; node < nodes; ++node) {
    if (dofs.kind(node) != DofMap::NodeKind::independent)
      continue;
    for (int direction = 0; direction < 6; ++direction) {
      const long dof = dofs.free_dof(node, direction);
      if (dof >= 0)
        motion(static_cast<Eigen::Index>(node), direction) = free(dof);
    }
  }
  // A slave moves rigidly with its (independent) master: u = G u_master. Casing nodes move with
  // x0, which is 0 here; unused nodes have no motion.
  for (std::size_t node = 0; node < nodes; ++node) {
    if (dofs.kind(node) != DofMap::NodeKind::slave)
      continue;
    const Eigen::Matrix<std::complex<double>, 6, 1> master =
        motion.row(static_cast<Eigen::Index>(dofs.master(node))).transpose();
    motion.row(static_cast<Eigen::Index>(node)) =
        (dofs.transfer(node).cast<std::complex<double>>() * master).transpose();
  }
  return motion;
}

Eigen::MatrixXd ModeShape::at_phase(double phase) const {
  return (node_motion * std::polar(1.0, phase)).real();
}

double model_size(const Model& model) {
  if (model.nodes().empty())
    return 1.0;
  Vector3 low = model.nodes().front().position, high = low;
  for (const Node& node : model.nodes()) {
    low = low.cwiseMin(node.position);
    high = high.cwiseMax(node.position);
  }
  const double diagonal = (high - low).norm();
  return diagonal > 0 ? diagonal : 1.0;
}

namespace {

/// Turns the motion in phase so that its largest translation component is real and positive,
/// and scales it so that the largest node translation is kDisplayFraction of the model's size.
/// Returns the scale applied.
double normalise_for_display(const Model& model, Eigen::MatrixXcd& motion) {
  Eigen::Index node = 0, direction = 0;
  motion.leftCols<3>().cwiseAbs().maxCoeff(&node, &direction);
  const std::complex<double> largest = motion(node, direction);
  if (std::abs(largest) > 0)
    motion *= std::conj(largest) / std::abs(largest);
  // The largest translation magnitude |u| over the nodes (all three components together).
  double translation = 0;
  for (Eigen::Index i = 0; i < motion.rows(); ++i)
    translation = std::max(translation, motion.row(i).leftCols<3>().norm());
  const double scale = translation > 0 ? kDisplayFraction * model_size(model) / translation : 1.0;
  motion *= scale;
  return scale;
}

}  // namespace

ModeShape mode_shape(const Model& model, const System& system, const ModalBasis& modes, int i,
                     const std::string& label) {
  if (i < 0 || i >= modes.count())
    throw InputError("mode " + std::to_string(i + 1),
                     "is not one of the " + std::to_string(modes.count()) + " modes solved for",
                     "ask for more modes");
  ModeShape shape;
  shape.name = "mode " + std::to_string(i + 1);
  shape.label = label;
  shape.frequency_hz = modes.frequency_hz(i);
  shape.node_motion = node_motion(system, modes.shapes.col(i).cast<std::complex<double>>());
  shape.scale = normalise_for_display(model, shape.node_motion);
  return shape;
}

ModeShape mode_shape(const Model& model, const System& system, const CoriolisMode& mode,
                     const std::string& name, const std::string& label) {
  if (mode.shape.size() == 0)
    throw InputError(name, "carries no shape on the free DOFs",
                     "solve the Coriolis modes with CoriolisModeOptions::shapes on");
  ModeShape shape;
  shape.name = name;
  shape.label = label;
  shape.frequency_hz = mode.frequency_hz();
  shape.growth_rate = mode.growth_rate();
  shape.complex = true;
  shape.node_motion = node_motion(system, mode.shape);
  // v is normalised by v^T M v = 1 (complex, not Hermitian): its magnitude is the display scale's.
  shape.scale = normalise_for_display(model, shape.node_motion);
  return shape;
}

}  // namespace cmfm
