// cmfm/modal/coriolis_modes.hpp: the quadratic eigenproblem of a fluid-conveying structure (thesis
// Eq. 2.12, with damping and the flow stiffness):
//
//   (K + N + s (C + D) + s^2 M) v = 0,  C = Phi C1,  N = Phi^2 N2 + p Np,  s = -sigma + i omega,
//
// whose complex modes carry the Coriolis distortion. Each mode is normalised as the thesis does,
// v^T M v = 1 (no conjugate): then Re(v) is the conventional mode and Im(v) the Coriolis
// distortion mode, proportional to Phi at small flow.
//
// Two solvers:
//  - coriolis_modes(ReducedModel, ...): projection on a mass-orthonormal basis (undamped modes,
//    optionally with coriolis_corrected_basis) and a dense eigensolve of the 2m x 2m companion
//    form. The fast path, used by the sweeps.
//  - coriolis_modes_sparse(System, ...): the full linearisation, by Spectra's shift-invert
//    Arnoldi around a complex target i omega_t with a KLU factorisation of the complex matrix
//    K + N + sigma (C + D) + sigma^2 M (the check of the projection).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/constants.hpp"
#include "cmfm/modal/reduced_model.hpp"
#include "cmfm/model/operating_conditions.hpp"
#include "cmfm/progress.hpp"

namespace cmfm {

struct CoriolisModeOptions {
  int count = 6;  ///< modes wanted (each a pair s, conj(s); the one with omega >= 0 is kept)
  /// Modes nearest this frequency [Hz] are returned, sorted by frequency; 0 means the lowest.
  double target_hz = 0.0;
  /// Modal damping ratio added to every basis mode in the projection, D_red += 2 zeta omega_i
  /// (modal damping lives in the reduced model). 0: only the assembled D.
  double modal_damping_ratio = 0.0;
  double tolerance = 1e-12;   ///< sparse solver: relative tolerance of the Ritz values
  int max_iterations = 1000;  ///< sparse solver: Arnoldi restarts
  /// Projection: also form the full shapes v = V z (n entries per mode). Off, a mode carries
  /// its modal coordinates z only (sweeps: the sensors' rows can be projected instead, g V).
  bool shapes = true;
};

struct CoriolisMode {
  std::complex<double> eigenvalue;  ///< s [rad/s]: Re s = growth rate, Im s = omega
  Eigen::VectorXcd shape;           ///< v on the free DOFs, v^T M v = 1 (empty if not asked for)
  Eigen::VectorXcd modal;           ///< z (projection only: v = V z), empty for the sparse solver
  /// ||Q(s) x|| / (||K x|| + |s| ||(C + D) x|| + |s|^2 ||M x||) with x = v and the full matrices
  /// for the sparse solver, but x = z and the reduced matrices for the projection (the projected
  /// shapes leave a full-problem residual of the truncation's size, 1e-7 on the window example).
  /// The sparse solver's vectors converge best near the target: solve around the mode wanted.
  double residual = 0.0;

  double omega() const { return eigenvalue.imag(); }                      ///< [rad/s]
  double frequency_hz() const { return eigenvalue.imag() / (2.0 * pi); }  ///< [Hz]
  double growth_rate() const { return eigenvalue.real(); }                ///< [1/s], > 0 unstable
  /// zeta = -Re s / |s| (0 for s = 0).
  double damping_ratio() const;
};

/// Modes of the projected problem. Throws InputError for a bad count or non-finite conditions,
/// NumericalError when the dense eigensolver fails.
std::vector<CoriolisMode> coriolis_modes(const ReducedModel& reduced, const OperatingConditions& conditions,
                                         const CoriolisModeOptions& options = {});

/// All 2m eigenvalues of the projected problem (both members of each pair), without vectors:
/// for stability checks. Throws as coriolis_modes.
Eigen::VectorXcd coriolis_eigenvalues(const ReducedModel& reduced, const OperatingConditions& conditions,
                                      double modal_damping_ratio = 0.0);

/// The `count` modes of the full sparse problem nearest i 2 pi target_hz (target 0: the lowest;
/// the shift is then placed just above zero). Throws InputError for a bad count, NumericalError
/// when the factorisation fails (a shift on an eigenvalue) or the Arnoldi iteration does not
/// converge (with the converged count). modal_damping_ratio must be 0 (it exists only in a
/// reduced model).
std::vector<CoriolisMode> coriolis_modes_sparse(const System& system, const OperatingConditions& conditions,
                                                const CoriolisModeOptions& options = {},
                                                const ProgressCallback& progress = {});

/// Scales v so that v^T M v = 1 and the entry of largest modulus has a positive real part.
/// Returns false (leaving v) when v^T M v is zero to round-off (an exceptional point).
bool normalise_coriolis_shape(Eigen::VectorXcd& shape, const SparseMatrix& mass);

}  // namespace cmfm
