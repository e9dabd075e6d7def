// cmfm/modal/flow_sweep.hpp: Coriolis modes against mass flow on a reduced model, with the modes tracked
// from step to step and the first loss of stability located by bisection (thesis §2.3.1; the
// divergence and flutter of pipes conveying fluid, Paidoussis vol. 1 ch. 3-4).
//
// The reduced model is built once (C1, N2 and Np are per unit flow and pressure), so a step is
// one dense eigensolve of the 2m x 2m companion form.
//   - tracking: mode j of a step continues the mode i of the previous step with the largest
//     MAC_ij = |z_i^H z_j|^2 / (|z_i|^2 |z_j|^2) (greedy, best pairs first);
//   - stability: the step is unstable when some eigenvalue of the whole reduced problem (not
//     only the tracked modes) has Re s > growth_tolerance * |s|_max (assess_stability,
//     cmfm/modal/stability.hpp); the kind is divergence when that eigenvalue is real (a frequency has
//     gone through zero), flutter when it oscillates (a growth rate has crossed zero at omega > 0);
//   - between two stable steps whose reduced stiffness has a different number of negative
//     eigenvalues, the change points are located and probed: a divergence window that opens and
//     closes within one step is found. A flutter window that does so is not (the resolution
//     limit of the grid).
#pragma once

#include <optional>
#include <vector>

#include "cmfm/modal/coriolis_modes.hpp"
#include "cmfm/modal/reduced_model.hpp"
#include "cmfm/modal/stability.hpp"

namespace cmfm {

struct SweepOptions {
  CoriolisModeOptions modes;          ///< count, target and modal damping of each step
  double growth_tolerance = 1e-9;     ///< relative to the largest |s| of the reduced problem
  double bisection_tolerance = 1e-9;  ///< relative accuracy of the critical flow
};

struct CriticalFlow {
  enum class Kind { divergence, flutter };
  Kind kind = Kind::divergence;
  double mass_flow = 0.0;     ///< Phi_cr [kg/s], bracketed to bisection_tolerance
  double frequency_hz = 0.0;  ///< of the mode losing stability (0 for divergence)
  int bisection_steps = 0;
  /// The first step is unstable already: mass_flow is that step's, the loss of stability is
  /// below the swept range (no crossing was located).
  bool starts_unstable = false;
  /// Both neighbouring steps are stable: the window was found inside the step from a change of
  /// the reduced stiffness' negative eigenvalue count.
  bool inside_step = false;
};

struct FlowSweepStep {
  double mass_flow = 0.0;
  /// In tracked order: modes[j] continues modes[j] of the step before. Modal coordinates z only
  /// (shape empty): v = reduced.basis * z, and a sensor reads g V z.
  std::vector<CoriolisMode> modes;
  std::vector<double> mac;       ///< MAC with the previous step's mode (1 for the first step)
  double max_growth_rate = 0.0;  ///< max Re s over the whole reduced problem [1/s]
  bool stable = true;
  std::vector<UnstableEigenvalue> unstable;  ///< of the whole reduced problem, largest growth first
  int negative_stiffness = 0;                ///< negative_stiffness_count at this step
};

struct FlowSweep {
  std::vector<FlowSweepStep> steps;
  std::optional<CriticalFlow> critical;  ///< the first loss of stability between steps, if any
};

/// Sweeps `mass_flows` (monotonic) at pressure p. Throws InputError for an empty or
/// non-monotonic list or bad options, NumericalError when an eigensolve fails. A sweep that
/// starts unstable reports critical at its first flow with starts_unstable set.
FlowSweep sweep_flow(const ReducedModel& reduced, const std::vector<double>& mass_flows, double pressure,
                     const SweepOptions& options = {});

/// Reorders `current` to continue `previous` by MAC (greedy); returns the MAC of each pair.
/// Modes use their modal coordinates z (same basis) when both have them, else their shapes.
std::vector<double> track_modes(const std::vector<CoriolisMode>& previous,
                                std::vector<CoriolisMode>& current);

}  // namespace cmfm
