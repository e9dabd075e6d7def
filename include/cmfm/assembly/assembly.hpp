// cmfm/assembly/assembly.hpp: sparse assembly of M, D, K, C1, N2 and Np of a Model.
//
// The free DOFs q (cmfm/assembly/dof_map.hpp) and the prescribed casing DOFs x0 (3 translations and 3
// small rotations about the casing reference point) split every matrix into the free-free
// partition (M11, ...) and the free-casing coupling (M12, ...); thesis Eq. (2.1)-(2.3):
//
//   M11 q'' + (D11 + Phi C1) q' + (K11 + Phi^2 N2 + p Np) q = f - M12 a0 - ...
//
// C1 is the Coriolis matrix per kg/s of mass flow, N2 the centrifugal matrix per (kg/s)^2 and Np
// the pressure matrix per Pa; flow therefore never needs a new assembly (docs/architecture.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "cmfm/assembly/dof_map.hpp"
#include "cmfm/model/model.hpp"
#include "cmfm/progress.hpp"

namespace cmfm {

using SparseMatrix = Eigen::SparseMatrix<double>;
using MatrixX6 = Eigen::Matrix<double, Eigen::Dynamic, 6>;

/// How the steady fluid forces enter N2 and Np.
enum class FluidForceModel {
  /// The steady flow and pressure load every kink and bend; the tube carries the load as axial
  /// force, whose geometric stiffness is added to N2 and Np (Paidoussis vol. 1 ch. 6; the
  /// physically right model: a clamped curved pipe does not diverge).
  combined,
  /// Without the steady axial force (the "conventional" theory): for comparison only, since it
  /// predicts a divergence of curved pipes that does not exist.
  conventional,
};

struct AssemblyOptions {
  FluidForceModel fluid_forces = FluidForceModel::combined;
  /// Refuse mechanisms (parts tied to nothing, DOFs without stiffness). Off only to inspect the
  /// matrices of an incomplete model; its modes are then meaningless.
  bool check_mechanisms = true;
};

/// One matrix split into its free-free part and its coupling to the six casing DOFs.
struct PartitionedMatrix {
  SparseMatrix free;                        ///< n x n (the "11" partition)
  SparseMatrix casing;                      ///< n x 6 (the "12" partition)
  Matrix6 casing_casing = Matrix6::Zero();  ///< 6 x 6 (the "22" partition)
};

/// The assembled linear model. All free-free matrices share one sparsity pattern.
struct System {
  DofMap dofs;
  PartitionedMatrix mass;                ///< M [kg, kg m, kg m^2]: structure + fluid
  PartitionedMatrix damping;             ///< D: Rayleigh alpha M + beta K + bushing dampers
  PartitionedMatrix stiffness;           ///< K
  PartitionedMatrix coriolis;            ///< C1 per kg/s: C(Phi) = Phi C1
  PartitionedMatrix flow_stiffness;      ///< N2 per (kg/s)^2
  PartitionedMatrix pressure_stiffness;  ///< Np per Pa
  /// R (n x 6): the free DOFs' rigid-body motion for a unit casing motion x0 about the casing
  /// reference point, so that q = q_r + R x0 (docs/formulation.md §7).
  MatrixX6 rigid_influence;

  std::size_t size() const { return dofs.size(); }
  /// K + Phi^2 N2 + p Np (free partition) at mass flow Phi [kg/s] and pressure p [Pa].
  SparseMatrix operating_stiffness(double mass_flow, double pressure) const;
};

/// Assembles the model. Throws InputError on an inconsistent model, MechanismError when a part
/// of the model is tied to no support and not to the casing, or a free DOF has no stiffness
/// (both name the nodes and directions), NumericalError when the static solve
/// of the steady fluid load fails (a model that floats freely cannot carry it: support it, or use
/// FluidForceModel::conventional). The optional progress is called as elements are added
/// ("elements", elements done, total) and before the static solve of the steady fluid load
/// ("steady fluid load", 0, 0).
System assemble(const Model& model, const AssemblyOptions& options = {},
                const ProgressCallback& progress = {});

}  // namespace cmfm
