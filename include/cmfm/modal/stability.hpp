// cmfm/modal/stability.hpp: is an operating point (mass flow Phi, pressure p) stable? The one
// assessment every command runs (issue 13; Paidoussis vol. 1 ch. 3, the stability of pipes
// conveying fluid).
//
// Two checks, of different cost and reach:
//  - the eigenvalues s of the quadratic problem (K + N + s (C + D) + s^2 M) v = 0, N = Phi^2 N2
//    + p Np, C = Phi C1, projected on a reduced basis (all 2m of them, not only the listed
//    modes): the point is unstable when some Re s > growth_tolerance * max |s|. A real such s is a
//    divergence (a frequency has gone through zero), a complex one flutter. This is the verdict
//    `stable`; it covers both kinds but only within the basis.
//  - a Cholesky attempt of the full sparse sym(K + N) + delta M (delta the round-off threshold of
//    a zero eigenvalue, so that rigid-body modes pass): it succeeds exactly when no undamped
//    frequency has gone through zero (omega^2 > -delta), the divergence check of the full model
//    without a basis. It fails also where a conservative gyroscopic system is held stable by its
//    Coriolis coupling alone (the clamped pipe between its second divergence and coupled-mode
//    flutter); any dissipation destroys that stability (Kelvin-Tait-Chetaev theorem).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/constants.hpp"
#include "cmfm/control/state_space_file.hpp"
#include "cmfm/modal/coriolis_modes.hpp"
#include "cmfm/modal/reduced_model.hpp"

namespace cmfm {

struct UnstableEigenvalue {
  enum class Kind { divergence, flutter };
  std::complex<double> eigenvalue;  ///< s [rad/s], Re s > 0, Im s >= 0 (one of a conjugate pair)
  Kind kind = Kind::divergence;     ///< divergence: s real (to 1e-6 |s|); flutter: s oscillates
  double growth_rate() const { return eigenvalue.real(); }                ///< [1/s]
  double frequency_hz() const { return eigenvalue.imag() / (2.0 * pi); }  ///< [Hz]
};

struct Stability {
  bool stable = true;
  double max_growth_rate = 0.0;  ///< max Re s over every eigenvalue [1/s]
  std::complex<double> worst;    ///< the eigenvalue with the largest real part
  /// Re s > growth_tolerance * max |s|, one per conjugate pair, largest growth rate first.
  std::vector<UnstableEigenvalue> unstable;
  int eigenvalue_count = 0;  ///< how many eigenvalues were examined (2m for a basis of m)
};

/// Classifies a spectrum (of a state matrix A, or of the quadratic problem): Re s >
/// growth_tolerance * max |s| is unstable. Throws InputError for a non-positive tolerance or an
/// empty or non-finite spectrum.
Stability classify_spectrum(const Eigen::VectorXcd& eigenvalues, double growth_tolerance = 1e-9);

/// All 2m eigenvalues of the projected quadratic problem at `conditions`, classified.
/// Throws as coriolis_eigenvalues.
Stability assess_stability(const ReducedModel& reduced, const OperatingConditions& conditions,
                           double modal_damping_ratio = 0.0, double growth_tolerance = 1e-9);

/// Number of negative eigenvalues of sym(K_red + Phi^2 N2_red + p Np_red) below -1e-10 of the
/// largest |eigenvalue| (Sylvester's inertia): how many reduced frequencies have gone through
/// zero. It changes only where the stiffness is singular, that is where s = 0 is an eigenvalue
/// of the quadratic problem.
int negative_stiffness_count(const ReducedModel& reduced, const OperatingConditions& conditions);

/// True when the full sym(K + Phi^2 N2 + p Np) + delta M is positive definite (a sparse
/// Cholesky factorisation succeeds), delta = default_zero_eigenvalue(system): no undamped
/// frequency of the full model has gone through zero. Throws InputError for non-finite
/// conditions.
bool operating_stiffness_positive_definite(const System& system, const OperatingConditions& conditions);

/// The verdict at an operating point from both checks: a spectrum (of the projected quadratic
/// problem, or of a state matrix A on that basis) and the full stiffness test.
struct OperatingPointStability {
  Stability stability;                      ///< the spectrum's verdict, made unstable as below
  std::string checked;                      ///< which spectrum, on which basis, with which damping
  bool stiffness_positive_definite = true;  ///< operating_stiffness_positive_definite
  /// The full stiffness is indefinite but the basis has no direction of negative stiffness: the
  /// diverged modes lie outside the basis (far below the shift of the modal solver), so its
  /// spectrum cannot show them, and the point is unstable (divergence) from the stiffness test.
  bool divergence_outside_basis = false;
  int basis_size = 0;  ///< m, the number of basis vectors
  OperatingConditions conditions;
};

/// The projected quadratic problem's 2m eigenvalues and the full stiffness at `conditions`;
/// `checked` says in words what was checked (for reports). Throws as assess_stability.
OperatingPointStability assess_operating_point(const System& system, const ReducedModel& reduced,
                                               const OperatingConditions& conditions,
                                               double modal_damping_ratio, const std::string& checked);

/// The eigenvalues of a state matrix A built on the basis `reduced` (what state_space writes) and
/// the full stiffness. Throws NumericalError when the eigensolver of A does not converge.
OperatingPointStability assess_state_matrix(const System& system, const ReducedModel& reduced,
                                            const Eigen::MatrixXd& a, const OperatingConditions& conditions,
                                            const std::string& checked);

/// One unstable eigenvalue in words: "divergence, s = 96 rad/s (growth rate 96 1/s)" or
/// "flutter, s = 0.5 +- 612i rad/s (growth rate 0.5 1/s at 97.4 Hz)".
std::string describe(const UnstableEigenvalue& eigenvalue);

/// What makes the point unstable, in words: its three fastest-growing eigenvalues (divergence or
/// flutter, growth rate, frequency) and their count, or the stiffness test's divergence. "" for a
/// stable point.
std::string describe_instability(const OperatingPointStability& verdict);

/// The verdict as the state-space file records it.
control::StabilityRecord stability_record(const OperatingPointStability& verdict);

}  // namespace cmfm
