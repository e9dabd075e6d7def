// Precision and classification at the edges (issue 13): extreme mass ratios against the 2-mass
// closed form, a double pole at 0 that the plant cancels (the ideal feed-forward of Eq. 4.9), and
// signed margins at every crossover of a loop that crosses twice. Every expected value is computed
// here from the parameters, not by the code under test.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <complex>

#include "cmfm/control/blocks.hpp"
#include "cmfm/control/evaluation.hpp"
#include "cmfm/control/loops.hpp"
#include "cmfm/control/lumped.hpp"
#include "cmfm/error.hpp"

namespace {

using namespace cmfm::control;
using Complex = std::complex<double>;
constexpr double two_pi = 2 * M_PI;

// Table 3.1 with the casing mass m1 as given: casing on the floor (k1, d1), tube (m2, k2, d2) on it.
constexpr double kM2 = 5.2e-5, kK1 = 1.25e5, kD1 = 20.0, kK2 = 3.6, kD2 = 9e-6;

LumpedModel two_mass(double m1) {
  LumpedModel model;
  model.bodies = {{"casing", m1}, {"tube", kM2}};
  model.springs = {{"floor", "casing", kK1, kD1}, {"casing", "tube", kK2, kD2}};
  model.outputs = {{LumpedOutput::Kind::displacement, "ycor", "tube", "casing"}};
  return model;
}

// The passive attenuation |T_passive / T_reference| of ycor per a0 at s = i w, from the equations
// of motion solved by hand: with z_i = k_i + d_i s, P1 = m1 s^2 + z1 + z2, P2 = m2 s^2 + z2,
// ycor / a0 = -m2 z1 / (P1 P2 - z2^2), and the tube on the floor ycor / a0 = -m2 / P2. The
// determinant expanded, m1 m2 s^4 + s^2 (m1 z2 + m2 (z1 + z2)) + z1 z2, has no cancellation worse
// than a factor 4 at 87 Hz for any m1 (m1 m2 w^2 against m1 k2): accurate to ~1e-15 in double.
double passive_attenuation_db(double m1, double f_hz) {
  const Complex s(0.0, two_pi * f_hz);
  const Complex z1 = kK1 + kD1 * s, z2 = kK2 + kD2 * s;
  const Complex determinant = m1 * kM2 * s * s * s * s + s * s * (m1 * z2 + kM2 * (z1 + z2)) + z1 * z2;
  const Complex p2 = kM2 * s * s + z2;
  return 20 * std::log10(std::abs(z1 * p2 / determinant));
}

double computed_attenuation_db(double m1, double f_hz) {
  LumpedModel reference;
  reference.bodies = {{"tube", kM2}};
  reference.springs = {{"floor", "tube", kK2, kD2}};
  reference.outputs = {{LumpedOutput::Kind::displacement, "ycor", "tube", "floor"}};
  const Complex passive =
      frequency_response(channel(build_lumped_plant(two_mass(m1)), "a0", "ycor"), {f_hz})[0](0, 0);
  const Complex tube =
      frequency_response(channel(build_lumped_plant(reference), "a0", "ycor"), {f_hz})[0](0, 0);
  return 20 * std::log10(std::abs(passive / tube));
}

TEST(Numerics, PassiveAttenuationKeepsItsPrecisionForExtremeMassRatios) {
  // Before: -136.5 dB for m1 = 1e9 kg where the closed form gives -187.5 dB (floor-relative states
  // and a normwise-stable solve). 1e-6 dB is a relative 1.2e-7 of |T|: far above the ~1e-13 that
  // the refined solve reaches (measured), far below any error that matters.
  for (double m1 : {6.5, 1e3, 1e6, 1e9, 1e12, 1e15}) {
    const double expected = passive_attenuation_db(m1, 87.0);
    EXPECT_NEAR(computed_attenuation_db(m1, 87.0), expected, 1e-6) << "m1 = " << m1;
  }
  EXPECT_NEAR(passive_attenuation_db(1e9, 87.0), -187.54, 0.01);  // the exact value
}

TEST(Numerics, ATinyTubeOnAHeavyCasingKeepsItsPrecisionToo) {
  // The other extreme ratio: the tube 1e-9 kg (its stiffness scaled to keep its 41.9 Hz mode).
  LumpedModel model = two_mass(6.5);
  const double m2 = 1e-9, k2 = kK2 * m2 / kM2, d2 = kD2 * m2 / kM2;
  model.bodies[1].mass = m2;
  model.springs[1] = {"casing", "tube", k2, d2};
  const Complex s(0.0, two_pi * 87.0);
  const Complex z1 = kK1 + kD1 * s, z2 = k2 + d2 * s;
  const Complex expected =
      -m2 * z1 / (6.5 * m2 * s * s * s * s + s * s * (6.5 * z2 + m2 * (z1 + z2)) + z1 * z2);
  const Complex computed =
      frequency_response(channel(build_lumped_plant(model), "a0", "ycor"), {87.0})[0](0, 0);
  EXPECT_NEAR(std::abs(computed / expected - 1.0), 0.0, 1e-9);
}

TEST(Numerics, ADoublePoleAtZeroThatThePlantCancelsIsMarginal) {
  // The ideal feed-forward of Eq. 4.9 on the Ch. 4 stage: C_FF = -(d s + k)(s + w_ind) / (w_ind s^2)
  // in front of the plant, whose U -> a1 has s^2 in its numerator. T_a0,a1 = 0 exactly; the double
  // pole at 0 stays in A and round-off splits it (to +-4.6e-6i rad/s here).
  const double m1 = 0.2, d1 = 0.75, k1 = 7100, w_ind = two_pi * 148.5;
  LumpedModel model;
  model.bodies = {{"stage", m1}, {"tube", 2.45e-5}};
  model.springs = {{"floor", "stage", k1, d1}, {"stage", "tube", 10.4, 1.6e-5}};
  model.forces = {{"U", "stage", "floor", 148.5}};
  model.outputs = {{LumpedOutput::Kind::acceleration, "a1", "stage", ""}};
  const NamedSystem plant = build_lumped_plant(model);
  const StateSpaceModel ideal =
      to_state_space(TransferFunction({-d1 / w_ind, -(d1 + k1 / w_ind), -k1}, {1.0, 0.0, 0.0}));
  const NamedSystem system = add_feedforward(plant, ideal, "a0", "U");
  EXPECT_EQ(stability_of(system.model), Stability::marginal);
  for (double f : {10.0, 87.0, 175.0, 1000.0})
    EXPECT_LT(std::abs(frequency_response(channel(system, "a0", "a1"), {f})[0](0, 0)), 1e-9) << f;

  // A pole really right of the axis stays unstable: the same feed-forward with 1 / ((s - 1)(s - 2))
  // instead of 1 / s^2 (poles at +1 and +2 rad/s, far apart and far from the axis).
  const StateSpaceModel unstable =
      to_state_space(TransferFunction({-d1 / w_ind, -(d1 + k1 / w_ind), -k1}, {1.0, -3.0, 2.0}));
  EXPECT_EQ(stability_of(add_feedforward(plant, unstable, "a0", "U").model), Stability::unstable);
  // Round-off may as well split the double pole along the real axis, +-2e-6 rad/s (s^2 - 4e-12: the
  // coefficient 4e-12 is 3e-15 of A's balanced norm |A_b|_F = 1.4e3, round-off): still on the axis,
  // within |A_b|_F (n eps)^(1/2) = 5.5e-5 rad/s of its mean 0. (The tolerance 1e-9 alone calls it
  // unstable: checked by disabling the cluster rule.)
  const StateSpaceModel round_off =
      to_state_space(TransferFunction({-d1 / w_ind, -(d1 + k1 / w_ind), -k1}, {1.0, 0.0, -4e-12}));
  EXPECT_EQ(stability_of(add_feedforward(plant, round_off, "a0", "U").model), Stability::marginal);
  // A double pole split by more than round-off is unstable: +-1e-2 rad/s around 0 (s^2 - 1e-4).
  const StateSpaceModel split =
      to_state_space(TransferFunction({-d1 / w_ind, -(d1 + k1 / w_ind), -k1}, {1.0, 0.0, -1e-4}));
  EXPECT_EQ(stability_of(add_feedforward(plant, split, "a0", "U").model), Stability::unstable);
}

TEST(Numerics, EveryCrossoverOfALoopThatCrossesTwiceHasASignedMargin) {
  // L = 4 s / (s + 1)^2: |L| = 4 w / (1 + w^2) = 1 at w = 2 -+ sqrt(3), angle L = 90 - 2 atan(w)
  // = +60 deg (lead) and -60 deg (lag): signed phase margins (angle mod 360) - 180 = -120 and +120.
  // The angle stays in (-90, 90]: no phase crossover, GM = +inf.
  const StateSpaceModel loop = to_state_space(TransferFunction({4.0, 0.0}, {1.0, 2.0, 1.0}));
  const StabilityMargins margins = margins_of(loop);
  ASSERT_EQ(margins.gain_crossovers.size(), 2u);
  const double low = 2 - std::sqrt(3.0), high = 2 + std::sqrt(3.0);
  EXPECT_NEAR(margins.gain_crossovers[0].frequency_hz, low / two_pi, 1e-10);
  EXPECT_NEAR(margins.gain_crossovers[0].margin, -120.0, 1e-8);
  EXPECT_NEAR(margins.gain_crossovers[1].frequency_hz, high / two_pi, 1e-9);
  EXPECT_NEAR(margins.gain_crossovers[1].margin, 120.0, 1e-8);
  EXPECT_TRUE(margins.phase_crossovers.empty());
  EXPECT_TRUE(std::isinf(margins.gain_margin_db));
  // The summary is the worst: both are 120 deg from 0, the first found is kept.
  EXPECT_NEAR(std::abs(margins.phase_margin_deg), 120.0, 1e-8);

  // A conditionally stable loop crosses -180 deg twice: L = 100 (s + 1)^2 / (s^3 (s + 10)^2) has
  // angle 2 atan(w) - 2 atan(w / 10) - 270 deg, -180 where tan(atan w - atan(w / 10)) = 1, i.e.
  // 0.9 w / (1 + w^2 / 10) = 1: w^2 - 9 w + 10 = 0, w = (9 -+ sqrt(41)) / 2; there
  // |L| = 100 (w^2 + 1) / (w^3 (w^2 + 100)) and GM = -20 log10 |L|.
  const StateSpaceModel conditional =
      to_state_space(TransferFunction({100.0, 200.0, 100.0}, {1.0, 20.0, 100.0, 0.0, 0.0, 0.0}));
  const StabilityMargins twice = margins_of(conditional);
  ASSERT_EQ(twice.phase_crossovers.size(), 2u);
  const double roots[2] = {(9 - std::sqrt(41.0)) / 2, (9 + std::sqrt(41.0)) / 2};
  for (int k = 0; k < 2; ++k) {
    const double w = roots[k];
    EXPECT_NEAR(twice.phase_crossovers[static_cast<std::size_t>(k)].frequency_hz, w / two_pi, 1e-9 * w);
    const double magnitude = 100 * (w * w + 1) / (w * w * w * (w * w + 100));
    EXPECT_NEAR(twice.phase_crossovers[static_cast<std::size_t>(k)].margin, -20 * std::log10(magnitude),
                1e-7);
  }
}

TEST(Numerics, ALibraryErrorInAStrategyNamesItsIndexAndLoop) {
  // A gain on the accelerometer of the casing without actuator dynamics: a1 = Fa / m1 + ... has the
  // feedthrough d = 1 / m1; after a first loop K1 = 0.1 it is d / (1 - K1 d), and K2 = m1 - K1 = 6.4
  // makes 1 - K2 d / (1 - K1 d) = 0: the second loop is not well posed.
  LumpedModel model = two_mass(6.5);
  model.forces = {{"Fa", "casing", "floor", std::nullopt}};
  model.outputs.push_back({LumpedOutput::Kind::acceleration, "a1", "casing", ""});
  EvaluationSpec spec;
  spec.input = "a0";
  spec.output = "ycor";
  spec.roi_low_hz = 82;
  spec.roi_high_hz = 92;
  StrategySpec passive;
  passive.name = "passive";
  passive.plant = build_lumped_plant(model);
  passive.actuation_hz = 87.0;
  StrategySpec broken = passive;
  broken.name = "broken";
  broken.loops = {{"fine", "a1", "Fa", "", to_state_space(TransferFunction({0.1}, {1.0}))},
                  {"singular", "a1", "Fa", "", to_state_space(TransferFunction({6.4}, {1.0}))}};
  spec.strategies = {passive, broken};
  try {
    evaluate(spec);
    ADD_FAILURE() << "no StrategyError";
  } catch (const StrategyError& error) {
    EXPECT_EQ(error.strategy(), 1u);
    EXPECT_EQ(error.part(), StrategyError::Part::feedback);
    EXPECT_EQ(error.index(), 1u);
    EXPECT_NE(error.where().find("strategy 'broken', loop singular"), std::string::npos) << error.where();
    EXPECT_NE(std::string(error.problem()).find("not well posed"), std::string::npos) << error.what();
  }
}

}  // namespace

// A large gain on a loop whose I - D Dk is triangular with a unit diagonal (determinant 1) is well
// posed at any gain: the plant of a mass on a spring, inputs (a0, F), outputs (y, acc), with the
// feedthrough D = [[0, 0], [-1, 0.5]] of the accelerometer, and negative feedback F = -2 K y, so
// that I + D Dk = [[1, 0], [K, 1]]. The force enters y'' through B's 0.5: y'' + 2 zeta w y' +
// (w^2 + K) y = -a0, whose poles are the roots of s^2 + 2 zeta w s + (w^2 + K).
TEST(Numerics, LargeGainOnATriangularLoopIsWellPosed) {
  const double w = 2 * M_PI * 10, zeta = 0.01;
  StateSpaceModel plant;
  plant.A = (Eigen::Matrix2d() << 0, 1, -w * w, -2 * zeta * w).finished();
  plant.B = (Eigen::Matrix2d() << 0, 0, -1, 0.5).finished();
  plant.C = (Eigen::Matrix2d() << 1, 0, -w * w, -2 * zeta * w).finished();
  plant.D = (Eigen::Matrix2d() << 0, 0, -1, 0.5).finished();
  for (const double gain : {1e6, 1e7, 1e8}) {
    StateSpaceModel controller;
    controller.A.resize(0, 0);
    controller.B.resize(0, 2);
    controller.C.resize(2, 0);
    controller.D = (Eigen::Matrix2d() << 0, 0, 2 * gain, 0).finished();  // from (y, acc) to (a0, F)
    const StateSpaceModel closed = feedback(plant, controller, FeedbackSign::negative);
    const Eigen::VectorXcd poles = closed.A.eigenvalues();
    const std::complex<double> expected =
        -zeta * w + std::sqrt(std::complex<double>(zeta * zeta * w * w - (w * w + gain)));
    const double closest = std::min(std::abs(poles(0) - expected), std::abs(poles(1) - expected));
    // Relative 1e-10: a 2 x 2 eigenproblem of entries up to the gain (backward error eps |A|).
    EXPECT_LT(closest, 1e-10 * std::abs(expected)) << "gain " << gain;
  }
  // An exactly singular loop is still refused: D Dk = 1 on a 1 x 1 loop with negative feedback.
  const StateSpaceModel unit = to_state_space(TransferFunction({1.0}, {1.0}));
  const StateSpaceModel minus_unit = to_state_space(TransferFunction({-1.0}, {1.0}));
  EXPECT_THROW(feedback(unit, minus_unit, FeedbackSign::negative), cmfm::InputError);
}
