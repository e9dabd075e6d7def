// cmfm/control/fxlms.hpp: adaptive feed-forward by the filtered-reference LMS algorithm (FxLMS)
// with residual-noise shaping, after Ch. 4 of the thesis (Eq. 4.11-4.17, MIMO form of §4.3.2.1,
// z-disturbance basis Eq. 4.30).
//
// I references r_i, J actuators, K error sensors; reference i has L_i basis filters F_il. Per
// sample n:
//   x_il(n)     = F_il r_i(n)                       filtered references (the IIR basis)
//   x'_ijkl(n)  = N Shat_jk x_il(n)                 filtered references for the gradient
//   e'_k(n)     = N e_k(n)                          filtered errors (N: residual-noise filter)
//   f_j(n)      = sum_il w_ijl(n) x_il(n)           actuator commands
//   mu(n)       = mu / (eps + sum_ijkl x'_ijkl(n)^2)
//   w_ijl(n+1)  = w_ijl(n) - mu(n) sum_k x'_ijkl(n) e'_k(n)
// Shat is a real J x K gain matrix, the estimate of the secondary path S (actuator j to error k)
// in the band of N. The adaptation converges when the phase of Shat_jk differs from that of S_jk by
// less than 90 deg over that band (more precisely: when Re sum conj(N Shat F) (N S F)^T over the
// band has eigenvalues with positive real parts); a real gain is enough in a narrow band.
// It converges to the point where the Shat-filtered gradient vanishes, which is the least-squares
// (Wiener) optimum only when Shat = S; the difference grows with the residual error and the phase
// error of Shat.
//
// Units: frequencies in Hz, times in s; signals in the caller's units. Every function validates its
// arguments and throws cmfm::InputError; a diverging adaptation throws cmfm::NumericalError.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

#include "cmfm/control/lti.hpp"

namespace cmfm::detail {
struct FxlmsKernelState;
}

namespace cmfm::control {

/// A discrete SISO transfer function run sample by sample in direct form II transposed:
/// with the denominator made monic, y = b0 u + s0, s_i = s_(i+1) + b_(i+1) u - a_(i+1) y.
/// No allocation per sample.
class DiscreteFilter {
 public:
  /// Throws InputError for a continuous transfer function (sample time 0) or an improper one
  /// (numerator degree > denominator degree: it would need future inputs).
  explicit DiscreteFilter(const TransferFunction& transfer_function);

  /// The output for the next input sample (advances the state).
  double step(double input) noexcept {
    const double output = numerator_[0] * input + (order_ > 0 ? state_[0] : 0.0);
    for (std::size_t i = 0; i + 1 < order_; ++i)
      state_[i] = state_[i + 1] + numerator_[i + 1] * input - denominator_[i + 1] * output;
    if (order_ > 0)
      state_[order_ - 1] = numerator_[order_] * input - denominator_[order_] * output;
    return output;
  }

  /// Zero state (the filter at rest).
  void reset() noexcept;

  std::size_t order() const { return order_; }
  double sample_time() const { return sample_time_; }
  /// Monic denominator {1, a1, ..., an} and numerator {b0, ..., bn} padded to n + 1 coefficients.
  const std::vector<double>& numerator() const { return numerator_; }
  const std::vector<double>& denominator() const { return denominator_; }

 private:
  std::vector<double> numerator_, denominator_, state_;
  std::size_t order_ = 0;
  double sample_time_ = 0.0;
};

/// The basis of Eq. 4.17 for a y-type disturbance (primary path -40 dB/decade in the band):
///   F(z) = [ wx^2 T^2 / (z - (1 - a T))^2,  wx T / (z - (1 - a T)),  1 ],
/// forward-Euler double and single integrators made "tame" by the pole at a = 2 pi alpha_hz [rad/s]
/// (no drift, bounded low-frequency gain), scaled by wx = 2 pi scale_hz [rad/s], the centre of
/// the band of N, so that the three filtered references have similar power there. With it, Eq. 4.10
/// C_FF(s) = -k1/s^2 - (d1 + k1/w_ind)/s - d1/w_ind corresponds to the weights
/// w = [-k1/wx^2, -(d1 + k1/w_ind)/wx, -d1/w_ind] (exactly for a -> 0 and T -> 0 only).
/// Throws InputError unless T > 0, 0 < a T < 2 (a stable pole 1 - a T) and scale_hz > 0, all finite.
std::vector<TransferFunction> tame_integrator_basis(double sample_time, double alpha_hz = 10.0,
                                                    double scale_hz = 175.0);

/// The basis of Eq. 4.30 for a z-type disturbance (primary path flat in the band):
///   Fz(z) = [ 1,  (z - 1) / (T wx) ] * a2^2 T^2 / (z - (1 - a2 T))^2,
/// a low-pass and a differentiator ((z - 1) / T ~ s, scaled by 1/wx, wx = 2 pi scale_hz), both
/// rolled off by the double pole at a2 = 2 pi alpha2_hz [rad/s] (the differentiator's gain stays
/// finite). Throws InputError unless T > 0,
/// 0 < a2 T < 2 and scale_hz > 0, all finite.
std::vector<TransferFunction> z_disturbance_basis(double sample_time, double alpha2_hz = 500.0,
                                                  double scale_hz = 175.0);

/// C_FF(e^{i 2 pi f T}) = sum_l w_l F_l(e^{i 2 pi f T}) at each frequency [Hz]: the feed-forward
/// controller of one reference and one actuator. Throws InputError for an empty or continuous basis,
/// mixed sample times, weights.size() != basis.size(), non-finite weights or frequencies, and a
/// frequency on a pole of a basis filter.
std::vector<std::complex<double>> feedforward_response(const std::vector<TransferFunction>& basis,
                                                       const Eigen::VectorXd& weights,
                                                       const std::vector<double>& frequencies_hz);

/// Which compiled form of the per-sample arithmetic FxlmsController::step runs. Both compute the
/// recursion above; they differ in rounding only (fused multiply-adds, and the lane count changes
/// the order of the sums). Either way the common shapes (SISO and two references, three actuators,
/// one error sensor; N of order 2 to 8 or 2 to 5 second-order sections, basis filters of order 2)
/// run one function fused over the whole sample, the others a staged one.
enum class FxlmsKernel {
  automatic,  ///< avx2_fma where the CPU and the build have it, else portable
  portable,   ///< any CPU; IEEE double arithmetic without fused multiply-adds
  avx2_fma,   ///< x86-64 with AVX2 and FMA (four lanes per register, fused multiply-adds)
};

/// Whether `kernel` can run here (automatic and portable always can; avx2_fma needs an x86-64 build
/// with it and a CPU with AVX2 and FMA).
bool fxlms_kernel_available(FxlmsKernel kernel);

struct FxlmsOptions {
  double step_size = 0.01;      ///< mu > 0 (Eq. 4.16; the thesis uses 0.01)
  double regularisation = 1.0;  ///< eps > 0 in mu(n) = mu / (eps + x'^T x') (the thesis uses 1)
  bool adapt = true;            ///< false: frozen weights (a fixed feed-forward controller)
  /// Initial weights in the order of FxlmsController::weights(); empty: zeros.
  Eigen::VectorXd initial_weights;
  /// The Euclidean norm of all weights above this (or a non-finite weight) is taken as divergence:
  /// NumericalError.
  double weight_limit = 1e6;
  /// The compiled form of the step (automatic: the fastest one available).
  FxlmsKernel kernel = FxlmsKernel::automatic;
};

class FxlmsController {
 public:
  /// bases[i]: the L_i basis filters F_il of reference i (discrete, proper, one sample time);
  /// secondary_path_estimate: Shat, J actuators x K error sensors (real, finite, not all zero);
  /// error_filter: N, the residual-noise filter (discrete, proper, same sample time).
  /// Throws InputError for empty bases, mismatched sample times, an improper filter, a bad Shat or
  /// bad options (mu or eps not > 0 and finite, weight_limit not > 0, initial weights of the
  /// wrong size or not finite, a kernel that is not available here).
  FxlmsController(std::vector<std::vector<TransferFunction>> bases, Eigen::MatrixXd secondary_path_estimate,
                  const TransferFunction& error_filter, FxlmsOptions options = {});
  /// The same with N as a cascade N = N_0 N_1 ... (butterworth_band_pass_sections): a narrow
  /// band-pass of high order keeps its poles only as sections. InputError also for no sections and
  /// sections of different sample times.
  FxlmsController(std::vector<std::vector<TransferFunction>> bases, Eigen::MatrixXd secondary_path_estimate,
                  const std::vector<TransferFunction>& error_filter_sections, FxlmsOptions options = {});
  FxlmsController(const FxlmsController& other);
  FxlmsController& operator=(const FxlmsController& other);
  FxlmsController(FxlmsController&&) noexcept;
  FxlmsController& operator=(FxlmsController&&) noexcept;
  ~FxlmsController();

  /// One sample: references r (I values) and errors e (K values) in, commands f (J values) out:
  /// f(n) = w(n)^T x(n), then (when adapting) w(n+1). No heap allocation. Throws InputError for a
  /// non-finite input, NumericalError when the weights diverge (|w| > weight_limit or not finite)
  /// or a command is not finite (an unstable filter); the controller is then left as it is: reset()
  /// or set_weights() before going on.
  void step(const double* references, const double* errors, double* commands);
  /// The same with size checks (InputError).
  void step(const Eigen::Ref<const Eigen::VectorXd>& references,
            const Eigen::Ref<const Eigen::VectorXd>& errors, Eigen::Ref<Eigen::VectorXd> commands);

  Eigen::Index references() const { return static_cast<Eigen::Index>(bases_.size()); }
  Eigen::Index actuators() const { return secondary_path_estimate_.rows(); }
  Eigen::Index error_sensors() const { return secondary_path_estimate_.cols(); }
  Eigen::Index weights_per_reference(Eigen::Index reference) const;
  Eigen::Index weight_count() const { return actuators() * offsets_.back(); }
  double sample_time() const { return sample_time_; }
  /// The kernel that runs (portable or avx2_fma; automatic resolved).
  FxlmsKernel kernel() const { return kernel_; }
  /// Samples stepped since construction or reset().
  std::int64_t samples() const { return samples_; }

  /// All weights w_ijl, actuator-major: actuator j's sum_i L_i weights, reference i's L_i within them
  /// (index weight_index(i, j, l) = j sum_i L_i + L_0 + ... + L_(i-1) + l).
  Eigen::VectorXd weights() const;
  Eigen::Index weight_index(Eigen::Index reference, Eigen::Index actuator, Eigen::Index basis) const;
  double weight(Eigen::Index reference, Eigen::Index actuator, Eigen::Index basis) const;
  const std::vector<std::vector<TransferFunction>>& bases() const { return bases_; }
  const Eigen::MatrixXd& secondary_path_estimate() const { return secondary_path_estimate_; }
  const FxlmsOptions& options() const { return options_; }

  void set_weights(const Eigen::VectorXd& weights);
  void set_adaptation(bool adapt);
  void set_step_size(double step_size);
  /// Filters at rest, weights back to the initial ones, sample count 0.
  void reset();

  /// The feed-forward controller from references to commands at the current weights: one J x I
  /// matrix per frequency [Hz], C_ji = sum_l w_ijl F_il(e^{i 2 pi f T}).
  std::vector<Eigen::MatrixXcd> response(const std::vector<double>& frequencies_hz) const;

 private:
  // The exception for a sample that failed (a non-finite input, diverged weights or commands).
  [[noreturn]] void report_step_failure(const double* references, const double* errors,
                                        const double* commands) const;
  std::size_t kernel_weight_index(Eigen::Index actuator, Eigen::Index m) const;
  void set_kernel_weights(const Eigen::VectorXd& weights);

  std::vector<std::vector<TransferFunction>> bases_;
  Eigen::MatrixXd secondary_path_estimate_;
  FxlmsOptions options_;
  FxlmsKernel kernel_ = FxlmsKernel::portable;
  double sample_time_ = 0.0;
  std::vector<Eigen::Index> offsets_;  // L_0 + ... + L_(i-1) (I + 1 entries)
  // The per-sample arithmetic's arrays and the kernel (src/control/fxlms_kernel.hpp): lanes of four
  // doubles, N once per reference and error sensor, the basis filters on r_i and on N r_i.
  std::unique_ptr<cmfm::detail::FxlmsKernelState> state_;
  std::int64_t samples_ = 0;
};

/// The wiring of simulate_fxlms.
struct FxlmsSimulationOptions {
  /// Which disturbance inputs (0-based among the plant's first inputs) are the references (I).
  std::vector<Eigen::Index> reference_inputs;
  /// Which plant outputs are the error sensors (K).
  std::vector<Eigen::Index> error_outputs;
  /// Added to the references / errors the controller sees (samples x I / samples x K); empty: none.
  /// The recorded outputs are noise-free.
  Eigen::MatrixXd reference_noise, error_noise;
  /// Record the weights every this many samples (0: no history).
  Eigen::Index history_interval = 0;
  /// The plant's initial state; empty: zeros.
  Eigen::VectorXd initial_state;
};

struct FxlmsSimulationResult {
  Eigen::MatrixXd outputs;         ///< samples x plant outputs, y[k] = C x[k] + D [d[k]; f[k]]
  Eigen::MatrixXd commands;        ///< samples x J, f[k]
  Eigen::MatrixXd weight_history;  ///< row s: the weights after (s + 1) * history_interval samples
  Eigen::VectorXd final_state;     ///< x[samples]: pass as initial_state to continue
};

/// Runs the discrete plant (inputs [disturbances d (m - J); actuators f (J)]) in closed loop with the
/// controller, which keeps its state (call again to continue). Per sample k:
///   e[k] = C_e x[k] + D_ed d[k] (+ error noise),  r[k] = d_ref[k] (+ reference noise),
///   f[k] = controller.step(r[k], e[k]),  x[k+1] = A x[k] + B [d[k]; f[k]].
/// disturbances: samples x (m - J). Throws InputError for a continuous plant or one with another
/// sample time, wrong sizes or indices, non-finite values, and a feedthrough from an actuator to an
/// error output (D_ef != 0: the loop would be algebraic). NumericalError from the controller
/// propagates.
FxlmsSimulationResult simulate_fxlms(const StateSpaceModel& plant, const Eigen::MatrixXd& disturbances,
                                     FxlmsController& controller, const FxlmsSimulationOptions& options);

/// A random-phase multisine with a flat one-sided PSD [units^2/Hz] between f_lo_hz and f_hi_hz:
///   d[n] = sum_m A cos(2 pi m n / samples + phi_m),  A = sqrt(2 psd df),  df = 1 / (samples T),
/// over the FFT bins m with f_lo_hz <= m df <= f_hi_hz; phi_m uniform in [0, 2 pi) from a
/// 64-bit Mersenne twister seeded with `seed` (the same signal on every platform). The signal is
/// periodic in `samples` (computed by one inverse FFT: fast when samples has small prime factors).
/// Throws InputError unless samples >= 2, T > 0, 0 < f_lo_hz <= f_hi_hz < 1 / (2 T), psd > 0 (all
/// finite) and at least one bin lies in the band.
Eigen::VectorXd flat_psd_multisine(Eigen::Index samples, double sample_time, double f_lo_hz, double f_hi_hz,
                                   double psd, std::uint64_t seed = 1);

}  // namespace cmfm::control
