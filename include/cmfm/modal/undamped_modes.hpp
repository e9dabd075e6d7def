// cmfm/modal/undamped_modes.hpp: undamped modes of an assembled System.
//
// Solves (K + N_s) v = omega^2 M v for the modes nearest a shift sigma, where
// N_s = sym(Phi^2 N2 + p Np) is the symmetric part of the flow and pressure stiffness (N is not
// symmetric at a free outlet; the whole N enters the quadratic eigenproblem, not this one).
// Method: Spectra's SymGEigsShiftSolver in shift-invert mode, with a CHOLMOD factorisation of
// K + N_s - sigma M (KLU sparse LU where that matrix is indefinite, i.e. beyond a divergence).
// The modes are mass-normalised, V^T M V = I, and sorted by omega^2.
//
// Example:
//   cmfm::System system = cmfm::assemble(model);
//   cmfm::ModalOptions options;
//   options.count = 10;
//   cmfm::ModalBasis modes = cmfm::undamped_modes(system, options);
//   double f1 = modes.frequency_hz(0);
#pragma once

#include <Eigen/Core>
#include <optional>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/progress.hpp"

namespace cmfm {

struct ModalOptions {
  int count = 10;  ///< number of modes nev (1 <= nev < number of free DOFs)
  /// Shift sigma [rad^2/s^2]; the modes nearest it are found. The default is negative so that
  /// K - sigma M is positive definite even with rigid-body modes (sigma = 0 fails on them).
  double shift = -1.0;
  double mass_flow = 0.0;     ///< Phi [kg/s] for N = Phi^2 N2 + p Np
  double pressure = 0.0;      ///< p [Pa]
  double tolerance = 1e-10;   ///< relative tolerance of the Ritz values (Spectra)
  int max_iterations = 1000;  ///< restarts of the implicitly restarted Lanczos method
  /// |omega^2| below this counts as a zero-energy mode [rad^2/s^2]; used to detect mechanisms
  /// (a supported model must have none, a free one at most six). Default (unset): each mode
  /// against 100 times the round-off of its own eigenvalue (see default_zero_eigenvalue).
  std::optional<double> zero_eigenvalue;
  bool check_mechanisms = true;  ///< throw MechanismError on a zero-energy mode of a supported model
  /// Also solve (K_s - sigma M) w_i = C1 v_i for the first N modes with the eigensolver's own
  /// factorisation: the static-correction vectors of coriolis_corrected_basis, for the price of
  /// N solves instead of a second factorisation (ModalBasis::coriolis_correction).
  int coriolis_correction = 0;
  /// Terms of the correction per mode (1 to 3): w_i1 = (K_s - sigma M)^-1 C1 v_i and
  /// w_i(t+1) = (K_s - sigma M)^-1 M w_it, the first terms of the Neumann series
  /// (K - omega_i^2 M)^-1 = sum_t omega_i^(2(t-1)) (K^-1 M)^(t-1) K^-1 of the exact first-order
  /// Coriolis distortion. What the basis then misses of it shrinks like
  /// (omega_i / omega_(m+1))^(2 t), omega_(m+1) the first mode left out.
  int coriolis_correction_terms = 1;
};

struct ModalBasis {
  Eigen::VectorXd eigenvalues;  ///< omega^2 [rad^2/s^2], ascending; negative beyond a divergence
  Eigen::MatrixXd shapes;       ///< V (n x count), V^T M V = I
  /// (K_s - sigma M)^-1 C1 v_i, and the further terms (ModalOptions::coriolis_correction_terms),
  /// for the first ModalOptions::coriolis_correction modes: n x (N terms), mode by mode (the
  /// columns of mode i are i terms ... i terms + terms - 1).
  Eigen::MatrixXd coriolis_correction;
  int coriolis_correction_terms = 1;  ///< terms per corrected mode in coriolis_correction
  int iterations = 0;                 ///< Lanczos restarts used
  int operations = 0;                 ///< shift-invert solves used

  int count() const { return static_cast<int>(eigenvalues.size()); }
  /// omega_i [rad/s]: sqrt(omega^2), or minus sqrt(-omega^2) for a negative eigenvalue.
  double omega(int i) const;
  /// f_i = omega_i / (2 pi) [Hz].
  double frequency_hz(int i) const;
};

/// max(1e-6, 1e-13 max_j K_jj / M_jj) [rad^2/s^2]: a bound on the round-off of a computed zero
/// eigenvalue over the whole model. The mechanism check does not use it: it judges each mode
/// against the round-off of its own eigenvalue (100 eps sqrt(sum_jk (K_jk v_j v_k)^2)), which
/// a soft mode of a large model (0.8 Hz at W = 2 m) passes and this bound did not.
double default_zero_eigenvalue(const System& system);

/// Throws MechanismError (naming the DOFs that move) when the model has a zero-energy mode it
/// should not have: any in a supported model, more than six in a free one. Solves for the lowest
/// seven modes; cmfm check uses it. Throws NumericalError when the lowest modes lie between one
/// and 100 round-offs of zero (a mesh too fine for its section: they can be neither computed nor
/// called a mechanism). The optional progress is the eigensolver's, as for undamped_modes.
void check_mechanisms(const System& system, const ProgressCallback& progress = {});

/// Undamped modes. Throws InputError for a bad count or a non-finite option, NumericalError when
/// the factorisation fails or the eigensolver does not converge (it reports how many of the
/// requested modes converged), MechanismError when a supported model has a zero-energy mode
/// (naming the nodes and directions that move) or a free one has more than six. The optional
/// progress is called after each shift-invert solve ("eigensolver", solves done, 0).
ModalBasis undamped_modes(const System& system, const ModalOptions& options = {},
                          const ProgressCallback& progress = {});

/// The rigid-body mass of the casing motion x0: R^T M11 R + R^T M12 + M12^T R + M22 [kg, kg m,
/// kg m^2], about the casing reference point (its (0, 0) entry is the total moving mass).
Matrix6 rigid_body_mass(const System& system);

/// The effective modal mass of every mode for each casing motion x, y, z, Rx, Ry, Rz (m x 6,
/// [kg] and [kg m^2]): Gamma_id^2 with Gamma = V^T (M11 R + M12), the participation of mode i in
/// the casing's inertia load. Over all modes of a model (V V^T = M11^-1) each column sums to the
/// diagonal of R^T M11 R + R^T M12 + M12^T R + M12^T M11^-1 M12: rigid_body_mass with M22 (the mass
/// the casing carries at its own nodes) replaced by the part of it the free DOFs feel.
Eigen::Matrix<double, Eigen::Dynamic, 6> effective_modal_masses(const System& system,
                                                                const ModalBasis& modes);

}  // namespace cmfm
