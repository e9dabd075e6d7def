#include "cmfm/modal/coriolis_modes.hpp"

// GCC 12 reports a false use-after-free inside Spectra's dense Hessenberg eigensolver (an Eigen
// temporary freed and reallocated by resize); the header is third-party and correct.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include <Spectra/GenEigsComplexShiftSolver.h>
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic pop
#endif

#include <Eigen/Dense>
#include <Eigen/KLUSupport>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "../format.hpp"
#include "cmfm/error.hpp"
#include "cmfm/modal/undamped_modes.hpp"

namespace cmfm {

using Complex = std::complex<double>;
using ComplexSparse = Eigen::SparseMatrix<Complex>;

double CoriolisMode::damping_ratio() const {
  const double magnitude = std::abs(eigenvalue);
  return magnitude > 0 ? -eigenvalue.real() / magnitude : 0.0;
}

bool normalise_coriolis_shape(Eigen::VectorXcd& shape, const SparseMatrix& mass) {
  const Eigen::VectorXcd mass_shape = mass.cast<Complex>() * shape;
  const Complex modal_mass = shape.transpose() * mass_shape;
  const double scale = shape.squaredNorm() * mass.diagonal().cwiseAbs().maxCoeff();
  if (!(std::abs(modal_mass) > 1e-13 * scale))
    return false;
  shape /= std::sqrt(modal_mass);
  Eigen::Index largest = 0;
  shape.cwiseAbs().maxCoeff(&largest);
  if (shape[largest].real() < 0)
    shape = -shape;
  return true;
}

namespace {

void check_options(const OperatingConditions& conditions, const CoriolisModeOptions& options,
                   Eigen::Index limit, const char* who) {
  if (options.count < 1 || options.count > limit) {
    throw InputError(who,
                     "asked for " + std::to_string(options.count) + " modes; this problem has at most " +
                         std::to_string(limit),
                     "ask for at least 1 and at most that many");
  }
  if (!std::isfinite(conditions.mass_flow) || !std::isfinite(conditions.pressure) ||
      !std::isfinite(options.target_hz) || options.target_hz < 0 ||
      !std::isfinite(options.modal_damping_ratio) || options.modal_damping_ratio < 0) {
    throw InputError(
        who, "the mass flow, pressure, target frequency or damping ratio is not finite (or is negative)",
        "give finite values, a target frequency >= 0 and a damping ratio >= 0");
  }
}

// Keeps the eigenvalues with Im s >= 0 (one of each conjugate pair, every real one), picks the
// `count` nearest i omega_target and sorts them by frequency, then by growth rate.
std::vector<Eigen::Index> select(const Eigen::VectorXcd& eigenvalues, double omega_target, int count) {
  std::vector<Eigen::Index> kept;
  const double scale = eigenvalues.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i)
    if (eigenvalues[i].imag() >= -1e-14 * scale)
      kept.push_back(i);
  const Complex target(0, omega_target);
  std::stable_sort(kept.begin(), kept.end(), [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(eigenvalues[a] - target) < std::abs(eigenvalues[b] - target);
  });
  if (static_cast<int>(kept.size()) > count)
    kept.resize(static_cast<std::size_t>(count));
  std::stable_sort(kept.begin(), kept.end(), [&](Eigen::Index a, Eigen::Index b) {
    const Complex x = eigenvalues[a], y = eigenvalues[b];
    return x.imag() != y.imag() ? x.imag() < y.imag() : x.real() < y.real();
  });
  return kept;
}

// Balanced first-order form of z'' + C z' + K z = 0 (V^T M V = I). With W = diag(w_i), w_i the
// basis vector's own frequency sqrt(K_ii) (or the mean of the positive ones for a rigid-body
// vector), the state y = [W z; z'] obeys
//   y' = [0 W; -K W^-1 -C] y,
// which for K = diag(omega^2) is [0 Omega; -Omega -C]: all blocks of the size of the
// frequencies. The plain companion [0 I; -K -C] mixes 1 and omega^2 and loses ~omega_max^2
// / omega_min digits in the eigenvectors (1e-8 residuals on the window example).
struct Companion {
  Eigen::MatrixXd stiffness, damping, matrix;
  Eigen::VectorXd scale;  // w
};

Companion companion_form(const ReducedModel& reduced, const OperatingConditions& conditions,
                         double modal_damping_ratio) {
  const Eigen::Index m = reduced.size();
  Companion out;
  out.stiffness = reduced.operating_stiffness(conditions.mass_flow, conditions.pressure);
  out.damping = conditions.mass_flow * reduced.coriolis + reduced.damping;
  if (modal_damping_ratio > 0) {
    for (Eigen::Index i = 0; i < m; ++i)
      out.damping(i, i) += 2 * modal_damping_ratio * std::sqrt(std::max(0.0, reduced.stiffness(i, i)));
  }
  out.scale = reduced.stiffness.diagonal().cwiseMax(0.0).cwiseSqrt();
  double positive_sum = 0;
  int positive = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (out.scale[i] > 0) {
      positive_sum += out.scale[i];
      ++positive;
    }
  }
  const double fallback = positive > 0 ? positive_sum / positive : 1.0;
  for (Eigen::Index i = 0; i < m; ++i)
    if (!(out.scale[i] > 1e-8 * fallback))
      out.scale[i] = fallback;
  out.matrix = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  out.matrix.topRightCorner(m, m) = out.scale.asDiagonal();
  out.matrix.bottomLeftCorner(m, m) = -out.stiffness * out.scale.cwiseInverse().asDiagonal();
  out.matrix.bottomRightCorner(m, m) = -out.damping;
  return out;
}

}  // namespace

Eigen::VectorXcd coriolis_eigenvalues(const ReducedModel& reduced, const OperatingConditions& conditions,
                                      double modal_damping_ratio) {
  CoriolisModeOptions options;
  options.count = 1;
  options.modal_damping_ratio = modal_damping_ratio;
  check_options(conditions, options, 2 * reduced.size(), "coriolis eigenvalues");
  Eigen::EigenSolver<Eigen::MatrixXd> solver(companion_form(reduced, conditions, modal_damping_ratio).matrix,
                                             false);
  if (solver.info() != Eigen::Success) {
    throw NumericalError("coriolis eigenvalues",
                         "the dense eigensolver of the projected problem did not converge",
                         "check the model's matrices for non-finite values");
  }
  return solver.eigenvalues();
}

std::vector<CoriolisMode> coriolis_modes(const ReducedModel& reduced, const OperatingConditions& conditions,
                                         const CoriolisModeOptions& options) {
  const Eigen::Index m = reduced.size();
  check_options(conditions, options, 2 * m, "coriolis modes");
  const Companion companion_parts = companion_form(reduced, conditions, options.modal_damping_ratio);
  const Eigen::MatrixXd& stiffness = companion_parts.stiffness;
  const Eigen::MatrixXd& damping = companion_parts.damping;
  const Eigen::MatrixXd& companion = companion_parts.matrix;
  Eigen::EigenSolver<Eigen::MatrixXd> solver(companion);
  if (solver.info() != Eigen::Success) {
    throw NumericalError("coriolis modes", "the dense eigensolver of the projected problem did not converge",
                         "check the model's matrices for non-finite values");
  }
  const Eigen::VectorXcd eigenvalues = solver.eigenvalues();
  const Eigen::MatrixXcd vectors = solver.eigenvectors();
  std::vector<CoriolisMode> modes;
  for (const Eigen::Index i : select(eigenvalues, 2 * M_PI * options.target_hz, options.count)) {
    CoriolisMode mode;
    mode.eigenvalue = eigenvalues[i];
    mode.modal = companion_parts.scale.cwiseInverse().cast<Complex>().asDiagonal() * vectors.col(i).head(m);
    // v^T M v = z^T V^T M V z = z^T z.
    const Complex modal_mass = mode.modal.transpose() * mode.modal;
    if (std::abs(modal_mass) > 1e-13 * mode.modal.squaredNorm())
      mode.modal /= std::sqrt(modal_mass);
    // Sign (the shapes' sign is fixed below, from v): the largest entry of z has a positive real part.
    Eigen::Index largest = 0;
    mode.modal.cwiseAbs().maxCoeff(&largest);
    if (mode.modal[largest].real() < 0)
      mode.modal = -mode.modal;
    const Complex s = mode.eigenvalue;
    const Eigen::VectorXcd kz = stiffness.cast<Complex>() * mode.modal,
                           cz = damping.cast<Complex>() * mode.modal;
    const Eigen::VectorXcd residual = kz + s * cz + s * s * mode.modal;
    mode.residual =
        residual.norm() / (kz.norm() + std::abs(s) * cz.norm() + std::norm(s) * mode.modal.norm());
    modes.push_back(std::move(mode));
  }
  if (options.shapes && !modes.empty()) {
    // v = V z for all modes at once, as two real products (V is real).
    Eigen::MatrixXcd modal(m, static_cast<Eigen::Index>(modes.size()));
    for (std::size_t j = 0; j < modes.size(); ++j)
      modal.col(static_cast<Eigen::Index>(j)) = modes[j].modal;
    const Eigen::MatrixXd real = reduced.basis * modal.real(), imag = reduced.basis * modal.imag();
    for (std::size_t j = 0; j < modes.size(); ++j) {
      const Eigen::Index c = static_cast<Eigen::Index>(j);
      modes[j].shape = real.col(c).cast<Complex>() + Complex(0, 1) * imag.col(c).cast<Complex>();
      // The largest entry of v has a positive real part.
      Eigen::Index largest = 0;
      modes[j].shape.cwiseAbs().maxCoeff(&largest);
      if (modes[j].shape[largest].real() < 0) {
        modes[j].shape = -modes[j].shape;
        modes[j].modal = -modes[j].modal;
      }
    }
  }
  return modes;
}

namespace {

// Re{(T - sigma I)^-1 x} for Spectra's complex-shift solver, with T the companion operator of the
// quadratic problem in the scaled variable s^ = s / omega0:
//   (K + s^ C^ + s^2 M^) v = 0,  C^ = omega0 (C + D),  M^ = omega0^2 M,
//   A^ x = s^ B^ x,  x = [v; s^ v],  A^ = [0 I; -K -C^],  B^ = [I 0; 0 M^],  T = B^-1 A^.
// (A^ - sigma B^) y = B^ x is solved by block elimination with one sparse factorisation of
// Q(sigma) = K + sigma C^ + sigma^2 M^:  y1 = -Q^-1 (M^ x2 + (C^ + sigma M^) x1),  y2 = x1 + sigma y1.
// The scaling makes the target O(1) and both halves of x of the same size.
class QuadraticShiftInvert {
 public:
  using Scalar = double;

  QuadraticShiftInvert(const SparseMatrix& stiffness, const SparseMatrix& damping, const SparseMatrix& mass,
                       double omega0, const ProgressCallback& progress)
      : stiffness_(stiffness.cast<Complex>()),
        damping_((omega0 * damping).cast<Complex>()),
        mass_((omega0 * omega0 * mass).cast<Complex>()),
        n_(stiffness.rows()),
        progress_(progress) {}

  Eigen::Index rows() const { return 2 * n_; }
  Eigen::Index cols() const { return 2 * n_; }

  void set_shift(double real, double imag) {
    shift_ = Complex(real, imag);
    const ComplexSparse q = stiffness_ + shift_ * damping_ + (shift_ * shift_) * mass_;
    solver_ = std::make_unique<Eigen::KLU<ComplexSparse>>();
    solver_->compute(q);
    if (solver_->info() != Eigen::Success) {
      throw NumericalError(
          "coriolis modes (sparse)",
          "K + N + s (C + D) + s^2 M is singular at the shift s = " + detail::format_number(real, 3) + " + " +
              detail::format_number(imag, 3) + "i (scaled)",
          "move the target frequency off the eigenvalue");
    }
  }

  void perform_op(const double* x_in, double* y_out) const {
    const Eigen::Map<const Eigen::VectorXd> x1(x_in, n_), x2(x_in + n_, n_);
    const Eigen::VectorXcd first = x1.cast<Complex>();
    const Eigen::VectorXcd rhs = mass_ * x2.cast<Complex>() + damping_ * first + shift_ * (mass_ * first);
    const Eigen::VectorXcd y1 = -solver_->solve(rhs);
    Eigen::Map<Eigen::VectorXd>(y_out, n_) = y1.real();
    Eigen::Map<Eigen::VectorXd>(y_out + n_, n_) = (first + shift_ * y1).real();
    ++operations_;
    if (progress_)
      progress_("eigensolver", operations_, 0);
  }

  int operations() const { return operations_; }

 private:
  ComplexSparse stiffness_, damping_, mass_;
  Eigen::Index n_;
  const ProgressCallback& progress_;
  Complex shift_;
  std::unique_ptr<Eigen::KLU<ComplexSparse>> solver_;
  mutable int operations_ = 0;
};

}  // namespace

std::vector<CoriolisMode> coriolis_modes_sparse(const System& system, const OperatingConditions& conditions,
                                                const CoriolisModeOptions& options,
                                                const ProgressCallback& progress) {
  const Eigen::Index n = static_cast<Eigen::Index>(system.size());
  // Spectra needs nev <= 2n - 2 for the 2n x 2n operator, and both members of a pair count.
  check_options(conditions, options, std::max<Eigen::Index>(0, n - 1), "coriolis modes (sparse)");
  if (options.modal_damping_ratio != 0) {
    throw InputError(
        "coriolis modes (sparse)", "modal damping exists only in a reduced model",
        "use the projection (coriolis_modes) for modal damping, or Rayleigh damping in the model");
  }
  const SparseMatrix stiffness = system.operating_stiffness(conditions.mass_flow, conditions.pressure);
  const SparseMatrix damping = conditions.mass_flow * system.coriolis.free + system.damping.free;
  const SparseMatrix& mass = system.mass.free;

  // The target fixes the scale omega0; without one, the lowest undamped mode does.
  double omega0 = 2 * M_PI * options.target_hz;
  if (omega0 == 0) {
    ModalOptions lowest;
    lowest.count = 1;
    lowest.check_mechanisms = false;
    lowest.mass_flow = conditions.mass_flow;
    lowest.pressure = conditions.pressure;
    omega0 = std::max(undamped_modes(system, lowest).omega(0), 1e-3);
  }
  QuadraticShiftInvert op(stiffness, damping, mass, omega0, progress);
  const Eigen::Index nev = 2 * options.count;
  const Eigen::Index ncv = std::min<Eigen::Index>(2 * n, std::max<Eigen::Index>(2 * nev + 1, 30));
  // Target 0: shift at the lowest mode's frequency (i in scaled units); the nearest modes are
  // the lowest ones and those just above.
  Spectra::GenEigsComplexShiftSolver<QuadraticShiftInvert> solver(op, nev, ncv, 0.0, 1.0);
  solver.init();
  const Eigen::Index converged =
      solver.compute(Spectra::SortRule::LargestMagn, options.max_iterations, options.tolerance);
  if (solver.info() != Spectra::CompInfo::Successful) {
    throw NumericalError(
        "coriolis modes (sparse)",
        "the Arnoldi iteration did not converge: " + std::to_string(converged) + " of " +
            std::to_string(nev) + " eigenvalues met the tolerance " +
            detail::format_number(options.tolerance, 3) + " after " +
            std::to_string(solver.num_iterations()) + " restarts",
        "raise max_iterations, loosen the tolerance, or move the target nearer the wanted modes");
  }
  const Eigen::VectorXcd eigenvalues = omega0 * solver.eigenvalues();
  const Eigen::MatrixXcd vectors = solver.eigenvectors();
  std::vector<CoriolisMode> modes;
  const ComplexSparse k = stiffness.cast<Complex>(), c = damping.cast<Complex>(), mc = mass.cast<Complex>();
  for (const Eigen::Index i : select(eigenvalues, omega0, options.count)) {
    CoriolisMode mode;
    mode.eigenvalue = eigenvalues[i];
    mode.shape = vectors.col(i).head(n);
    normalise_coriolis_shape(mode.shape, mass);
    const Complex s = mode.eigenvalue;
    const Eigen::VectorXcd kv = k * mode.shape, cv = c * mode.shape, mv = mc * mode.shape;
    mode.residual =
        (kv + s * cv + s * s * mv).norm() / (kv.norm() + std::abs(s) * cv.norm() + std::norm(s) * mv.norm());
    modes.push_back(std::move(mode));
  }
  return modes;
}

}  // namespace cmfm
