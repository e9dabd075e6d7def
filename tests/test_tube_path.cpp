// Tube path discretisation (cmfm/model/tube_path.hpp) against closed-form geometry: tangent points and
// arc lengths of rounded corners, stations on nodes, element sizes, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cmfm/constants.hpp"
#include "cmfm/model/tube_path.hpp"

namespace {

using cmfm::pi;
using cmfm::Vector3;

// Round-off of the geometry: lengths of order 1 m built from a few dozen operations.
constexpr double kTight = 1e-12;

// A right-angle corner: legs a along x and b along y from a corner at (a, 0, 0), bend radius r.
cmfm::TubePath right_angle(double a, double b, double r, double max_length = 0.01) {
  cmfm::TubePath path;
  path.corners = {Vector3(0, 0, 0), Vector3(a, 0, 0), Vector3(a, b, 0)};
  path.bend_radii = {r};
  path.max_element_length = max_length;
  return path;
}

// The index of the point at arc length s, or -1.
int point_at(const cmfm::DiscretisedPath& path, double s) {
  for (std::size_t i = 0; i < path.arc_length.size(); ++i)
    if (std::abs(path.arc_length[i] - s) < kTight)
      return static_cast<int>(i);
  return -1;
}

// A 90 degree bend of radius r takes r tan(45 deg) = r from each leg (the tangent points) and
// adds the quarter circle pi r / 2: length a + b - 2 r + pi r / 2.
TEST(TubePath, RightAngleCornerHasTangentPointsAtRFromTheCorner) {
  const double a = 0.3, b = 0.2, r = 0.05;
  const cmfm::DiscretisedPath path = cmfm::discretise(right_angle(a, b, r), "t", 0.01);
  EXPECT_NEAR(path.length, a + b - 2 * r + pi * r / 2, kTight);
  // The bend starts and ends on nodes: the tangent points (a - r, 0, 0) and (a, r, 0).
  const int first = point_at(path, a - r), last = point_at(path, a - r + pi * r / 2);
  ASSERT_GE(first, 0);
  ASSERT_GE(last, 0);
  EXPECT_LT((path.points[first] - Vector3(a - r, 0, 0)).norm(), kTight);
  EXPECT_LT((path.points[last] - Vector3(a, r, 0)).norm(), kTight);
  // Between them every node lies on the circle about (a - r, r, 0), at the angle its arc length
  // says: s = a - r + r phi.
  const Vector3 centre(a - r, r, 0);
  for (int i = first; i <= last; ++i) {
    const double phi = (path.arc_length[i] - (a - r)) / r;
    EXPECT_LT((path.points[i] - (centre + r * Vector3(std::sin(phi), -std::cos(phi), 0))).norm(), kTight)
        << i;
  }
  // The corner's point is the middle of the bend, at 45 degrees.
  ASSERT_EQ(path.corner_point.size(), 1u);
  EXPECT_NEAR(path.arc_length[path.corner_point[0]], a - r + pi * r / 4, kTight);
  EXPECT_LT((path.points[path.corner_point[0]] - (centre + r * Vector3(1, -1, 0) / std::sqrt(2.0))).norm(),
            kTight);
  EXPECT_LT((path.points.back() - Vector3(a, b, 0)).norm(), kTight);
}

// A U of two 90 degree bends of radius r, legs a, width w: length 2 (a - r) + (w - 2 r) + pi r;
// with w = 2 r the straight middle vanishes and the two bends make one semicircle.
TEST(TubePath, UShapedPathLength) {
  const double a = 0.4, r = 0.03;
  for (const double w : {0.1, 2 * r}) {
    cmfm::TubePath path;
    path.corners = {Vector3(0, 0, 0), Vector3(a, 0, 0), Vector3(a, w, 0), Vector3(0, w, 0)};
    path.bend_radii = {r, r};
    path.max_element_length = 0.01;
    const cmfm::DiscretisedPath u = cmfm::discretise(path, "u", 6e-3);
    EXPECT_NEAR(u.length, 2 * (a - r) + (w - 2 * r) + pi * r, kTight) << "w = " << w;
    EXPECT_LT((u.points.back() - Vector3(0, w, 0)).norm(), kTight) << "w = " << w;
    // The point of the bend's apex: the middle of each bend, 45 degrees round.
    ASSERT_EQ(u.corner_point.size(), 2u);
    EXPECT_NEAR(u.arc_length[u.corner_point[0]], a - r + pi * r / 4, kTight);
    EXPECT_NEAR(u.arc_length[u.corner_point[1]], a - r + 3 * pi * r / 4 + (w - 2 * r), kTight);
  }
}

// A sharp corner (radius 0) keeps the kink itself as a node, and the length of the polyline.
TEST(TubePath, SharpCornerIsANode) {
  const cmfm::DiscretisedPath path = cmfm::discretise(right_angle(0.3, 0.2, 0.0), "t", 0.01);
  EXPECT_NEAR(path.length, 0.5, kTight);
  EXPECT_NEAR(cmfm::polyline_length(right_angle(0.3, 0.2, 0.0)), 0.5, kTight);
  ASSERT_EQ(path.corner_point.size(), 1u);
  EXPECT_LT((path.points[path.corner_point[0]] - Vector3(0.3, 0, 0)).norm(), kTight);
}

// Stations on a straight leg, in the bend and at both ends each get a node at exactly their arc
// length, at the position of the closed-form geometry.
TEST(TubePath, StationsLandOnNodes) {
  const double a = 0.3, b = 0.2, r = 0.05;
  cmfm::TubePath input = right_angle(a, b, r, 0.04);
  const double in_bend = a - r + r * pi / 6;  // 30 degrees round the bend
  input.stations = {0.1234, in_bend, 0.0, a + b - 2 * r + pi * r / 2, 0.4321};
  const cmfm::DiscretisedPath path = cmfm::discretise(input, "t", 0.01);
  ASSERT_EQ(path.station_point.size(), input.stations.size());
  for (std::size_t k = 0; k < input.stations.size(); ++k)
    EXPECT_NEAR(path.arc_length[path.station_point[k]], input.stations[k], kTight) << k;
  EXPECT_LT((path.points[path.station_point[0]] - Vector3(0.1234, 0, 0)).norm(), kTight);
  const Vector3 centre(a - r, r, 0);
  EXPECT_LT((path.points[path.station_point[1]] - (centre + r * Vector3(0.5, -std::sqrt(3.0) / 2, 0))).norm(),
            kTight);
  EXPECT_EQ(path.station_point[2], 0u);
  EXPECT_EQ(path.station_point[3], path.points.size() - 1);
  // On the outlet leg, which starts at (a, r, 0) at arc length a - r + pi r / 2.
  const double along = 0.4321 - (a - r + pi * r / 2);
  EXPECT_LT((path.points[path.station_point[4]] - Vector3(a, r + along, 0)).norm(), kTight);
}

// Straight parts: ceil(length / h) equal elements; a bend: max(elements_per_bend, ceil(arc / h)).
TEST(TubePath, MaximumElementLengthIsRespected) {
  const double a = 0.3, b = 0.2, r = 0.05, h = 0.012;
  for (const int per_bend : {2, 8}) {
    cmfm::TubePath input = right_angle(a, b, r, h);
    input.elements_per_bend = per_bend;
    const cmfm::DiscretisedPath path = cmfm::discretise(input, "t", 0.01);
    for (std::size_t i = 0; i + 1 < path.points.size(); ++i) {
      EXPECT_LE(path.arc_length[i + 1] - path.arc_length[i], h * (1 + kTight)) << i;
      EXPECT_LE((path.points[i + 1] - path.points[i]).norm(), h * (1 + kTight)) << i;
    }
    const int inlet_leg = static_cast<int>(std::ceil((a - r) / h));                    // 21
    const int bend = std::max(per_bend, static_cast<int>(std::ceil(pi * r / 2 / h)));  // 7 or 8
    const int outlet_leg = static_cast<int>(std::ceil((b - r) / h));                   // 13
    EXPECT_EQ(path.points.size(), static_cast<std::size_t>(inlet_leg + bend + outlet_leg + 1));
  }
}

TEST(TubePath, NearestPoint) {
  const cmfm::DiscretisedPath path = cmfm::discretise(right_angle(0.3, 0.2, 0.0, 0.1), "t", 0.01);
  // Points every 0.1 m along x, then along y: (0.3, 0.1) is a node, (0.14, 0.01) nearest (0.1, 0).
  EXPECT_LT((path.points[cmfm::nearest_point(path, Vector3(0.3, 0.1, 0))] - Vector3(0.3, 0.1, 0)).norm(),
            kTight);
  EXPECT_LT((path.points[cmfm::nearest_point(path, Vector3(0.14, 0.01, 0))] - Vector3(0.1, 0, 0)).norm(),
            kTight);
}

// The point a TubePathError names and its problem, or (-1, "") for an accepted path.
std::pair<int, std::string> refusal(const cmfm::TubePath& path, double clearance = 0.01) {
  try {
    cmfm::discretise(path, "t", clearance);
  } catch (const cmfm::TubePathError& error) {
    return {static_cast<int>(error.point()), error.problem()};
  }
  return {-1, ""};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(TubePathRefusals, ZeroLengthSegmentAtItsSecondPoint) {
  cmfm::TubePath path;
  path.corners = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(1, 0, 0), Vector3(1, 1, 0)};
  path.bend_radii = {0, 0};
  path.max_element_length = 0.1;
  const auto [point, problem] = refusal(path);
  EXPECT_EQ(point, 2);
  EXPECT_TRUE(contains(problem, "segment 2 (points 2 and 3) has zero length")) << problem;
}

// Radius r at a right angle takes r of each leg: r = 0.25 fits a 0.25 m leg, r = 0.26 does not.
TEST(TubePathRefusals, RadiusTooLargeForTheLeg) {
  EXPECT_EQ(refusal(right_angle(0.25, 1.0, 0.25)).first, -1);
  const auto [point, problem] = refusal(right_angle(0.25, 1.0, 0.26));
  EXPECT_EQ(point, 1);
  EXPECT_TRUE(contains(problem, "need 0.26 m of it, but it is only 0.25 m long")) << problem;
  // Below half the outer diameter the inner wall cannot be bent.
  EXPECT_TRUE(contains(refusal(right_angle(0.3, 0.2, 4e-3), 10e-3).second, "less than half")) << "r < D/2";
}

TEST(TubePathRefusals, UTurnAtTheCorner) {
  cmfm::TubePath path;
  path.corners = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0.5, 0, 0)};
  path.bend_radii = {0.1};
  path.max_element_length = 0.1;
  const auto [point, problem] = refusal(path);
  EXPECT_EQ(point, 1);
  EXPECT_TRUE(contains(problem, "180 degree U-turn")) << problem;
}

TEST(TubePathRefusals, StationBeyondTheEnd) {
  cmfm::TubePath path = right_angle(0.3, 0.2, 0.05);
  path.stations = {0.1, 0.5};  // the length is 0.4785
  try {
    cmfm::discretise(path, "t", 0.01);
    FAIL() << "a station beyond the end was accepted";
  } catch (const cmfm::TubeStationError& error) {
    EXPECT_EQ(error.station(), 1u);
    EXPECT_NEAR(error.path_length(), 0.4 + pi * 0.05 / 2, kTight);
    EXPECT_TRUE(contains(error.problem(), "lies outside the path")) << error.problem();
  }
}

TEST(TubePathRefusals, PathAsAWhole) {
  cmfm::TubePath path;
  path.corners = {Vector3(0, 0, 0)};
  path.max_element_length = 0.1;
  EXPECT_THROW(cmfm::discretise(path, "t", 0.01), cmfm::InputError);
  path = right_angle(0.3, 0.2, 0.05);
  path.max_element_length = 0;
  EXPECT_THROW(cmfm::discretise(path, "t", 0.01), cmfm::InputError);
  path = right_angle(0.3, 0.2, 0.05);
  path.bend_radii = {};
  EXPECT_THROW(cmfm::discretise(path, "t", 0.01), cmfm::InputError);
}

}  // namespace
