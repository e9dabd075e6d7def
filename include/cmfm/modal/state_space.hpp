// cmfm/modal/state_space.hpp: reduced state-space models (thesis Eq. 2.8) and frequency responses.
//
// On a mass-orthonormal basis V (q = V z + R x0, V^T M V = I) the model is
//   z'' + (D_z + Phi C_red) z' + (K_red + N_red) z = B_z u - F_dis a0        (ReducedModel)
// with the state x = [z; z'] and
//   A = [0 I; -K -C],  B = [0; B_z -F_dis ...],
//   y = C x + D u:  relative sensors read g V z; accelerometers g q'' = g V z'' + (g R + g_0) a0,
//   so their rows are g V [-K -C] and they have feedthrough; modal outputs read z.
// The casing accelerations a0 = (ax, ay, az, aRx, aRy, aRz) are about a reference point (the
// model's casing reference, or one given per export). The velocity terms of the casing motion
// (Coriolis and damping forces of a moving casing, O(Phi) and O(D) against the inertia term) are
// not in the model (docs/formulation.md §7).
//
// Static correction (mode acceleration): for displacement outputs the residual flexibility
//   D += g ((K + N)^-1 f - V (K_red + N_red)^-1 V^T f)
// of every input's force pattern f makes the static gain equal to the full model's.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/assembly/transducer_matrices.hpp"
#include "cmfm/control/state_space_file.hpp"
#include "cmfm/modal/reduced_model.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm {

/// The casing-acceleration inputs, in this order: "a0.x" ... "a0.Rz" ("a0" names all six).
extern const char* const kCasingInputs[6];

struct StateSpaceOptions {
  /// Actuators or named inputs of the model, "a0" (all six casing accelerations) or "a0.x" ...
  /// "a0.Rz", and "coriolis" (the Coriolis force pattern -C_red e_k of a unit modal velocity of
  /// basis vector coriolis_mode, per kg/s: what a flow makes at the actuation mode).
  std::vector<std::string> inputs;
  /// Sensors or named outputs of the model, and "modal" (every modal coordinate z_i).
  std::vector<std::string> outputs;
  double mass_flow = 0.0;  ///< Phi [kg/s]: C = Phi C_red, N = Phi^2 N2_red + p Np_red
  double pressure = 0.0;   ///< p [Pa]
  /// Modal damping ratio zeta of every basis vector (Q = 1 / (2 zeta)); unset: the projected
  /// assembled damping D_red (Rayleigh and dampers).
  std::optional<double> modal_damping_ratio;
  bool static_correction = false;
  int coriolis_mode = 0;  ///< 0-based basis vector of the "coriolis" input
  /// Reference point of a0 [m]; unset: the model's casing reference point.
  std::optional<Eigen::Vector3d> reference_point;
};

/// The state space is the control library's, the type of the shared state-space file: one type
/// from the FE model to cmfm-control. state_space() fills its matrices and signal names (system),
/// the units, the state names "z1" ... "zm", "dz1" ... "dzm", the operating point, the basis
/// frequencies (modal_frequencies_hz), the casing reference point, the damping and whether the
/// static correction is in D; the caller adds the model file, a description and a stability record
/// if it has them. `.system` is the control::NamedSystem that the loops and strategies take.
using StateSpace = control::StateSpaceFile;

/// Builds the state space. Throws InputError for an unknown input or output name (with a
/// suggestion), an empty list, a bad damping ratio or coriolis_mode; NumericalError when the
/// static correction's factorisation of K + N fails.
StateSpace state_space(const Model& model, const System& system, const ReducedModel& reduced,
                       const StateSpaceOptions& options);

/// G(i omega) = C (i omega I - A)^-1 B + D at each frequency [Hz] (outputs x inputs per
/// frequency): the second-order states scaled to [Omega z; z'], then control::FrequencyResponse
/// (one decomposition; the refined Hessenberg solve, or the modal sum for large models at many
/// frequencies). Throws NumericalError when a response overflows.
std::vector<Eigen::MatrixXcd> frequency_response(const StateSpace& model,
                                                 const std::vector<double>& frequencies_hz);

/// The same transfer functions from the full sparse model: one KLU factorisation of
/// K + N + i omega (Phi C1 + D) - omega^2 M per frequency. Inputs and outputs as for
/// state_space (no "modal", no "coriolis"); D is the assembled damping (no modal damping).
std::vector<Eigen::MatrixXcd> full_frequency_response(const Model& model, const System& system,
                                                      const StateSpaceOptions& options,
                                                      const std::vector<double>& frequencies_hz);

}  // namespace cmfm
