// cmfm/model/section.hpp: beam cross-sections.
#pragma once

#include <string>

namespace cmfm {

/// A beam cross-section in the element's local y-z plane.
///
/// A circular tube is given by its outer diameter and wall; its properties follow from
/// A = pi (D^2 - d^2) / 4, I = pi (D^4 - d^4) / 64, J = 2 I, bore d = D - 2 wall, and the shear
/// factor of Cowper (1966), which needs Poisson's ratio (see shear_area()). A generic section gives
/// A, Iy, Iz, J and the shear areas directly; a generic section used by a tube needs a bore area.
///
/// The properties are computed once by the factories and read through the accessors: a section
/// cannot be edited, so its derived values (A, I, J, bore) always belong to its inputs.
class Section {
 public:
  enum class Kind { circular_tube, generic };

  /// An empty section (no name, no properties) to assign a factory's result to;
  /// Model::add_section rejects it.
  Section() = default;

  /// A circular tube. Throws InputError unless 0 < wall < D/2 (wall = D/2 would leave no bore;
  /// a wall larger than D/2 is a bore larger than the outer diameter).
  static Section circular_tube(std::string name, double outer_diameter, double wall);
  /// A solid circular rod of diameter D (no bore; Kind::circular_tube with wall = D/2).
  /// Throws InputError unless D > 0.
  static Section circular_rod(std::string name, double diameter);
  /// A generic section. Shear areas of 0 mean "rigid in shear" (Euler-Bernoulli even for a
  /// Timoshenko element). Throws InputError unless A, Iy, Iz, J > 0 and the rest >= 0.
  static Section generic(std::string name, double area, double second_moment_y, double second_moment_z,
                         double torsion_constant, double shear_area_y = 0, double shear_area_z = 0,
                         double bore_area = 0);

  const std::string& name() const { return name_; }
  Kind kind() const { return kind_; }
  double area() const { return area_; }                          ///< A [m^2]
  double second_moment_y() const { return second_moment_y_; }    ///< Iy [m^4], about local y (x-z bending)
  double second_moment_z() const { return second_moment_z_; }    ///< Iz [m^4], about local z (x-y bending)
  double torsion_constant() const { return torsion_constant_; }  ///< J [m^4]
  double bore_area() const { return bore_area_; }            ///< A_f [m^2] of the fluid channel (0: solid)
  double outer_diameter() const { return outer_diameter_; }  ///< D [m] (circular only, else 0)
  double wall() const { return wall_; }                      ///< wall thickness [m] (circular only, else 0)

  /// The shear area along local y (axis = 1) or z (axis = 2): for a circular tube kappa A with
  /// Cowper's kappa = 6 (1 + nu)(1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2), m = d/D;
  /// for a generic section the A_sy or A_sz it was given.
  double shear_area(int axis, double poisson_ratio) const;

  /// Throws InputError (naming the section) on a non-positive or non-finite property, such as an
  /// I that underflowed to 0 for a tiny diameter, or an empty section. Model::add_section calls it.
  void validate() const;

 private:
  std::string name_;
  Kind kind_ = Kind::generic;
  double area_ = 0;
  double second_moment_y_ = 0;
  double second_moment_z_ = 0;
  double torsion_constant_ = 0;
  double shear_area_y_ = 0;  // A_sy [m^2] (generic only; a circular tube's follows from nu)
  double shear_area_z_ = 0;
  double bore_area_ = 0;
  double outer_diameter_ = 0;
  double wall_ = 0;
};

}  // namespace cmfm
