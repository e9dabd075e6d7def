// cmfm/modal/percussion.hpp: the percussion point of a reduced model (thesis §2.5.1).
#pragma once

#include <Eigen/Core>

#include "cmfm/modal/reduced_model.hpp"

namespace cmfm {

/// The reference height h along `direction` (from the model's casing reference point) at which a
/// casing rotation about `axis` (0 x, 1 y, 2 z) stops exciting basis vector `mode`:
/// F_dis(mode, R_axis) + h F_dis(mode, t) . (direction x e_axis) = 0 (thesis §2.5.1, Fig. 2.11).
/// Throws InputError when the translation part vanishes (no such height).
double percussion_height(const ReducedModel& reduced, int mode, int axis, const Eigen::Vector3d& direction);

}  // namespace cmfm
