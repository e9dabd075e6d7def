// Vibration spectra: closed-form integrals, the vibration criteria against hand calculations, and
// every rejection of the PSD CSV reader with its file:line:column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "cmfm/control/vibration_spectra.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {
namespace {

namespace fs = std::filesystem;

// The InputError that `action` throws (fails the test when it throws nothing).
template <typename Action>
InputError input_error_of(Action action) {
  try {
    action();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---- interpolation and integrals --------------------------------------------------------------

TEST(ControlSpectra, FlatPsdRmsIsSqrtOfLevelTimesBandwidth) {
  const AccelerationPsd psd = flat_psd(1e-4, 10.0, 100.0);
  EXPECT_EQ(psd.name(), "flat");
  EXPECT_NEAR(psd.rms(), std::sqrt(1e-4 * 90.0), 1e-15);
  EXPECT_NEAR(psd.mean_square(), 1e-4 * 90.0, 1e-15);
  // Part of the band, and a band reaching outside the PSD (which is zero there).
  EXPECT_NEAR(psd.mean_square(20.0, 30.0), 1e-4 * 10.0, 1e-16);
  EXPECT_NEAR(psd.mean_square(1.0, 1000.0), 1e-4 * 90.0, 1e-15);
  EXPECT_EQ(psd.mean_square(200.0, 300.0), 0.0);
  EXPECT_EQ(psd.mean_square(50.0, 50.0), 0.0);
  EXPECT_EQ(psd.value(50.0), 1e-4);
  EXPECT_EQ(psd.value(10.0), 1e-4);
  EXPECT_EQ(psd.value(100.0), 1e-4);
  EXPECT_EQ(psd.value(9.99), 0.0);
  EXPECT_EQ(psd.value(100.01), 0.0);
  EXPECT_EQ(psd.value(-5.0), 0.0);
}

TEST(ControlSpectra, PowerLawSegmentMatchesItsAnalyticIntegral) {
  // S = c f^k through (2, c 2^k) and (50, c 50^k): int_a^b c f^k df = c (b^(k+1) - a^(k+1)) / (k+1).
  for (double k : {-3.0, -2.0, -0.5, 0.5, 1.0, 2.0, 4.0}) {
    const double c = 3e-6;
    const AccelerationPsd psd("power law", {2.0, 50.0}, {c * std::pow(2.0, k), c * std::pow(50.0, k)});
    const double a = 3.0, b = 40.0;
    const double exact = c * (std::pow(b, k + 1) - std::pow(a, k + 1)) / (k + 1);
    EXPECT_NEAR(psd.mean_square(a, b), exact, 1e-12 * std::abs(exact)) << "k = " << k;
    EXPECT_NEAR(psd.value(7.0), c * std::pow(7.0, k), 1e-12 * c * std::pow(7.0, k)) << "k = " << k;
  }
}

TEST(ControlSpectra, InverseFrequencySegmentIntegratesToALogarithm) {
  // k = -1 exactly: int_a^b c / f df = c ln(b / a); and k = -1 +- 1e-10 stays close to it.
  const double c = 2e-5;
  const AccelerationPsd psd("1/f", {1.0, 100.0}, {c, c / 100.0});
  EXPECT_NEAR(psd.mean_square(2.0, 30.0), c * std::log(15.0), 1e-13 * c);
  const double k = -1.0 + 1e-10;
  const AccelerationPsd almost("near 1/f", {1.0, 100.0}, {c, c * std::pow(100.0, k)});
  // (30^m - 2^m) / m with m = 1e-10, without the cancellation of the plain difference.
  const double m = k + 1;
  const double exact = c * (std::expm1(m * std::log(30.0)) - std::expm1(m * std::log(2.0))) / m;
  EXPECT_NEAR(almost.mean_square(2.0, 30.0), exact, 1e-12 * exact);
  EXPECT_NEAR(exact, c * std::log(15.0), 1e-9 * exact);
}

TEST(ControlSpectra, PiecewiseIntegralAddsTheSegments) {
  // Flat 1e-6 on [1, 10], then S = 1e-6 (f / 10)^2 on [10, 100]: 9e-6 + 1e-8 (100^3 - 10^3) / 3.
  const AccelerationPsd psd("two segments", {1.0, 10.0, 100.0}, {1e-6, 1e-6, 1e-4});
  const double exact = 9e-6 + 1e-8 * (1e6 - 1e3) / 3.0;
  EXPECT_NEAR(psd.mean_square(), exact, 1e-13 * exact);
  EXPECT_NEAR(psd.rms(), std::sqrt(exact), 1e-13 * std::sqrt(exact));
  EXPECT_NEAR(psd.value(50.0), 1e-6 * 25.0, 1e-18);
  const std::vector<double> values = psd.values({0.5, 1.0, 5.0, 100.0, 200.0});
  ASSERT_EQ(values.size(), 5u);
  EXPECT_EQ(values[0], 0.0);
  EXPECT_EQ(values[1], 1e-6);
  EXPECT_NEAR(values[2], 1e-6, 1e-21);
  EXPECT_EQ(values[3], 1e-4);
  EXPECT_EQ(values[4], 0.0);
}

TEST(ControlSpectra, ZeroBreakpointMakesItsSegmentsLinear) {
  // (1, 0) -> (3, 2e-6) -> (5, 0): two triangles, each linear in f: area 2 x (2 x 2e-6 / 2).
  const AccelerationPsd psd("triangle", {1.0, 3.0, 5.0}, {0.0, 2e-6, 0.0});
  EXPECT_NEAR(psd.mean_square(), 4e-6, 1e-20);
  EXPECT_NEAR(psd.value(2.0), 1e-6, 1e-20);
  EXPECT_NEAR(psd.value(4.5), 0.5e-6, 1e-20);
  EXPECT_NEAR(psd.mean_square(2.0, 3.0), 0.5 * (1e-6 + 2e-6), 1e-20);
  // Both ends zero: a zero segment.
  const AccelerationPsd gap("gap", {1.0, 2.0, 3.0, 4.0}, {1e-6, 0.0, 0.0, 1e-6});
  EXPECT_EQ(gap.value(2.5), 0.0);
  EXPECT_NEAR(gap.mean_square(), 2 * 0.5e-6, 1e-20);
}

TEST(ControlSpectra, RejectsBadBreakpointsAndBands) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto make = [](std::vector<double> f, std::vector<double> s) { return AccelerationPsd("m", f, s); };
  EXPECT_TRUE(contains(input_error_of([&] { make({1.0, 2.0}, {1.0}); }).what(), "PSD 'm'"));
  EXPECT_TRUE(contains(input_error_of([&] { make({1.0}, {1.0}); }).what(), "at least 2"));
  EXPECT_TRUE(contains(input_error_of([&] { make({0.0, 2.0}, {1.0, 1.0}); }).what(), "breakpoint 1"));
  EXPECT_TRUE(contains(input_error_of([&] { make({1.0, -2.0}, {1.0, 1.0}); }).what(), "not > 0"));
  EXPECT_TRUE(contains(input_error_of([&] { make({1.0, nan}, {1.0, 1.0}); }).what(), "breakpoint 2"));
  EXPECT_TRUE(contains(input_error_of([&] {
                         make({1.0, 2.0, 2.0}, {1.0, 1.0, 1.0});
                       }).what(),
                       "not greater than the previous"));
  EXPECT_TRUE(contains(input_error_of([&] { make({1.0, 2.0}, {1.0, -1e-9}); }).what(), "not >= 0"));
  EXPECT_TRUE(contains(input_error_of([&] { make({1.0, 2.0}, {inf, 1.0}); }).what(), "not >= 0 and finite"));

  const AccelerationPsd psd = flat_psd(1.0, 1.0, 2.0);
  EXPECT_TRUE(contains(input_error_of([&] { psd.value(nan); }).what(), "not finite"));
  EXPECT_TRUE(contains(input_error_of([&] { psd.mean_square(2.0, 1.0); }).what(), "lower edge above"));
  EXPECT_TRUE(contains(input_error_of([&] { psd.mean_square(1.0, inf); }).what(), "not finite"));
  EXPECT_TRUE(contains(input_error_of([&] { flat_psd(-1.0, 1.0, 2.0); }).what(), "level"));
  EXPECT_TRUE(contains(input_error_of([&] { flat_psd(1.0, 0.0, 2.0); }).what(), "0 < f_lo < f_hi"));
  EXPECT_TRUE(contains(input_error_of([&] { flat_psd(1.0, 3.0, 2.0); }).what(), "0 < f_lo < f_hi"));
  EXPECT_TRUE(contains(input_error_of([&] { acceleration_psd_of_third_octave_velocity(-1.0, 1.0); }).what(),
                       "velocity"));
  EXPECT_TRUE(contains(input_error_of([&] { acceleration_psd_of_third_octave_velocity(1.0, 0.0); }).what(),
                       "band centre"));
}

// ---- vibration criteria -------------------------------------------------------------------------

TEST(ControlSpectra, ThirdOctaveBandwidth) {
  EXPECT_NEAR(third_octave_relative_bandwidth(), 0.2316, 1e-4);
  EXPECT_NEAR(third_octave_relative_bandwidth(), 1.122462048309373 - 0.890898718140339, 1e-14);
}

TEST(ControlSpectra, VcAAtTenHertzByHand) {
  // (2 pi 10)^2 (50e-6)^2 / (0.2316 x 10) with the rounded bandwidth 0.2316 (exact 0.231563...:
  // 1.6e-4 relative).
  const double by_hand = (2 * M_PI * 10) * (2 * M_PI * 10) * (50e-6 * 50e-6) / (0.2316 * 10);
  const AccelerationPsd vc_a = vibration_criterion("VC-A");
  EXPECT_EQ(vc_a.name(), "VC-A");
  EXPECT_NEAR(vc_a.value(10.0), by_hand, 2e-4 * by_hand);
  EXPECT_NEAR(vc_a.value(10.0), acceleration_psd_of_third_octave_velocity(50e-6, 10.0), 1e-12 * by_hand);
  // Constant velocity: S proportional to f over 1 to 80 Hz, zero outside.
  EXPECT_NEAR(vc_a.value(40.0) / vc_a.value(10.0), 4.0, 1e-12);
  EXPECT_NEAR(vc_a.value(1.0) * 80.0, vc_a.value(80.0), 1e-12 * vc_a.value(80.0));
  EXPECT_EQ(vc_a.min_frequency_hz(), 1.0);
  EXPECT_EQ(vc_a.max_frequency_hz(), 80.0);
  EXPECT_EQ(vc_a.value(81.0), 0.0);
  // int_1^80 (2 pi)^2 v^2 f / b df = (2 pi)^2 v^2 (80^2 - 1) / (2 b).
  const double b = third_octave_relative_bandwidth();
  const double exact = 4 * M_PI * M_PI * 50e-6 * 50e-6 * (6400.0 - 1.0) / (2 * b);
  EXPECT_NEAR(vc_a.mean_square(), exact, 1e-12 * exact);
}

TEST(ControlSpectra, CriteriaScaleWithTheVelocityRatioSquared) {
  const std::vector<std::pair<std::string, double>> velocities = {{"VC-A", 50e-6},
                                                                  {"VC-B", 25e-6},
                                                                  {"VC-C", 12.5e-6},
                                                                  {"VC-D", 6.25e-6},
                                                                  {"VC-E", 3.12e-6},
                                                                  {"operating-theatre", 100e-6},
                                                                  {"residential-day", 200e-6},
                                                                  {"office", 400e-6},
                                                                  {"workshop", 800e-6}};
  const AccelerationPsd vc_a = vibration_criterion("VC-A");
  for (const auto& [name, velocity] : velocities) {
    const AccelerationPsd criterion = vibration_criterion(name);
    const double ratio = (velocity / 50e-6) * (velocity / 50e-6);
    // In the constant-velocity range (8 to 80 Hz for all of them).
    for (double f : {8.0, 12.5, 31.5, 80.0})
      EXPECT_NEAR(criterion.value(f) / vc_a.value(f), ratio, 1e-12 * ratio) << name << " at " << f << " Hz";
  }
  // The ISO curves among themselves: the same shape, factors 1 : 2 : 4 : 8 in velocity at every
  // frequency, the integrals too.
  const AccelerationPsd theatre = vibration_criterion("operating-theatre");
  const AccelerationPsd workshop = vibration_criterion("workshop");
  for (double f : {1.0, 2.0, 4.0, 6.0, 8.0, 50.0})
    EXPECT_NEAR(workshop.value(f) / theatre.value(f), 64.0, 1e-10) << f;
  EXPECT_NEAR(workshop.mean_square() / theatre.mean_square(), 64.0, 1e-10);
  EXPECT_EQ(vibration_criterion_names().size(), velocities.size());
}

TEST(ControlSpectra, IsoCurvesFollowTheVerticalBaseCurveBelowEightHertz) {
  // Band RMS acceleration a = sqrt(S b f): 2 pi 8 x 100 um/s = 5.03e-3 m/s^2 from 4 to 8 Hz (ISO's
  // 0.005), twice that at 1 Hz (ISO's 0.01), a ~ f^(-1/2) in between.
  const AccelerationPsd theatre = vibration_criterion("operating-theatre");
  const double b = third_octave_relative_bandwidth();
  auto band_acceleration = [&](double f) { return std::sqrt(theatre.value(f) * b * f); };
  const double a8 = 2 * M_PI * 8 * 100e-6;
  for (double f : {4.0, 5.0, 6.3, 8.0})
    EXPECT_NEAR(band_acceleration(f), a8, 1e-12 * a8) << f;
  EXPECT_NEAR(band_acceleration(1.0), 2 * a8, 1e-12 * a8);
  EXPECT_NEAR(band_acceleration(2.0), a8 * std::sqrt(2.0), 1e-12 * a8);
  EXPECT_NEAR(a8, 0.005, 0.01 * 0.005);
  // Above 8 Hz the band velocity is 100 um/s.
  EXPECT_NEAR(band_acceleration(40.0) / (2 * M_PI * 40.0), 100e-6, 1e-12 * 100e-6);
}

TEST(ControlSpectra, CriterionNamesAndExtension) {
  EXPECT_EQ(vibration_criterion("vc_c").name(), "VC-C");
  EXPECT_EQ(vibration_criterion("Residential day").name(), "residential-day");
  EXPECT_EQ(vibration_criterion("OFFICE").name(), "office");
  const InputError unknown = input_error_of([] { vibration_criterion("VC-Z"); });
  EXPECT_EQ(unknown.where(), "vibration criterion");
  EXPECT_TRUE(contains(unknown.problem(), "'VC-Z'"));
  EXPECT_EQ(unknown.fix(),
            "use one of: VC-A, VC-B, VC-C, VC-D, VC-E, operating-theatre, residential-day, office, workshop");
  EXPECT_TRUE(
      contains(input_error_of([] { vibration_criterion("workshp"); }).problem(), "did you mean 'workshop'"));
  EXPECT_TRUE(contains(input_error_of([] { vibration_criterion("VC-A", {50.0}); }).what(), ">= 80 Hz"));

  // Extended to 1000 Hz: the same curve to 80 Hz, constant velocity beyond.
  const AccelerationPsd extended = vibration_criterion("VC-E", {1000.0});
  const AccelerationPsd defined = vibration_criterion("VC-E");
  EXPECT_EQ(extended.max_frequency_hz(), 1000.0);
  EXPECT_NEAR(extended.value(500.0), acceleration_psd_of_third_octave_velocity(3.12e-6, 500.0),
              1e-12 * extended.value(500.0));
  EXPECT_NEAR(extended.mean_square(1.0, 80.0), defined.mean_square(), 1e-12 * defined.mean_square());

  // The ISO curves as straight constant-velocity lines: the office is 8 x VC-A in velocity, 64 x in
  // PSD, at every frequency.
  VibrationCriterionOptions straight;
  straight.max_frequency_hz = 1000.0;
  straight.iso_shape_below_8_hz = false;
  const AccelerationPsd office = vibration_criterion("office", straight);
  const AccelerationPsd vc_a = vibration_criterion("VC-A", straight);
  for (double f : {1.0, 3.0, 8.0, 100.0, 1000.0})
    EXPECT_NEAR(office.value(f) / vc_a.value(f), 64.0, 1e-12 * 64.0) << f;
  EXPECT_NEAR(office.value(1.0), acceleration_psd_of_third_octave_velocity(400e-6, 1.0), 1e-12);
}

// ---- CSV ----------------------------------------------------------------------------------------------

// A fresh directory under the system's temporary directory, removed at the end of the test.
class PsdCsv : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    directory_ = fs::temp_directory_path() / ("cmfm_psd_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(directory_, ignored);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (directory_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  // Writes `text`, reads it and returns the error; checks where() = "path:line:column".
  InputError rejection(const std::string& text, int line, int column) const {
    const std::string path = write("bad.csv", text);
    const InputError error = input_error_of([&] { read_psd_csv(path); });
    EXPECT_EQ(error.where(), path + ":" + std::to_string(line) + ":" + std::to_string(column))
        << error.what();
    return error;
  }
  fs::path directory_;
};

TEST_F(PsdCsv, ReadsHeaderCommentsBlankLinesAndCrlf) {
  const std::string path = write("floor.csv",
                                 "\xEF\xBB\xBF# measured on the floor\r\n"
                                 "frequency_hz, psd\r\n"
                                 "\r\n"
                                 "  1.0 , 1e-6   # first\r\n"
                                 "# a comment between rows\n"
                                 "10,\t+1E-6\n"
                                 "100,1e-4\n"
                                 "   \n");
  const AccelerationPsd psd = read_psd_csv(path);
  EXPECT_EQ(psd.name(), "floor");
  EXPECT_EQ(psd.frequencies_hz(), (std::vector<double>{1.0, 10.0, 100.0}));
  EXPECT_EQ(psd.psd(), (std::vector<double>{1e-6, 1e-6, 1e-4}));
  const double exact = 9e-6 + 1e-8 * (1e6 - 1e3) / 3.0;
  EXPECT_NEAR(psd.mean_square(), exact, 1e-13 * exact);
  EXPECT_EQ(read_psd_csv(path, "named").name(), "named");
  // Without a header; zero PSD values are allowed.
  const AccelerationPsd plain = read_psd_csv(write("plain.csv", "1,0\n2,0.5\n"));
  EXPECT_EQ(plain.psd(), (std::vector<double>{0.0, 0.5}));
}

TEST_F(PsdCsv, MissingFileOrDirectory) {
  const std::string missing = (directory_ / "missing.csv").string();
  const InputError error = input_error_of([&] { read_psd_csv(missing); });
  EXPECT_EQ(error.where(), missing + ":1:1");
  EXPECT_TRUE(contains(error.problem(), "does not exist"));
  const InputError directory = input_error_of([&] { read_psd_csv(directory_.string()); });
  EXPECT_EQ(directory.where(), directory_.string() + ":1:1");
  EXPECT_TRUE(contains(directory.problem(), "directory"));
}

TEST_F(PsdCsv, NonNumericCell) {
  EXPECT_TRUE(
      contains(rejection("frequency_hz,psd\n1,1e-6\n2, abc\n", 3, 4).problem(), "'abc' is not a number"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n2x,1e-6\n", 2, 1).problem(), "frequency '2x'"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n2,\n", 2, 3).problem(), "PSD cell is empty"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n2,1e999\n", 2, 3).problem(), "out of the range"));
  // A first row with one number is data, not a header.
  EXPECT_TRUE(contains(rejection("1.0,psd\n2,1\n", 1, 5).problem(), "'psd' is not a number"));
}

TEST_F(PsdCsv, WrongColumnCount) {
  EXPECT_TRUE(contains(rejection("1,1e-6\n2,1e-6,7\n", 2, 8).problem(), "3 cells, not 2"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n# note\n  2\n", 3, 4).problem(), "1 cell, not 2"));
  EXPECT_TRUE(
      contains(rejection("frequency_hz,psd,phase\n1,1\n2,1\n", 1, 18).problem(), "header has 3 cells"));
}

TEST_F(PsdCsv, FrequencyNotPositiveOrNotIncreasing) {
  EXPECT_TRUE(contains(rejection("0,1e-6\n1,1e-6\n", 1, 1).problem(), "not > 0"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n -2,1e-6\n", 2, 2).problem(), "not > 0"));
  EXPECT_TRUE(contains(rejection("1,1e-6\nnan,1e-6\n", 2, 1).problem(), "not > 0 and finite"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n\n2,1e-6\n2,1e-6\n", 4, 1).problem(),
                       "not greater than the 2 Hz of line 3"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n3,1e-6\n2,1e-6\n", 3, 1).problem(), "not greater"));
}

TEST_F(PsdCsv, PsdNegativeOrNotFinite) {
  EXPECT_TRUE(contains(rejection("1,1e-6\n2,-1e-9\n", 2, 3).problem(), "PSD -1e-9 is not >= 0"));
  EXPECT_TRUE(contains(rejection("1,inf\n2,1e-6\n", 1, 3).problem(), "not >= 0 and finite"));
  EXPECT_TRUE(contains(rejection("1,1e-6\n2,  NaN\n", 2, 5).problem(), "not >= 0 and finite"));
}

TEST_F(PsdCsv, FewerThanTwoDataRows) {
  EXPECT_TRUE(contains(rejection("frequency_hz,psd\n1,1e-6\n# end\n", 3, 1).problem(), "1 data row;"));
  EXPECT_TRUE(contains(rejection("frequency_hz,psd\n", 1, 1).problem(), "0 data rows"));
  EXPECT_TRUE(contains(rejection("", 1, 1).problem(), "0 data rows"));
}

}  // namespace
}  // namespace cmfm::control
