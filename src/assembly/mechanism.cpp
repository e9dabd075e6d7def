#include "mechanism.hpp"

#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cmfm/error.hpp"

namespace cmfm::detail {

double zero_eigenvalue_threshold(const SparseMatrix& stiffness, const SparseMatrix& mass) {
  // The round-off of a computed zero eigenvalue is about eps * cond(K - sigma M) ~ 1e-16 times
  // the largest DOF-level K_jj / M_jj; 1e-13 of it leaves a margin of 1e3 and stays far below
  // the lowest real mode of any practical mesh.
  double scale = 0.0;
  for (long j = 0; j < stiffness.outerSize(); ++j) {
    const double m = mass.coeff(j, j), k = stiffness.coeff(j, j);
    if (m > 0)
      scale = std::max(scale, k / m);
  }
  return std::max(1e-6, 1e-13 * scale);
}

namespace {
[[noreturn]] void throw_mechanism(const DofMap& dofs, const Eigen::MatrixXd& null_modes,
                                  const std::string& what) {
  // The DOFs with the largest components of the null space.
  const Eigen::VectorXd amplitude = null_modes.rowwise().norm();
  const double largest = amplitude.maxCoeff();
  std::vector<std::size_t> moving;
  std::vector<std::string> labels;
  for (long i = 0; i < amplitude.size(); ++i) {
    if (amplitude[i] < 0.1 * largest)
      continue;
    moving.push_back(static_cast<std::size_t>(i));
    labels.push_back(dofs.label(moving.back()));
  }
  throw MechanismError("model", what + "; the motion involves " + dofs.describe(moving),
                       "add supports, elements or stiffer connections for these nodes and directions",
                       labels);
}
}  // namespace

Eigen::VectorXd eigenvalue_round_off(const SparseMatrix& stiffness, const Eigen::MatrixXd& shapes) {
  // Row-major copy of the shapes: the inner loop reads one DOF's entries of every mode.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = shapes;
  const long modes = shapes.cols();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(modes);
  for (long j = 0; j < stiffness.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(stiffness, j); it; ++it) {
      const double* a = rows.row(it.row()).data();
      const double* b = rows.row(it.col()).data();
      for (long i = 0; i < modes; ++i) {
        const double term = it.value() * a[i] * b[i];
        sum[i] += term * term;
      }
    }
  }
  return std::numeric_limits<double>::epsilon() * sum.cwiseSqrt();
}

void check_zero_energy_modes(const SparseMatrix& stiffness, const SparseMatrix& mass, const DofMap& dofs,
                             const MatrixX6& rigid_influence, const Eigen::VectorXd& eigenvalues,
                             const Eigen::MatrixXd& shapes, std::optional<double> threshold) {
  Eigen::VectorXd thresholds, round_off;
  if (threshold) {
    thresholds = Eigen::VectorXd::Constant(eigenvalues.size(), *threshold);
  } else {
    round_off = eigenvalue_round_off(stiffness, shapes);
    thresholds = kRoundOffMargin * round_off;
  }
  std::vector<long> zero;
  for (long i = 0; i < eigenvalues.size(); ++i)
    if (std::abs(eigenvalues[i]) < thresholds[i])
      zero.push_back(i);
  const long allowed = dofs.grounded() ? 0 : 6;
  if (static_cast<long>(zero.size()) <= allowed)
    return;
  Eigen::MatrixXd null_modes(shapes.rows(), static_cast<long>(zero.size()));
  for (std::size_t k = 0; k < zero.size(); ++k)
    null_modes.col(static_cast<long>(k)) = shapes.col(zero[k]);
  if (!dofs.grounded()) {
    // Remove the rigid-body part (R spans it) so that only the mechanism remains.
    const Eigen::MatrixXd r = rigid_influence;
    const Eigen::MatrixXd mr = mass * r;
    null_modes -= r * (r.transpose() * mr).ldlt().solve(mr.transpose() * null_modes);
  }
  // The eigenvalues judged, with their thresholds, so that a reader can tell a mechanism (omega^2
  // at round-off, either sign) from a soft real mode.
  std::string judged;
  double largest_threshold = 0;
  for (std::size_t k = 0; k < zero.size(); ++k) {
    const long i = zero[k];
    largest_threshold = std::max(largest_threshold, thresholds[i]);
    if (k == 8) {
      judged += ", ...";
      break;
    }
    const double lambda = eigenvalues[i];
    const double hz = (lambda >= 0 ? std::sqrt(lambda) : -std::sqrt(-lambda)) / (2 * M_PI);
    judged += std::string(k == 0 ? "" : ", ") + format_number(hz, 3) +
              " Hz (omega^2 = " + format_number(lambda, 3) + " < " + format_number(thresholds[i], 3) + ")";
  }
  // A mode above one round-off but within the margin is neither clearly zero nor clearly real:
  // the lowest modes of a mesh much finer than its section (1e5 elements on a 1 m tube: the
  // lowest computed at 83.5 Hz instead of 52 Hz, 0.36 and 6 round-offs) look like this. Calling
  // them a mechanism would be wrong; they cannot be computed either.
  bool ambiguous = false;
  for (const long i : zero)
    ambiguous = ambiguous || (round_off.size() > 0 && std::abs(eigenvalues[i]) >= round_off[i]);
  if (ambiguous) {
    throw NumericalError(
        "model",
        "the lowest modes cannot be told from zero-energy modes: " + judged + " rad^2/s^2 lie within " +
            format_number(kRoundOffMargin, 3) +
            " round-offs of zero (eps times each mode's stiffness terms), some above one round-off, so they "
            "are real modes lost in round-off or a mechanism; a mesh much finer than its section (elements "
            "much shorter than the tube diameter) makes the round-off grow like N^3.5",
        "use longer elements (max_element_length of at least half the tube diameter) and check again");
  }
  std::string what = std::to_string(zero.size()) + " zero-frequency modes in a " +
                     (dofs.grounded() ? "supported model (a supported model must have none"
                                      : "free model (at most six are rigid-body modes") +
                     "): " + judged + " rad^2/s^2, zero meaning |omega^2| below " +
                     (threshold ? "the given threshold"
                                : format_number(kRoundOffMargin, 3) +
                                      " times the round-off of that mode's eigenvalue (eps times its "
                                      "stiffness terms)");
  if (largest_threshold > 1.0) {
    // The round-off level, not a real mechanism, may be the cause on a very fine mesh.
    what +=
        " (or the mesh is so fine for its section that real modes are lost in round-off: the round-off "
        "grows like N^3.5 with the elements per wavelength; elements much shorter than the tube "
        "diameter cause it)";
  }
  throw_mechanism(dofs, null_modes, what);
}

void report_singular_stiffness(const SparseMatrix& stiffness, const SparseMatrix& mass, const DofMap& dofs,
                               const MatrixX6& rigid_influence, const std::string& context) {
  const long n = stiffness.rows();
  const long count = std::min<long>(12, n - 1);
  if (count >= 1) {
    try {
      ShiftInvertOperator op(stiffness, mass);
      Spectra::SparseSymMatProd<double> mass_op(mass);
      Spectra::SymGEigsShiftSolver<ShiftInvertOperator, Spectra::SparseSymMatProd<double>,
                                   Spectra::GEigsMode::ShiftInvert>
          solver(op, mass_op, count, std::min<long>(n, std::max<long>(2 * count + 1, 20)), -1.0);
      solver.init();
      solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10, Spectra::SortRule::SmallestAlge);
      if (solver.info() == Spectra::CompInfo::Successful) {
        Eigen::MatrixXd shapes = solver.eigenvectors();
        for (long i = 0; i < shapes.cols(); ++i)
          shapes.col(i) /= std::sqrt(shapes.col(i).dot(mass * shapes.col(i)));
        check_zero_energy_modes(stiffness, mass, dofs, rigid_influence, solver.eigenvalues(), shapes,
                                std::nullopt);
      }
    } catch (const MechanismError&) {
      throw;
    } catch (const Error&) {
      // fall through to the generic report
    }
  }
  throw MechanismError(
      "model",
      context +
          ": the free stiffness is singular (a mechanism), but its zero-energy motion could not be isolated",
      "check that every part is supported and every DOF has stiffness", {});
}

}  // namespace cmfm::detail
