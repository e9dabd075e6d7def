// The model loader's hardening (issue 13 §4 and §5): folded tube paths against the closed form of
// the check, decimal commas, document markers, line endings and NULs through parse_model_text,
// and the flow-continuity warnings.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cmfm/io/model_file.hpp"
#include "cmfm/model/tube_path.hpp"

namespace {

using cmfm::Vector3;

// Legs of length L from a sharp corner at the origin, the second turned by `turn_degrees`.
cmfm::TubePath sharp_corner(double turn_degrees, double leg = 1.0) {
  const double turn = turn_degrees * M_PI / 180;
  cmfm::TubePath path;
  path.corners = {Vector3(-leg, 0, 0), Vector3::Zero(), leg * Vector3(std::cos(turn), std::sin(turn), 0)};
  path.bend_radii = {0.0};
  path.max_element_length = 0.1;
  return path;
}

// The point index a TubePathError names, or -1 when the path is accepted.
int refused_point(const cmfm::TubePath& path, double diameter) {
  try {
    cmfm::discretise(path, "t", diameter);
  } catch (const cmfm::TubePathError& error) {
    return static_cast<int>(error.point());
  }
  return -1;
}

// A sharp (mitred) corner cuts the inner wall back by (D/2) tan(turn/2) on both legs, so that with
// legs L it is accepted up to the turn 2 atan(2 L / D): 179.427 degrees for L = 1 m, D = 10 mm.
// The limit is tested 0.01 degrees on either side (tan changes by 2 % there, far above round-off).
TEST(TubePathFold, SharpCornerLimitIsTheClosedForm) {
  const double diameter = 10e-3, leg = 1.0;
  const double limit_degrees = 2 * std::atan(2 * leg / diameter) * 180 / M_PI;
  EXPECT_NEAR(limit_degrees, 179.427, 1e-3);
  EXPECT_EQ(refused_point(sharp_corner(limit_degrees - 0.01, leg), diameter), -1);
  EXPECT_EQ(refused_point(sharp_corner(limit_degrees + 0.01, leg), diameter), 1);
  EXPECT_EQ(refused_point(sharp_corner(179.9, leg), diameter), 1);
  EXPECT_EQ(refused_point(sharp_corner(90, leg), diameter), -1);
  // A generic section (no diameter, a tiny clearance) keeps only the exact U-turn check.
  EXPECT_EQ(refused_point(sharp_corner(179.9, leg), 1e-9), -1);
}

TEST(TubePathFold, MessageSaysWhatFolds) {
  try {
    cmfm::discretise(sharp_corner(179.9), "t", 10e-3);
    FAIL() << "a 179.9 degree corner was accepted";
  } catch (const cmfm::TubePathError& error) {
    EXPECT_NE(error.problem().find("turns by 179.9 degrees"), std::string::npos) << error.problem();
    EXPECT_NE(error.problem().find("folds back onto itself"), std::string::npos) << error.problem();
  }
}

// A U-turn of two 90 degree bends of radius r with a middle segment of width w: each bend takes
// r tan(45) = r of the middle segment, and the parallel legs are w apart; accepted for w >= 2 r and
// w >= D, with r >= D/2.
TEST(TubePathFold, UTurnWithAProperRadiusIsAccepted) {
  const double diameter = 10e-3;
  auto u_turn = [](double width, double radius) {
    cmfm::TubePath path;
    path.corners = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(1, width, 0), Vector3(0, width, 0)};
    path.bend_radii = {radius, radius};
    path.max_element_length = 0.05;
    return path;
  };
  EXPECT_EQ(refused_point(u_turn(0.05, 0.02), diameter), -1);
  // Nearly the tightest, r = D/2 and w = 1.01 D (w = D exactly would test round-off, not the rule).
  EXPECT_EQ(refused_point(u_turn(1.01 * diameter, diameter / 2), diameter), -1);
  EXPECT_EQ(refused_point(u_turn(0.05, 0.03), diameter), 1);  // 2r > w: bends do not fit
  EXPECT_EQ(refused_point(u_turn(0.05, 4e-3), diameter), 1);  // r < D/2: cannot be bent
  EXPECT_EQ(refused_point(u_turn(8e-3, 0.0), diameter), 1);   // sharp corners 8 mm apart: 2 (D/2) > 8 mm
}

TEST(TubePathFold, OverlappingNonNeighbourSegmentsAreReportedAtTheLaterOne) {
  // Segment 4 comes back to 6 mm above segment 1 (D = 10 mm): corner polyline distance 6 mm.
  cmfm::TubePath path;
  path.corners = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(1, 0, 0.5), Vector3(0.5, 0, 0.5),
                  Vector3(0.5, 0, 6e-3)};
  path.bend_radii = {0, 0, 0};
  path.max_element_length = 0.05;
  EXPECT_EQ(refused_point(path, 10e-3), 3);
  path.corners.back() = Vector3(0.5, 0, 11e-3);  // 11 mm > D: clear
  EXPECT_EQ(refused_point(path, 10e-3), -1);
}

const char* const kPipe = R"(cmfm_model: 1
parameters:
  L: LENGTH
  D: 10e-3
materials:
  steel: {E: 200e9, nu: 0.3, density: 7800}
sections:
  pipe: {outer_diameter: D, wall: 1e-3}
fluids:
  water: {density: 1000}
tubes:
  pipe: {section: pipe, material: steel, fluid: water, path: [[0, 0, 0], [L, 0, 0]], max_element_length: L/10,
         ends: {inlet: fixed, outlet: fixed}FRACTION}
)";

std::string pipe(const std::string& length, const std::string& fraction = "") {
  std::string text = kPipe;
  text.replace(text.find("LENGTH"), 6, length);
  text.replace(text.find("FRACTION"), 8, fraction);
  return text;
}

// The location and the problem of the InputFileError that parse_model_text throws.
std::string refusal(const std::string& text, const cmfm::LoadOptions& options = {}) {
  try {
    cmfm::parse_model_text(text, "m.yaml", options);
  } catch (const cmfm::InputFileError& error) {
    return error.where() + " " + error.problem() + " " + error.fix();
  }
  return "accepted";
}

TEST(ModelInput, DecimalCommaIsRefusedWithTheHint) {
  EXPECT_NE(refusal(pipe("\"0,25\"")).find("m.yaml:3:6 parameter 'L': '0,25' has a comma"),
            std::string::npos);
  EXPECT_NE(refusal(pipe("0,25")).find("0.25?"), std::string::npos);
  EXPECT_NE(refusal(pipe("3*(0,25)")).find("3*(0.25)?"), std::string::npos);
  // Commas between a function's arguments stay: min(2, 1) = 1.
  EXPECT_EQ(cmfm::parse_model_text(pipe("min(2, 1)"), "m.yaml").parameters.at("L"), 1.0);
  EXPECT_EQ(cmfm::parse_model_text(pipe("max(min(2, 0.5), 0.25)"), "m.yaml").parameters.at("L"), 0.5);
}

TEST(ModelInput, ContentAfterTheDocumentIsRefusedWhereItStarts) {
  EXPECT_EQ(refusal(pipe("1") + "...\nnodes: {n: [0, 0, 1]}\n").substr(0, 10), "m.yaml:15:");
  EXPECT_EQ(refusal(pipe("1") + "---\nnodes: {n: [0, 0, 1]}\n").substr(0, 12), "m.yaml:14:1 ");
  EXPECT_EQ(refusal(pipe("1") + "...\n# only a comment\n"), "accepted");
}

TEST(ModelInput, LineEndingsAndEmptyText) {
  std::string cr = pipe("0,5");
  for (char& c : cr)
    if (c == '\n')
      c = '\r';
  EXPECT_EQ(refusal(cr).substr(0, 11), "m.yaml:3:6 ");  // line 3 as with LF
  EXPECT_EQ(refusal("").substr(0, 28), "m.yaml:1:1 the file is empty");
  EXPECT_EQ(refusal("\r\r# c\r").substr(0, 28), "m.yaml:1:1 the file is empty");
}

TEST(ModelInput, NulInAReferenceIsRefused) {
  std::string text = pipe("1");
  text.replace(text.find("fluid: water,"), 13, "fluid: \"wa\\0ter\",");
  EXPECT_NE(refusal(text).find("contains a NUL character (\\0) after 'wa'"), std::string::npos)
      << refusal(text);
}

TEST(ModelInput, SetTakesAnExpressionWhereTheParameterIsDefined) {
  cmfm::LoadOptions options;
  options.parameter_expressions["L"] = "2*D";  // D comes after L in the file: not yet defined
  try {
    cmfm::parse_model_text(pipe("1"), "m.yaml", options);
    FAIL() << "--set L=2*D accepted before D is defined";
  } catch (const cmfm::InputFileError&) {
    FAIL() << "a --set error must not have a file position";
  } catch (const cmfm::InputError& error) {
    EXPECT_EQ(error.where(), "--set L=2*D");
  }
  std::string text = pipe("1");
  text.replace(text.find("  D: 10e-3\n"), 11, "");
  text.replace(text.find("parameters:\n"), 12, "parameters:\n  D: 10e-3\n");
  EXPECT_EQ(cmfm::parse_model_text(text, "m.yaml", options).parameters.at("L"), 20e-3);
}

TEST(ModelInput, FlowContinuityOfASingleTube) {
  EXPECT_TRUE(cmfm::parse_model_text(pipe("1"), "m.yaml").warnings.empty());
  const cmfm::ModelFile half = cmfm::parse_model_text(pipe("1", ", flow_fraction: 0.5"), "m.yaml");
  ASSERT_EQ(half.warnings.size(), 2u);  // the inlets and the outlets carry half the flow
  EXPECT_NE(half.warnings[0].message.find("inlets ('pipe.0' 0.5)"), std::string::npos)
      << half.warnings[0].message;
  EXPECT_EQ(half.warnings[0].location.str(), "m.yaml:12:3");  // the tube's name
  cmfm::LoadOptions strict;
  strict.strict = true;
  EXPECT_NE(refusal(pipe("1", ", flow_fraction: 0.5"), strict).find("(an error with --strict)"),
            std::string::npos);
  EXPECT_TRUE(cmfm::parse_model_text(pipe("1", ", flow_fraction: 0"), "m.yaml").warnings.empty());  // no flow
}

}  // namespace
