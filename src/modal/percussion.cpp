#include "cmfm/modal/percussion.hpp"

#include <cmath>
#include <string>

#include "cmfm/error.hpp"

namespace cmfm {

double percussion_height(const ReducedModel& reduced, int mode, int axis, const Eigen::Vector3d& direction) {
  if (mode < 0 || mode >= reduced.size() || axis < 0 || axis > 2) {
    throw InputError(
        "percussion point",
        "mode " + std::to_string(mode + 1) + " or axis " + std::to_string(axis) + " is out of range",
        "give a mode of the basis and an axis 0 (x), 1 (y) or 2 (z)");
  }
  // Moving the reference by h d adds h F_t . (d x e_axis) to the rotation column (x0 = T x0').
  const Eigen::Vector3d lever = direction.cross(Eigen::Vector3d::Unit(axis));
  const double slope = reduced.casing_inertia.row(mode).head<3>().dot(lever);
  const double value = reduced.casing_inertia(mode, 3 + axis);
  const double scale = reduced.casing_inertia.row(mode).cwiseAbs().maxCoeff();
  if (!(std::abs(slope) > 1e-12 * scale)) {
    throw InputError(
        "percussion point",
        "moving the reference along this direction does not change the rotation's influence on mode " +
            std::to_string(mode + 1),
        "choose another direction or mode");
  }
  return -value / slope;
}

}  // namespace cmfm
