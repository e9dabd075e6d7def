#include "stability_output.hpp"

#include <Eigen/Eigenvalues>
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

std::string describe(const cmfm::UnstableEigenvalue& eigenvalue) {
  const std::string growth = number(eigenvalue.growth_rate(), 6);
  if (eigenvalue.kind == cmfm::UnstableEigenvalue::Kind::divergence)
    return "divergence, s = " + growth + " rad/s (growth rate " + growth + " 1/s)";
  return "flutter, s = " + growth + " +- " + number(eigenvalue.eigenvalue.imag(), 6) +
         "i rad/s (growth rate " + growth + " 1/s at " + number(eigenvalue.frequency_hz(), 6) + " Hz)";
}

StabilityReport with_stiffness(const cmfm::System& system, const cmfm::ReducedModel& reduced,
                               cmfm::Stability stability, const cmfm::OperatingConditions& conditions,
                               const std::string& checked) {
  StabilityReport report;
  report.stability = std::move(stability);
  report.checked = checked;
  report.conditions = conditions;
  report.basis_size = static_cast<int>(reduced.size());
  report.stiffness_positive_definite = cmfm::operating_stiffness_positive_definite(system, conditions);
  // A stable spectrum with an indefinite full stiffness is a gyroscopically stabilised point only
  // when the basis holds the diverged directions (its own stiffness is indefinite too). Without
  // them the basis simply missed the diverged modes (the shift-invert solver returns the modes
  // nearest its shift; far beyond divergence the negative omega^2 lie far below it), and the
  // spectrum says nothing: the full stiffness's Cholesky failure is then the verdict, divergence.
  if (report.stability.stable && !report.stiffness_positive_definite &&
      cmfm::negative_stiffness_count(reduced, conditions) == 0) {
    report.divergence_outside_basis = true;
    report.stability.stable = false;
  }
  return report;
}

std::string missed_divergence(const StabilityReport& report) {
  return "divergence: the full stiffness K + N is indefinite (an undamped frequency has gone through zero), "
         "and the basis of " +
         std::to_string(report.basis_size) +
         " vectors missed the diverged modes, so none of its eigenvalues shows them";
}

}  // namespace

StabilityReport assess_operating_point(const cmfm::System& system, const cmfm::ReducedModel& reduced,
                                       const cmfm::OperatingConditions& conditions,
                                       double modal_damping_ratio, const std::string& checked) {
  return with_stiffness(system, reduced, cmfm::assess_stability(reduced, conditions, modal_damping_ratio),
                        conditions, checked);
}

StabilityReport assess_state_matrix(const cmfm::System& system, const cmfm::ReducedModel& reduced,
                                    const Eigen::MatrixXd& a, const cmfm::OperatingConditions& conditions,
                                    const std::string& checked) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a, false);
  if (solver.info() != Eigen::Success) {
    throw cmfm::NumericalError("state matrix A", "its eigensolver did not converge",
                               "check the model's matrices for non-finite values");
  }
  return with_stiffness(system, reduced, cmfm::classify_spectrum(solver.eigenvalues()), conditions, checked);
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
          {"divergence_outside_basis", report.divergence_outside_basis},
          {"checked", report.checked},
          {"eigenvalues_checked", report.stability.eigenvalue_count},
          {"max_growth_rate_1_s", report.stability.max_growth_rate},
          {"unstable_eigenvalues", unstable_eigenvalues_json(report.stability.unstable)}};
}

cmfm::control::StabilityRecord stability_record(const StabilityReport& report) {
  cmfm::control::StabilityRecord out;
  out.stable = report.stability.stable;
  out.checked = report.checked;
  out.eigenvalues_checked = report.stability.eigenvalue_count;
  out.max_growth_rate_1_s = report.stability.max_growth_rate;
  out.stiffness_positive_definite = report.stiffness_positive_definite;
  out.divergence_outside_basis = report.divergence_outside_basis;
  for (const cmfm::UnstableEigenvalue& eigenvalue : report.stability.unstable)
    out.unstable_eigenvalues.push_back(eigenvalue.eigenvalue);
  return out;
}

void print_stability(const StabilityReport& report) {
  const cmfm::Stability& s = report.stability;
  if (s.stable) {
    std::printf("stability: stable (%d eigenvalues, none with Re s > 1e-9 max |s|; %s)\n", s.eigenvalue_count,
                report.checked.c_str());
  } else if (report.divergence_outside_basis) {
    std::printf("stability: UNSTABLE, beyond %s (%d eigenvalues checked; %s)\n",
                missed_divergence(report).c_str(), s.eigenvalue_count, report.checked.c_str());
    std::printf(
        "  the results below describe an operating point that cannot be held: lower the mass flow\n"
        "  (cmfm sweep --flow finds the critical one)\n");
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
  if (!report.stiffness_positive_definite && !report.divergence_outside_basis) {
    std::printf(
        "  the full stiffness K + N is not positive definite: an undamped frequency has gone through zero\n"
        "  (beyond divergence)%s\n",
        s.stable ? "; only the Coriolis coupling holds it stable, which any dissipation destroys\n"
                   "  (Kelvin-Tait-Chetaev)"
                 : "");
  }
}

std::string describe_instability(const StabilityReport& report) {
  if (report.divergence_outside_basis)
    return missed_divergence(report);
  // The three fastest-growing, so that a message far beyond divergence stays readable.
  const std::vector<cmfm::UnstableEigenvalue>& unstable = report.stability.unstable;
  std::string text;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, unstable.size()); ++i)
    text += (text.empty() ? "" : "; ") + describe(unstable[i]);
  return text + " (" + std::to_string(unstable.size()) + " eigenvalue(s) with Re s > 0)";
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
      "is unstable (--strict): " + describe_instability(report) + " (" + report.checked + ")",
      "lower the mass flow below the critical one (cmfm sweep --flow finds it), or leave out --strict to get "
      "the results of the unstable point");
}

void require_stable_for(const StabilityReport& report, const std::string& consequence) {
  if (report.stability.stable)
    return;
  throw cmfm::NumericalError(operating_point(report),
                             "is unstable, beyond divergence or flutter: " + describe_instability(report) +
                                 " (" + report.checked + "); " + consequence,
                             "lower the mass flow below the critical one (cmfm sweep --flow finds it)");
}

}  // namespace cli
