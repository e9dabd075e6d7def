// cmfm/control/blocks.hpp: the filters and controllers of the thesis' isolation designs.
//
// Loop-shaping filters (Eq. 3.18, 4.7), the virtual-mass and skyhook acceleration feedback of van
// Dijk (Eq. 3.14-3.16, 4.8, 4.18), the Coriolis-mode damping controllers (Eq. 3.21, 5.14), Bessel
// and Butterworth low-passes, and the band-pass that phase demodulation amounts to (Sec. 2.3.4,
// Eq. 6.18-6.23). Every block is a continuous TransferFunction (coefficients in descending powers
// of s); frequencies are in Hz at the interface, w = 2 pi f [rad/s] inside.
//
// Sign convention: a controller C is added to the actuator input, u = r + C y (FeedbackSign::positive
// in feedback, close_loop in loops.hpp). With C1 = -(Ka + Kv / s) acting on a measured acceleration,
// m y'' + d y' + k y = u closes as (m + Ka) s^2 + (d + Kv) s + k: Ka is an added mass, Kv a skyhook
// damper.
//
// Failure modes: every function throws cmfm::InputError for a frequency that is not > 0 and finite,
// a damping ratio that is negative or not finite, an order out of range or a discrete argument.
#pragma once

#include <complex>

#include "cmfm/control/lti.hpp"

namespace cmfm::control {

/// first * second (the output of one drives the other), by polynomial products. Common factors s
/// (trailing zero coefficients of both numerator and denominator) are cancelled, so that a
/// high-pass s^2 / (...) after an integrator 1 / s leaves no pole at 0. InputError when the sample
/// times differ.
TransferFunction product(const TransferFunction& first, const TransferFunction& second);

/// H1 of Eq. 3.18 and 4.7: s^2 / (s^2 + 2 zeta w s + w^2), w = 2 pi f.
TransferFunction second_order_high_pass(double frequency_hz, double damping_ratio);

/// H2 of Eq. 3.18 and 4.7: w^2 / (s^2 + 2 zeta w s + w^2). Its peak at w is 1 / (2 zeta).
TransferFunction second_order_low_pass(double frequency_hz, double damping_ratio);

/// w / (s + w).
TransferFunction first_order_low_pass(double frequency_hz);

/// H3 of Eq. 3.18 and 4.7, a zero for phase lead: (s + w) / w. Improper on its own: put it in a
/// product with a low-pass before making a state space of it.
TransferFunction zero_block(double frequency_hz);

/// (s / wz + 1) / (s / wp + 1): phase lead for f_zero < f_pole, lag for f_zero > f_pole.
TransferFunction lead_lag(double zero_frequency_hz, double pole_frequency_hz);

/// (s^2 + 2 zeta_z w s + w^2) / (s^2 + 2 zeta_p w s + w^2): depth zeta_z / zeta_p at w. The
/// defaults are the notch of Eq. 5.14 (2 zeta_z = 1e-4, 2 zeta_p = 0.1: -60 dB). zeta_z >= 0,
/// zeta_p > 0.
TransferFunction notch(double frequency_hz, double zero_damping_ratio = 5e-5,
                       double pole_damping_ratio = 0.05);

/// The gains of C1 = -(Ka + Kv / s) (Eq. 3.14).
struct VirtualMassSkyhook {
  double added_mass;       ///< Ka [kg]: the proportional gain on the acceleration
  double skyhook_damping;  ///< Kv [N s / m]: the integral gain on the acceleration
};

/// The gains that move a suspension of mass m from f_suspension to f_new with damping ratio zeta_new
/// (van Dijk; Eq. 3.15-3.16 and 4.8):
///   Ka = m (f_suspension^2 / f_new^2 - 1),  Kv = 2 zeta_new m (f_suspension / f_new) 2 pi f_suspension.
/// The closed loop (m + Ka) s^2 + (d + Kv) s + k then has natural frequency f_new and, with d = 0,
/// damping ratio zeta_new. f_new > f_suspension gives Ka < 0 (mass removed; m + Ka stays > 0).
VirtualMassSkyhook virtual_mass_skyhook(double mass_kg, double suspension_frequency_hz,
                                        double new_frequency_hz, double new_damping_ratio);

/// C1(s) = -(Ka + Kv / s) = -(Ka s + Kv) / s (Eq. 3.14): the force [N] from a measured acceleration
/// [m/s^2], closed as u = r + C1 y. InputError for non-finite gains.
TransferFunction pi_acceleration_feedback(const VirtualMassSkyhook& gains);

/// C2(s) = -(Kv / s) H1(s) (Eq. 4.18): skyhook damping only, limited at low frequencies by a
/// high-pass (second_order_high_pass) so that the integrator does not saturate. The s of an
/// s^2 high-pass cancels the integrator.
TransferFunction skyhook_feedback(double skyhook_damping, const TransferFunction& high_pass);

/// Ccor(s) = kp s^2 / (s^2 + 2 zeta wl s + wl^2) 2 wl / (s + 2 wl) N(s) (Eq. 3.21): a D-action
/// around the Coriolis mode wl (+90 deg there), rolled off below by the high-pass and above by the
/// pole at 2 wl, with the notch N (e.g. notch(f_actuation)) keeping the actuation mode free of
/// control action. Position [m] in, force [N] out.
TransferFunction coriolis_mode_damping(double gain, double mode_frequency_hz, double damping_ratio,
                                       const TransferFunction& notch_at_actuation);

/// Cycor(s) of Eq. 5.14, positive position feedback on the Coriolis displacement with a notch at the
/// actuation frequency:
///   kp wc^2 / (s^2 + 0.01 wc s + wc^2) (s^2 + 1e-4 wa s + wa^2) / (s^2 + 0.1 wa s + wa^2).
TransferFunction cms_position_feedback(double gain, double coriolis_frequency_hz,
                                       double actuation_frequency_hz);

/// The Bessel low-pass of order 1..10 with |H(i 2 pi f_c)| = 1 / sqrt(2) and H(0) = 1 (as
/// scipy.signal.bessel(order, 2 pi f_c, analog=True, norm='mag')): theta_n(0) / theta_n(s / a) with
/// the reverse Bessel polynomial theta_n(s) = sum_k (2n - k)! / (2^(n - k) k! (n - k)!) s^k and
/// a = 2 pi f_c / x3, x3 the -3 dB frequency of theta_n(0) / theta_n(s) found by bisection.
TransferFunction bessel_low_pass(int order, double cutoff_hz);

/// The Butterworth low-pass of order 1..10: poles w exp(i pi (2k + n + 1) / (2n)), k = 0..n-1,
/// H(0) = 1, |H(i w)| = 1 / sqrt(2) at w = 2 pi f_c.
TransferFunction butterworth_low_pass(int order, double cutoff_hz);

/// The real band-pass of a low-pass by the narrow-band substitution s_lp = (s^2 + w0^2) / (2 s)
/// (numerator and denominator multiplied by (2 s)^n, n the low-pass order). On the axis
///   F_BP(i w) = F_LP(i (w^2 - w0^2) / (2 w)) = F_LP(i (w - w0) (1 - (w - w0) / (2 w))),
/// exactly: F_LP(0) at the centre, a -3 dB point of the low-pass at wc maps to the two frequencies
/// w = sqrt(w0^2 + wc^2) +- wc (width exactly 2 wc), and F_BP(i w) = F_LP(i (w - w0)) up to an
/// argument error of (w - w0)^2 / (2 w). The expanded polynomials of degree 2n lose about
/// n log10(f0 / fc) digits near the centre when evaluated: prefer DemodulationFilter::gain for
/// weights. InputError for a discrete or improper low-pass.
TransferFunction low_pass_to_band_pass(const TransferFunction& low_pass, double centre_hz);

/// A discrete Butterworth band-pass of the given order (1..10; 2 x order poles) between f_low and
/// f_high [Hz], by the bilinear transform with both edges prewarped (its -3 dB points are exactly
/// there) and unit gain at the prewarped centre: the residual-noise filter N of FxLMS (Eq. 4.12,
/// "a 50 Hz band-pass between 150 and 200 Hz"). Each order adds 20 dB/decade of rejection on both
/// sides, which keeps resonances outside the band (the 30 Hz suspension of Ch. 4) out of the
/// adaptation, where a real secondary-path estimate has the wrong phase. InputError unless
/// 0 < f_low < f_high < 1 / (2 T), and when the expanded polynomials no longer have the designed
/// poles (a narrow band of high order: at 10 kHz, 150-200 Hz, order 5 and above), a numerical limit
/// of any single polynomial ratio: use butterworth_band_pass_sections then.
TransferFunction butterworth_band_pass(int order, double f_low_hz, double f_high_hz, double sample_time);

/// The same band-pass as `order` second-order sections, N = N_0 N_1 ... N_(order-1): section k has
/// one conjugate pair of poles (or, for a band wider than its centre at odd order, two real ones),
/// one zero at z = 1 and one at z = -1, and unit gain at the prewarped centre. The cascade keeps
/// the poles where they were designed at every order and width; FxlmsController runs it section
/// by section. Same InputErrors for the arguments.
std::vector<TransferFunction> butterworth_band_pass_sections(int order, double f_low_hz, double f_high_hz,
                                                             double sample_time);

/// Phase demodulation (Sec. 2.3.2, 2.3.4; Eq. 6.18-6.23): the sensor signals are mixed with the
/// actuation frequency and low-pass filtered (a Bessel F_LP in the thesis), so that a disturbance at
/// frequency f reaches the measurement weighted by F_LP(i 2 pi (f - f_act)): a band-pass of width
/// 2 f_c around f_act (Eq. 2.28).
class DemodulationFilter {
 public:
  /// A Bessel low-pass of the given order with cut-off f_c. InputError unless 0 < f_c < f_act
  /// (finite) and 1 <= order <= 10.
  DemodulationFilter(double actuation_frequency_hz, double cutoff_hz, int bessel_order = 4);

  /// Any continuous proper low-pass; f_c is its nominal cut-off (the half-width of band_pass() when
  /// |F_LP(i 2 pi f_c)| = |F_LP(0)| / sqrt(2)). InputError unless 0 < f_c < f_act.
  DemodulationFilter(double actuation_frequency_hz, double cutoff_hz, TransferFunction low_pass);

  double actuation_frequency_hz() const { return actuation_frequency_hz_; }
  double cutoff_hz() const { return cutoff_hz_; }
  const TransferFunction& low_pass() const { return low_pass_; }

  /// F_LP(i 2 pi (f - f_act)) for f >= 0: the weight of a disturbance at f after mixing and
  /// low-pass filtering. One-sided: the image at -f of a real disturbance gives the conjugate
  /// weight, which integrating a one-sided PSD over f >= 0 counts. InputError for f < 0 or not finite.
  std::complex<double> gain(double frequency_hz) const;

  /// low_pass_to_band_pass(low_pass(), actuation_frequency_hz()).
  TransferFunction band_pass() const;

  /// The noise-equivalent bandwidth [Hz] integral |F_LP(i 2 pi nu)|^2 d nu over all nu (the H2 norm
  /// squared, by a Lyapunov solve): the integral of |gain(f)|^2 over f >= 0 up to the tail of the
  /// low-pass beyond f_act, and the F of Eq. 6.23 for a flat disturbance (without the slope
  /// correction). pi f_c for a first-order low-pass. InputError for a low-pass that is not strictly
  /// proper (the integral diverges) or not stable.
  double noise_bandwidth_hz() const;

 private:
  double actuation_frequency_hz_, cutoff_hz_;
  TransferFunction low_pass_;
};

}  // namespace cmfm::control
