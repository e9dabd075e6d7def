// Verification of the Coriolis-mode code (cmfm/modal/coriolis_modes.hpp, reduced_model.hpp,
// phase_difference.hpp, flow_sweep.hpp, transducer_matrices.hpp) against closed forms and
// independent computations.
//
//   CoriolisTwoDof (examples/two_dof.yaml, thesis App. B):
//     - zero-flow frequencies of the projection and of the sparse QEP against Eq. B.13, and against
//       B.13 with the water of the model's closure stubs (l_c = 1e-9 m) added;
//     - Delta phi and Delta t of the translational (B.23, B.26, B.27) and rotational (B.30-B.32)
//       actuation modes at Phi = 1e-5 kg/s, from both solvers;
//     - the exact phase of both solvers against the closed-form solution of the 2-DOF quadratic
//       eigenproblem, and where the linear formula B.23 stops holding (1 %), with the O(Phi^2)
//       scaling of its error.
//   CoriolisWindow (examples/window_cmfm.yaml, thesis ch. 2):
//     - projection (20 modes + 10 correction vectors) against the sparse shift-invert solve;
//     - C_red = V^T C1 V skew-symmetric; the twist mode couples only to out-of-plane modes;
//     - Delta t linear in Phi at small flow; the dependence of Delta t / Phi on the fluid density
//       (measured and printed).
//   CoriolisDensity (straight clamped-clamped tube): Delta t independent of the fluid density
//     without rotary inertia (first-order perturbation argument below), a small measured
//     dependence with it; the degenerate y/z bending pair seen through observe_mode.
//   CoriolisSweep: sweep_flow on reduced models against Paidoussis' divergence of pinned-pinned
//     (u = pi) and clamped-clamped (u = 2 pi) pipes and the flutter of a cantilevered pipe
//     (Gregory & Paidoussis 1966, u_cf = 5.6 at beta = 0.2, the reference of test_fluid.cpp).
//   CoriolisRejects: bad counts and flows, a sensor that does not see the mode, non-monotonic
//     sweeps.
//
// Measured values are printed with the prefix "[ measured ]".
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

// CMFM_SOURCE_DIR (tests/CMakeLists.txt) locates the source tree; __FILE__ would not under a
// compiler cache that rewrites paths to relative ones.
std::string example_path(const std::string& name) {
  return (std::filesystem::path(CMFM_SOURCE_DIR) / "examples" / name).string();
}

double relative_error(double value, double expected) {
  return std::abs(value / expected - 1.0);
}

// Undamped modes (count) plus static correction vectors for the first `corrected`, projected.
ReducedModel reduced_model(const System& system, int count, int corrected) {
  ModalOptions options;
  options.count = count;
  const ModalBasis modes = undamped_modes(system, options);
  return reduce(system, coriolis_corrected_basis(system, modes, corrected));
}

struct SensorRows {
  Eigen::RowVectorXd first, second;
};

SensorRows sensor_rows(const Model& model, const System& system, const std::string& first,
                       const std::string& second) {
  const TransducerMatrices transducers = transducer_matrices(model, system);
  return {transducers.output_free.row(transducers.output(first)),
          transducers.output_free.row(transducers.output(second))};
}

std::vector<CoriolisMode> projected_modes(const ReducedModel& reduced, double flow, int count) {
  CoriolisModeOptions options;
  options.count = count;
  return coriolis_modes(reduced, {flow, 0.0}, options);
}

std::vector<CoriolisMode> sparse_modes(const System& system, double flow, int count, double target_hz) {
  CoriolisModeOptions options;
  options.count = count;
  options.target_hz = target_hz;
  return coriolis_modes_sparse(system, {flow, 0.0}, options);
}

// ---------------------------------------------------------------------------------------------
// 1. The 2-DOF meter of App. B (examples/two_dof.yaml): a rigid tube on springs, y1 (translation)
// and theta1 (rotation), Eq. B.12:
//   [m1 0; 0 m2] q'' + Phi [0 L; -L 0] q' + [k1 0; 0 k2] q = 0,
//   m1 = m + rho_f A_f L, m2 = J + rho_f A_f L^3 / 12, k1 = 2 k, k2 = k Lk^2 / 2,
// sensors s1 = y1 + r theta1, s2 = y1 - r theta1 (B.14).
//
// Exact solution (closed form, no solver): with s = i omega the characteristic equation is
//   (k1 - m1 omega^2)(k2 - m2 omega^2) = (Phi L omega)^2,
// a quadratic in omega^2. Mode 1 (y1 = 1): the second row gives theta1 = i Phi L omega / (k2 - m2
// omega^2), so s1,2 = 1 +- i r Phi L omega / (k2 - m2 omega^2) and Delta phi1 = 2 atan(r Phi L
// omega / (k2 - m2 omega^2)). Mode 2 (theta1 = 1): y1 = i Phi L omega / (m1 omega^2 - k1), s1,2 =
// +-r + i y1 (antiphase) and Delta phi2 = 2 atan(Phi L omega / (r (m1 omega^2 - k1))). To first
// order in Phi these are B.23 and B.30.
//
// Two things of the model are not in B.12 (examples/two_dof.yaml explains both):
//  - the water in the two closure stubs (length l_c, along z): the consistent mass of a Hermite
//    beam element puts 13/35 of rho_f A_f l_c on each tip's transverse DOF (their rotation about x
//    is fixed), i.e. m1 += 2 (13/35) rho_f A_f l_c and m2 += 2 (13/35) rho_f A_f l_c (L/2)^2;
//  - the centrifugal term of the fluid in the rigid tube, -P int v'^2 with P = Phi^2 / (rho_f A_f)
//    and v' = theta1 over the length L (the stubs' own term is cancelled by their tension):
//    k2 -> k2 - Phi^2 L / (rho_f A_f).
struct TwoDof {
  double length = 0, r = 0, spring = 0;  // L, r, k
  double fluid_per_length = 0;           // rho_f A_f [kg/m]
  double m1 = 0, m2 = 0, k1 = 0, k2 = 0;
  double n2 = 0;  // centrifugal stiffness on theta1 per (kg/s)^2 (0 in B.12)

  double omega1() const { return std::sqrt(k1 / m1); }  // B.13
  double omega2() const { return std::sqrt(k2 / m2); }
  double alpha() const { return omega2() / omega1(); }
  // B.23 (mode 1) and B.30 (mode 2): Delta phi linear in Phi.
  double linear_phase(int mode, double phi) const {
    const double w1 = omega1(), w2 = omega2();
    return mode == 1 ? 2 * r * length * w1 / (m2 * (w2 * w2 - w1 * w1)) * phi
                     : 2 * length * w2 / (r * m1 * (w2 * w2 - w1 * w1)) * phi;
  }
  // B.27 and B.32 in their spring form: Delta t = (24 r / L or 2 L / r) Phi / (2 k (alpha^2 - 1)).
  double linear_time_lag(int mode, double phi) const {
    const double a2 = alpha() * alpha();
    return (mode == 1 ? 24 * r / length : 2 * length / r) * phi / (2 * spring * (a2 - 1));
  }
  // The exact 2-DOF solution above (including n2 when set).
  double exact_omega(int mode, double phi) const {
    const double stiffness2 = k2 + phi * phi * n2;
    const double a = m1 * m2, b = k1 * m2 + stiffness2 * m1 + phi * phi * length * length,
                 c = k1 * stiffness2;
    const double q = 0.5 * (b + std::sqrt(b * b - 4 * a * c));  // no cancellation
    return std::sqrt(mode == 1 ? c / q : q / a);
  }
  double exact_phase(int mode, double phi) const {
    const double w = exact_omega(mode, phi), stiffness2 = k2 + phi * phi * n2;
    return mode == 1 ? 2 * std::atan(r * phi * length * w / (stiffness2 - m2 * w * w))
                     : 2 * std::atan(phi * length * w / (r * (m1 * w * w - k1)));
  }
};

// B.12 with the file's parameters: m = rho_s pi/4 (D^2 - d^2) L, J = m L^2 / 12, A_f = pi/4 d^2.
TwoDof two_dof_closed_form(const ModelFile& file) {
  const auto& p = file.parameters;
  const double length = p.at("L"), bore = p.at("D") - 2 * p.at("t");
  const double mass = p.at("rho_s") * M_PI / 4 * (p.at("D") * p.at("D") - bore * bore) * length;
  const double inertia = mass * length * length / 12;
  TwoDof out;
  out.length = length;
  out.r = p.at("r");
  out.spring = p.at("k");
  out.fluid_per_length = p.at("rho_f") * M_PI / 4 * bore * bore;
  out.m1 = mass + out.fluid_per_length * length;
  out.m2 = inertia + out.fluid_per_length * length * length * length / 12;
  out.k1 = 2 * p.at("k");
  out.k2 = p.at("k") * p.at("Lk") * p.at("Lk") / 2;
  return out;
}

// The same with what the model has beyond B.12: the closure stubs' water and the centrifugal term.
TwoDof two_dof_as_modelled(const ModelFile& file) {
  TwoDof out = two_dof_closed_form(file);
  const double stubs = 2 * (13.0 / 35.0) * out.fluid_per_length * file.parameters.at("l_c");
  out.m1 += stubs;
  out.m2 += stubs * out.length * out.length / 4;
  out.n2 = -out.length / out.fluid_per_length;
  return out;
}

struct TwoDofSetup {
  ModelFile file = load_model_file(example_path("two_dof.yaml"));
  System system = assemble(file.model);
  ReducedModel reduced = reduced_model(system, 2, 0);  // y1 and theta1; uz lies far above (MHz)
  SensorRows sensors = sensor_rows(file.model, system, "s1", "s2");
  TwoDof b12 = two_dof_closed_form(file);
  TwoDof modelled = two_dof_as_modelled(file);
};

const TwoDofSetup& two_dof() {
  static const TwoDofSetup setup;
  return setup;
}

// The model has 3 free DOFs (y1, theta1, uz), so the sparse solver returns at most n - 1 = 2 modes:
// one call per mode, with count 1 and the target near it. The target is put 1 % off the mode, so
// that the shift is not on the eigenvalue at zero flow.
CoriolisMode two_dof_sparse_mode(int mode, double flow) {
  const TwoDofSetup& s = two_dof();
  const double f = (mode == 1 ? s.b12.omega1() : s.b12.omega2()) / (2 * M_PI);
  const std::vector<CoriolisMode> modes = sparse_modes(s.system, flow, 1, 1.01 * f);
  EXPECT_EQ(modes.size(), 1u);
  return modes.front();
}

CoriolisMode two_dof_projected_mode(int mode, double flow) {
  const std::vector<CoriolisMode> modes = projected_modes(two_dof().reduced, flow, 2);
  EXPECT_EQ(modes.size(), 2u);
  return modes[static_cast<std::size_t>(mode - 1)];
}

// B.13 holds for the rigid tube on springs; the model adds the stubs' water, 2 x 13/35 rho_f A_f
// l_c on the tube ends. With l_c = 1e-9 m (the file's value; it was 1e-6 m, which gave 2e-7 and
// 6e-7) that is 1.5e-13 kg, 4e-10 of m1 and 1.3e-9 of m2 (lever arm L/2): it lowers omega1 by 2e-10
// and omega2 by 6e-10, inside the 1e-9 asked of B.13. With the stubs' water in the formulas what
// remains is the eigensolvers' tolerance (Ritz values to 1e-10 relative, i.e. 5e-11 in omega;
// Arnoldi 1e-12) and the stubs' bending stiffness (12 E I / l_c^3 = 2.4e-13 N/m against
// k = 10.6 N/m): 1e-12 there.
TEST(CoriolisTwoDof, ZeroFlowFrequenciesMatchB13) {
  const TwoDofSetup& s = two_dof();
  for (int mode : {1, 2}) {
    const double expected = mode == 1 ? s.b12.omega1() : s.b12.omega2();
    const double with_stubs = mode == 1 ? s.modelled.omega1() : s.modelled.omega2();
    const double projected = two_dof_projected_mode(mode, 0.0).omega();
    const double sparse = two_dof_sparse_mode(mode, 0.0).omega();
    std::printf(
        "[ measured ] two-DOF omega%d: B.13 %.10g rad/s; projection %.10g (B.13 %+.3e, with stubs "
        "%+.3e), sparse %.10g (B.13 %+.3e, with stubs %+.3e)\n",
        mode, expected, projected, projected / expected - 1, projected / with_stubs - 1, sparse,
        sparse / expected - 1, sparse / with_stubs - 1);
    EXPECT_LT(relative_error(projected, expected), 1e-9) << "mode " << mode;
    EXPECT_LT(relative_error(sparse, expected), 1e-9) << "mode " << mode;
    EXPECT_LT(relative_error(projected, with_stubs), 1e-12) << "mode " << mode;
    EXPECT_LT(relative_error(sparse, with_stubs), 1e-12) << "mode " << mode;
  }
  // The file's own printout of B.13 (f1 = 39.696142 Hz, f2 = 86.976004 Hz) is this closed form.
  EXPECT_NEAR(s.b12.omega1() / (2 * M_PI), 39.696142, 1e-6);
  EXPECT_NEAR(s.b12.omega2() / (2 * M_PI), 86.976004, 1e-6);
}

// At the operating point Phi = 1e-5 kg/s, against the linear formulas B.23/B.27 (mode 1,
// translational actuation, sensors in phase) and B.30/B.32 (mode 2, rotational, antiphase).
// Tolerance 1e-4 (the brief's): the exact phase differs from the linear one by O(Phi^2), 3.4e-7
// here (next test: mostly the model's centrifugal term, 2e-7, and the gyroscopic frequency
// shifts), the stubs' water by ~1e-9: far below 1e-4, which still catches a wrong factor or sign
// in C1, in the sensor rows or in the phase (signed comparisons).
TEST(CoriolisTwoDof, PhaseAndTimeLagMatchB23ToB32) {
  const TwoDofSetup& s = two_dof();
  const double flow = s.file.operating_point.mass_flow;
  ASSERT_EQ(flow, 1e-5);
  for (int mode : {1, 2}) {
    const double phase = s.b12.linear_phase(mode, flow);
    const double time_lag = phase / (mode == 1 ? s.b12.omega1() : s.b12.omega2());  // B.27, B.32
    // The spring forms of B.27 / B.32 are the same closed form rewritten (B.24-B.25).
    EXPECT_LT(relative_error(s.b12.linear_time_lag(mode, flow), time_lag), 1e-12);
    for (const bool sparse : {false, true}) {
      const CoriolisMode m = sparse ? two_dof_sparse_mode(mode, flow) : two_dof_projected_mode(mode, flow);
      const PhaseDifference p = phase_difference(m, s.sensors.first, s.sensors.second, flow);
      std::printf(
          "[ measured ] two-DOF mode %d (%s): dphi = %.9e rad (B.%s %.9e, %+.2e), dt = %.9e s "
          "(%+.2e), exact vs closed-form exact %+.2e\n",
          mode, sparse ? "sparse" : "projection", p.exact, mode == 1 ? "23" : "30", phase,
          p.exact / phase - 1, p.time_lag, p.time_lag / time_lag - 1,
          p.exact / s.modelled.exact_phase(mode, flow) - 1);
      EXPECT_EQ(p.antiphase, mode == 2);
      EXPECT_LT(relative_error(p.exact, phase), 1e-4);
      EXPECT_LT(relative_error(p.time_lag, time_lag), 1e-4);
      EXPECT_LT(relative_error(p.time_lag_sensitivity, time_lag / flow), 1e-4);
      EXPECT_LT(relative_error(p.sensitivity, phase / flow), 1e-4);
      // Symmetric sensors: s1,2 = a (1 +- i x) (mode 1) or a (+-r + i x) (mode 2), so both
      // approximations are 2 x and the exact phase 2 atan(x): an identity, to round-off (1e-9).
      EXPECT_LT(relative_error(p.common_mode_approximation, 2 * std::tan(p.exact / 2)), 1e-9);
      EXPECT_LT(relative_error(p.ratio_approximation, 2 * std::tan(p.exact / 2)), 1e-9);
      // Against the exact solution of the model as built (stubs, centrifugal term): the solvers'
      // round-off in the imaginary part of the shape (1e-12 of the shape against 1e-4) and the
      // eigensolver tolerance; 1e-7 is a loose bound.
      EXPECT_LT(relative_error(p.exact, s.modelled.exact_phase(mode, flow)), 1e-7);
    }
  }
}

// Where does the linear formula B.23 stop holding? The exact Delta phi1 departs from it by
// O(Phi^2): atan (relative (Delta phi / 2)^2 / 3), the gyroscopic shift of omega1 and omega2 and,
// most of all, the model's centrifugal term on theta1 (k2 - Phi^2 L / (rho_f A_f), which B.12 does
// not have). Sweep Phi by decades from the operating point, bisect the 1 % crossing, and check
// that the error scales as Phi^2 at small flow.
double two_dof_linear_error(double flow, const TwoDof& linear) {
  const TwoDofSetup& s = two_dof();
  const PhaseDifference p =
      phase_difference(two_dof_projected_mode(1, flow), s.sensors.first, s.sensors.second, flow);
  return std::abs(p.exact - linear.linear_phase(1, flow)) / std::abs(p.exact);
}

// The first flow, Phi >= start, where error(Phi) > threshold: decades, then bisection in log Phi.
template <class Function>
double first_flow_above(Function error, double start, double threshold, double* bracket_low = nullptr) {
  double low = start, high = start;
  while (error(high) <= threshold) {
    low = high;
    high *= 10;
    if (high > 1e3)
      return std::numeric_limits<double>::quiet_NaN();
  }
  if (bracket_low)
    *bracket_low = low;
  while (high / low > 1 + 1e-6) {
    const double middle = std::sqrt(low * high);
    (error(middle) > threshold ? high : low) = middle;
  }
  return std::sqrt(low * high);
}

TEST(CoriolisTwoDof, SmallAngleApproximationHoldsToAFewGramsPerSecond) {
  const TwoDofSetup& s = two_dof();
  const double small = s.file.operating_point.mass_flow;

  // The closed-form exact solution needs the model's centrifugal term: N2_red = V^T N2 V on the
  // mass-normalised modes (y1 / sqrt(m1), theta1 / sqrt(m2)) is diag(0, -L / (rho_f A_f m2)).
  // The stubs' N2 (1 / (rho_f A_f l_c) = 5e12 per unit y1^2) cancels against their tension to
  // round-off (the y1 entry that remains, ~6e-9 of the theta1 entry, shifts omega1^2 by 1e-8 at
  // 1e-2 kg/s): 1e-6 of the theta1 entry is a loose bound.
  const Eigen::MatrixXd& n2 = s.reduced.flow_stiffness;
  const double expected_n2 = s.modelled.n2 / s.modelled.m2;
  std::printf("[ measured ] two-DOF N2_red = [%.6e %.6e; %.6e %.6e], expected theta1 entry %.6e\n", n2(0, 0),
              n2(0, 1), n2(1, 0), n2(1, 1), expected_n2);
  ASSERT_EQ(n2.rows(), 2);
  EXPECT_LT(relative_error(n2(1, 1), expected_n2), 1e-6);
  EXPECT_LT(std::abs(n2(0, 0)) + std::abs(n2(0, 1)) + std::abs(n2(1, 0)), 1e-6 * std::abs(expected_n2));

  // Library exact phase against the closed-form exact solution, decade by decade up to 1e-2 kg/s
  // (the centrifugal term takes 30 % of k2 there): the projection is exact for this model (the
  // basis spans y1 and theta1), so they agree to the solver's round-off and the N2 round-off
  // above (1e-7 as above).
  for (double flow = small; flow <= 1.01e-2; flow *= 10) {
    const PhaseDifference p =
        phase_difference(two_dof_projected_mode(1, flow), s.sensors.first, s.sensors.second, flow);
    const double exact = s.modelled.exact_phase(1, flow);
    std::printf(
        "[ measured ] two-DOF mode 1 at %.0e kg/s: dphi = %.9e rad, closed-form exact %.9e "
        "(%+.2e), B.23 %.9e (%+.2e)\n",
        flow, p.exact, exact, p.exact / exact - 1, s.b12.linear_phase(1, flow),
        s.b12.linear_phase(1, flow) / p.exact - 1);
    EXPECT_LT(relative_error(p.exact, exact), 1e-7) << flow << " kg/s";
  }

  // The 1 % crossing of |exact - B.23| / exact, for the model and for B.12 itself (closed form
  // without the centrifugal term, where only atan and the gyroscopic shift remain).
  double bracket = 0;
  const double crossing =
      first_flow_above([&](double f) { return two_dof_linear_error(f, s.b12); }, small, 0.01, &bracket);
  const double crossing_b12 = first_flow_above(
      [&](double f) { return std::abs(s.b12.exact_phase(1, f) / s.b12.linear_phase(1, f) - 1); }, small,
      0.01);
  std::printf(
      "[ measured ] two-DOF: |dphi1 - B.23| / dphi1 exceeds 1 %% above %.4e kg/s (last decade "
      "below: %.0e kg/s); B.12 alone (no centrifugal term): above %.4e kg/s\n",
      crossing, bracket, crossing_b12);
  ASSERT_TRUE(std::isfinite(crossing));
  EXPECT_GT(crossing, 100 * small);  // "well above" the operating point: two decades at least

  // O(Phi^2): the error grows 100x per decade. Perturbations of that ratio: the O(Phi^4) term,
  // relative 3.4e-5 at 1e-4 kg/s; the constant error of B.23's coefficient against the model's
  // (the stubs' water, 1e-11 against 3.4e-7 at 1e-5 kg/s: 3e-5); the phases' round-off (~1e-13
  // relative): 2 % is a loose bound that still tells Phi^2 (100) from Phi (10) or Phi^3 (1000).
  const double e1 = two_dof_linear_error(small, s.b12), e2 = two_dof_linear_error(10 * small, s.b12);
  std::printf(
      "[ measured ] two-DOF |dphi1 - B.23| / dphi1 at %.0e kg/s: %.4e, at %.0e kg/s: %.4e (ratio "
      "%.4f)\n",
      small, e1, 10 * small, e2, e2 / e1);
  EXPECT_NEAR(e2 / e1, 100.0, 2.0);
}

// ---------------------------------------------------------------------------------------------
// 2. The window meter (examples/window_cmfm.yaml): sensors s1, s2 on the top tube, actuation mode
// 3 (twist), Phi = 1e-5 kg/s of air.

struct WindowSetup {
  ModelFile file = load_model_file(example_path("window_cmfm.yaml"));
  System system = assemble(file.model);
  ReducedModel reduced = reduced_model(system, 20, 10);
  SensorRows sensors = sensor_rows(file.model, system, "s1", "s2");
};

const WindowSetup& window() {
  static const WindowSetup setup;
  return setup;
}

constexpr double kWindowFlow = 1e-5;  // [kg/s]
constexpr int kTwist = 2;             // mode 3, 0-based

PhaseDifference window_twist_phase(const ReducedModel& reduced, const System& system,
                                   const SensorRows& sensors, double flow) {
  const std::vector<CoriolisMode> modes = projected_modes(reduced, flow, 3);
  const ObservedMode observed = observe_mode(modes, kTwist, sensors.first, sensors.second, system.mass.free);
  EXPECT_EQ(observed.multiplicity, 1);
  return phase_difference(observed.mode, sensors.first, sensors.second, flow);
}

// The projection on 20 modes + 10 static-correction vectors against the full sparse QEP. The
// correction vectors hold the quasi-static part K^-1 C1 v_i of the Coriolis distortion; what is
// left is the dynamic part of the truncated modes' response (modes 21 and up lie above 1 kHz) and
// their O(Phi^2) effect on the frequencies. The bounds are the brief's, 1e-6 in f and 1e-4 in
// Delta t, and loose (the CLI reports 6e-9 and 5e-9): they check that the two solvers solve the
// same problem (a wrong sign or factor of C1 in either is a 100 % error), not the benefit of the
// correction (20 modes without it are 5e-5 off in Delta t).
//
// The sparse solver converges Ritz values (1e-12); the vectors of modes away from the target are
// less converged in the stiff DOFs, which the residual (weighted by K) shows: with the target at
// the lowest mode, the residual of mode 3 is 0.15 while its M-norm error is 7e-9 and its Delta t
// is 6e-7 off. Delta t is therefore taken from a solve targeted at mode 3, as cmfm coriolis does;
// its residual (4e-8 measured) is bounded by 1e-6.
TEST(CoriolisWindow, ProjectionAgreesWithSparseSolve) {
  const WindowSetup& w = window();
  const std::vector<CoriolisMode> projected = projected_modes(w.reduced, kWindowFlow, 3);
  const std::vector<CoriolisMode> sparse = sparse_modes(w.system, kWindowFlow, 3, 0.0);
  ASSERT_EQ(projected.size(), 3u);
  ASSERT_EQ(sparse.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    std::printf(
        "[ measured ] window mode %d: f = %.9f Hz (projection), %.9f Hz (sparse), difference %.2e; "
        "residuals %.1e, %.1e\n",
        i + 1, projected[i].frequency_hz(), sparse[i].frequency_hz(),
        relative_error(projected[i].frequency_hz(), sparse[i].frequency_hz()), projected[i].residual,
        sparse[i].residual);
    EXPECT_LT(relative_error(projected[i].frequency_hz(), sparse[i].frequency_hz()), 1e-6)
        << "mode " << i + 1;
    // No damping: the modes stay on the imaginary axis (gyroscopic, conservative) to round-off.
    EXPECT_LT(std::abs(projected[i].growth_rate()), 1e-9 * projected[i].omega());
  }
  const PhaseDifference p = window_twist_phase(w.reduced, w.system, w.sensors, kWindowFlow);
  const std::vector<CoriolisMode> targeted =
      sparse_modes(w.system, kWindowFlow, 1, projected[kTwist].frequency_hz());
  ASSERT_EQ(targeted.size(), 1u);
  EXPECT_LT(relative_error(targeted[0].frequency_hz(), projected[kTwist].frequency_hz()), 1e-6);
  EXPECT_LT(targeted[0].residual, 1e-6);
  const PhaseDifference q = phase_difference(targeted[0], w.sensors.first, w.sensors.second, kWindowFlow);
  const PhaseDifference untargeted =
      phase_difference(sparse[kTwist], w.sensors.first, w.sensors.second, kWindowFlow);
  std::printf(
      "[ measured ] window twist mode: dt = %.9e s (projection), %.9e s (sparse at f3, residual "
      "%.1e), difference %.2e; sparse at f1: %.2e; dphi = %.6e rad\n",
      p.time_lag, q.time_lag, targeted[0].residual, relative_error(p.time_lag, q.time_lag),
      relative_error(p.time_lag, untargeted.time_lag), p.exact);
  // The twist mode moves the sensors in antiphase (either side of the twist axis).
  EXPECT_TRUE(p.antiphase);
  EXPECT_TRUE(q.antiphase);
  EXPECT_LT(relative_error(p.time_lag, q.time_lag), 1e-4);
}

// The free DOFs of the window split into in-plane (x, z, ry) and out-of-plane (y, rx, rz) motion,
// which decouple exactly in M, K and C1 (planar tube, in-plane flow). A basis vector is one or
// the other; its share of y among its translations tells which.
std::vector<bool> in_plane_columns(const System& system, const Eigen::MatrixXd& basis) {
  std::vector<bool> in_plane;
  for (Eigen::Index j = 0; j < basis.cols(); ++j) {
    double y = 0, translation = 0;
    for (std::size_t dof = 0; dof < system.size(); ++dof) {
      const int direction = system.dofs.direction_of(dof);
      const double v = basis(static_cast<Eigen::Index>(dof), j);
      if (direction < 3)
        translation += v * v;
      if (direction == static_cast<int>(Direction::uy))
        y += v * v;
    }
    const double share = y / translation;
    // Exact decoupling: a share of 0 or 1 to the eigensolver's round-off.
    EXPECT_TRUE(share < 1e-8 || share > 1 - 1e-8) << "basis vector " << j + 1 << ": y share " << share;
    in_plane.push_back(share < 0.5);
  }
  return in_plane;
}

// C_red = V^T C1 V is skew-symmetric between fixed ends (C1 + C1^T = 2 (E_out^T E_out - E_in^T
// E_in) vanishes on the free DOFs; test_fluid.cpp checks C1 to 1e-12): the projection keeps it to
// round-off (1e-10 of max |C_red|). By the plane symmetry the twist mode (3) couples only to
// out-of-plane vectors: C_red(3, j) vanishes for every in-plane j to round-off (1e-8 of the row).
TEST(CoriolisWindow, ReducedCoriolisMatrixIsSkewAndRespectsThePlaneSymmetry) {
  const WindowSetup& w = window();
  const Eigen::MatrixXd& c = w.reduced.coriolis;
  const double largest = c.cwiseAbs().maxCoeff();
  ASSERT_GT(largest, 0);
  const double skew = (c + c.transpose()).cwiseAbs().maxCoeff() / largest;
  std::printf("[ measured ] window: basis %ld vectors, max|C_red + C_red^T| / max|C_red| = %.2e\n",
              static_cast<long>(c.rows()), skew);
  EXPECT_LT(skew, 1e-10);

  const std::vector<bool> in_plane = in_plane_columns(w.system, w.reduced.basis);
  ASSERT_FALSE(in_plane[0]) << "mode 1 (swing) is out of plane";
  ASSERT_TRUE(in_plane[1]) << "mode 2 is in plane";
  ASSERT_FALSE(in_plane[kTwist]) << "mode 3 (twist) is out of plane";
  const double row_largest = c.row(kTwist).cwiseAbs().maxCoeff();
  double in_plane_largest = 0;
  int in_plane_count = 0;
  for (Eigen::Index j = 0; j < c.cols(); ++j) {
    if (!in_plane[static_cast<std::size_t>(j)])
      continue;
    ++in_plane_count;
    in_plane_largest = std::max(in_plane_largest, std::abs(c(kTwist, j)));
  }
  std::printf(
      "[ measured ] window: %d in-plane basis vectors; max |C_red(3, in-plane)| / max |C_red(3, :)| = "
      "%.2e; C_red(3, 1) / max = %.4f\n",
      in_plane_count, in_plane_largest / row_largest, c(kTwist, 0) / row_largest);
  EXPECT_GT(in_plane_count, 0);
  EXPECT_LT(in_plane_largest, 1e-8 * row_largest);
  // The twist mode's Coriolis force drives the swing mode (thesis ch. 2): a leading coupling.
  EXPECT_GT(std::abs(c(kTwist, 0)), 0.1 * row_largest);
}

// Delta t = S Phi (1 + c Phi^2 + ...): the phase is odd in Phi (reversing the flow mirrors the
// distortion) and the frequency even, so Delta t(2 Phi) / Delta t(Phi) = 2 (1 + 3 c Phi^2). The
// relative O(Phi^2) term is of the order of Delta phi^2 (the phase itself is the small parameter:
// 2 atan x = 2 x (1 - x^2 / 3) with x = Delta phi / 2, plus the gyroscopic shift of the
// frequencies, of the same order): Delta phi = 9.2e-4 rad at 1e-5 kg/s, Delta phi^2 = 8.5e-7. The
// centrifugal term, which for air would be (Phi / Phi_cr)^2 ~ 5e-4 in a straight pipe
// (Phi_cr = 2 pi sqrt(EI rho_f A_f) / L ~ 4.6e-4 kg/s), is cancelled by the steady tension of the
// combined model (with the conventional model the ratio is off by 5e-3; with water instead of air
// it is unchanged). So 3 c Phi^2 is itself of order 1e-6 (measured -8.8e-7): the 1e-6 bound of the
// brief holds, narrowly. That the departure is this O(Phi^2) term and not an error is checked by
// its scaling: halving the flows divides it by 4 (within 2 %: the O(Phi^4) term is 1e-6 of it,
// the round-off of the phases ~1e-13 / 9e-4 against 2e-7). A phase that is not zero at zero flow
// would show as a constant offset.
TEST(CoriolisWindow, TimeLagIsLinearInFlowAtSmallFlow) {
  const WindowSetup& w = window();
  auto time_lag = [&](double flow) {
    return window_twist_phase(w.reduced, w.system, w.sensors, flow).time_lag;
  };
  const double dt_half = time_lag(0.5 * kWindowFlow), dt1 = time_lag(kWindowFlow),
               dt2 = time_lag(2 * kWindowFlow);
  const double zero = time_lag(0.0);
  const double departure = dt2 / dt1 - 2, half_departure = dt1 / dt_half - 2;
  std::printf(
      "[ measured ] window: dt(2e-5) / dt(1e-5) - 2 = %.4e, dt(1e-5) / dt(5e-6) - 2 = %.4e (ratio "
      "%.4f); dt(0) = %.2e s\n",
      departure, half_departure, departure / half_departure, zero);
  EXPECT_NEAR(dt2 / dt1, 2.0, 1e-6);
  EXPECT_NEAR(departure / half_departure, 4.0, 0.08);
  EXPECT_LT(std::abs(zero), 1e-12 * std::abs(dt1));
}

// Delta t / Phi of the window filled with air (1.2 kg/m^3) and with water (998 kg/m^3): measured
// and printed. To first order in Phi it would not depend on rho_f if the fluid scaled the whole
// mass matrix (CoriolisDensity below); here the fluid does not share the wall's rotary inertia:
// (r_g k)^2 ~ 5e-5 (r_g^2 = (D^2 + d^2) / 16 = 4.6e-8 m^2, k ~ pi / W) times the water's 11 % of
// the mass per length, i.e. ~6e-6, while f3 drops by 6 %. Bound 1e-2: a sanity check only (a
// density in a Coriolis term would change Delta t / Phi by the 800x of the densities).
TEST(CoriolisWindow, TimeLagDependsLittleOnFluidDensity) {
  const WindowSetup& w = window();
  const double air = w.file.model.fluids()[0].density;
  ASSERT_EQ(air, 1.2);
  Model water = w.file.model;
  water.set_fluid_density(0, 998.0);
  const System system = assemble(water);
  const ReducedModel reduced = reduced_model(system, 20, 10);
  const SensorRows sensors = sensor_rows(water, system, "s1", "s2");
  const double s_air = window_twist_phase(w.reduced, w.system, w.sensors, kWindowFlow).time_lag_sensitivity;
  const double s_water = window_twist_phase(reduced, system, sensors, kWindowFlow).time_lag_sensitivity;
  const double f_air = projected_modes(w.reduced, 0.0, 3)[kTwist].frequency_hz();
  const double f_water = projected_modes(reduced, 0.0, 3)[kTwist].frequency_hz();
  std::printf(
      "[ measured ] window dt / Phi: air %.9e s/(kg/s), water %.9e s/(kg/s), relative change %+.3e "
      "(f3: %.6f Hz -> %.6f Hz, %+.3e)\n",
      s_air, s_water, s_water / s_air - 1, f_air, f_water, f_water / f_air - 1);
  EXPECT_LT(relative_error(s_water, s_air), 1e-2);
}

// ---------------------------------------------------------------------------------------------
// 3. Density independence of Delta t: a straight clamped-clamped steel tube, 6 mm x 0.5 mm,
// 0.2 m, 50 elements of 4 mm, sensors reading y at x = 0.2 L and 0.8 L relative to the casing,
// actuation = the first bending mode in y.
//
// Without the wall's rotary inertia the fluid scales the whole mass matrix, M = (m_p + m_f) M0,
// while K and C1 (a mass flow, no density) do not change. Then omega ~ mu^-1/2 and the
// mass-normalised modes ~ mu^-1/2 (mu = m_p + m_f), and the first-order distortion
// v1 = -i omega sum_j v_j (v_j^T C1 v) / (omega_j^2 - omega^2) ~ mu^-1: v1 / v ~ omega, so
// Delta phi ~ omega and Delta t = Delta phi / omega does not depend on mu. What remains is the
// centrifugal term Phi^2 N2 (N2 ~ 1 / rho_f): (Phi / Phi_cr)^2 ~ 1e-9 for air at 1e-5 kg/s
// (Phi_cr = 0.39 kg/s), and the projection's round-off: 1e-6 is the brief's bound.
// With rotary inertia the wall's rho I is not scaled by the fluid (plug flow carries no rotary
// inertia): Delta t then depends on rho_f by O((r_g k)^2 m_f / (m_p + m_f)) ~ 2e-3 x 0.2 ~ 1e-4.

struct StraightTubeTimeLag {
  double sensitivity = 0;  // Delta t / Phi [s per kg/s]
  double frequency_hz = 0;
  int multiplicity = 0;
  double second_combination_ratio = 0;
};

StraightTubeTimeLag straight_tube_time_lag(double density, bool rotary_inertia, double flow) {
  constexpr int kElements = 50;
  const Fluid fluid{"fluid", density, 0.0};
  StraightMember member = straight_member(0.2, kElements, Section::circular_tube("tube", 6e-3, 0.5e-3),
                                          steel(), End::clamped, End::clamped, BeamTheory::euler_bernoulli,
                                          Vector3::UnitX(), Vector3::UnitZ(), &fluid, rotary_inertia);
  Model& model = member.model;
  // Attachment{} is the casing (at rest here: the tube is clamped to the ground).
  model.add_sensor(Sensor{"s1", Sensor::Kind::relative_displacement,
                          Attachment{member.nodes[kElements / 5], Vector3::Zero()}, Attachment{},
                          Vector3::UnitY()});
  model.add_sensor(Sensor{"s2", Sensor::Kind::relative_displacement,
                          Attachment{member.nodes[4 * kElements / 5], Vector3::Zero()}, Attachment{},
                          Vector3::UnitY()});
  const System system = assemble(model);
  const ReducedModel reduced = reduced_model(system, 20, 10);
  const SensorRows sensors = sensor_rows(model, system, "s1", "s2");
  const std::vector<CoriolisMode> modes = projected_modes(reduced, flow, 4);
  // Mode 1 is the first bending pair (y and z): observe_mode picks the combination the y sensors
  // see, whatever rotation of the pair the eigensolver returned.
  const ObservedMode observed = observe_mode(modes, 0, sensors.first, sensors.second, system.mass.free);
  const PhaseDifference p = phase_difference(observed.mode, sensors.first, sensors.second, flow);
  EXPECT_FALSE(p.antiphase) << "the first bending mode moves both sensors alike";
  return {p.time_lag_sensitivity, observed.mode.frequency_hz(), observed.multiplicity,
          observed.second_combination_ratio};
}

constexpr double kStraightTubeFlow = 1e-5;  // [kg/s]

TEST(CoriolisDensity, TimeLagIsIndependentOfFluidDensityWithoutRotaryInertia) {
  const StraightTubeTimeLag air = straight_tube_time_lag(1.2, false, kStraightTubeFlow);
  for (double density : {1.2, 998.0, 2000.0}) {
    const StraightTubeTimeLag t = straight_tube_time_lag(density, false, kStraightTubeFlow);
    std::printf(
        "[ measured ] straight tube, no rotary inertia, rho_f = %g: f1 = %.6f Hz, dt / Phi = %.9e "
        "s/(kg/s) (%+.2e from air), multiplicity %d, second combination ratio %.1e\n",
        density, t.frequency_hz, t.sensitivity, t.sensitivity / air.sensitivity - 1, t.multiplicity,
        t.second_combination_ratio);
    // The y and z bending modes of a round tube have the same eigenvalue at any flow (C1 couples
    // y with y, z with z); the y sensors see only the y combination: the second singular value is
    // round-off.
    EXPECT_EQ(t.multiplicity, 2);
    EXPECT_LT(t.second_combination_ratio, 1e-8);
    EXPECT_LT(relative_error(t.sensitivity, air.sensitivity), 1e-6) << "rho_f = " << density;
  }
}

TEST(CoriolisDensity, RotaryInertiaMakesTheTimeLagDependOnFluidDensity) {
  const StraightTubeTimeLag air = straight_tube_time_lag(1.2, true, kStraightTubeFlow);
  double largest = 0;
  for (double density : {998.0, 2000.0}) {
    const StraightTubeTimeLag t = straight_tube_time_lag(density, true, kStraightTubeFlow);
    const double change = t.sensitivity / air.sensitivity - 1;
    std::printf(
        "[ measured ] straight tube, rotary inertia, rho_f = %g: dt / Phi = %.9e s/(kg/s), %+.3e from "
        "air (%.9e)\n",
        density, t.sensitivity, change, air.sensitivity);
    EXPECT_EQ(t.multiplicity, 2);
    largest = std::max(largest, std::abs(change));
  }
  // Order 1e-4 expected (above); the bounds separate it from round-off and from a real error.
  EXPECT_GT(largest, 1e-6);
  EXPECT_LT(largest, 1e-2);
  // For the record: at a larger flow the centrifugal term Phi^2 N2 (~ 1 / rho_f) adds its own
  // dependence, (Phi / Phi_cr,air)^2 with Phi_cr,air = 0.39 kg/s.
  for (double flow : {1e-3, 1e-2}) {
    const StraightTubeTimeLag a = straight_tube_time_lag(1.2, true, flow);
    const StraightTubeTimeLag b = straight_tube_time_lag(998.0, true, flow);
    std::printf("[ measured ] straight tube, rotary inertia, Phi = %g kg/s: dt / Phi water vs air %+.3e\n",
                flow, b.sensitivity / a.sensitivity - 1);
  }
}

// ---------------------------------------------------------------------------------------------
// 4. Flow sweeps on reduced models of 20 undamped modes: straight 10 mm x 1 mm steel pipes of 1 m
// and 20 elements conveying water (the pipes of test_fluid.cpp). With u = U L sqrt(rho_f A_f / EI):
// divergence at u = pi (pinned-pinned) and 2 pi (clamped-clamped) (Paidoussis 2014, vol. 1, sec.
// 3.3), i.e. Phi_cr = u sqrt(EI rho_f A_f) / L. Tolerance 0.5 %: the 20-element FE divergence is
// within 1e-5 of these (test_fluid.cpp measures 4e-7 and 7e-6), the 20-mode projection adds a
// Ritz error of the buckling shape, which is close to the first mode; a wrong factor in N2 or in
// the stability test moves it by tens of %.

const Section kPipe = Section::circular_tube("pipe", 0.01, 0.001);

double mass_flow_per_u(double fluid_density) {
  return std::sqrt(steel().youngs_modulus * kPipe.second_moment_z() * fluid_density * kPipe.bore_area()) /
         1.0;
}

ReducedModel straight_pipe_reduced(End start, End finish, double fluid_density, bool rotary_inertia) {
  const Fluid fluid{"fluid", fluid_density, 0.0};
  StraightMember member = straight_member(1.0, 20, kPipe, steel(), start, finish, BeamTheory::euler_bernoulli,
                                          Vector3::UnitX(), Vector3::UnitZ(), &fluid, rotary_inertia);
  return reduced_model(assemble(member.model), 20, 0);
}

std::vector<double> flows_up_to(double last, int steps) {
  std::vector<double> flows;
  for (int i = 0; i <= steps; ++i)
    flows.push_back(last * i / steps);
  return flows;
}

void expect_divergence(End start, End finish, double expected_u, const char* name) {
  const double unit = mass_flow_per_u(1000.0);
  const ReducedModel reduced = straight_pipe_reduced(start, finish, 1000.0, true);
  const FlowSweep sweep = sweep_flow(reduced, flows_up_to(1.5 * expected_u * unit, 15), 0.0);
  ASSERT_TRUE(sweep.critical.has_value()) << name;
  const double u = sweep.critical->mass_flow / unit;
  std::printf(
      "[ measured ] %s pipe: %s at Phi = %.6f kg/s, u = %.7f, u / %.4f - 1 = %+.2e (%d bisection "
      "steps)\n",
      name, sweep.critical->kind == CriticalFlow::Kind::divergence ? "divergence" : "flutter",
      sweep.critical->mass_flow, u, expected_u, u / expected_u - 1, sweep.critical->bisection_steps);
  EXPECT_EQ(sweep.critical->kind, CriticalFlow::Kind::divergence) << name;
  EXPECT_LT(relative_error(u, expected_u), 5e-3) << name;
  // Stable below, unstable from the first step beyond.
  for (const FlowSweepStep& step : sweep.steps)
    EXPECT_EQ(step.stable, step.mass_flow < sweep.critical->mass_flow) << name << " at " << step.mass_flow;
}

TEST(CoriolisSweep, PinnedPinnedPipeDivergesAtUEqualsPi) {
  expect_divergence(End::pinned, End::pinned, M_PI, "pinned-pinned");
}

TEST(CoriolisSweep, ClampedClampedPipeDivergesAtUEqualsTwoPi) {
  expect_divergence(End::clamped, End::clamped, 2 * M_PI, "clamped-clamped");
}

// Cantilever (clamped inlet, free outlet), beta = m_f / (m_f + m_p) = 0.2, without rotary inertia:
// the second mode flutters at u_cf = 5.6 (Gregory & Paidoussis 1966a, Paidoussis 2014 p. 112),
// the reference FluidCantilever.FlutterOfSecondModeMatchesGregoryPaidoussis uses (its full
// 20-element companion solve gives 5.5914, 0.15 % below). Tolerance 1 % (the brief's): the
// reference is read to two figures (+-0.05, 0.9 %); the 20-mode basis (8 bending modes per
// plane) converges the flutter flow far better than that (Paidoussis uses 4-6 Galerkin modes).
TEST(CoriolisSweep, CantileverFluttersAtGregoryPaidoussisFlow) {
  constexpr double kBeta = 0.2, kReferenceU = 5.6;
  const double density = kBeta * steel().density * kPipe.area() / ((1 - kBeta) * kPipe.bore_area());
  const double unit = mass_flow_per_u(density);
  const ReducedModel reduced = straight_pipe_reduced(End::clamped, End::free, density, false);
  const FlowSweep sweep = sweep_flow(reduced, flows_up_to(8.0 * unit, 32), 0.0);
  ASSERT_TRUE(sweep.critical.has_value()) << "no flutter up to u = 8";
  const double u = sweep.critical->mass_flow / unit;
  // Dimensionless frequency omega / sqrt(EI / ((m_p + m_f) L^4)).
  const double omega_scale = std::sqrt(steel().youngs_modulus * kPipe.second_moment_z() /
                                       (steel().density * kPipe.area() / (1 - kBeta)));
  std::printf(
      "[ measured ] cantilever beta = 0.2: %s at u = %.6f (%+.2e from 5.6), f = %.4f Hz, "
      "omega / omega_scale = %.5f\n",
      sweep.critical->kind == CriticalFlow::Kind::flutter ? "flutter" : "divergence", u, u / kReferenceU - 1,
      sweep.critical->frequency_hz, 2 * M_PI * sweep.critical->frequency_hz / omega_scale);
  EXPECT_EQ(sweep.critical->kind, CriticalFlow::Kind::flutter);
  EXPECT_LT(relative_error(u, kReferenceU), 1e-2);
  // Flow damps every mode below u_cf (the jet carries energy away): all steps before are stable.
  for (const FlowSweepStep& step : sweep.steps)
    EXPECT_EQ(step.stable, step.mass_flow < sweep.critical->mass_flow) << "u = " << step.mass_flow / unit;
}

// ---------------------------------------------------------------------------------------------
// 5. Rejections.

TEST(CoriolisRejects, BadCountOrNonFiniteConditions) {
  const TwoDofSetup& s = two_dof();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  CoriolisModeOptions none;
  none.count = 0;
  EXPECT_THROW(coriolis_modes(s.reduced, {1e-5, 0.0}, none), InputError);
  EXPECT_THROW(coriolis_modes_sparse(s.system, {1e-5, 0.0}, none), InputError);
  for (const OperatingConditions& bad :
       {OperatingConditions{nan, 0.0}, OperatingConditions{inf, 0.0}, OperatingConditions{1e-5, nan}}) {
    EXPECT_THROW(coriolis_modes(s.reduced, bad), InputError);
    EXPECT_THROW(coriolis_modes_sparse(s.system, bad), InputError);
  }
  CoriolisModeOptions two;
  two.count = 2;  // the reduced model has 2 DOFs: at most 4 modes (the default 6 is refused too)
  EXPECT_NO_THROW(coriolis_modes(s.reduced, {1e-5, 0.0}, two));
}

// A sensor reading z on the 2-DOF meter's y1 mode: the tube's uz is a free DOF decoupled from y1
// and theta1 (exact zeros in M, K, C1), so the mode has no z displacement and its phase is
// undefined. The y sensors see it (the control).
TEST(CoriolisRejects, SensorThatDoesNotSeeTheMode) {
  const TwoDofSetup& s = two_dof();
  const long uz = s.system.dofs.free_dof(s.file.model.node_index("centre"), static_cast<int>(Direction::uz));
  ASSERT_GE(uz, 0);
  Eigen::RowVectorXd z_sensor = Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(s.system.size()));
  z_sensor[uz] = 1.0;
  const CoriolisMode mode = two_dof_projected_mode(1, 1e-5);
  EXPECT_NO_THROW(phase_difference(mode, s.sensors.first, s.sensors.second, 1e-5));
  EXPECT_THROW(phase_difference(mode, z_sensor, s.sensors.second, 1e-5), InputError);
  EXPECT_THROW(phase_difference(mode, s.sensors.first, z_sensor, 1e-5), InputError);
}

TEST(CoriolisRejects, NonMonotonicOrEmptyFlowSweep) {
  const TwoDofSetup& s = two_dof();
  SweepOptions options;
  options.modes.count = 2;
  EXPECT_THROW(sweep_flow(s.reduced, {0.0, 1e-3, 5e-4}, 0.0, options), InputError);
  EXPECT_THROW(sweep_flow(s.reduced, {1e-3, 0.0, 2e-3}, 0.0, options), InputError);
  EXPECT_THROW(sweep_flow(s.reduced, {1e-3, 1e-3}, 0.0, options), InputError);
  EXPECT_THROW(sweep_flow(s.reduced, {}, 0.0, options), InputError);
  EXPECT_NO_THROW(sweep_flow(s.reduced, {1e-3, 0.0, -1e-3}, 0.0, options));  // decreasing is monotonic
}

}  // namespace
}  // namespace cmfm::test
