#include "cmfm/modal/phase_difference.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "../format.hpp"
#include "cmfm/error.hpp"

namespace cmfm {

using Complex = std::complex<double>;

ObservedMode observe_mode(const std::vector<CoriolisMode>& modes, int index,
                          const Eigen::RowVectorXd& first_sensor, const Eigen::RowVectorXd& second_sensor,
                          const SparseMatrix& mass, double degeneracy_tolerance) {
  if (index < 0 || index >= static_cast<int>(modes.size())) {
    throw InputError("mode " + std::to_string(index + 1),
                     "does not exist: " + std::to_string(modes.size()) + " modes were computed",
                     "ask for a mode from 1 to the number computed (or compute more)");
  }
  const CoriolisMode& chosen = modes[static_cast<std::size_t>(index)];
  if (first_sensor.size() != chosen.shape.size() || second_sensor.size() != chosen.shape.size()) {
    throw InputError("sensor rows",
                     "have " + std::to_string(first_sensor.size()) + " and " +
                         std::to_string(second_sensor.size()) + " entries for modes of " +
                         std::to_string(chosen.shape.size()) + " DOFs",
                     "build them with transducer_matrices on the same System");
  }
  std::vector<const CoriolisMode*> cluster;
  for (const CoriolisMode& other : modes) {
    if (std::abs(other.eigenvalue - chosen.eigenvalue) <= degeneracy_tolerance * std::abs(chosen.eigenvalue))
      cluster.push_back(&other);
  }
  ObservedMode observed{chosen, static_cast<int>(cluster.size()), 0.0};
  if (cluster.size() == 1)
    return observed;
  // Y (2 x g): the sensors' response to each member; the best-seen combination is Y's first
  // right singular vector.
  const Eigen::Index n = chosen.shape.size(), g = static_cast<Eigen::Index>(cluster.size());
  Eigen::MatrixXcd members(n, g);
  for (Eigen::Index j = 0; j < g; ++j)
    members.col(j) = cluster[static_cast<std::size_t>(j)]->shape;
  Eigen::MatrixXcd rows(2, n);
  rows.row(0) = first_sensor.cast<Complex>();
  rows.row(1) = second_sensor.cast<Complex>();
  const Eigen::MatrixXcd response = rows * members;
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(response, Eigen::ComputeFullV);
  const Eigen::VectorXd singular = svd.singularValues();
  if (!(singular[0] > 0))
    return observed;  // no member is seen: phase_difference reports it
  observed.second_combination_ratio = singular.size() > 1 ? singular[1] / singular[0] : 0.0;
  // The best-seen combination V_0 still contains an arbitrary amount of the combinations the
  // sensors do not see (singular values zero, to 1e-6 of the first: right singular vectors V_u).
  // They leave s1 and s2 alone but enter v^T M v and so the phase of the normalised mode: a
  // common phase of both sensors that Eq. 2.14's arctan x ~ x turns into an error (the sparse
  // solve's members are arbitrary combinations). Remove them in the bilinear M form,
  //   c = V_0 - V_u g,  (V_u^T B V_u) g = V_u^T B V_0,  B = U^T M U,
  // so that v = U c is M-orthogonal (v^T M w = 0) to every unseen combination w = U V_u.
  const Eigen::MatrixXcd right = svd.matrixV();
  Eigen::VectorXcd weights = right.col(0);
  Eigen::Index unseen_first = 1;
  while (unseen_first < singular.size() && singular[unseen_first] > 1e-6 * singular[0])
    ++unseen_first;
  const Eigen::Index unseen = g - unseen_first;
  if (unseen > 0) {
    const Eigen::MatrixXcd bilinear = members.transpose() * (mass.cast<Complex>() * members);
    const Eigen::MatrixXcd unseen_weights = right.rightCols(unseen);
    const Eigen::MatrixXcd gram = unseen_weights.transpose() * bilinear * unseen_weights;
    const Eigen::VectorXcd coupling = unseen_weights.transpose() * bilinear * weights;
    weights -= unseen_weights * gram.fullPivLu().solve(coupling);
  }
  observed.mode.shape = members * weights;
  if (chosen.modal.size() > 0) {
    Eigen::MatrixXcd modal(chosen.modal.size(), g);
    for (Eigen::Index j = 0; j < g; ++j)
      modal.col(j) = cluster[static_cast<std::size_t>(j)]->modal;
    observed.mode.modal = modal * weights;
  }
  // Renormalise v^T M v = 1 (and the modal coordinates with the same factor).
  const Eigen::VectorXcd before = observed.mode.shape;
  normalise_coriolis_shape(observed.mode.shape, mass);
  if (observed.mode.modal.size() > 0) {
    Eigen::Index k = 0;
    before.cwiseAbs().maxCoeff(&k);
    observed.mode.modal *= observed.mode.shape[k] / before[k];
  }
  return observed;
}

PhaseDifference phase_difference(const CoriolisMode& mode, const Eigen::RowVectorXd& first_sensor,
                                 const Eigen::RowVectorXd& second_sensor, double mass_flow) {
  if (first_sensor.size() != mode.shape.size() || second_sensor.size() != mode.shape.size()) {
    throw InputError("sensor rows", "do not match the mode's DOFs",
                     "build them with transducer_matrices on the same System");
  }
  PhaseDifference out;
  out.first = first_sensor.cast<Complex>() * mode.shape;
  out.second = second_sensor.cast<Complex>() * mode.shape;
  // A mode from an eigenproblem whose products overflowed (a mass flow far beyond any physical
  // one) reads NaN: a numerical failure, not a sensor that misses the mode.
  if (!std::isfinite(std::abs(out.first)) || !std::isfinite(std::abs(out.second)) ||
      !mode.shape.allFinite()) {
    throw NumericalError("phase difference",
                         "the sensor readings of the mode are not finite (the eigenproblem at mass flow " +
                             detail::format_number(mass_flow, 3) + " kg/s overflowed)",
                         "give a mass flow of a physical size (the divergence flow, from cmfm sweep --flow, "
                         "bounds the meaningful ones)");
  }
  // "Zero" relative to what the sensors would read of the largest displacement of the mode.
  const double reference = mode.shape.cwiseAbs().maxCoeff() *
                           std::max(first_sensor.cwiseAbs().sum(), second_sensor.cwiseAbs().sum());
  if (!(std::abs(out.first) > 1e-9 * reference) || !(std::abs(out.second) > 1e-9 * reference)) {
    throw InputError(
        "phase difference",
        "a sensor does not see this mode (|s1| = " + detail::format_number(std::abs(out.first), 3) +
            ", |s2| = " + detail::format_number(std::abs(out.second), 3) + ")",
        "pick a mode both sensors move in (an actuation mode), or sensors that see it");
  }
  if (!(mode.omega() > 0)) {
    throw InputError("phase difference", "the mode has no frequency (omega = 0), so no time lag",
                     "pick an oscillating mode");
  }
  // Antiphase: the real parts (the conventional mode) have opposite signs.
  out.antiphase = out.first.real() * out.second.real() < 0;
  double phase = std::arg(out.first / out.second) + (out.antiphase ? M_PI : 0.0);
  phase = std::remainder(phase, 2 * M_PI);  // (-pi, pi]
  out.exact = phase;
  out.ratio_approximation = out.first.imag() / out.first.real() - out.second.imag() / out.second.real();
  const Complex difference = 0.5 * (out.first - out.second), sum = 0.5 * (out.first + out.second);
  out.actuation = out.antiphase ? difference : sum;
  out.coriolis = out.antiphase ? sum : difference;
  out.common_mode_approximation = 2 * out.coriolis.imag() / out.actuation.real();
  out.time_lag = out.exact / mode.omega();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.sensitivity = mass_flow != 0 ? out.exact / mass_flow : nan;
  out.time_lag_sensitivity = mass_flow != 0 ? out.time_lag / mass_flow : nan;
  return out;
}

ModeReading read_mode(const CoriolisModeSolve& solve, const CoriolisModePick& pick, double mass_flow,
                      const Eigen::RowVectorXd& first_sensor, const Eigen::RowVectorXd& second_sensor,
                      const SparseMatrix& mass) {
  const auto observe = [&](const std::vector<CoriolisMode>& modes) {
    return observe_mode(modes, pick(modes), first_sensor, second_sensor, mass);
  };
  ModeReading out;
  out.modes = solve(mass_flow);
  out.observed = observe(out.modes);
  if (!(out.observed.mode.omega() > 0)) {
    throw ModeWithoutFrequency("mode at " + detail::format_number(mass_flow) + " kg/s",
                               "has no frequency there (omega = 0), so no phase difference or time lag",
                               "read a mode that oscillates (a lower mass flow, or another mode)");
  }
  out.phase = phase_difference(out.observed.mode, first_sensor, second_sensor, mass_flow);
  out.sensitivity_flow = mass_flow != 0 ? mass_flow : kProbeMassFlow;
  if (mass_flow != 0) {
    out.sensitivity_phase = out.phase;
  } else {
    const ObservedMode probe = observe(solve(kProbeMassFlow));
    out.sensitivity_phase = phase_difference(probe.mode, first_sensor, second_sensor, kProbeMassFlow);
  }
  return out;
}

int nearest_mode(const std::vector<CoriolisMode>& modes, double target_hz) {
  int nearest = modes.empty() ? -1 : 0;
  for (int i = 1; i < static_cast<int>(modes.size()); ++i) {
    if (std::abs(modes[static_cast<std::size_t>(i)].frequency_hz() - target_hz) <
        std::abs(modes[static_cast<std::size_t>(nearest)].frequency_hz() - target_hz))
      nearest = i;
  }
  return nearest;
}

std::pair<Eigen::RowVectorXd, Eigen::RowVectorXd> actuation_and_coriolis_rows(
    const Eigen::RowVectorXd& first_sensor, const Eigen::RowVectorXd& second_sensor, bool antiphase) {
  const double sign = antiphase ? 1.0 : -1.0;
  return {0.5 * (first_sensor - sign * second_sensor), 0.5 * (first_sensor + sign * second_sensor)};
}

}  // namespace cmfm
