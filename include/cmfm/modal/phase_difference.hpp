// cmfm/modal/phase_difference.hpp: what two displacement sensors see of a Coriolis mode (thesis
// §2.3.2, Eq. 2.14-2.20; App. B, Eq. B.19-B.33).
//
// A tube oscillating in an actuation mode v (v^T M v = 1) gives the sensors the complex
// amplitudes s1 = g1 v and s2 = g2 v (g: the sensors' rows on the free DOFs). The flow rotates
// their phases apart by
//   exact:                  dphi = arg(s1) - arg(s2)  (+ pi when the sensors are in antiphase,
//                                   as on either side of a twist axis), wrapped to (-pi, pi]
//   Eq. 2.14, first step:   Im(s1)/Re(s1) - Im(s2)/Re(s2)              (arctan x ~ x)
//   Eq. 2.17 / B.20:        2 Im(y_cor) / Re(y_act),  y_act, y_cor the differential and common
//                           mode (s1 -+ s2)/2 for antiphase sensors, the other way round for
//                           sensors in phase (App. B's translational actuation mode)
// and the time lag dt = dphi / omega; the sensitivities are dphi / Phi and dt / Phi.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <utility>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/error.hpp"
#include "cmfm/modal/coriolis_modes.hpp"

namespace cmfm {

/// A mode as the sensors see it. A degenerate eigenvalue (a straight round tube bends alike in
/// two planes) has a whole space of modes; only the combination the sensors see has a phase.
struct ObservedMode {
  CoriolisMode mode;     ///< the mode, or within a degenerate cluster the combination seen most
  int multiplicity = 1;  ///< modes with the same eigenvalue (to the tolerance)
  /// Within a cluster: the second singular value of the sensors' response to the cluster over
  /// the first. Near 0: one combination is seen and the phase is well defined; large: the
  /// sensors see two independent combinations and the phase depends on the excitation.
  double second_combination_ratio = 0.0;
};

/// Picks modes[index], or the combination of its degenerate cluster (eigenvalues within
/// `degeneracy_tolerance` relative) that maximises |g1 v|^2 + |g2 v|^2, freed of the
/// combinations the sensors do not see (made M-orthogonal to them, so that its phase does not
/// depend on how the eigensolver mixed the cluster) and renormalised v^T M v = 1. With
/// second_combination_ratio above ~1e-6 the sensors see two combinations and the phase is
/// arbitrary (cmfm coriolis warns, and refuses under --strict). Throws InputError for an index out of range
/// or rows of the wrong length.
ObservedMode observe_mode(const std::vector<CoriolisMode>& modes, int index,
                          const Eigen::RowVectorXd& first_sensor, const Eigen::RowVectorXd& second_sensor,
                          const SparseMatrix& mass, double degeneracy_tolerance = 1e-8);

struct PhaseDifference {
  std::complex<double> first, second;      ///< s1, s2 [m per unit modal amplitude]
  std::complex<double> actuation;          ///< y_act
  std::complex<double> coriolis;           ///< y_cor
  bool antiphase = false;                  ///< Re(s1) Re(s2) < 0: the pi of Eq. 2.14 is added
  double exact = 0.0;                      ///< dphi [rad]
  double ratio_approximation = 0.0;        ///< Eq. 2.14 first approximation [rad]
  double common_mode_approximation = 0.0;  ///< Eq. 2.17 / B.20 [rad]
  double time_lag = 0.0;                   ///< dt = dphi / omega [s]
  /// dphi / Phi [rad s/kg] and dt / Phi [s^2/kg = s per kg/s]; NaN at zero flow.
  double sensitivity = 0.0;
  double time_lag_sensitivity = 0.0;
};

/// The phase difference of a mode between two sensors at mass flow Phi. Throws InputError when a
/// sensor does not see the mode at all (s1 or s2 zero to round-off: the phase is undefined) or
/// the mode has no frequency (omega = 0).
PhaseDifference phase_difference(const CoriolisMode& mode, const Eigen::RowVectorXd& first_sensor,
                                 const Eigen::RowVectorXd& second_sensor, double mass_flow);

/// The rows of the differential and common-mode outputs of two sensors (Eq. 2.18-2.19): for
/// sensors in antiphase (either side of a twist axis) y_act = (g1 - g2)/2 and y_cor = (g1 + g2)/2,
/// for sensors in phase the other way round (App. B's translational actuation mode); `antiphase`
/// as PhaseDifference::antiphase. Times a basis V they are each output's participation per vector.
std::pair<Eigen::RowVectorXd, Eigen::RowVectorXd> actuation_and_coriolis_rows(
    const Eigen::RowVectorXd& first_sensor, const Eigen::RowVectorXd& second_sensor, bool antiphase);

/// The mass flow [kg/s] at which read_mode takes the flow sensitivity of a meter at zero flow:
/// small enough for the linear regime of any meter (dt is linear in Phi up to far larger flows),
/// large enough that dphi stays far above round-off.
inline constexpr double kProbeMassFlow = 1e-6;

/// The mode read has no frequency (omega = 0: a diverged mode, or a rigid-body one), so it has no
/// phase difference or time lag.
class ModeWithoutFrequency : public InputError {
 public:
  using InputError::InputError;
};

/// What the meter reads from one mode at a mass flow.
struct ModeReading {
  ObservedMode observed;              ///< the mode picked at the flow, as the sensors see it
  PhaseDifference phase;              ///< its phase difference at the flow
  double sensitivity_flow = 0.0;      ///< the flow the sensitivity is taken at [kg/s]
  PhaseDifference sensitivity_phase;  ///< at sensitivity_flow (phase when the flow is not 0)
  std::vector<CoriolisMode> modes;    ///< every mode solved at the flow
};

/// The modes at a mass flow (the projected or the sparse quadratic eigenproblem).
using CoriolisModeSolve = std::function<std::vector<CoriolisMode>(double mass_flow)>;
/// Which of the solved modes is the one read (an index into them).
using CoriolisModePick = std::function<int(const std::vector<CoriolisMode>&)>;

/// Solves at `mass_flow`, picks the mode, observes it with the two sensors (observe_mode) and takes
/// its phase difference there; the flow sensitivity dphi / Phi comes from the same solve, or at
/// zero flow (where dphi / Phi is 0 / 0) from a second solve at kProbeMassFlow. Throws what
/// `solve`, `pick`, observe_mode and phase_difference throw: ModeWithoutFrequency for a picked
/// mode with omega = 0, InputError for one a sensor does not see.
ModeReading read_mode(const CoriolisModeSolve& solve, const CoriolisModePick& pick, double mass_flow,
                      const Eigen::RowVectorXd& first_sensor, const Eigen::RowVectorXd& second_sensor,
                      const SparseMatrix& mass);

/// The index of the mode whose frequency is nearest `target_hz` (the first of equals): how the
/// modes of a sparse solve near a target are matched to an undamped mode. -1 for no modes.
int nearest_mode(const std::vector<CoriolisMode>& modes, double target_hz);

}  // namespace cmfm
