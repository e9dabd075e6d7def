#include "cmfm/control/frequency_response.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include "../balancing.hpp"

namespace cmfm::control {

namespace {

using Complex = std::complex<double>;

// x = s = i 2 pi f (continuous) or z = exp(i 2 pi f T) (discrete).
Complex frequency_variable(const StateSpaceModel& model, double frequency_hz) {
  const Complex s(0.0, 2 * M_PI * frequency_hz);
  return model.is_discrete() ? std::exp(s * model.sample_time) : s;
}

}  // namespace

class FrequencyResponse::Kernel {
 public:
  virtual ~Kernel() = default;
  virtual Eigen::MatrixXcd at(Complex x) const = 0;
  virtual Complex at(Complex x, Eigen::Index output, Eigen::Index input) const = 0;
  // One entry at many x; `precise[k]` asks for x[k] as at() computes it, else a kernel may return
  // a value that is below its model's own round-off as it is (ModalKernel).
  virtual Eigen::VectorXcd channel(const std::vector<Complex>& x, const std::vector<bool>& /*precise*/,
                                   Eigen::Index output, Eigen::Index input) const {
    Eigen::VectorXcd out(static_cast<Eigen::Index>(x.size()));
    for (std::size_t k = 0; k < x.size(); ++k)
      out(static_cast<Eigen::Index>(k)) = at(x[k], output, input);
    return out;
  }
  virtual const Eigen::VectorXcd* poles() const { return nullptr; }
  virtual bool is_modal() const { return false; }
};

namespace {

// G(x) = C (x I - A)^-1 B + D at many x from one Hessenberg reduction A = Q H Q^T: then
// G(x) = (C Q) (x I - H)^-1 (Q^T B) + D, and x I - H is upper Hessenberg, solved in O(n^2 m) by
// Gaussian elimination with partial pivoting between adjacent rows (Laub, "Efficient multivariable
// frequency response computations", IEEE Trans. Autom. Control 26(2), 1981), instead of an
// O(n^3) LU per frequency. A frequency on a pole gives a zero pivot and a non-finite result.
// A is balanced first (detail::balancing, exact powers of two): lumped models with masses 1e4
// apart otherwise lose digits near sharp resonances. Then G(x) = (C S) (x I - A_b)^-1 (S^-1 B) + D
// with A_b = S^-1 A S.
// The solve is backward stable in the norm of A only: a state far smaller than the others (the
// tube's displacement on a 1e9 kg casing, 1e-10 of the casing's) comes out with an error of
// eps |x|, not eps |x_i|. One step of iterative refinement with the residual of the original
// x I - A (Skeel, "Iterative refinement implies numerical stability for Gaussian elimination",
// Math. Comp. 35, 1980) makes the solve stable entry by entry: the 2-mass passive attenuation with
// m1 = 1e15 kg then agrees with the closed form to 1e-12 dB instead of 4.5 dB.
class HessenbergKernel final : public FrequencyResponse::Kernel {
 public:
  explicit HessenbergKernel(const StateSpaceModel& model) {
    const Eigen::VectorXd scale = detail::balancing(model.A);
    const Eigen::MatrixXd balanced = scale.cwiseInverse().asDiagonal() * model.A * scale.asDiagonal();
    const Eigen::HessenbergDecomposition<Eigen::MatrixXd> decomposition(balanced);
    hessenberg_ = decomposition.matrixH();
    const Eigen::MatrixXd q = decomposition.matrixQ();
    to_hessenberg_ = (q.transpose() * scale.cwiseInverse().asDiagonal()).cast<Complex>();
    from_hessenberg_ = (scale.asDiagonal() * q).cast<Complex>();
    a_ = model.A.cast<Complex>();
    b_ = model.B.cast<Complex>();
    c_ = model.C.cast<Complex>();
    d_ = model.D.cast<Complex>();
  }

  Eigen::MatrixXcd at(Complex x) const override { return d_ + c_ * refined_solve(x, b_); }

  Complex at(Complex x, Eigen::Index output, Eigen::Index input) const override {
    return d_(output, input) + (c_.row(output) * refined_solve(x, b_.col(input)))(0, 0);
  }

 private:
  // (x I - A)^-1 rhs with one correction by the residual rhs - (x I - A) X in the original
  // coordinates.
  Eigen::MatrixXcd refined_solve(Complex x, const Eigen::MatrixXcd& rhs) const {
    Eigen::MatrixXcd state = solve(x, rhs);
    Eigen::MatrixXcd residual = rhs - x * state;
    residual.noalias() += a_ * state;
    state += solve(x, residual);
    return state;
  }

  // (x I - A)^-1 rhs through the Hessenberg form.
  Eigen::MatrixXcd solve(Complex x, const Eigen::MatrixXcd& rhs) const {
    const Eigen::Index n = hessenberg_.rows();
    Eigen::MatrixXcd matrix = -hessenberg_.cast<Complex>();
    matrix.diagonal().array() += x;
    Eigen::MatrixXcd solution = to_hessenberg_ * rhs;
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      if (std::abs(matrix(k + 1, k)) > std::abs(matrix(k, k))) {
        matrix.row(k).tail(n - k).swap(matrix.row(k + 1).tail(n - k));
        solution.row(k).swap(solution.row(k + 1));
      }
      const Complex factor = matrix(k + 1, k) / matrix(k, k);
      matrix.row(k + 1).tail(n - k - 1) -= factor * matrix.row(k).tail(n - k - 1);
      solution.row(k + 1) -= factor * solution.row(k);
    }
    matrix.triangularView<Eigen::Upper>().solveInPlace(solution);
    return from_hessenberg_ * solution;
  }

  Eigen::MatrixXd hessenberg_;
  Eigen::MatrixXcd to_hessenberg_, from_hessenberg_, a_, b_, c_, d_;
};

// G(x) = (C S V) diag(1 / (x - lambda_k)) (V^-1 S^-1 B) + D from the eigendecomposition of the
// balanced A_b = S^-1 A S = V Lambda V^-1: O(n p m) per frequency after one O(n^3) decomposition,
// where the Hessenberg solve costs O(n^2 m) per frequency. The grid of an evaluation refines every
// resonance, so it grows with n, and the Hessenberg solve made it cubic in n (600 states: minutes).
// Accuracy: the term of mode k carries its spectral projector v_k w_k^T (w_k^T row k of V^-1), whose
// rounding is about eps s_k relative, s_k = |v_k| |w_k| the condition number of lambda_k
// (Wilkinson 1965, Sec. 2.8); a backward-stable solve of (x I - A) has errors of the same order
// (its resolvent norm near lambda_k is s_k / |x - lambda_k|). So the form is kept when every
// s_k <= 1e6 (the modal sum then loses at most some 2e-10 relative to its terms); a defective or
// nearly defective A (close eigenvalues with a large s_k, whose computed eigenvectors are nearly
// parallel) goes to the Hessenberg kernel. (kappa(V), the test before, is about sum_k s_k: n times
// too strict, it sent a 600-state chain with s_k <= 1.4e3 to the Hessenberg kernel.)
class ModalKernel final : public FrequencyResponse::Kernel {
 public:
  // Nothing when the eigendecomposition does not converge or an eigenvalue is ill conditioned.
  static std::unique_ptr<ModalKernel> of(const StateSpaceModel& model) {
    constexpr double kMaxEigenvalueCondition = 1e6;
    const Eigen::VectorXd scale = detail::balancing(model.A);
    const Eigen::MatrixXd balanced = scale.cwiseInverse().asDiagonal() * model.A * scale.asDiagonal();
    const Eigen::EigenSolver<Eigen::MatrixXd> solver(balanced, true);
    if (solver.info() != Eigen::Success)
      return nullptr;
    const Eigen::MatrixXcd vectors = solver.eigenvectors();  // unit columns
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(vectors);
    if (!(lu.rcond() > 1e3 * std::numeric_limits<double>::epsilon()))
      return nullptr;  // numerically singular: parallel eigenvectors
    const Eigen::MatrixXcd inverse = lu.inverse();
    const double condition = inverse.allFinite() ? inverse.rowwise().norm().maxCoeff() : HUGE_VAL;
    if (!(condition <= kMaxEigenvalueCondition))
      return nullptr;
    auto kernel = std::unique_ptr<ModalKernel>(new ModalKernel(model));
    const Eigen::MatrixXd balanced_input = scale.cwiseInverse().asDiagonal() * model.B;
    const Eigen::MatrixXd balanced_output = model.C * scale.asDiagonal();
    kernel->d_ = model.D.cast<Complex>();
    kernel->eigenvalues_ = solver.eigenvalues();
    kernel->input_ = inverse * balanced_input.cast<Complex>();
    kernel->output_ = balanced_output.cast<Complex>() * vectors;
    kernel->input_size_ = inverse.cwiseAbs() * balanced_input.cwiseAbs();
    kernel->output_size_ = balanced_output.cwiseAbs() * vectors.cwiseAbs();
    kernel->rounding_ =
        std::numeric_limits<double>::epsilon() * (static_cast<double>(model.states()) + condition);
    return kernel;
  }

  Eigen::MatrixXcd at(Complex x) const override {
    const Eigen::VectorXcd w = weights(x);
    const Eigen::MatrixXcd value = d_ + output_ * (w.asDiagonal() * input_);
    const Eigen::ArrayXXd terms = std::numeric_limits<double>::epsilon() *
                                  (output_size_ * (w.cwiseAbs().asDiagonal() * input_size_)).array();
    if ((rounding_ * terms <= kTrusted * value.array().abs()).all())
      return value;
    return exact().at(x);
  }

  Complex at(Complex x, Eigen::Index output, Eigen::Index input) const override {
    return entry(x, weights(x), output_.row(output).transpose().array() * input_.col(input).array(),
                 output_size_.row(output).transpose().array() * input_size_.col(input).array(), output, input,
                 true);
  }

  // The residues of the channel once, then sum_k r_k / (x - lambda_k) per frequency.
  Eigen::VectorXcd channel(const std::vector<Complex>& x, const std::vector<bool>& precise,
                           Eigen::Index output, Eigen::Index input) const override {
    const Eigen::ArrayXcd residues = output_.row(output).transpose().array() * input_.col(input).array();
    const Eigen::ArrayXd sizes =
        output_size_.row(output).transpose().array() * input_size_.col(input).array();
    Eigen::VectorXcd out(static_cast<Eigen::Index>(x.size()));
    for (std::size_t k = 0; k < x.size(); ++k)
      out(static_cast<Eigen::Index>(k)) =
          entry(x[k], weights(x[k]), residues, sizes, output, input, precise[k]);
    return out;
  }

  const Eigen::VectorXcd* poles() const override { return &eigenvalues_; }
  bool is_modal() const override { return true; }

 private:
  // The modal sum is used where its rounding bound is below 1e-6 of its value (results print 4 to
  // 5 significant digits, and the bound is a worst case, some 100 times the error seen against
  // the Hessenberg solve); elsewhere (a response far below its modal terms: deep in a stop band, or
  // at a zero) the refined Hessenberg solve gives the value.
  static constexpr double kTrusted = 1e-6;
  // Where even eps times the size of the terms exceeds 1e-1 of the value, the value is far below
  // the round-off of the modal sum (below and above the band of a 300-mass chain the response
  // falls to 1e-300 of its peak). The refined Hessenberg solve still resolves many of those
  // (1e-6 relative at 1e-12 of the peak), at O(n^2) per frequency: a minute for the stop band of
  // a 600-state chain. So it is done only where asked (`precise`: single values, the region of
  // interest of an evaluation); elsewhere such a value stays the modal sum, which is wrong
  // relative to itself but some 1e-15 of the channel's larger values, as a normwise solve is.
  static constexpr double kResolved = 1e-1;

  explicit ModalKernel(const StateSpaceModel& model) : model_(model) {}
  // (rounding_ = eps (n + max_k s_k) is the worst-case factor of the modal sum.)

  // 1 / (x - lambda_k) as conj(d) / |d|^2: the library's complex division (__divdc3, which rescales
  // against overflow) was a quarter of an evaluation's time; |d|^2 cannot overflow for the
  // frequencies and poles of a model (|d| < 1e150). On a pole it is not finite, as it should be.
  Eigen::VectorXcd weights(Complex x) const {
    const Eigen::ArrayXcd difference = x - eigenvalues_.array();
    return (difference.conjugate() / difference.abs2()).matrix();
  }

  // G(output, input) from its residues, or from the Hessenberg solve where the sum is not trusted:
  // the rounding of each term is bounded by eps (n + max_k s_k) (|C S| |V|)_k (|V^-1| |S^-1 B|)_k
  // / |x - lambda_k| (the products forming the residues, the summation, and the projector's
  // conditioning).
  Complex entry(Complex x, const Eigen::VectorXcd& w, const Eigen::ArrayXcd& residues,
                const Eigen::ArrayXd& sizes, Eigen::Index output, Eigen::Index input, bool precise) const {
    const Complex value = d_(output, input) + (residues * w.array()).sum();
    const double terms = std::numeric_limits<double>::epsilon() * (sizes * w.array().abs()).sum();
    if (rounding_ * terms <= kTrusted * std::abs(value) ||
        (!precise && !(terms <= kResolved * std::abs(value))))
      return value;
    return exact().at(x, output, input);
  }

  const HessenbergKernel& exact() const {
    std::call_once(exact_once_, [this] { exact_ = std::make_unique<HessenbergKernel>(model_); });
    return *exact_;
  }

  StateSpaceModel model_;
  Eigen::MatrixXcd d_, input_, output_;
  Eigen::MatrixXd input_size_, output_size_;
  Eigen::VectorXcd eigenvalues_;
  double rounding_ = 0.0;
  mutable std::once_flag exact_once_;
  mutable std::unique_ptr<HessenbergKernel> exact_;
};

// D alone: a static gain.
class StaticKernel final : public FrequencyResponse::Kernel {
 public:
  explicit StaticKernel(const Eigen::MatrixXd& d) : d_(d.cast<Complex>()) {}
  Eigen::MatrixXcd at(Complex) const override { return d_; }
  Complex at(Complex, Eigen::Index output, Eigen::Index input) const override { return d_(output, input); }
  const Eigen::VectorXcd* poles() const override { return &poles_; }

 private:
  Eigen::MatrixXcd d_;
  Eigen::VectorXcd poles_;
};

}  // namespace

// The eigendecomposition costs some 35 n^3 flops (the real Schur form, its vectors and the
// inverse) against some 12 n^2 per Hessenberg solve: it pays from about 2n frequencies; below
// 64 states the Hessenberg solve is cheap anyway, and its refinement keeps extreme scales exact.
FrequencyResponse::FrequencyResponse(const StateSpaceModel& model, std::size_t evaluations) : model_(model) {
  validate(model, "frequency response");
  constexpr Eigen::Index kBlockDiagonalMinStates = 64;
  const Eigen::Index n = model.states();
  if (n == 0) {
    kernel_ = std::make_unique<StaticKernel>(model.D);
    return;
  }
  if (n >= kBlockDiagonalMinStates && evaluations > static_cast<std::size_t>(2 * n))
    kernel_ = ModalKernel::of(model);
  if (!kernel_)
    kernel_ = std::make_unique<HessenbergKernel>(model);
}

FrequencyResponse::~FrequencyResponse() = default;
FrequencyResponse::FrequencyResponse(FrequencyResponse&&) noexcept = default;
FrequencyResponse& FrequencyResponse::operator=(FrequencyResponse&&) noexcept = default;

Eigen::MatrixXcd FrequencyResponse::at(double frequency_hz) const {
  return kernel_->at(frequency_variable(model_, frequency_hz));
}

std::complex<double> FrequencyResponse::at(double frequency_hz, Eigen::Index output,
                                           Eigen::Index input) const {
  return kernel_->at(frequency_variable(model_, frequency_hz), output, input);
}

Eigen::VectorXcd FrequencyResponse::channel(const std::vector<double>& frequencies_hz, Eigen::Index output,
                                            Eigen::Index input, double precise_from_hz,
                                            double precise_to_hz) const {
  std::vector<Complex> x;
  std::vector<bool> precise;
  x.reserve(frequencies_hz.size());
  for (double f : frequencies_hz) {
    x.push_back(frequency_variable(model_, f));
    precise.push_back(f >= precise_from_hz && f <= precise_to_hz);
  }
  return kernel_->channel(x, precise, output, input);
}

const Eigen::VectorXcd& FrequencyResponse::poles() const {
  if (const Eigen::VectorXcd* own = kernel_->poles())
    return *own;
  if (!poles_)
    poles_ = control::poles(model_);
  return *poles_;
}

bool FrequencyResponse::is_modal() const {
  return kernel_->is_modal();
}

}  // namespace cmfm::control
