#include "stability_output.hpp"

#include <Eigen/Eigenvalues>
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

std::string describe(const cmfm::UnstableEigenvalue& eigenvalue) {
  const std::string growth = number(eigenvalue.growth_rate(), 6);
  if (eigenvalue.kind == cmfm::UnstableEigenvalue::Kind::divergence)
    return "divergence, s = " + growth + " rad/s (growth rate " + growth + " 1/s)";
  return "flutter, s = " + growth + " +- " + number(eigenvalue.eigenvalue.imag(), 6) +
         "i rad/s (growth rate " + growth + " 1/s at " + number(eigenvalue.frequency_hz(), 6) + " Hz)";
}

StabilityReport with_stiffness(const cmfm::System& system, cmfm::Stability stability,
                               const cmfm::OperatingConditions& conditions, const std::string& checked) {
  StabilityReport report;
  report.stability = std::move(stability);
  report.checked = checked;
  report.conditions = conditions;
  report.stiffness_positive_definite = cmfm::operating_stiffness_positive_definite(system, conditions);
  return report;
}

}  // namespace

StabilityReport assess_operating_point(const cmfm::System& system, const cmfm::ReducedModel& reduced,
                                       const cmfm::OperatingConditions& conditions,
                                       double modal_damping_ratio, const std::string& checked) {
  return with_stiffness(system, cmfm::assess_stability(reduced, conditions, modal_damping_ratio), conditions,
                        checked);
}

StabilityReport assess_state_matrix(const cmfm::System& system, const Eigen::MatrixXd& a,
                                    const cmfm::OperatingConditions& conditions, const std::string& checked) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a, false);
  if (solver.info() != Eigen::Success) {
    throw cmfm::NumericalError("state matrix A", "its eigensolver did not converge",
                               "check the model's matrices for non-finite values");
  }
  return with_stiffness(system, cmfm::classify_spectrum(solver.eigenvalues()), conditions, checked);
}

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
  } else {
    std::printf("stability: UNSTABLE, beyond %s: %zu eigenvalue%s with Re s > 0 (%d checked; %s)\n",
                kind_name(s.unstable.front()), s.unstable.size(), s.unstable.size() == 1 ? "" : "s",
                s.eigenvalue_count, report.checked.c_str());
    for (const cmfm::UnstableEigenvalue& eigenvalue : s.unstable)
      std::printf("  %s\n", describe(eigenvalue).c_str());
    std::printf(
        "  the results below describe an operating point that cannot be held: lower the mass flow\n"
        "  (cmfm sweep --flow finds the critical one)\n");
  }
  if (!report.stiffness_positive_definite) {
    std::printf(
        "  the full stiffness K + N is not positive definite: an undamped frequency has gone through zero\n"
        "  (beyond divergence)%s\n",
        s.stable ? "; only the Coriolis coupling holds it stable, which any dissipation destroys\n"
                   "  (Kelvin-Tait-Chetaev)"
                 : "");
  }
}

void require_stability(const Common& common, const StabilityReport& report) {
  if (!common.strict || report.stability.stable)
    return;
  throw cmfm::NumericalError(
      "operating point (mass flow " + number(report.conditions.mass_flow, 6) + " kg/s, pressure " +
          number(report.conditions.pressure, 6) + " Pa)",
      "is unstable (--strict): " + describe(report.stability.unstable.front()) + "; " +
          std::to_string(report.stability.unstable.size()) + " eigenvalue(s) with Re s > 0 (" +
          report.checked + ")",
      "lower the mass flow below the critical one (cmfm sweep --flow finds it), or leave out --strict to get "
      "the results of the unstable point");
}

}  // namespace cli
