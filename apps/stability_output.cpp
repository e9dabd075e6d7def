#include "stability_output.hpp"

#include <algorithm>
#include <cstdio>

namespace cli {

namespace {

std::string number(double value, int digits) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return text;
}

const char* kind_name(const cmfm::UnstableEigenvalue& eigenvalue) {
  return eigenvalue.kind == cmfm::UnstableEigenvalue::Kind::divergence ? "divergence" : "flutter";
}

}  // namespace

nlohmann::json unstable_eigenvalues_json(const std::vector<cmfm::UnstableEigenvalue>& eigenvalues) {
  nlohmann::json unstable = nlohmann::json::array();
  for (const cmfm::UnstableEigenvalue& eigenvalue : eigenvalues) {
    unstable.push_back({{"kind", kind_name(eigenvalue)},
                        {"re", eigenvalue.eigenvalue.real()},
                        {"im", eigenvalue.eigenvalue.imag()},
                        {"growth_rate_1_s", eigenvalue.growth_rate()},
                        {"frequency_hz", eigenvalue.frequency_hz()}});
  }
  return unstable;
}

nlohmann::json stability_json(const StabilityReport& report) {
  return {{"stable", report.stability.stable},
          {"stiffness_positive_definite", report.stiffness_positive_definite},
          {"divergence_outside_basis", report.divergence_outside_basis},
          {"checked", report.checked},
          {"eigenvalues_checked", report.stability.eigenvalue_count},
          {"max_growth_rate_1_s", report.stability.max_growth_rate},
          {"unstable_eigenvalues", unstable_eigenvalues_json(report.stability.unstable)}};
}

void print_stability(const StabilityReport& report) {
  const cmfm::Stability& s = report.stability;
  if (s.stable) {
    std::printf("stability: stable (%d eigenvalues, none with Re s > 1e-9 max |s|; %s)\n", s.eigenvalue_count,
                report.checked.c_str());
  } else if (report.divergence_outside_basis) {
    std::printf("stability: UNSTABLE, beyond %s (%d eigenvalues checked; %s)\n",
                cmfm::describe_instability(report).c_str(), s.eigenvalue_count, report.checked.c_str());
    std::printf(
        "  the results below describe an operating point that cannot be held: lower the mass flow\n"
        "  (cmfm sweep --flow finds the critical one)\n");
  } else {
    std::printf("stability: UNSTABLE, beyond %s: %zu eigenvalue%s with Re s > 0 (%d checked; %s)\n",
                kind_name(s.unstable.front()), s.unstable.size(), s.unstable.size() == 1 ? "" : "s",
                s.eigenvalue_count, report.checked.c_str());
    for (const cmfm::UnstableEigenvalue& eigenvalue : s.unstable)
      std::printf("  %s\n", cmfm::describe(eigenvalue).c_str());
    std::printf(
        "  the results below describe an operating point that cannot be held: lower the mass flow\n"
        "  (cmfm sweep --flow finds the critical one)\n");
  }
  if (!report.stiffness_positive_definite && !report.divergence_outside_basis) {
    std::printf(
        "  the full stiffness K + N is not positive definite: an undamped frequency has gone through zero\n"
        "  (beyond divergence)%s\n",
        s.stable ? "; only the Coriolis coupling holds it stable, which any dissipation destroys\n"
                   "  (Kelvin-Tait-Chetaev)"
                 : "");
  }
}

std::string operating_point(const StabilityReport& report) {
  return "operating point (mass flow " + number(report.conditions.mass_flow, 6) + " kg/s, pressure " +
         number(report.conditions.pressure, 6) + " Pa)";
}

void require_stability(const Common& common, const StabilityReport& report) {
  if (!common.strict || report.stability.stable)
    return;
  throw cmfm::NumericalError(
      operating_point(report),
      "is unstable (--strict): " + cmfm::describe_instability(report) + " (" + report.checked + ")",
      "lower the mass flow below the critical one (cmfm sweep --flow finds it), or leave out --strict to get "
      "the results of the unstable point");
}

void require_stable_for(const StabilityReport& report, const std::string& consequence) {
  if (report.stability.stable)
    return;
  throw cmfm::NumericalError(
      operating_point(report),
      "is unstable, beyond divergence or flutter: " + cmfm::describe_instability(report) + " (" +
          report.checked + "); " + consequence,
      "lower the mass flow below the critical one (cmfm sweep --flow finds it)");
}

}  // namespace cli
