// The stability block every cmfm command that takes an operating point prints (issue 13):
// `stable`, the eigenvalues with positive real part, what was checked on which basis, and the
// full model's stiffness check (cmfm/stability.hpp); --strict turns an unstable point into a
// numerical failure (exit status 1).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "cmfm/control/state_space_file.hpp"

namespace cli {

struct StabilityReport {
  cmfm::Stability stability;
  std::string checked;                      ///< which spectrum, on which basis, with which damping
  bool stiffness_positive_definite = true;  ///< full sym(K + N) + delta M (Cholesky)
  /// The full stiffness is indefinite but the basis has no direction of negative stiffness: the
  /// diverged modes lie outside the basis (far below the solver's shift), so its spectrum cannot
  /// show them and the point is reported unstable (divergence) from the stiffness test alone.
  bool divergence_outside_basis = false;
  int basis_size = 0;  ///< m, the number of basis vectors
  cmfm::OperatingConditions conditions;
};

/// The projected quadratic problem's eigenvalues and the full stiffness at `conditions`.
StabilityReport assess_operating_point(const cmfm::System& system, const cmfm::ReducedModel& reduced,
                                       const cmfm::OperatingConditions& conditions,
                                       double modal_damping_ratio, const std::string& checked);
/// The eigenvalues of a state matrix A (what cmfm statespace writes, on the basis `reduced`) and
/// the full stiffness.
StabilityReport assess_state_matrix(const cmfm::System& system, const cmfm::ReducedModel& reduced,
                                    const Eigen::MatrixXd& a, const cmfm::OperatingConditions& conditions,
                                    const std::string& checked);

/// [{"kind": "divergence" | "flutter", "re", "im" [rad/s], "growth_rate_1_s", "frequency_hz"}].
nlohmann::json unstable_eigenvalues_json(const std::vector<cmfm::UnstableEigenvalue>& eigenvalues);
/// {"stable", "stiffness_positive_definite", "divergence_outside_basis", "checked",
///  "max_growth_rate_1_s", "eigenvalues_checked", "unstable_eigenvalues"}.
nlohmann::json stability_json(const StabilityReport& report);
/// The report as the state-space file carries it.
cmfm::control::StabilityRecord stability_record(const StabilityReport& report);
/// "stability: ..." lines on stdout.
void print_stability(const StabilityReport& report);
/// Under --strict, throws NumericalError (exit status 1) when the point is unstable.
void require_stability(const Common& common, const StabilityReport& report);
/// What makes the point unstable: its unstable eigenvalues, or the full stiffness test.
std::string describe_instability(const StabilityReport& report);
/// At an unstable point, throws NumericalError (exit status 1) saying that the point is beyond
/// divergence or flutter and then `consequence` (what could not be computed there, and why).
/// The caller has met a result that needs a stable point (a mode without frequency, say); at a
/// stable point that result is the caller's to report.
void require_stable_for(const StabilityReport& report, const std::string& consequence);

}  // namespace cli
