// cmfm/control/lti.hpp: continuous and discrete linear time-invariant systems.
//
// A model is the state space
//   continuous (sample_time = 0):          x' = A x + B u,       y = C x + D u
//   discrete (sample_time = T > 0 [s]):    x[k+1] = A x[k] + B u[k],  y[k] = C x[k] + D u[k]
// with G(s) = C (s I - A)^-1 B + D, evaluated at s = i 2 pi f (continuous) or z = exp(i 2 pi f T)
// (discrete). Frequencies are in Hz, times in s, phases in degrees; the units of u and y are the
// caller's. The control library does not depend on the finite-element model.
//
// Failure modes: every function validates its arguments (dimensions, finite entries, sample
// times) and throws cmfm::InputError saying what is wrong and what to do; nothing returns NaN
// silently.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace cmfm::control {

/// A state-space model (states n, inputs m, outputs p): A n x n, B n x m, C p x n, D p x m.
/// A static gain has n = 0 (A 0 x 0, B 0 x m, C p x 0).
struct StateSpaceModel {
  Eigen::MatrixXd A, B, C, D;
  double sample_time = 0.0;  ///< 0: continuous; > 0: discrete with period T [s]

  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }
  bool is_discrete() const { return sample_time > 0.0; }
};

/// Throws InputError (naming `where`) when the dimensions do not fit together, an entry is not
/// finite, or the sample time is negative or not finite. Every function below calls it.
void validate(const StateSpaceModel& model, const std::string& where = "state-space model");

/// A SISO transfer function num(x) / den(x) in x = s (continuous) or z (discrete); coefficients in
/// descending powers (den = {1, 3, 2} is x^2 + 3 x + 2). Leading zero coefficients are dropped.
class TransferFunction {
 public:
  /// Throws InputError for an empty or non-finite coefficient list, a zero denominator or a bad
  /// sample time.
  TransferFunction(std::vector<double> numerator, std::vector<double> denominator, double sample_time = 0.0);

  /// gain * prod(x - zeros) / prod(x - poles). Complex zeros and poles must come in conjugate pairs
  /// (matched to a relative 1e-9 of the root's magnitude) so that the coefficients are real;
  /// otherwise InputError.
  static TransferFunction from_zeros_poles_gain(const std::vector<std::complex<double>>& zeros,
                                                const std::vector<std::complex<double>>& poles, double gain,
                                                double sample_time = 0.0);

  const std::vector<double>& numerator() const { return numerator_; }
  const std::vector<double>& denominator() const { return denominator_; }
  double sample_time() const { return sample_time_; }

 private:
  std::vector<double> numerator_, denominator_;
  double sample_time_;
};

/// The controllable canonical form of a proper transfer function (deg num <= deg den): with the
/// denominator made monic, x^n + a1 x^(n-1) + ... + an, and the numerator b0 x^n + ... + bn,
///   A = [-a1 ... -an; I 0], B = e1, C = [b1 - b0 a1, ..., bn - b0 an], D = b0.
/// Throws InputError for an improper transfer function (it has no state space).
StateSpaceModel to_state_space(const TransferFunction& transfer_function);

/// y = G2 G1 u: the output of G1 drives G2 (G1 outputs = G2 inputs, same sample time).
/// States [x1; x2]. Throws InputError on mismatched dimensions or sample times.
StateSpaceModel series(const StateSpaceModel& first, const StateSpaceModel& second);

/// y = (G1 + G2) u (same inputs, outputs and sample time). States [x1; x2].
StateSpaceModel parallel(const StateSpaceModel& first, const StateSpaceModel& second);

/// The sign of the fed-back signal: negative u = r - K y, positive u = r + K y.
enum class FeedbackSign { negative, positive };

/// The closed loop from r to y of plant G (x, u -> y) with K in the feedback path (y -> K y):
///   negative: u = r - K y,  y = G (I + K G)^-1 r = (I + G K)^-1 G
///   positive: u = r + K y,  y = G (I - K G)^-1 r = (I - G K)^-1 G
/// States [x_G; x_K]. K has G's outputs as inputs and G's inputs as outputs. Throws InputError on
/// mismatched dimensions or sample times, and when the loop is not well posed (I -/+ D_G D_K
/// singular: the algebraic loop through the feedthroughs has no solution).
StateSpaceModel feedback(const StateSpaceModel& plant, const StateSpaceModel& controller, FeedbackSign sign);

/// G at each frequency [Hz] (outputs x inputs per frequency), from one decomposition of A
/// (FrequencyResponse: Hessenberg or block-diagonal Schur form). Throws InputError for a
/// non-finite frequency and for a frequency on a pole (the response is not finite).
std::vector<Eigen::MatrixXcd> frequency_response(const StateSpaceModel& model,
                                                 const std::vector<double>& frequencies_hz);

/// The eigenvalues of A [rad/s for continuous models; dimensionless z for discrete ones].
Eigen::VectorXcd poles(const StateSpaceModel& model);

/// Asymptotic stability: every pole with Re p < -tolerance [rad/s] (continuous) or
/// |z| < 1 - tolerance (discrete). The tolerance keeps poles computed on the boundary with
/// round-off (an integrator's 0 as +-1e-16) from counting as stable: marginal is not stable.
bool is_stable(const StateSpaceModel& model, double tolerance = 1e-9);

/// Stable: every pole strictly inside (Re p < -tolerance max(1, |p|), or |z| < 1 - tolerance);
/// marginal: none outside but some on the boundary within the tolerance (an integrator's pole at 0,
/// an undamped mode); unstable: some pole outside.
enum class Stability { stable, marginal, unstable };
Stability stability_of(const StateSpaceModel& model, double tolerance = 1e-9);
/// The same from the poles of `model` already computed (FrequencyResponse::poles()).
Stability stability_of(const StateSpaceModel& model, const Eigen::VectorXcd& poles, double tolerance = 1e-9);

/// The search of margins_of: a logarithmic grid over [min, max] [Hz] refined by bisection.
/// Unset bounds are taken from the poles: 1e-3 x the smallest non-zero |p| / 2 pi to 1e3 x the
/// largest (1e-3 and 1e3 Hz when every pole is 0); a discrete model's grid ends at the Nyquist
/// frequency 1 / (2 T). A crossover outside the grid is not found: give the bounds when the loop's
/// zeros or gain put crossovers further out.
struct MarginOptions {
  std::optional<double> min_frequency_hz, max_frequency_hz;
  int points_per_decade = 200;
};

/// Gain and phase margins of a SISO loop transfer L (the closed loop is 1 / (1 + L)), signed as
/// python-control's stability_margins signs them:
///   gain margin at a phase crossover (angle L = -180 deg mod 360):  GM = 1 / |L|, 20 log10 GM dB;
///   phase margin at a gain crossover (|L| = 1): PM = (angle L mod 360 deg) - 180, in [-180, 180):
///     positive when L lags -1 by less than 180 deg (that much more lag makes the loop critical),
///     negative when L leads (-PM deg more lead does; acceleration feedback with an integrator).
/// Every crossover on the search grid is listed; the summary fields hold the worst one: the gain
/// margin closest to 0 dB and the phase margin closest to 0 deg. A margin without a crossover is
/// +inf and its frequency unset. The margins only say something about robustness when the closed
/// loop is stable (stability_of the feedback); they are computed either way.
struct Crossover {
  double frequency_hz = 0.0;
  double margin = 0.0;  ///< the gain margin [dB] at a phase crossover, the phase margin [deg] at a gain one
};

struct StabilityMargins {
  double gain_margin = 0.0;                  ///< 1 / |L| at the worst phase crossover (factor, not dB)
  double gain_margin_db = 0.0;               ///< 20 log10(gain_margin)
  std::optional<double> phase_crossover_hz;  ///< where angle L = -180 deg (mod 360), the worst
  double phase_margin_deg = 0.0;             ///< the signed phase margin at the worst gain crossover
  std::optional<double> gain_crossover_hz;   ///< where |L| = 1, the worst
  std::vector<Crossover> phase_crossovers;   ///< all, by frequency: (f, gain margin dB)
  std::vector<Crossover> gain_crossovers;    ///< all, by frequency: (f, signed phase margin deg)
};

/// Throws InputError for a loop that is not SISO or bad options (bounds not 0 < min < max, fewer
/// than 10 points per decade).
StabilityMargins margins_of(const StateSpaceModel& loop, const MarginOptions& options = {});

enum class DiscretisationMethod { zero_order_hold, tustin };

/// The discrete model with period T [s] of a continuous one.
///   zero_order_hold: exp([[A B]; [0 0]] T) = [[Ad Bd]; [0 I]], C and D unchanged (exact for
///     inputs held constant over each period).
///   tustin: s = w (z - 1) / (z + 1) with w = 2 / T, or w = 2 pi f_p / tan(pi f_p T) when a
///     prewarping frequency f_p [Hz] is given (the response is then exact at f_p). With h = 2 / w:
///     Ad = (I - h A / 2)^-1 (I + h A / 2), Bd = (I - h A / 2)^-1 h B, Cd = C (I - h A / 2)^-1,
///     Dd = D + Cd h B / 2.
/// Throws InputError for a discrete model, T not > 0 and finite, a prewarping frequency not in
/// (0, 1 / (2 T)) or given with ZOH, and (Tustin) a pole at w (I - h A / 2 singular).
StateSpaceModel c2d(const StateSpaceModel& model, double sample_time, DiscretisationMethod method,
                    std::optional<double> prewarp_frequency_hz = std::nullopt);

/// Runs a discrete model: inputs (samples x inputs), initial state (states; zeros:
/// Eigen::VectorXd::Zero(model.states())) -> outputs (samples x outputs), y[k] = C x[k] + D u[k].
/// Throws InputError for a continuous model, wrong sizes or non-finite values.
Eigen::MatrixXd simulate(const StateSpaceModel& model, const Eigen::MatrixXd& inputs,
                         const Eigen::VectorXd& initial_state);

}  // namespace cmfm::control
