// The stability block every cmfm command that takes an operating point prints (issue 13): the
// library's verdict (cmfm/modal/stability.hpp: the spectrum and the full stiffness) as JSON and as
// "stability: ..." lines; --strict turns an unstable point into a numerical failure (exit status 1).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "cmfm/modal/stability.hpp"

namespace cli {

using StabilityReport = cmfm::OperatingPointStability;

/// [{"kind": "divergence" | "flutter", "re", "im" [rad/s], "growth_rate_1_s", "frequency_hz"}].
nlohmann::json unstable_eigenvalues_json(const std::vector<cmfm::UnstableEigenvalue>& eigenvalues);
/// {"stable", "stiffness_positive_definite", "divergence_outside_basis", "checked",
///  "max_growth_rate_1_s", "eigenvalues_checked", "unstable_eigenvalues"}.
nlohmann::json stability_json(const StabilityReport& report);
/// "stability: ..." lines on stdout.
void print_stability(const StabilityReport& report);
/// Under --strict, throws NumericalError (exit status 1) when the point is unstable.
void require_stability(const Common& common, const StabilityReport& report);
/// At an unstable point, throws NumericalError (exit status 1) saying that the point is beyond
/// divergence or flutter and then `consequence` (what could not be computed there, and why).
/// The caller has met a result that needs a stable point (a mode without frequency, say); at a
/// stable point that result is the caller's to report.
void require_stable_for(const StabilityReport& report, const std::string& consequence);

}  // namespace cli
