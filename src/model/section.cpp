#include "cmfm/model/section.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "../format.hpp"
#include "cmfm/constants.hpp"
#include "cmfm/error.hpp"
#include "require.hpp"

namespace cmfm {

Section Section::circular_tube(std::string name, double outer_diameter, double wall) {
  const std::string where = "section '" + name + "'";
  detail::require_positive(outer_diameter, where, "outer diameter", "m");
  detail::require_positive(wall, where, "wall thickness", "m");
  if (!(wall < 0.5 * outer_diameter)) {
    throw InputError(where,
                     "wall " + detail::format_number(wall) + " m is not less than half the outer diameter " +
                         detail::format_number(outer_diameter) + " m, so the bore would be " +
                         detail::format_number(outer_diameter - 2 * wall) + " m",
                     "make the wall thinner than D/2, or use circular_rod for a solid section");
  }
  const double bore = outer_diameter - 2.0 * wall;
  Section section;
  section.name_ = std::move(name);
  section.kind_ = Kind::circular_tube;
  section.outer_diameter_ = outer_diameter;
  section.wall_ = wall;
  section.area_ = pi / 4.0 * (outer_diameter * outer_diameter - bore * bore);
  section.second_moment_y_ = pi / 64.0 * (std::pow(outer_diameter, 4) - std::pow(bore, 4));
  section.second_moment_z_ = section.second_moment_y_;
  section.torsion_constant_ = 2.0 * section.second_moment_y_;
  section.bore_area_ = pi / 4.0 * bore * bore;
  return section;
}

Section Section::circular_rod(std::string name, double diameter) {
  detail::require_positive(diameter, "section '" + name + "'", "diameter", "m");
  Section section;
  section.name_ = std::move(name);
  section.kind_ = Kind::circular_tube;
  section.outer_diameter_ = diameter;
  section.wall_ = diameter / 2.0;
  section.area_ = pi / 4.0 * diameter * diameter;
  section.second_moment_y_ = pi / 64.0 * std::pow(diameter, 4);
  section.second_moment_z_ = section.second_moment_y_;
  section.torsion_constant_ = 2.0 * section.second_moment_y_;
  return section;
}

Section Section::generic(std::string name, double area, double second_moment_y, double second_moment_z,
                         double torsion_constant, double shear_area_y, double shear_area_z,
                         double bore_area) {
  Section section;
  section.name_ = std::move(name);
  section.kind_ = Kind::generic;
  section.area_ = area;
  section.second_moment_y_ = second_moment_y;
  section.second_moment_z_ = second_moment_z;
  section.torsion_constant_ = torsion_constant;
  section.shear_area_y_ = shear_area_y;
  section.shear_area_z_ = shear_area_z;
  section.bore_area_ = bore_area;
  section.validate();
  return section;
}

double Section::shear_area(int axis, double poisson_ratio) const {
  if (kind_ == Kind::generic)
    return axis == 1 ? shear_area_y_ : shear_area_z_;
  // Cowper (1966), J. Appl. Mech. 33:335-340, hollow circular section.
  const double m = (outer_diameter_ - 2.0 * wall_) / outer_diameter_;
  const double m2 = m * m, s = (1.0 + m2) * (1.0 + m2), nu = poisson_ratio;
  const double kappa = 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m2);
  return kappa * area_;
}

void Section::validate() const {
  const std::string where = "section '" + name_ + "'";
  detail::require_positive(area_, where, "area A", "m^2");
  detail::require_positive(second_moment_y_, where, "second moment Iy", "m^4");
  detail::require_positive(second_moment_z_, where, "second moment Iz", "m^4");
  detail::require_positive(torsion_constant_, where, "torsion constant J", "m^4");
  detail::require_positive(shear_area_y_, where, "shear area A_sy", "m^2", true);
  detail::require_positive(shear_area_z_, where, "shear area A_sz", "m^2", true);
  detail::require_positive(bore_area_, where, "bore area", "m^2", true);
  // D and the wall of a circular section need no check here: only its factories set them.
}

}  // namespace cmfm
