#include "cmfm/modal/stability.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cmfm/error.hpp"
#include "cmfm/modal/undamped_modes.hpp"

namespace cmfm {

Stability classify_spectrum(const Eigen::VectorXcd& eigenvalues, double growth_tolerance) {
  if (!(growth_tolerance > 0) || !std::isfinite(growth_tolerance))
    throw InputError("stability", "the growth tolerance must be positive", "leave it at its default");
  if (eigenvalues.size() == 0 || !eigenvalues.allFinite())
    throw InputError("stability", "the spectrum is empty or not finite", "check the model's matrices");
  Stability out;
  out.eigenvalue_count = static_cast<int>(eigenvalues.size());
  Eigen::Index worst = 0;
  out.max_growth_rate = eigenvalues.real().maxCoeff(&worst);
  out.worst = eigenvalues[worst];
  // Relative to the largest |s|: the companion form's round-off puts ~1e-15 |s|_max on the real
  // part of an undamped eigenvalue, so an absolute zero test would call every undamped model
  // unstable.
  const double threshold = growth_tolerance * eigenvalues.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    const std::complex<double> s = eigenvalues[i];
    // One of each conjugate pair: the member with Im s >= 0 (a real s has Im s = +-round-off).
    const bool real = std::abs(s.imag()) <= 1e-6 * std::abs(s);
    if (!(s.real() > threshold) || (!real && s.imag() < 0))
      continue;
    out.unstable.push_back({real ? std::complex<double>(s.real(), 0.0) : s,
                            real ? UnstableEigenvalue::Kind::divergence : UnstableEigenvalue::Kind::flutter});
  }
  std::stable_sort(out.unstable.begin(), out.unstable.end(),
                   [](const UnstableEigenvalue& a, const UnstableEigenvalue& b) {
                     return a.growth_rate() > b.growth_rate();
                   });
  out.stable = out.unstable.empty();
  return out;
}

Stability assess_stability(const ReducedModel& reduced, const OperatingConditions& conditions,
                           double modal_damping_ratio, double growth_tolerance) {
  return classify_spectrum(coriolis_eigenvalues(reduced, conditions, modal_damping_ratio), growth_tolerance);
}

int negative_stiffness_count(const ReducedModel& reduced, const OperatingConditions& conditions) {
  const Eigen::MatrixXd stiffness = reduced.operating_stiffness(conditions.mass_flow, conditions.pressure);
  const Eigen::MatrixXd symmetric = 0.5 * (stiffness + stiffness.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(symmetric, Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) {
    throw NumericalError("stability", "the eigensolver of the reduced stiffness did not converge",
                         "check the model's matrices for non-finite values");
  }
  const Eigen::VectorXd& values = solver.eigenvalues();
  const double threshold = 1e-10 * values.cwiseAbs().maxCoeff();
  return static_cast<int>((values.array() < -threshold).count());
}

bool operating_stiffness_positive_definite(const System& system, const OperatingConditions& conditions) {
  if (!std::isfinite(conditions.mass_flow) || !std::isfinite(conditions.pressure))
    throw InputError("stability", "the mass flow or pressure is not finite", "give finite values");
  const SparseMatrix stiffness = system.operating_stiffness(conditions.mass_flow, conditions.pressure);
  const SparseMatrix stiffness_transpose = stiffness.transpose();
  // sym(K + N) + delta M: the undamped problem's matrix (undamped_modes.hpp) shifted by the zero-eigenvalue
  // threshold, positive definite iff every omega^2 > -delta (Sylvester).
  const SparseMatrix shifted =
      0.5 * (stiffness + stiffness_transpose) + default_zero_eigenvalue(system) * system.mass.free;
  Eigen::CholmodSupernodalLLT<SparseMatrix> cholesky;
  cholesky.cholmod().print = 0;  // not positive definite is an answer here, not a message on stdout
  cholesky.compute(shifted);
  return cholesky.info() == Eigen::Success;
}

namespace {

std::string number(double value, int digits) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return text;
}

OperatingPointStability with_stiffness(const System& system, const ReducedModel& reduced, Stability stability,
                                       const OperatingConditions& conditions, const std::string& checked) {
  OperatingPointStability verdict;
  verdict.stability = std::move(stability);
  verdict.checked = checked;
  verdict.conditions = conditions;
  verdict.basis_size = static_cast<int>(reduced.size());
  verdict.stiffness_positive_definite = operating_stiffness_positive_definite(system, conditions);
  // A stable spectrum with an indefinite full stiffness is a gyroscopically stabilised point only
  // when the basis holds the diverged directions (its own stiffness is indefinite too). Without
  // them the basis simply missed the diverged modes (the shift-invert solver returns the modes
  // nearest its shift; far beyond divergence the negative omega^2 lie far below it), and the
  // spectrum says nothing: the full stiffness's Cholesky failure is then the verdict, divergence.
  if (verdict.stability.stable && !verdict.stiffness_positive_definite &&
      negative_stiffness_count(reduced, conditions) == 0) {
    verdict.divergence_outside_basis = true;
    verdict.stability.stable = false;
  }
  return verdict;
}

}  // namespace

OperatingPointStability assess_operating_point(const System& system, const ReducedModel& reduced,
                                               const OperatingConditions& conditions,
                                               double modal_damping_ratio, const std::string& checked) {
  return with_stiffness(system, reduced, assess_stability(reduced, conditions, modal_damping_ratio),
                        conditions, checked);
}

OperatingPointStability assess_state_matrix(const System& system, const ReducedModel& reduced,
                                            const Eigen::MatrixXd& a, const OperatingConditions& conditions,
                                            const std::string& checked) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a, false);
  if (solver.info() != Eigen::Success) {
    throw NumericalError("state matrix A", "its eigensolver did not converge",
                         "check the model's matrices for non-finite values");
  }
  return with_stiffness(system, reduced, classify_spectrum(solver.eigenvalues()), conditions, checked);
}

std::string describe(const UnstableEigenvalue& eigenvalue) {
  const std::string growth = number(eigenvalue.growth_rate(), 6);
  if (eigenvalue.kind == UnstableEigenvalue::Kind::divergence)
    return "divergence, s = " + growth + " rad/s (growth rate " + growth + " 1/s)";
  return "flutter, s = " + growth + " +- " + number(eigenvalue.eigenvalue.imag(), 6) +
         "i rad/s (growth rate " + growth + " 1/s at " + number(eigenvalue.frequency_hz(), 6) + " Hz)";
}

std::string describe_instability(const OperatingPointStability& verdict) {
  if (verdict.divergence_outside_basis) {
    return "divergence: the full stiffness K + N is indefinite (an undamped frequency has gone through "
           "zero), "
           "and the basis of " +
           std::to_string(verdict.basis_size) +
           " vectors missed the diverged modes, so none of its eigenvalues shows them";
  }
  const std::vector<UnstableEigenvalue>& unstable = verdict.stability.unstable;
  if (unstable.empty())
    return "";
  // The three fastest-growing, so that a message far beyond divergence stays readable.
  std::string text;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, unstable.size()); ++i)
    text += (text.empty() ? "" : "; ") + describe(unstable[i]);
  return text + " (" + std::to_string(unstable.size()) + " eigenvalue(s) with Re s > 0)";
}

control::StabilityRecord stability_record(const OperatingPointStability& verdict) {
  control::StabilityRecord out;
  out.stable = verdict.stability.stable;
  out.checked = verdict.checked;
  out.eigenvalues_checked = verdict.stability.eigenvalue_count;
  out.max_growth_rate_1_s = verdict.stability.max_growth_rate;
  out.stiffness_positive_definite = verdict.stiffness_positive_definite;
  out.divergence_outside_basis = verdict.divergence_outside_basis;
  for (const UnstableEigenvalue& eigenvalue : verdict.stability.unstable)
    out.unstable_eigenvalues.push_back(eigenvalue.eigenvalue);
  return out;
}

}  // namespace cmfm
