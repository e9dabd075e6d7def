// Private to the library: the shift-invert operator for Spectra and the report of zero-energy
// modes (mechanisms), shared by assembly (the static solve of the steady fluid load) and the
// modal solvers.
#pragma once

#include <Eigen/CholmodSupport>
#include <Eigen/KLUSupport>
#include <Eigen/SparseCore>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "../format.hpp"
#include "cmfm/assembly/assembly.hpp"
#include "cmfm/assembly/dof_map.hpp"
#include "cmfm/error.hpp"

namespace cmfm::detail {

using SparseMatrix = Eigen::SparseMatrix<double>;

// y = (A - sigma B)^{-1} x for Spectra, by one sparse factorisation: CHOLMOD (supernodal where
// it pays) when A - sigma B is positive definite, KLU (LGPL) LU otherwise.
class ShiftInvertOperator {
 public:
  using Scalar = double;

  ShiftInvertOperator(const SparseMatrix& a, const SparseMatrix& b, ProgressCallback progress = {})
      : a_(a), b_(b), progress_(std::move(progress)) {}

  Eigen::Index rows() const { return a_.rows(); }
  Eigen::Index cols() const { return a_.cols(); }

  void set_shift(double sigma) {
    const SparseMatrix shifted = a_ - sigma * b_;
    cholesky_ = std::make_unique<Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower>>();
    cholesky_->cholmod().print = 0;  // a failed Cholesky is handled below, not printed
    cholesky_->compute(shifted);
    if (cholesky_->info() == Eigen::Success)
      return;
    cholesky_.reset();
    lu_ = std::make_unique<Eigen::KLU<SparseMatrix>>();
    lu_->compute(shifted);
    if (lu_->info() != Eigen::Success) {
      throw NumericalError(
          "undamped modes",
          "K - sigma M is singular at the shift sigma = " + format_number(sigma, 3) + " rad^2/s^2",
          "choose another shift (ModalOptions::shift), away from an eigenvalue");
    }
  }

  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    if (cholesky_) {
      y = cholesky_->solve(x);
    } else {
      y = lu_->solve(x);
    }
    ++operations_;
    if (progress_)
      progress_("eigensolver", operations_, 0);
  }

  int operations() const { return operations_; }

 private:
  const SparseMatrix& a_;
  const SparseMatrix& b_;
  ProgressCallback progress_;
  std::unique_ptr<Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower>> cholesky_;
  std::unique_ptr<Eigen::KLU<SparseMatrix>> lu_;
  mutable int operations_ = 0;
};

/// max(1e-6, 1e-13 max_j K_jj / M_jj): the round-off of a computed zero eigenvalue, with margin.
double zero_eigenvalue_threshold(const SparseMatrix& stiffness, const SparseMatrix& mass);

/// An eigenvalue below this many round-offs (eigenvalue_round_off) counts as zero. Measured
/// omega^2 / round-off: 0.1 for the collinear-truss mechanism (tests/bad_models), 570 for the
/// lowest mode of a 1 m tube in 1e4 elements (itself 8e-4 off in frequency: 0.45 round-offs),
/// 1.3e6 for the window example scaled to W = 2 m, 2.5e7 for the window itself.
constexpr double kRoundOffMargin = 100;

/// The round-off of each computed eigenvalue omega_i^2 = v_i^T K v_i (v_i M-normalised):
/// eps sqrt(sum_jk (K_jk v_ij v_ik)^2), the spread of v^T dK v when every entry of K carries a
/// relative error of eps of its own (assembly and a backward-stable factorisation give such
/// componentwise errors, |dK| <~ c eps |K|: Higham 2002, Thm. 10.3). It is the model's own scale
/// as the mode sees it: for a smooth mode of a fine mesh it grows like eps N^3.5 times the lowest
/// eigenvalue (N elements of a beam), for a mode of a coarse one it is negligible.
Eigen::VectorXd eigenvalue_round_off(const SparseMatrix& stiffness, const Eigen::MatrixXd& shapes);

/// Throws MechanismError when the modes (eigenvalues, M-normalised shapes) contain more
/// zero-energy modes than the model allows (none when supported, six when free), naming the DOFs
/// that move and the eigenvalues judged; the rigid-body part (rigid_influence) is removed first in
/// a free model. A mode is zero when |omega_i^2| < threshold, or without one when
/// |omega_i^2| < kRoundOffMargin eigenvalue_round_off(stiffness, shapes)_i.
void check_zero_energy_modes(const SparseMatrix& stiffness, const SparseMatrix& mass, const DofMap& dofs,
                             const MatrixX6& rigid_influence, const Eigen::VectorXd& eigenvalues,
                             const Eigen::MatrixXd& shapes, std::optional<double> threshold);

/// For a stiffness that cannot be factorised: finds its lowest modes and throws the
/// MechanismError that names the DOFs free to move (or a generic one if none is found).
[[noreturn]] void report_singular_stiffness(const SparseMatrix& stiffness, const SparseMatrix& mass,
                                            const DofMap& dofs, const MatrixX6& rigid_influence,
                                            const std::string& context);

}  // namespace cmfm::detail
