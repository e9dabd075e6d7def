// Private to the library: the steady combined force of the flow and the pressure on the bends and
// kinks of the tubes, and the geometric stiffness of the axial force that carries it
// (docs/formulation.md §8.5).
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "assembler.hpp"
#include "cmfm/assembly/assembly.hpp"
#include "cmfm/elements/element_matrices.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm::detail {

// The steady load F = -N X of the tubes on the free DOFs, per unit of each coefficient.
class SteadyFluidLoad {
 public:
  explicit SteadyFluidLoad(std::size_t free_dofs);

  // Adds one tube element's steady loads (TubeFluidElement::steady_flow_load, ...).
  void add(const Assembler& assembler, const ElementMap<2>& map, const TubeFluidElement& element);
  // False where the element loads cancel to round-off, as on a straight pipe: no steady force.
  bool present() const;
  const Eigen::VectorXd& per_flow_squared() const { return per_flow_squared_; }  // per (kg/s)^2
  const Eigen::VectorXd& per_pressure() const { return per_pressure_; }          // per Pa

 private:
  Eigen::VectorXd per_flow_squared_, per_pressure_;
  double scale_ = 0;  // sum of the element loads' norms: the round-off reference
};

// Solves K11 u = F once per unit load and adds the geometric stiffness of every beam's, tube's and
// truss's resulting axial force to N2 (`flow`) and Np (`pressure`). system holds K, M, the DOF map
// and R already assembled. Throws NumericalError when K11 is singular (a model that floats freely
// cannot carry the load), MechanismError naming the DOFs that move when a supported one is.
void add_steady_geometric_stiffness(const Model& model, const System& system, const Assembler& assembler,
                                    BeamCache& cache, const SteadyFluidLoad& load, Accumulator& flow,
                                    Accumulator& pressure);

}  // namespace cmfm::detail
