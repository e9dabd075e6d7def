// cmfm/section.hpp: beam cross-sections.
#pragma once

#include <string>

namespace cmfm {

/// A beam cross-section in the element's local y-z plane.
///
/// A circular tube is given by its outer diameter and wall; its properties follow from
/// A = pi (D^2 - d^2) / 4, I = pi (D^4 - d^4) / 64, J = 2 I, bore d = D - 2 wall, and the shear
/// factor of Cowper (1966), which needs Poisson's ratio (see shear_area()). A generic section gives
/// A, Iy, Iz, J and the shear areas directly; a generic section used by a tube needs a bore area.
struct Section {
  enum class Kind { circular_tube, generic };

  std::string name;
  Kind kind = Kind::generic;
  double area = 0;              ///< A [m^2]
  double second_moment_y = 0;   ///< Iy [m^4], about local y (bending in the local x-z plane)
  double second_moment_z = 0;   ///< Iz [m^4], about local z (bending in the local x-y plane)
  double torsion_constant = 0;  ///< J [m^4]
  double shear_area_y = 0;      ///< A_sy [m^2] for shear along local y (generic only)
  double shear_area_z = 0;      ///< A_sz [m^2] for shear along local z (generic only)
  double bore_area = 0;         ///< A_f [m^2] of the fluid channel (0: a solid section)
  double outer_diameter = 0;    ///< D [m] (circular tube only)
  double wall = 0;              ///< wall thickness [m] (circular tube only)

  /// A circular tube. Throws InputError unless 0 < wall < D/2 (wall = D/2 would leave no bore;
  /// a wall larger than D/2 is a bore larger than the outer diameter).
  static Section circular_tube(std::string name, double outer_diameter, double wall);
  /// A solid circular rod of diameter D (no bore).
  static Section circular_rod(std::string name, double diameter);
  /// A generic section. Shear areas of 0 mean "rigid in shear" (Euler-Bernoulli even for a
  /// Timoshenko element). Throws InputError unless A, Iy, Iz, J > 0 and the rest >= 0.
  static Section generic(std::string name, double area, double second_moment_y, double second_moment_z,
                         double torsion_constant, double shear_area_y = 0, double shear_area_z = 0,
                         double bore_area = 0);

  /// The shear area along local y (axis = 1) or z (axis = 2): for a circular tube kappa A with
  /// Cowper's kappa = 6 (1 + nu)(1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2), m = d/D.
  double shear_area(int axis, double poisson_ratio) const;

  /// Throws InputError (naming the section) on a non-positive or non-finite property.
  void validate() const;
};

}  // namespace cmfm
