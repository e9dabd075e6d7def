// cmfm/modal/reduced_model.hpp: projection of a System on a mass-orthonormal basis (thesis Eq. 2.4,
// 2.9-2.11, 2.26).
//
// With q = V z and V^T M V = I:
//   z'' + (D_red + Phi C_red) z' + (K_red + Phi^2 N2_red + p Np_red) z = V^T f - F_dis a0 - ...
// where C_red = V^T C1 V is per kg/s (skew-symmetric between fixed ends), N2_red per (kg/s)^2,
// Np_red per Pa, and F_dis = V^T (M11 R + M12) couples the casing accelerations a0 (3
// translations, 3 rotations about the casing reference point) into the modes (docs/formulation.md §7,
// casing and partitions; the thesis' V^T M12 in its absolute coordinates).
#pragma once

#include <Eigen/Core>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/modal/undamped_modes.hpp"
#include "cmfm/progress.hpp"

namespace cmfm {

struct ReducedModel {
  Eigen::MatrixXd basis;               ///< V (n x m), V^T M V = I
  Eigen::MatrixXd stiffness;           ///< K_red = V^T K V (diag(omega_i^2) for undamped modes)
  Eigen::MatrixXd damping;             ///< D_red = V^T D V (Rayleigh and dampers; no modal damping)
  Eigen::MatrixXd coriolis;            ///< C_red = V^T C1 V per kg/s
  Eigen::MatrixXd flow_stiffness;      ///< N2_red = V^T N2 V per (kg/s)^2
  Eigen::MatrixXd pressure_stiffness;  ///< Np_red = V^T Np V per Pa
  Eigen::Matrix<double, Eigen::Dynamic, 6> casing_inertia;   ///< F_dis = V^T (M11 R + M12) [kg, kg m]
  Eigen::Matrix<double, Eigen::Dynamic, 6> casing_coriolis;  ///< V^T (C1 R + C1_12) per kg/s

  Eigen::Index size() const { return basis.cols(); }
  /// K_red + Phi^2 N2_red + p Np_red.
  Eigen::MatrixXd operating_stiffness(double mass_flow, double pressure) const;
};

/// Projects the system on `basis` (n x m, columns M-orthonormal: V^T M V = I to round-off).
/// Throws InputError when the basis has the wrong number of rows or is not M-orthonormal to 1e-8.
ReducedModel reduce(const System& system, const Eigen::MatrixXd& basis);

/// The undamped modes plus static-correction vectors for the Coriolis force (Craig-Bampton-like
/// residual vectors): w_i = K^-1 C1 v_i for the first `corrected` modes, the exact first-order
/// shape of the Coriolis distortion that modal truncation leaves out, and with
/// ModalBasis::coriolis_correction_terms > 1 also K^-1 M w_i, ... (the next terms of
/// (K - omega_i^2 M)^-1 C1 v_i; ModalOptions::coriolis_correction_terms). The augmented basis is
/// M-orthonormalised and rotated (Rayleigh-Ritz) so that V^T M V = I and V^T K V is diagonal;
/// vectors that add nothing (within 1e-10) are dropped. When `modes` carries
/// coriolis_correction vectors (ModalOptions::coriolis_correction), they are used instead of a
/// new factorisation of K. Throws NumericalError when K is singular (a free-floating model:
/// correction needs a supported one).
Eigen::MatrixXd coriolis_corrected_basis(const System& system, const ModalBasis& modes, int corrected,
                                         const ProgressCallback& progress = {});

/// A reduced model with the basis it was built on: undamped modes, then the Coriolis correction
/// vectors of the first `corrected_modes` of them (coriolis_corrected_basis; after
/// orthogonalisation `correction_vectors` of them are kept).
struct ReducedBasis {
  ModalBasis modes;
  ReducedModel model;
  int corrected_modes = 0;
  int correction_vectors = 0;
};

}  // namespace cmfm
