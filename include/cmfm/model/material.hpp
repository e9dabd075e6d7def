// cmfm/model/material.hpp: structural materials and conveyed fluids (SI units).
#pragma once

#include <string>

namespace cmfm {

/// An isotropic linear-elastic material.
struct Material {
  std::string name;
  double youngs_modulus = 0;  ///< E [Pa], > 0
  double shear_modulus = 0;   ///< G [Pa], > 0
  double density = 0;         ///< rho [kg/m^3], >= 0

  /// Poisson's ratio nu = E / (2 G) - 1, used by the shear factor of circular tubes.
  double poisson_ratio() const { return youngs_modulus / (2.0 * shear_modulus) - 1.0; }

  /// A material from E and Poisson's ratio (G = E / (2 (1 + nu))). Throws InputError unless
  /// E > 0, -1 < nu < 0.5 and density >= 0.
  static Material from_poisson(std::string name, double youngs_modulus, double poisson_ratio, double density);
  /// Throws InputError (naming the material) unless E > 0, G > 0, density >= 0, all finite.
  void validate() const;
};

/// An incompressible fluid in plug flow. The mass flow is a property of the operating point,
/// not of the fluid: assembly gives C and N per unit flow and per unit pressure.
struct Fluid {
  std::string name;
  double density = 0;   ///< rho_f [kg/m^3], > 0
  double pressure = 0;  ///< static gauge pressure p [Pa] of the operating point (any sign)

  /// Throws InputError unless density > 0 and pressure is finite.
  void validate() const;
};

}  // namespace cmfm
