// cmfm/model/transducers.hpp: actuators, sensors and named combinations of them (thesis Eq. 2.6,
// 2.15-2.16: M_act from a force pair, y_act = (s1 - s2)/2, y_cor = (s1 + s2)/2).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace cmfm {

/// A material point: a node plus a rigid offset [m] (global axes), or, without a node, a point
/// of the casing at the global position `offset`.
struct Attachment {
  std::optional<std::size_t> node;  ///< empty: the casing
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();

  bool on_casing() const { return !node.has_value(); }
};

/// A force pair: +F direction on `on`, -F direction on `reaction` (e.g. a voice coil between
/// the tube and the casing). Input unit: N.
struct Actuator {
  std::string name;
  Attachment on;
  Attachment reaction;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  ///< unit vector (normalised on add)
};

/// A sensor: the displacement of `point` relative to `reference` along `direction` [m], or the
/// absolute acceleration of `point` along `direction` [m/s^2].
struct Sensor {
  enum class Kind { relative_displacement, absolute_acceleration };
  std::string name;
  Kind kind = Kind::relative_displacement;
  Attachment point;
  Attachment reference;  ///< unused for an accelerometer
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();
};

/// A named linear combination of actuators (an input) or of sensors (an output).
struct Combination {
  std::string name;
  std::vector<std::pair<std::string, double>> terms;  ///< (actuator or sensor name, weight)
};

}  // namespace cmfm
