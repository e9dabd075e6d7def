// cmfm/model/operating_conditions.hpp: the operating point of a meter (mass flow and pressure), as a
// model file gives it and as the modal analyses take it.
#pragma once

namespace cmfm {

/// The flow and pressure at which C(Phi), N(Phi^2) and Np enter the equations of motion.
struct OperatingConditions {
  double mass_flow = 0.0;  ///< Phi [kg/s]; negative for reverse flow
  double pressure = 0.0;   ///< p [Pa] (gauge)
};

}  // namespace cmfm
