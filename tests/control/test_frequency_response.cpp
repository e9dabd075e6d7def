// FrequencyResponse: its two kernels (Hessenberg, modal) against closed forms and each other.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "cmfm/control/frequency_response.hpp"

namespace cmfm::control {
namespace {

using Complex = std::complex<double>;
constexpr std::size_t kMany = FrequencyResponse::kManyFrequencies;

// n/2 decoupled modes with frequencies 1 ... 100 Hz and damping 0.1 ... 2 %, mixed by a random
// orthogonal similarity (so that A is full), with 2 inputs and 3 outputs: G is known in closed
// form from the modes.
struct MixedModes {
  StateSpaceModel model;
  std::vector<double> omega, zeta;
  Eigen::MatrixXd modal_input, modal_output;  // B and C in the modal coordinates
};

MixedModes mixed_modes(int modes) {
  std::mt19937 generator(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  MixedModes out;
  const int n = 2 * modes;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < modes; ++k) {
    out.omega.push_back(2 * M_PI * std::pow(100.0, static_cast<double>(k) / (modes - 1)));
    out.zeta.push_back(0.001 + 0.019 * uniform(generator));
    a(2 * k, 2 * k + 1) = 1.0;
    a(2 * k + 1, 2 * k) = -out.omega[k] * out.omega[k];
    a(2 * k + 1, 2 * k + 1) = -2 * out.zeta[k] * out.omega[k];
  }
  out.modal_input = Eigen::MatrixXd::Zero(n, 2);
  out.modal_output = Eigen::MatrixXd::Zero(3, n);
  for (int k = 0; k < modes; ++k) {
    for (int j = 0; j < 2; ++j)
      out.modal_input(2 * k + 1, j) = uniform(generator) - 0.5;
    for (int i = 0; i < 3; ++i)
      out.modal_output(i, 2 * k) = uniform(generator) - 0.5;
  }
  const Eigen::MatrixXd q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd::Random(n, n)).householderQ();
  out.model.A = q * a * q.transpose();
  out.model.B = q * out.modal_input;
  out.model.C = out.modal_output * q.transpose();
  out.model.D = Eigen::MatrixXd::Zero(3, 2);
  return out;
}

// sum_k c_k b_k / (omega_k^2 - w^2 + 2 i zeta_k omega_k w): each mode's own response.
Complex closed_form(const MixedModes& system, double frequency_hz, int output, int input) {
  const double w = 2 * M_PI * frequency_hz;
  Complex sum = 0.0;
  for (std::size_t k = 0; k < system.omega.size(); ++k) {
    const double om = system.omega[k];
    sum += system.modal_output(output, 2 * k) * system.modal_input(2 * k + 1, input) /
           Complex(om * om - w * w, 2 * system.zeta[k] * om * w);
  }
  return sum;
}

TEST(FrequencyResponse, BothKernelsMatchTheModesOfAMixedSystem) {
  const MixedModes system = mixed_modes(60);  // 120 states
  const FrequencyResponse modal(system.model, kMany);
  const FrequencyResponse hessenberg(system.model, 1);
  ASSERT_TRUE(modal.is_modal());
  ASSERT_FALSE(hessenberg.is_modal());
  const std::vector<double> frequencies = {0.3, 1.0, 2.7, 10.0, 31.6, 57.0, 100.0, 250.0, 1e4};
  for (double f : frequencies) {
    const Eigen::MatrixXcd full = modal.at(f);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 2; ++j) {
        const Complex exact = closed_form(system, f, i, j);
        // Modal: 1e-7, inside the kernel's own worst-case bound of 1e-6 (it falls back to the
        // Hessenberg solve beyond it); measured 1.6e-9 (at 10 Hz and 10 kHz, where the pairs'
        // terms cancel to 1/w^2). Hessenberg: 1e-9, the random similarity is orthogonal and the
        // modes have Q <= 500 (measured 3e-11).
        EXPECT_LT(std::abs(full(i, j) - exact), 1e-7 * std::abs(exact)) << f << " Hz";
        EXPECT_LT(std::abs(modal.at(f, i, j) - exact), 1e-7 * std::abs(exact)) << f << " Hz";
        EXPECT_LT(std::abs(hessenberg.at(f, i, j) - exact), 1e-9 * std::abs(exact)) << f << " Hz";
      }
    }
    EXPECT_LT(std::abs(modal.channel({f}, 2, 1)(0) - closed_form(system, f, 2, 1)),
              1e-7 * std::abs(closed_form(system, f, 2, 1)));
  }
}

TEST(FrequencyResponse, PolesAreTheEigenvaluesOfEitherKernel) {
  const MixedModes system = mixed_modes(40);
  for (std::size_t evaluations : {std::size_t{1}, kMany}) {
    const Eigen::VectorXcd p = FrequencyResponse(system.model, evaluations).poles();
    ASSERT_EQ(p.size(), 80);
    for (std::size_t k = 0; k < system.omega.size(); ++k) {
      const double om = system.omega[k], z = system.zeta[k];
      const Complex expected(-z * om, om * std::sqrt(1 - z * z));
      double nearest = HUGE_VAL;
      for (Eigen::Index i = 0; i < p.size(); ++i)
        nearest = std::min(nearest, std::abs(p(i) - expected));
      EXPECT_LT(nearest, 1e-9 * om);  // eigenvalues of a normal-like matrix: eps |A| accuracy
    }
  }
}

// A Jordan block of order 80 at -10 rad/s: G(s) = 1 / (s + 10)^80 from B = e_80, C = e_1. Its
// eigenvalues are infinitely ill conditioned (computed, they spread on a circle of radius ~9), so
// the modal kernel must not be used; the Hessenberg solve of the bidiagonal matrix is exact.
TEST(FrequencyResponse, ADefectiveMatrixGoesToTheHessenbergKernel) {
  const int n = 80;
  StateSpaceModel model;
  model.A = -10.0 * Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i + 1 < n; ++i)
    model.A(i, i + 1) = 1.0;
  model.B = Eigen::MatrixXd::Zero(n, 1);
  model.B(n - 1, 0) = 1.0;
  model.C = Eigen::MatrixXd::Zero(1, n);
  model.C(0, 0) = 1.0;
  model.D = Eigen::MatrixXd::Zero(1, 1);
  const FrequencyResponse response(model, kMany);
  EXPECT_FALSE(response.is_modal());
  for (double f : {0.01, 0.5, 1.59, 5.0, 30.0}) {
    const Complex s(0.0, 2 * M_PI * f);
    const Complex exact = 1.0 / std::pow(s + 10.0, n);
    // 1e-12: back substitution through 80 rows, each with one rounding.
    EXPECT_LT(std::abs(response.at(f, 0, 0) - exact), 1e-12 * std::abs(exact)) << f << " Hz";
  }
}

// A 2-state static gain and an empty model: D alone.
TEST(FrequencyResponse, AStaticGainIsItsFeedthrough) {
  StateSpaceModel model;
  model.A.resize(0, 0);
  model.B.resize(0, 2);
  model.C.resize(1, 0);
  model.D = Eigen::MatrixXd(1, 2);
  model.D << 2.5, -1.0;
  const FrequencyResponse response(model, kMany);
  EXPECT_EQ(response.at(3.0, 0, 1), Complex(-1.0));
  EXPECT_EQ(response.poles().size(), 0);
}

}  // namespace
}  // namespace cmfm::control
