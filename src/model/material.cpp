#include "cmfm/model/material.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "../format.hpp"
#include "cmfm/error.hpp"
#include "require.hpp"

namespace cmfm {

Material Material::from_poisson(std::string name, double youngs_modulus, double poisson_ratio,
                                double density) {
  if (!(std::isfinite(poisson_ratio) && poisson_ratio > -1.0 && poisson_ratio < 0.5)) {
    throw InputError(
        "material '" + name + "'",
        "Poisson's ratio is " + detail::format_number(poisson_ratio) + " but must lie in (-1, 0.5)",
        "give nu of the material (0.3 for steel)");
  }
  Material material{std::move(name), youngs_modulus, youngs_modulus / (2.0 * (1.0 + poisson_ratio)), density};
  material.validate();
  return material;
}

void Material::validate() const {
  const std::string where = "material '" + name + "'";
  detail::require_positive(youngs_modulus, where, "Young's modulus E", "Pa");
  detail::require_positive(shear_modulus, where, "shear modulus G", "Pa");
  detail::require_positive(density, where, "density", "kg/m^3", true);
  const double nu = poisson_ratio();
  if (!(nu > -1.0 && nu < 0.5)) {
    throw InputError(where,
                     "E and G give Poisson's ratio nu = E / (2 G) - 1 = " + detail::format_number(nu) +
                         ", outside (-1, 0.5)",
                     "check E and G (for steel G is about E / 2.6)");
  }
}

void Fluid::validate() const {
  const std::string where = "fluid '" + name + "'";
  detail::require_positive(density, where, "density", "kg/m^3");
  if (!std::isfinite(pressure))
    throw InputError(where, "pressure is not finite", "give the gauge pressure in Pa");
}

}  // namespace cmfm
