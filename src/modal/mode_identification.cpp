#include "cmfm/modal/mode_identification.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <tuple>

#include "../format.hpp"
#include "cmfm/error.hpp"
#include "cmfm/modal/mode_shape.hpp"

namespace cmfm {

namespace {

using detail::format_number;

/// The independent and slave nodes: those that move in a mode.
std::vector<std::size_t> moving_nodes(const DofMap& dofs) {
  std::vector<std::size_t> nodes;
  for (std::size_t node = 0; node < dofs.node_count(); ++node)
    if (dofs.kind(node) == DofMap::NodeKind::independent || dofs.kind(node) == DofMap::NodeKind::slave)
      nodes.push_back(node);
  return nodes;
}

/// Nodes by position, to find the node at a point to within `tolerance` (a grid of cells of that
/// size: a match lies in the point's cell or a neighbour).
class NodeLocator {
 public:
  NodeLocator(const Model& model, const std::vector<std::size_t>& nodes, double tolerance)
      : model_(model), tolerance_(tolerance) {
    for (std::size_t node : nodes)
      cells_.emplace(cell(model.nodes()[node].position), node);
  }
  /// The node within the tolerance of `point`, or -1.
  long find(const Vector3& point) const {
    const auto [x, y, z] = cell(point);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto range = cells_.equal_range({x + dx, y + dy, z + dz});
          for (auto it = range.first; it != range.second; ++it)
            if ((model_.nodes()[it->second].position - point).norm() <= tolerance_)
              return static_cast<long>(it->second);
        }
    return -1;
  }

 private:
  using Cell = std::tuple<long, long, long>;
  Cell cell(const Vector3& point) const {
    return {std::lround(point.x() / tolerance_), std::lround(point.y() / tolerance_),
            std::lround(point.z() / tolerance_)};
  }
  const Model& model_;
  double tolerance_;
  std::multimap<Cell, std::size_t> cells_;
};

/// The correlation of a motion with its mirror image: sum u(image) . S u / sum |u|^2.
double mirror_correlation(const MirrorPlane& mirror, const Eigen::MatrixXd& motion,
                          const std::vector<std::size_t>& nodes) {
  const Matrix3 reflection = Matrix3::Identity() - 2 * mirror.normal * mirror.normal.transpose();
  double correlation = 0, energy = 0;
  for (std::size_t node : nodes) {
    const Vector3 u = motion.row(static_cast<Eigen::Index>(node)).leftCols<3>().transpose();
    const Vector3 image = motion.row(mirror.image[node]).leftCols<3>().transpose();
    correlation += image.dot(reflection * u);
    energy += u.squaredNorm();
  }
  return energy > 0 ? correlation / energy : 0.0;
}

/// The plane's word for a mode's parity, or "" (see the header).
std::string parity_word(int parity, bool pairing, bool out_of_plane) {
  if (parity == 0)
    return "";
  if (pairing)
    return parity > 0 ? "antiphase" : "in-phase";
  if (out_of_plane)
    return parity > 0 ? "swing" : "twist";
  return parity > 0 ? "symmetric" : "antisymmetric";
}

std::string label_of(const ModeIdentification& identification, const ModeIdentity& mode, int index) {
  std::vector<std::string> role;
  if (identification.drive_mode == index)
    role.push_back("drive");
  if (identification.coriolis_mode == index)
    role.push_back("Coriolis for drive");
  const auto& symmetry = identification.symmetry;
  std::string plane;  // "out-of-plane" / "in-plane" / ""
  if (mode.out_of_plane)
    plane = *mode.out_of_plane > 0.8 ? "out-of-plane" : *mode.out_of_plane < 0.2 ? "in-plane" : "";
  std::string pairing, in_plane;
  int in_plane_mirrors = 0;
  for (std::size_t m = 0; m < symmetry.mirrors.size(); ++m) {
    const MirrorPlane& mirror = symmetry.mirrors[m];
    if (mirror.contains_all_nodes)
      continue;  // the model's own plane: its parity is the in-plane / out-of-plane split
    const bool normal_to_plane =
        symmetry.plane_normal && std::abs(mirror.normal.dot(*symmetry.plane_normal)) > 0.9;
    const std::string word = parity_word(mode.mirror_parity[m], normal_to_plane, plane == "out-of-plane");
    if (word.empty())
      continue;
    if (normal_to_plane) {
      pairing = word;
    } else {
      ++in_plane_mirrors;
      in_plane += (in_plane.empty() ? "" : ", ") + word + " about " + mirror.describe();
    }
  }
  // One mirror in the plane needs no name ("swing"); several do ("swing about x = 0, ...").
  if (in_plane_mirrors == 1)
    in_plane = in_plane.substr(0, in_plane.find(" about "));
  std::string shape = pairing;
  if (!plane.empty())
    shape += (shape.empty() ? "" : " ") + plane;
  if (!in_plane.empty())
    shape += (shape.empty()                                        ? ""
              : (plane == "out-of-plane" && in_plane_mirrors == 1) ? " "
                                                                   : ", ") +
             in_plane;
  std::string label;
  for (const std::string& part : role)
    label += (label.empty() ? "" : ", ") + part;
  if (!shape.empty())
    label += (label.empty() ? "" : ", ") + shape;
  return label;
}

}  // namespace

std::string MirrorPlane::describe() const {
  static const char* axes[3] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(normal(axis)) > 1 - 1e-9) {
      const double offset = point(axis);
      return std::string(axes[axis]) + " = " + format_number(std::abs(offset) < 1e-12 ? 0.0 : offset);
    }
  }
  return "the plane through (" + format_number(point.x()) + ", " + format_number(point.y()) + ", " +
         format_number(point.z()) + ") normal to (" + format_number(normal.x()) + ", " +
         format_number(normal.y()) + ", " + format_number(normal.z()) + ")";
}

ModelSymmetry model_symmetry(const Model& model, const System& system) {
  ModelSymmetry symmetry;
  const std::vector<std::size_t> nodes = moving_nodes(system.dofs);
  if (nodes.size() < 2)
    return symmetry;
  Vector3 centroid = Vector3::Zero();
  for (std::size_t node : nodes)
    centroid += model.nodes()[node].position;
  centroid /= static_cast<double>(nodes.size());
  Matrix3 covariance = Matrix3::Zero();
  for (std::size_t node : nodes) {
    const Vector3 d = model.nodes()[node].position - centroid;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Matrix3> principal(covariance);  // ascending variances
  const Eigen::Vector3d variances = principal.eigenvalues();
  if (variances(1) > 0 && variances(0) < 0.25 * variances(1))
    symmetry.plane_normal = principal.eigenvectors().col(0);

  const double tolerance = 1e-6 * model_size(model);
  const NodeLocator locator(model, nodes, tolerance);
  std::vector<Vector3> candidates = {Vector3::UnitX(), Vector3::UnitY(), Vector3::UnitZ()};
  for (int i = 0; i < 3; ++i)
    candidates.push_back(principal.eigenvectors().col(i));
  std::vector<Vector3> tried;
  for (const Vector3& normal : candidates) {
    if (std::any_of(tried.begin(), tried.end(),
                    [&](const Vector3& t) { return std::abs(t.dot(normal)) > 1 - 1e-9; }))
      continue;
    tried.push_back(normal);
    MirrorPlane mirror;
    mirror.point = centroid;
    mirror.normal = normal;
    mirror.image.assign(system.dofs.node_count(), -1);
    mirror.contains_all_nodes = true;
    bool symmetric = true;
    for (std::size_t node : nodes) {
      const Vector3& p = model.nodes()[node].position;
      const double distance = (p - centroid).dot(normal);
      mirror.contains_all_nodes = mirror.contains_all_nodes && std::abs(distance) <= tolerance;
      const long image = locator.find(p - 2 * distance * normal);
      if (image < 0) {
        symmetric = false;
        break;
      }
      mirror.image[node] = image;
    }
    if (symmetric)
      symmetry.mirrors.push_back(std::move(mirror));
  }
  return symmetry;
}

ModeIdentification identify_modes(const Model& model, const System& system,
                                  const TransducerMatrices& transducers, const ModalBasis& modes,
                                  const std::string& drive) {
  ModeIdentification identification;
  identification.input_names = transducers.input_names;
  identification.output_names = transducers.output_names;
  identification.symmetry = model_symmetry(model, system);
  identification.drive = drive;
  const int count = modes.count();
  // |phi^T b| and |c phi| (omega^2 |c phi| for an accelerometer), each row then as a share of its
  // largest entry.
  Eigen::MatrixXd participation = (transducers.input_free.transpose() * modes.shapes).cwiseAbs();
  Eigen::MatrixXd observation = (transducers.output_free * modes.shapes).cwiseAbs();
  for (Eigen::Index k = 0; k < observation.rows(); ++k)
    if (transducers.output_is_acceleration[static_cast<std::size_t>(k)])
      for (int j = 0; j < count; ++j)
        observation(k, j) *= std::abs(modes.eigenvalues(j));
  auto shares = [](Eigen::MatrixXd& values) {
    for (Eigen::Index k = 0; k < values.rows(); ++k) {
      const double largest = values.row(k).maxCoeff();
      if (largest > 0)
        values.row(k) /= largest;
    }
  };
  const Eigen::MatrixXd raw_participation = participation;
  shares(participation);
  shares(observation);

  if (!drive.empty() && count > 0) {
    // The mode the drive excites most: the largest share of the drive point's static compliance
    // sum_j (phi_j^T b)^2 / omega_j^2 (a mass-normalised higher mode can take a larger modal
    // force |phi^T b| and still respond far less).
    const Eigen::Index input = transducers.input(drive);
    Eigen::VectorXd compliance(count);
    for (int j = 0; j < count; ++j) {
      const double omega_squared = std::abs(modes.eigenvalues(j));
      compliance(j) = omega_squared > 0 ? std::pow(raw_participation(input, j), 2) / omega_squared
                                        : (raw_participation(input, j) > 0 ? HUGE_VAL : 0.0);
    }
    Eigen::Index best = 0;
    const double largest = compliance.maxCoeff(&best);
    if (largest > 0) {
      identification.drive_mode = static_cast<int>(best);
      double runner_up = 0;
      for (int j = 0; j < count; ++j)
        if (j != best)
          runner_up = std::max(runner_up, compliance(j));
      identification.drive_runner_up = std::isfinite(largest) ? runner_up / largest : 1.0;
      // The Coriolis distortion of the drive mode, first order: sum_j phi_j (phi_j^T C1 phi_d)
      // omega_d / (omega_j^2 - omega_d^2); its largest term is the Coriolis mode.
      const Eigen::VectorXd drive_shape = modes.shapes.col(best);
      const Eigen::VectorXd coriolis_force = system.coriolis.free * drive_shape;
      const double omega_d = std::abs(modes.omega(static_cast<int>(best)));
      double strongest = 0;
      for (int j = 0; j < count; ++j) {
        if (j == best)
          continue;
        const double coupling = std::abs(modes.shapes.col(j).dot(coriolis_force));
        // Round-off coupling (a symmetric model's zero terms) is no Coriolis mode: the cosine of
        // the angle between phi_j and C1 phi_d must exceed 1e-6.
        if (!(coupling > 1e-6 * coriolis_force.norm() * modes.shapes.col(j).norm()))
          continue;
        const double gap = std::abs(modes.eigenvalues(j) - modes.eigenvalues(best));
        const double term = gap > 0 ? coupling * omega_d / gap : HUGE_VAL;
        if (term > strongest) {
          strongest = term;
          identification.coriolis_mode = j;
        }
      }
    }
  }

  const std::vector<std::size_t> nodes = moving_nodes(system.dofs);
  for (int j = 0; j < count; ++j) {
    ModeIdentity mode;
    mode.input_participation = participation.col(j);
    mode.output_observation = observation.col(j);
    const Eigen::MatrixXd motion =
        node_motion(system, modes.shapes.col(j).cast<std::complex<double>>()).real();
    if (identification.symmetry.plane_normal) {
      double normal = 0, total = 0;
      for (std::size_t node : nodes) {
        const Vector3 u = motion.row(static_cast<Eigen::Index>(node)).leftCols<3>().transpose();
        normal += std::pow(u.dot(*identification.symmetry.plane_normal), 2);
        total += u.squaredNorm();
      }
      if (total > 0)
        mode.out_of_plane = normal / total;
    }
    for (const MirrorPlane& mirror : identification.symmetry.mirrors) {
      const double correlation = mirror_correlation(mirror, motion, nodes);
      mode.mirror_parity.push_back(correlation > 0.9 ? 1 : correlation < -0.9 ? -1 : 0);
    }
    identification.modes.push_back(std::move(mode));
  }
  for (int j = 0; j < count; ++j)
    identification.modes[static_cast<std::size_t>(j)].label =
        label_of(identification, identification.modes[static_cast<std::size_t>(j)], j);
  return identification;
}

ModeChoice choose_mode(const std::string& specification, const std::string& option,
                       const ModeIdentification& identification, const ModalBasis& modes,
                       const std::vector<Eigen::Index>& outputs) {
  const std::string where = option + " " + specification;
  const std::string forms = "give an index (1 for the lowest mode), drive, or near:HZ";
  const int count = modes.count();
  ModeChoice choice;
  if (specification == "drive") {
    if (identification.drive.empty())
      throw InputError(
          where, "the model names no drive",
          "name the drive input in the model file (drive: NAME, an input or an actuator), or " + forms);
    if (!identification.drive_mode)
      throw InputError(where,
                       "the drive '" + identification.drive + "' excites none of the " +
                           std::to_string(count) + " modes solved for",
                       "check where the drive acts, or " + forms);
    choice.index = *identification.drive_mode;
    choice.how = "the drive mode (the mode '" + identification.drive + "' excites most)";
    if (identification.drive_runner_up > 1 - kAmbiguityShare)
      choice.doubts.push_back(
          "another mode is excited almost as much by '" + identification.drive + "' (" +
          format_number(100 * identification.drive_runner_up, 3) +
          " % of the drive mode's compliance (phi^T b)^2 / omega^2): the choice is ambiguous");
  } else if (specification.rfind("near:", 0) == 0) {
    const std::string number = specification.substr(5);
    char* end = nullptr;
    const double target = std::strtod(number.c_str(), &end);
    if (number.empty() || *end != '\0' || !std::isfinite(target) || target < 0)
      throw InputError(where, "is not near:HZ with a frequency of 0 Hz or more", "give for example near:60");
    std::vector<std::pair<double, int>> distances;
    for (int j = 0; j < count; ++j)
      distances.emplace_back(std::abs(modes.frequency_hz(j) - target), j);
    if (distances.empty())
      throw InputError(where, "there are no modes", "solve for at least one mode");
    std::sort(distances.begin(), distances.end());
    choice.index = distances.front().second;
    choice.how = "the mode nearest " + format_number(target) + " Hz";
    if (distances.size() > 1 && distances[1].first - distances[0].first < kAmbiguityShare * target)
      choice.doubts.push_back("mode " + std::to_string(distances[1].second + 1) + " at " +
                              format_number(modes.frequency_hz(distances[1].second)) +
                              " Hz is almost as near: the choice is ambiguous");
  } else {
    errno = 0;
    char* end = nullptr;
    const long value = std::strtol(specification.c_str(), &end, 10);
    if (specification.empty() || *end != '\0' || errno == ERANGE)
      throw InputError(where, "is not a mode", forms);
    if (value < 1)
      throw InputError(where, "is below 1", "count modes from 1");
    if (value > count)
      throw InputError(where, "is beyond the " + std::to_string(count) + " modes solved for",
                       "give a mode from 1 to " + std::to_string(count));
    choice.index = static_cast<int>(value - 1);
    choice.how = "mode " + std::to_string(value);
  }
  if (!outputs.empty() && choice.index < static_cast<int>(identification.modes.size())) {
    const ModeIdentity& mode = identification.modes[static_cast<std::size_t>(choice.index)];
    double seen = 0;
    std::string names;
    for (Eigen::Index k : outputs) {
      seen = std::max(seen, mode.output_observation(k));
      names += (names.empty() ? "" : ", ") + identification.output_names[static_cast<std::size_t>(k)];
    }
    if (seen < kBarelySeenShare)
      choice.doubts.push_back("mode " + std::to_string(choice.index + 1) + " is barely seen by " + names +
                              " (" + format_number(seen, 2) + " of the best-seen mode)");
  }
  return choice;
}

}  // namespace cmfm
