// cmfm/control/lumped.hpp: 1-D lumped mass-spring-damper plants driven by floor acceleration.
//
// The thesis' control models are chains of masses on springs in the one direction that matters
// (Fig. 3.4, 4.3, 5.3, 5.6): a suspended stage or casing m1 on the floor, the tube's Coriolis mode m2
// on it, or a compliantly mounted sensor m1 next to the tube. In coordinates relative to the floor,
// x_i = y_i - y0, the equations of motion are
//   M x'' + D x' + K x = -M 1 a0 + sum_f b_f F_f,
// with a0 = y0'' the floor acceleration, so that the plant's inputs are accelerations and forces.
// A force acts on one body (and its reaction on another, or on the floor); an actuator pole w_ind
// (voltage-driven voice coil, Eq. 4.4) makes F = w_ind / (s + w_ind) U with U the input.
// Outputs: the absolute acceleration y_i'' = x_i'' + a0 of a body (accelerometer), or the relative
// displacement y_i - y_j between two bodies (or a body and the floor: a displacement sensor).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cmfm/control/loops.hpp"

namespace cmfm::control {

struct LumpedBody {
  std::string name;
  double mass = 0.0;  ///< [kg] > 0
};

/// A spring and a viscous damper in parallel between two bodies (or a body and "floor").
struct LumpedSpring {
  std::string first, second;  ///< body names; "floor" for the ground
  double stiffness = 0.0;     ///< [N/m] >= 0
  double damping = 0.0;       ///< [N s/m] >= 0
};

/// An input force on `body`, reacting on `reaction` ("floor" or empty: no reaction on a body).
struct LumpedForce {
  std::string name, body, reaction;
  std::optional<double> actuator_pole_hz;  ///< w_ind / 2 pi of Eq. 4.4 (unity gain at low frequency)
};

struct LumpedOutput {
  enum class Kind { acceleration, displacement } kind = Kind::acceleration;
  std::string name;
  std::string body;       ///< the body measured
  std::string reference;  ///< displacement only: y_body - y_reference ("floor" allowed)
};

struct LumpedModel {
  std::vector<LumpedBody> bodies;
  std::vector<LumpedSpring> springs;
  std::vector<LumpedForce> forces;
  std::vector<LumpedOutput> outputs;
  std::string floor_input = "a0";  ///< the name of the floor-acceleration input (the first input)
};

/// The plant as a NamedSystem: inputs [floor_input, forces...], outputs as listed; states
/// [q; q'] then one state per actuator pole, where q_i = y_i - y_parent(i) is the elongation of the
/// spring that holds body i in a spanning tree of the springs with stiffness grown from the floor
/// (in the order listed): relative displacements are then states or exact sums of states, which
/// keeps their precision for extreme mass ratios (x = y - y0 loses it: a difference of nearly equal
/// states). Throws InputError (naming the body, spring, force or
/// output) for non-positive masses, negative stiffness or damping, unknown or repeated names, and
/// for a body that no spring connects to the floor (it would float: the stiffness is singular).
NamedSystem build_lumped_plant(const LumpedModel& model);

/// A plant given by modes (Eq. 5.8, Table 5.1): the output is sum_i q_i with
///   q_i'' + (w_i / Q_i) q_i' + w_i^2 q_i = g_i a
/// driven by the acceleration input (g_i the modal gain, -1 for a single mass on a spring).
struct ModalMode {
  double frequency_hz = 0.0, gain = 0.0, quality_factor = 0.0;
};
NamedSystem build_modal_plant(const std::vector<ModalMode>& modes, const std::string& input,
                              const std::string& output);

/// The compliantly mounted sensor (Eq. 5.6, Fig. 5.3, 5.6): a mass m on a spring-damper to the
/// casing, whose motion the plant's casing-acceleration input `casing_input` gives; the sensor now
/// measures the plant's `sensor_output` relative to this mass: y'cor = ycor - q1, q1 = y1 - y0.
/// Adds the input `force` (on the mass, reacting on the casing) and the outputs `acceleration`
/// (absolute, a1 of Fig. 5.6) and replaces `sensor_output` by y'cor (same name). The casing is taken
/// as rigid and not loaded by the mass (as in the thesis' model).
struct CompliantSensorMount {
  double mass = 1e-3;          ///< [kg] the transmissibility does not depend on it; gains scale with it
  double frequency_hz = 0.0;   ///< w_CMS / 2 pi = sqrt(k1 / m1) / 2 pi
  double damping_ratio = 0.0;  ///< zeta_CMS = d1 / (2 sqrt(k1 m1))
  std::string force = "Fa", acceleration = "a1";
};
NamedSystem add_compliant_sensor_mount(const NamedSystem& plant, const CompliantSensorMount& mount,
                                       const std::string& casing_input, const std::string& sensor_output);

/// The optimal CMS frequency (Eq. 5.16, thesis §5.8): the w_CMS that puts the zero of Eq. 5.8 at
/// the actuation frequency, for Q = infinity and zeta_CMS = 0, from two modes with gains g1, g2.
/// Returns nothing when no real frequency does it (the term under the root is negative).
std::optional<double> optimal_cms_frequency_hz(const ModalMode& first, const ModalMode& second,
                                               double actuation_hz);

/// The same optimum for any plant: the CMS frequency whose 1 / (w_CMS^2 - w^2) cancels the real part
/// of the plant's T_sensor,casing(i w_act) (zeta_CMS = 0): w_CMS^2 = w_act^2 - 1 / Re T(i w_act).
/// For a modal plant with Q = infinity this is Eq. 5.16. Nothing when no positive w_CMS^2 does it.
std::optional<double> optimal_cms_frequency_hz(const NamedSystem& plant, const std::string& casing_input,
                                               const std::string& sensor_output, double actuation_hz);

}  // namespace cmfm::control
