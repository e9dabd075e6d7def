// Lumped plants, closed loops, the compliant sensor mount and the metrics against the thesis' closed
// forms (Ch. 3-5): every expected value is computed here from the printed parameters, not by the code
// under test.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "cmfm/control/loops.hpp"
#include "cmfm/control/lumped.hpp"
#include "cmfm/control/metrics.hpp"
#include "cmfm/error.hpp"

namespace {

using namespace cmfm::control;
using Complex = std::complex<double>;
constexpr double two_pi = 2 * M_PI;

Complex at(const StateSpaceModel& model, double f_hz) {
  return frequency_response(model, {f_hz})[0](0, 0);
}

// Table 3.1 (passive / active): stage m1 on the floor, tube mode m2 on the stage, Fa on the stage.
LumpedModel table_3_1(std::optional<double> actuator_pole_hz = std::nullopt) {
  LumpedModel model;
  model.bodies = {{"casing", 6.5}, {"tube", 5.2e-5}};
  model.springs = {{"floor", "casing", 1.25e5, 20.0}, {"casing", "tube", 3.6, 9e-6}};
  model.forces = {{"Fa", "casing", "floor", actuator_pole_hz}, {"Fcor", "tube", "", std::nullopt}};
  model.outputs = {{LumpedOutput::Kind::acceleration, "a1", "casing", ""},
                   {LumpedOutput::Kind::displacement, "ycor", "tube", "casing"}};
  return model;
}

TEST(LumpedPlant, ReferenceTubeOnTheFloorIsTheCoriolisModeOfEq3_3) {
  LumpedModel model;
  model.bodies = {{"tube", 5.2e-5}};
  model.springs = {{"floor", "tube", 3.6, 9e-6}};
  model.outputs = {{LumpedOutput::Kind::displacement, "ycor", "tube", "floor"}};
  const NamedSystem plant = build_lumped_plant(model);
  for (double f : {1.0, 39.0, 41.9, 87.0, 500.0}) {
    const Complex s(0, two_pi * f);
    const Complex expected = -1.0 / (s * s + 9e-6 / 5.2e-5 * s + 3.6 / 5.2e-5);  // T_ycor,a0 (Eq. 3.3, 5.5)
    // Round-off of a dense 2 x 2 solve near the Q = 1600 resonance: 1e-12 relative.
    EXPECT_NEAR(std::abs(at(channel(plant, "a0", "ycor"), f) - expected), 0.0, 1e-12 * std::abs(expected))
        << f;
  }
}

TEST(LumpedPlant, PassiveSuspensionFollowsTheSingleMassTransmissibilityAndItsAsymptote) {
  const NamedSystem plant = build_lumped_plant(table_3_1());
  const double m1 = 6.5, d1 = 20, k1 = 1.25e5;
  for (double f : {5.0, 22.0, 87.0, 300.0}) {
    const Complex s(0, two_pi * f);
    const Complex single_mass = (d1 * s + k1) / (m1 * s * s + d1 * s + k1);  // Eq. 4.5 / 3.17
    // The tube adds its apparent mass m2 / (1 - (f / 41.9 Hz)^2) to m1 (a relative 1e-5 at 22 Hz),
    // amplified by the suspension's Q = 90 at its resonance: 2e-3 there, 1e-4 elsewhere.
    const double tolerance = f == 22.0 ? 2e-3 : 1e-4;
    EXPECT_NEAR(std::abs(at(channel(plant, "a0", "a1"), f) / single_mass - 1.0), 0.0, tolerance) << f;
  }
  // Eq. 3.17: |T| ~ w1^2 / (w_act^2 - w1^2) -> w1^2 / w_act^2 well above w1. The thesis prints 24 dB
  // for the 22 Hz suspension at 87 Hz; the asymptote gives 23.8 dB and the exact value is 23.2 dB
  // (the factor 1 / (1 - w1^2 / w^2) is 0.58 dB). The damping term d1 s adds 0.03 dB.
  const double w1_hz = std::sqrt(k1 / m1) / two_pi;
  EXPECT_NEAR(magnitude_db(at(channel(plant, "a0", "a1"), 87.0)),
              20 * std::log10(w1_hz * w1_hz / (87.0 * 87.0 - w1_hz * w1_hz)), 0.05);
}

TEST(Loops, VirtualMassAndSkyhookGiveTheClosedLoopOfEq3_14) {
  const double m1 = 6.5, d1 = 20, k1 = 1.25e5, fs = 22, fn = 14, zeta = 0.7;
  const double ka = m1 * (fs * fs / (fn * fn) - 1),
               kv = 2 * zeta * m1 * fs / fn * two_pi * fs;                              // Eq. 3.15-3.16
  const StateSpaceModel c1 = to_state_space(TransferFunction({-ka, -kv}, {1.0, 0.0}));  // Eq. 3.14
  const NamedSystem plant = build_lumped_plant(table_3_1());
  const NamedSystem closed = close_loop(plant, c1, "a1", "Fa");
  // C1's integrator also integrates the floor acceleration (it feeds back the absolute velocity):
  // that pole stays at 0, the loop is only marginally stable, which is why the thesis calls C1 not
  // implementable and cuts the integrator off with H1 in C2 (Eq. 3.18).
  EXPECT_EQ(stability_of(closed.model), Stability::marginal);
  for (double f : {3.0, 14.0, 87.0, 200.0}) {
    const Complex s(0, two_pi * f);
    const Complex expected = (d1 * s + k1) / ((m1 + ka) * s * s + (d1 + kv) * s + k1);
    EXPECT_NEAR(std::abs(at(channel(closed, "a0", "a1"), f) / expected - 1.0), 0.0, 1e-4) << f;
  }
  // L = -C1 Gpl ~ (Ka s + Kv) s / (m1 (s^2 + 2 zeta w1 s + w1^2)) crosses |L| = 1 near
  // w = m1 w1^2 / Kv (10 Hz) with a phase lead of 90 + atan(Ka w / Kv) deg: 73 deg of further lead
  // put it on -1, a signed phase margin of (angle L mod 360) - 180 = angle L - 180 = -73 deg.
  const StabilityMargins margins = margins_of(loop_transfer(plant, c1, "a1", "Fa"));
  ASSERT_TRUE(margins.gain_crossover_hz.has_value());
  const double wc = two_pi * *margins.gain_crossover_hz;
  const Complex sc(0, wc);
  const Complex loop = (ka * sc + kv) * sc / (m1 * (sc * sc + d1 / m1 * sc + k1 / m1));
  EXPECT_NEAR(std::abs(loop), 1.0, 1e-3);  // the tube's 1e-5 effect on Gpl, and the bisection's 1e-9
  ASSERT_GT(std::arg(loop), 0.0);
  EXPECT_NEAR(margins.phase_margin_deg, std::arg(loop) * 180 / M_PI - 180.0, 0.05);
}

TEST(Loops, SensorNoiseSensitivityIsEq4_19) {
  // Ch. 4 stage with a voltage-driven actuator (w_ind = R / L = 933 rad/s) and a P controller.
  LumpedModel model;
  model.bodies = {{"stage", 0.2}};
  model.springs = {{"floor", "stage", 7100, 0.75}};
  model.forces = {{"U", "stage", "floor", 933.0 / two_pi}};
  model.outputs = {{LumpedOutput::Kind::acceleration, "a1", "stage", ""}};
  NamedSystem plant = build_lumped_plant(model);
  const std::string measured = add_measurement_noise(plant, "a1", "n1");
  EXPECT_EQ(measured, "a1+n1");
  const StateSpaceModel controller =
      to_state_space(TransferFunction({-0.172 * 30.0, -30.8 * 30.0}, {1.0, 30.0}));
  const NamedSystem closed = close_loop(plant, controller, measured, "U");
  ASSERT_TRUE(is_stable(closed.model));
  for (double f : {10.0, 175.0, 1000.0}) {
    const Complex s(0, two_pi * f);
    const Complex secondary = s * s / (0.2 * s * s + 0.75 * s + 7100.0) * 933.0 / (s + 933.0);  // Eq. 4.6
    const Complex c = at(controller, f);
    const Complex expected = secondary * c / (1.0 - secondary * c);  // Eq. 4.19
    EXPECT_NEAR(std::abs(at(channel(closed, "n1", "a1"), f) - expected), 0.0, 1e-10 * std::abs(expected))
        << f;
  }
}

TEST(Loops, IdealFeedForwardOfEq4_9CancelsThePrimaryPathAndPassesReferenceNoise) {
  const double m1 = 0.2, d1 = 0.75, k1 = 7100, w_ind = 933.0;
  LumpedModel model;
  model.bodies = {{"stage", m1}};
  model.springs = {{"floor", "stage", k1, d1}};
  model.forces = {{"U", "stage", "floor", w_ind / two_pi}};
  model.outputs = {{LumpedOutput::Kind::acceleration, "a1", "stage", ""}};
  const NamedSystem plant = build_lumped_plant(model);
  // Eq. 4.9: CFF = -(d1 s + k1) (s + w_ind) / (w_ind s^2).
  const StateSpaceModel ideal =
      to_state_space(TransferFunction({-d1 / w_ind, -(d1 + k1 / w_ind), -k1}, {1.0, 0.0, 0.0}));
  const NamedSystem with_ff = add_feedforward(plant, ideal, "a0", "U", "n0");
  for (double f : {20.0, 175.0, 800.0}) {
    const Complex s(0, two_pi * f);
    const Complex primary = (d1 * s + k1) / (m1 * s * s + d1 * s + k1);
    // P + S CFF = 0 up to the round-off of the two paths (each of size |P|).
    EXPECT_LT(std::abs(at(channel(with_ff, "a0", "a1"), f)), 1e-9 * std::abs(primary)) << f;
    // Eq. 4.20 with C2 = 0: a1 / n0 = S CFF = -P.
    EXPECT_NEAR(std::abs(at(channel(with_ff, "n0", "a1"), f) + primary), 0.0, 1e-9 * std::abs(primary)) << f;
  }
}

TEST(CompliantSensorMount, ModalPlantWithMountIsEq5_8AndTheOptimumPutsTheZeroAtActuation) {
  // Table 5.1, air.
  const ModalMode first{96.03, -1.133, 1000}, second{378.3, 0.2107, 1000};
  const double f_act = 170.0;
  const NamedSystem tube = build_modal_plant({first, second}, "ay", "ycor");
  const auto optimum = optimal_cms_frequency_hz(first, second, f_act);
  ASSERT_TRUE(optimum.has_value());
  // The thesis' printed Eq. 5.16 (w in rad/s): w_CMS = sqrt(-D N) / D.
  const double wa = two_pi * f_act, w1 = two_pi * first.frequency_hz, w2 = two_pi * second.frequency_hz;
  const double g1 = first.gain, g2 = second.gain;
  const double d = (g1 + g2) * wa * wa - g1 * w2 * w2 - g2 * w1 * w1;
  const double n = wa * wa * w1 * w1 + wa * wa * w2 * w2 - w1 * w1 * w2 * w2 -
                   (g1 + g2 + 1) * std::pow(wa, 4) + g1 * wa * wa * w2 * w2 + g2 * wa * wa * w1 * w1;
  const double printed = std::sqrt(-d * n) / d / two_pi;
  EXPECT_NEAR(*optimum, printed, 1e-9 * printed);
  // "tuning the resonance frequency of the CMS to 110 Hz" for air (§5.3.2).
  EXPECT_NEAR(*optimum, 110.0, 0.5);

  const double zeta = 0.01;
  const NamedSystem mounted =
      add_compliant_sensor_mount(tube, {1e-3, *optimum, zeta, "Fa", "a1"}, "ay", "ycor");
  for (double f : {50.0, 150.0, 170.0, 400.0}) {
    const Complex s(0, two_pi * f);
    const double wc = two_pi * *optimum;
    const Complex expected = g1 / (s * s + w1 / 1000 * s + w1 * w1) + g2 / (s * s + w2 / 1000 * s + w2 * w2) +
                             1.0 / (s * s + 2 * zeta * wc * s + wc * wc);  // Eq. 5.8
    EXPECT_NEAR(std::abs(at(channel(mounted, "ay", "ycor"), f) - expected), 0.0, 1e-9 * std::abs(expected))
        << f;
  }
  // The general form on the plant's own T(i w_act) is Eq. 5.16 up to the modes' damping: Re T
  // differs from the undamped value by O(1 / Q^2) relative.
  const auto from_plant = optimal_cms_frequency_hz(tube, "ay", "ycor", f_act);
  ASSERT_TRUE(from_plant.has_value());
  EXPECT_NEAR(*from_plant, *optimum, 1e-5 * *optimum);
  // With zeta = 0 and Q = inf the zero sits at f_act: |T(f_act)| is far below the reference.
  const NamedSystem undamped =
      build_modal_plant({{96.03, -1.133, 1e12}, {378.3, 0.2107, 1e12}}, "ay", "ycor");
  const NamedSystem ideal =
      add_compliant_sensor_mount(undamped, {1e-3, *optimum, 0.0, "Fa", "a1"}, "ay", "ycor");
  EXPECT_LT(std::abs(at(channel(ideal, "ay", "ycor"), f_act)),
            1e-8 * std::abs(at(channel(undamped, "ay", "ycor"), f_act)));
}

TEST(Metrics, FlatSpectrumThroughUnitResponseGivesSqrtOfLevelTimesBandwidth) {
  const std::vector<double> grid = frequency_grid(1.0, 1000.0, 200, {{55.0, 45.0}}, Eigen::VectorXcd());
  Eigen::VectorXcd unit = Eigen::VectorXcd::Ones(static_cast<Eigen::Index>(grid.size()));
  std::vector<double> weight(grid.size(), 1.0), psd(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k)
    psd[k] = (grid[k] >= 10.0 && grid[k] <= 100.0) ? 1e-4 : 0.0;
  // The trapezoid loses at most one grid spacing (0.45 Hz at the band's edges) per edge of 90 Hz.
  EXPECT_NEAR(rms_response(grid, unit, weight, psd), std::sqrt(1e-4 * 90.0), std::sqrt(1e-4 * 90.0) * 0.005);
}

TEST(Metrics, AttenuationIsTheRatioInDb) {
  const std::vector<double> grid = frequency_grid(10.0, 1000.0, 100, {{87.0, 5.0}}, Eigen::VectorXcd());
  Eigen::VectorXcd reference(static_cast<Eigen::Index>(grid.size())), response(reference.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    reference(static_cast<Eigen::Index>(k)) = 1.0 / grid[k];
    response(static_cast<Eigen::Index>(k)) = 0.01 / grid[k];
  }
  const Attenuation result = attenuation(grid, response, reference, 87.0, 82.0, 92.0);
  EXPECT_NEAR(result.at_actuation_db, -40.0, 1e-9);
  EXPECT_NEAR(result.worst_in_band_db, -40.0, 1e-9);
  EXPECT_NEAR(result.power_average_in_band_db, -40.0, 1e-9);
}

TEST(Rejections, LumpedPlantsSayWhatIsWrong) {
  LumpedModel floating = table_3_1();
  floating.springs.erase(floating.springs.begin());  // the casing is held by nothing but the tube
  try {
    build_lumped_plant(floating);
    FAIL() << "a floating body was accepted";
  } catch (const cmfm::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("casing"), std::string::npos) << error.what();
  }
  LumpedModel unknown = table_3_1();
  unknown.forces[0].body = "casnig";
  EXPECT_THROW(build_lumped_plant(unknown), cmfm::InputError);
  LumpedModel massless = table_3_1();
  massless.bodies[1].mass = 0.0;
  EXPECT_THROW(build_lumped_plant(massless), cmfm::InputError);
  LumpedModel negative = table_3_1();
  negative.springs[0].stiffness = -1.0;
  EXPECT_THROW(build_lumped_plant(negative), cmfm::InputError);
  LumpedModel self = table_3_1();
  self.springs[1].first = "tube";
  EXPECT_THROW(build_lumped_plant(self), cmfm::InputError);
  LumpedModel pole = table_3_1(-5.0);
  EXPECT_THROW(build_lumped_plant(pole), cmfm::InputError);
  const NamedSystem plant = build_lumped_plant(table_3_1());
  EXPECT_THROW(plant.input("Fb"), cmfm::InputError);
  NamedSystem noisy = plant;
  EXPECT_THROW(add_measurement_noise(noisy, "a1", "Fa"), cmfm::InputError);
  EXPECT_THROW(close_loop(plant, to_state_space(TransferFunction({1.0}, {1.0, 1.0}, 1e-3)), "a1", "Fa"),
               cmfm::InputError);
  EXPECT_THROW(add_compliant_sensor_mount(plant, {1e-3, -1.0, 0.01, "Fm", "am"}, "a0", "ycor"),
               cmfm::InputError);
  EXPECT_THROW(add_compliant_sensor_mount(plant, {1e-3, 100.0, 0.01, "Fa", "am"}, "a0", "ycor"),
               cmfm::InputError);
  EXPECT_THROW(build_modal_plant({}, "ay", "ycor"), cmfm::InputError);
  EXPECT_THROW(frequency_grid(10.0, 1.0, 100, {}, Eigen::VectorXcd()), cmfm::InputError);
}

}  // namespace
