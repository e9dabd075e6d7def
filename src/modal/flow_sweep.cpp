#include "cmfm/modal/flow_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "cmfm/error.hpp"

namespace cmfm {

namespace {

double mac(const CoriolisMode& a, const CoriolisMode& b) {
  const bool modal = a.modal.size() > 0 && a.modal.size() == b.modal.size();
  const Eigen::VectorXcd& x = modal ? a.modal : a.shape;
  const Eigen::VectorXcd& y = modal ? b.modal : b.shape;
  const double denominator = x.squaredNorm() * y.squaredNorm();
  return denominator > 0 ? std::norm(x.dot(y)) / denominator : 0.0;
}

// The kind and frequency of the mode that loses stability: the fastest-growing one of an
// unstable step.
CriticalFlow losing_stability(const Stability& unstable) {
  const UnstableEigenvalue& worst = unstable.unstable.front();
  CriticalFlow critical;
  critical.kind = worst.kind == UnstableEigenvalue::Kind::divergence ? CriticalFlow::Kind::divergence
                                                                     : CriticalFlow::Kind::flutter;
  critical.frequency_hz = std::abs(worst.frequency_hz());
  return critical;
}

// The critical flow and kind between `low` (stable) and `high` (unstable there, `at_high`), by
// bisection on the stability verdict.
CriticalFlow bisect_critical_flow(const ReducedModel& reduced, double low, double high, Stability at_high,
                                  double pressure, const SweepOptions& options) {
  int bisection_steps = 0;
  while (std::abs(high - low) > options.bisection_tolerance * std::max(std::abs(low), std::abs(high)) &&
         bisection_steps < 200) {
    const double middle = 0.5 * (low + high);
    Stability at_middle = assess_stability(reduced, {middle, pressure}, options.modes.modal_damping_ratio,
                                           options.growth_tolerance);
    if (at_middle.stable) {
      low = middle;
    } else {
      high = middle;
      at_high = std::move(at_middle);
    }
    ++bisection_steps;
  }
  CriticalFlow critical = losing_stability(at_high);
  critical.mass_flow = 0.5 * (low + high);
  critical.bisection_steps = bisection_steps;
  return critical;
}

// An unstable flow strictly between two stable steps whose reduced stiffness has a different
// number of negative eigenvalues (`negative_low` at `low`, `negative_high` at `high`): such a
// change means a stiffness eigenvalue went through zero, i.e. s = 0 was an eigenvalue of the
// quadratic problem, and a divergence window may have opened and closed again between the grid
// points (the clamped pipe at beta = 0.5 diverges at u = 2 pi and is held stable again by its
// Coriolis coupling from u = 8.99, where its second stiffness eigenvalue goes negative). Each
// change point is located by bisection on the count and the problem probed just beyond it, where
// a divergence grows as the square root of the distance. A window that opens without a
// stiffness eigenvalue going through zero (flutter) and closes within one step is not found.
struct InsideStep {
  double mass_flow;
  Stability stability;
};
std::optional<InsideStep> unstable_inside_step(const ReducedModel& reduced, double low, int negative_low,
                                               double high, int negative_high, double pressure,
                                               const SweepOptions& options) {
  auto negative_at = [&](double flow) { return negative_stiffness_count(reduced, {flow, pressure}); };
  // Every pass moves past one change point; the count cannot change more often than it has
  // eigenvalues.
  for (Eigen::Index pass = 0; pass < reduced.size() && negative_low != negative_high; ++pass) {
    double before = low, after = high;
    for (int step = 0;
         step < 200 &&
         std::abs(after - before) > options.bisection_tolerance * std::max(std::abs(before), std::abs(after));
         ++step) {
      const double middle = 0.5 * (before + after);
      (negative_at(middle) == negative_low ? before : after) = middle;
    }
    for (const double probe : {after, after + 1e-3 * (high - after)}) {
      Stability at_probe = assess_stability(reduced, {probe, pressure}, options.modes.modal_damping_ratio,
                                            options.growth_tolerance);
      if (!at_probe.stable)
        return InsideStep{probe, std::move(at_probe)};
    }
    low = after;
    negative_low = negative_at(after);
  }
  return std::nullopt;
}

}  // namespace

std::vector<double> track_modes(const std::vector<CoriolisMode>& previous,
                                std::vector<CoriolisMode>& current) {
  const std::size_t p = previous.size(), c = current.size();
  std::vector<std::pair<double, std::pair<std::size_t, std::size_t>>> pairs;
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < c; ++j)
      pairs.push_back({mac(previous[i], current[j]), {i, j}});
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<long> match(p, -1);
  std::vector<bool> used(c, false);
  std::vector<double> values(c, 0.0);
  for (const auto& [value, ij] : pairs) {
    const auto [i, j] = ij;
    if (match[i] >= 0 || used[j])
      continue;
    match[i] = static_cast<long>(j);
    used[j] = true;
  }
  std::vector<CoriolisMode> ordered;
  std::vector<double> macs;
  for (std::size_t i = 0; i < p; ++i) {
    if (match[i] < 0)
      continue;
    ordered.push_back(current[static_cast<std::size_t>(match[i])]);
    macs.push_back(mac(previous[i], ordered.back()));
  }
  // Modes that continue none of the previous ones (the window moved) go last.
  for (std::size_t j = 0; j < c; ++j) {
    if (used[j])
      continue;
    ordered.push_back(current[j]);
    macs.push_back(0.0);
  }
  current = std::move(ordered);
  return macs;
}

FlowSweep sweep_flow(const ReducedModel& reduced, const std::vector<double>& mass_flows, double pressure,
                     const SweepOptions& options) {
  if (mass_flows.empty())
    throw InputError("flow sweep", "has no steps", "give at least one mass flow");
  for (std::size_t i = 0; i < mass_flows.size(); ++i) {
    if (!std::isfinite(mass_flows[i]))
      throw InputError("flow sweep", "a mass flow is not finite", "give finite mass flows");
    if (i >= 2 && (mass_flows[i] - mass_flows[i - 1]) * (mass_flows[1] - mass_flows[0]) <= 0) {
      throw InputError("flow sweep", "the mass flows are not strictly monotonic",
                       "give increasing (or decreasing) flows");
    }
  }
  if (mass_flows.size() == 2 && mass_flows[0] == mass_flows[1]) {
    throw InputError("flow sweep", "the mass flows are not strictly monotonic",
                     "give increasing (or decreasing) flows");
  }
  if (!(options.growth_tolerance > 0) || !(options.bisection_tolerance > 0)) {
    throw InputError("flow sweep", "the growth and bisection tolerances must be positive",
                     "leave them at their defaults");
  }
  // Modal coordinates only: n-long shapes for every mode of every step would dominate the time.
  CoriolisModeOptions modal_only = options.modes;
  modal_only.shapes = false;
  FlowSweep sweep;
  for (const double flow : mass_flows) {
    FlowSweepStep step;
    step.mass_flow = flow;
    step.modes = coriolis_modes(reduced, {flow, pressure}, modal_only);
    step.mac = sweep.steps.empty() ? std::vector<double>(step.modes.size(), 1.0)
                                   : track_modes(sweep.steps.back().modes, step.modes);
    Stability at_step = assess_stability(reduced, {flow, pressure}, options.modes.modal_damping_ratio,
                                         options.growth_tolerance);
    step.max_growth_rate = at_step.max_growth_rate;
    step.stable = at_step.stable;
    step.unstable = at_step.unstable;
    step.negative_stiffness = negative_stiffness_count(reduced, {flow, pressure});
    if (!sweep.critical && sweep.steps.empty() && !step.stable) {
      // Unstable from the first step: no crossing was seen, the critical flow is below the range.
      CriticalFlow critical = losing_stability(at_step);
      critical.mass_flow = flow;
      critical.starts_unstable = true;
      sweep.critical = critical;
    } else if (!sweep.critical && !sweep.steps.empty()) {
      const FlowSweepStep& previous = sweep.steps.back();
      if (!step.stable) {
        sweep.critical = bisect_critical_flow(reduced, previous.mass_flow, flow, at_step, pressure, options);
      } else if (step.negative_stiffness != previous.negative_stiffness) {
        if (std::optional<InsideStep> inside =
                unstable_inside_step(reduced, previous.mass_flow, previous.negative_stiffness, flow,
                                     step.negative_stiffness, pressure, options)) {
          sweep.critical = bisect_critical_flow(reduced, previous.mass_flow, inside->mass_flow,
                                                std::move(inside->stability), pressure, options);
          sweep.critical->inside_step = true;
        }
      }
    }
    sweep.steps.push_back(std::move(step));
  }
  return sweep;
}

}  // namespace cmfm
