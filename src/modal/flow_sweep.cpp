#include "cmfm/flow_sweep.hpp"

#include <algorithm>
#include <cmath>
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

struct Stability {
  double max_growth_rate = 0.0;
  std::complex<double> worst;  // the eigenvalue with the largest real part
  bool stable = true;
};

Stability stability(const ReducedModel& reduced, double mass_flow, double pressure,
                    const SweepOptions& options) {
  const Eigen::VectorXcd eigenvalues =
      coriolis_eigenvalues(reduced, {mass_flow, pressure}, options.modes.modal_damping_ratio);
  Eigen::Index worst = 0;
  Stability out;
  out.max_growth_rate = eigenvalues.real().maxCoeff(&worst);
  out.worst = eigenvalues[worst];
  out.stable = !(out.max_growth_rate > options.growth_tolerance * eigenvalues.cwiseAbs().maxCoeff());
  return out;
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
    const Stability s = stability(reduced, flow, pressure, options);
    step.max_growth_rate = s.max_growth_rate;
    step.stable = s.stable;
    if (!sweep.critical && !step.stable) {
      CriticalFlow critical;
      std::complex<double> worst = s.worst;
      if (!sweep.steps.empty()) {
        // Bisection between the last stable flow and this one.
        double low = sweep.steps.back().mass_flow, high = flow;
        while (std::abs(high - low) > options.bisection_tolerance * std::max(std::abs(low), std::abs(high)) &&
               critical.bisection_steps < 200) {
          const double middle = 0.5 * (low + high);
          const Stability m = stability(reduced, middle, pressure, options);
          if (m.stable) {
            low = middle;
          } else {
            high = middle;
            worst = m.worst;
          }
          ++critical.bisection_steps;
        }
        critical.mass_flow = 0.5 * (low + high);
      } else {
        critical.mass_flow = flow;
      }
      // A real eigenvalue (to round-off) has gone through zero: divergence; else flutter.
      const bool real = std::abs(worst.imag()) <= 1e-6 * std::abs(worst);
      critical.kind = real ? CriticalFlow::Kind::divergence : CriticalFlow::Kind::flutter;
      critical.frequency_hz = real ? 0.0 : std::abs(worst.imag()) / (2 * M_PI);
      sweep.critical = critical;
    }
    sweep.steps.push_back(std::move(step));
  }
  return sweep;
}

}  // namespace cmfm
