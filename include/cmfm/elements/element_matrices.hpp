// cmfm/elements/element_matrices.hpp: element matrices (the formulation is derived in docs/formulation.md).
//
// Beam-type elements use the local frame x = axis (node a to node b), y from the orientation
// vector, z = x cross y, and the local DOF order [u1 v1 w1 rx1 ry1 rz1 u2 v2 w2 rx2 ry2 rz2]
// with ry = -dw/dx and rz = dv/dx. Local matrices are rotated to the global frame by
// rotate_to_global(). All integrals use 5-point Gauss-Legendre quadrature, exact for the
// polynomial degrees involved (at most 6).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmfm/model/model.hpp"

namespace cmfm {

using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Vector12 = Eigen::Matrix<double, 12, 1>;
using Matrix3x12 = Eigen::Matrix<double, 3, 12>;

/// The rotation lambda whose rows are the local axes in global coordinates
/// (x_local = lambda x_global). Throws InputError naming `element` if the nodes coincide or the
/// orientation vector is (nearly) parallel to the axis.
Matrix3 beam_frame(const Vector3& node_a, const Vector3& node_b, const Vector3& orientation,
                   const std::string& element);

/// k_global = T^T k_local T with T = blockdiag(lambda, lambda, lambda, lambda).
Matrix12 rotate_to_global(const Matrix12& local, const Matrix3& lambda);

/// Interdependent interpolation (Friedman & Kosmatka 1993) of a two-node beam; with zero shear
/// parameters these are the Hermite cubics of Euler-Bernoulli theory.
class BeamShape {
 public:
  /// length L [m]; shear parameters phi_y = 12 E Iz / (G A_sy L^2) (bending in x-y) and
  /// phi_z = 12 E Iy / (G A_sz L^2) (bending in x-z); 0 for Euler-Bernoulli.
  BeamShape(double length, double phi_y, double phi_z);

  /// Translations (u, v, w) at xi = x / L in [0, 1] from the 12 local DOFs.
  Matrix3x12 translation(double xi) const;
  /// d/dx of translation(xi).
  Matrix3x12 translation_derivative(double xi) const;
  /// Rotations (rx, ry, rz) of the cross-section at xi (bending rotations psi for Timoshenko).
  Matrix3x12 rotation(double xi) const;
  /// d/dx of rotation(xi).
  Matrix3x12 rotation_derivative(double xi) const;

  double length() const { return length_; }

 private:
  double length_, phi_y_, phi_z_;
};

/// The section and material data a beam element needs, resolved from a Model.
struct BeamProperties {
  double length = 0;            ///< L [m]
  double youngs_modulus = 0;    ///< E [Pa]
  double shear_modulus = 0;     ///< G [Pa]
  double density = 0;           ///< rho [kg/m^3]
  double area = 0;              ///< A [m^2]
  double second_moment_y = 0;   ///< Iy [m^4]
  double second_moment_z = 0;   ///< Iz [m^4]
  double torsion_constant = 0;  ///< J [m^4]
  double shear_area_y = 0;      ///< A_sy [m^2]; 0: rigid in shear
  double shear_area_z = 0;      ///< A_sz [m^2]; 0: rigid in shear
  BeamTheory theory = BeamTheory::euler_bernoulli;
  bool rotary_inertia = true;  ///< include the bending rotary inertia rho Iy, rho Iz in the mass

  /// Resolves a Beam of `model` (length from its nodes, shear areas from the section).
  static BeamProperties of(const Model& model, const Beam& beam);
  /// The shape functions of this element (shear parameters zero for Euler-Bernoulli).
  BeamShape shape() const;
};

/// Local stiffness from the strain energy (axial, torsion, bending and, for Timoshenko, shear).
Matrix12 beam_local_stiffness(const BeamProperties& beam);
/// Local consistent mass: translational, torsional rho (Iy + Iz), and the bending rotary inertia
/// rho Iy, rho Iz when beam.rotary_inertia.
Matrix12 beam_local_mass(const BeamProperties& beam);
/// Local geometric stiffness of an axial force N [N] (tension positive): N int(v'^2 + w'^2) dx.
Matrix12 beam_local_geometric_stiffness(const BeamProperties& beam, double axial_force);

/// Fluid terms of a tube element, per unit of their coefficient, in local coordinates; s runs
/// from node a to node b (the flow direction). See docs/formulation.md.
struct TubeFluidMatrices {
  Matrix12 mass;         ///< int N^T N ds, to be multiplied by rho_f A_f (translations only)
  Matrix12 coriolis;     ///< 2 int N^T N' ds, per kg/s
  Matrix12 centrifugal;  ///< -int N'^T N' ds, per unit P = Phi^2 / (rho_f A_f) + p A_f
  Matrix12 inlet_end;    ///< -N^T N' at s = 0, per unit P (used where the path starts here)
  Matrix12 outlet_end;   ///< +N^T N' at s = L, per unit P (used where the path ends here)
};
TubeFluidMatrices tube_local_fluid_matrices(const BeamShape& shape);

/// The fluid data of one tube element, resolved from a Model.
struct TubeFluidProperties {
  double fluid_density = 0;  ///< rho_f [kg/m^3]
  double bore_area = 0;      ///< A_f [m^2]
  double flow_fraction = 1;  ///< f_e: the share of the model's mass flow through the element
  bool path_starts = false;  ///< no tube delivers flow into node a: the inlet end term applies
  bool path_ends = false;    ///< no tube takes flow out of node b: the outlet end term applies

  /// The properties of every tube of `model`, in the order of model.tubes(). A path starts (ends)
  /// where flow leaves (enters) a node that no other tube feeds (drains).
  static std::vector<TubeFluidProperties> of(const Model& model);
};

/// A tube element's fluid terms in global coordinates, per unit of their coefficient
/// (docs/formulation.md §8.2, §8.4, §8.5), with P_e = f_e^2 / (rho_f A_f) per (kg/s)^2 and
/// P_e = A_f per Pa, and (...)_e = -int N'^T N' ds plus the end terms where the path ends.
struct TubeFluidElement {
  Matrix12 mass;                  ///< M_f,e = rho_f A_f int N^T N ds [kg]
  Matrix12 coriolis;              ///< f_e C1,e = f_e 2 int N^T N' ds, per kg/s of the model's flow
  Matrix12 flow_stiffness;        ///< N2,e = f_e^2 / (rho_f A_f) (...)_e, per (kg/s)^2
  Matrix12 pressure_stiffness;    ///< Np,e = A_f (...)_e, per Pa
  Vector12 steady_flow_load;      ///< -N2,e X on the undeformed centreline X, per (kg/s)^2
  Vector12 steady_pressure_load;  ///< -Np,e X, per Pa
};
/// The element's fluid terms from its local matrices (tube_local_fluid_matrices), its frame
/// (beam_frame) and its node positions, which give the centreline X (translations, zero rotations).
TubeFluidElement tube_fluid_element(const TubeFluidProperties& tube, const TubeFluidMatrices& local,
                                    const Matrix3& lambda, const Vector3& node_a, const Vector3& node_b);

/// Truss in global coordinates (6 translational DOFs of each node embedded in the 12 DOFs):
/// stiffness EA/L t t^T blocks and consistent mass rho A L / 6 [2 1; 1 2] per direction.
Matrix12 truss_stiffness(const Vector3& node_a, const Vector3& node_b, double axial_stiffness_ea);
Matrix12 truss_mass(double length, double mass_per_length);
/// Geometric stiffness of a truss with axial force N: N / L (I - t t^T) blocks.
Matrix12 truss_geometric_stiffness(const Vector3& node_a, const Vector3& node_b, double axial_force);

/// 6x6 mass matrix of a rigid body at its node (global):
/// [[m I, -m [c]x], [m [c]x, I_c - m [c]x^2]].
Matrix6 rigid_body_mass(const RigidBody& body);

/// Rigid transfer of a node's motion to a point: u_p = u_n + theta_n x (p - x_n), i.e.
/// [[I, -[r]x], [0, I]] with r = p - x_n.
Matrix6 rigid_transfer(const Vector3& from_node, const Vector3& to_point);

/// 12x12 global matrix of a bushing for a 6x6 local matrix (stiffness or damping).
Matrix12 bushing_matrix(const Matrix6& local, const Matrix3& frame, const Vector3& location,
                        const Vector3& node_a, const Vector3& node_b);

/// [v]x, the cross-product matrix: [v]x w = v x w.
Matrix3 cross_matrix(const Vector3& v);

}  // namespace cmfm
