// Unit tests of one tube element's fluid terms (src/elements/tube.cpp) against the closed forms of
// docs/formulation.md §8: the fluid mass of a rigid translation, the skew-symmetry of C1 apart from
// its end terms (§8.3), the Hermite integral -int N'^T N' of the centrifugal and pressure matrices
// (§8.2) and the steady load of the end terms (§8.5).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

constexpr double kLength = 0.25;        // L [m]
constexpr double kFluidDensity = 998;   // rho_f [kg/m^3]
constexpr double kBore = 5.0e-5;        // A_f [m^2]
constexpr double kFlowFraction = 0.75;  // f_e

TubeFluidProperties tube(bool path_starts, bool path_ends) {
  TubeFluidProperties p;
  p.fluid_density = kFluidDensity;
  p.bore_area = kBore;
  p.flow_fraction = kFlowFraction;
  p.path_starts = path_starts;
  p.path_ends = path_ends;
  return p;
}

// One Euler-Bernoulli element of length kLength from node_a along `direction`.
struct Element {
  Vector3 a, b;
  Matrix3 lambda;
  TubeFluidMatrices local;
};
Element element_along(const Vector3& direction, const Vector3& orientation) {
  Element e;
  e.a = Vector3(0.1, -0.2, 0.3);
  e.b = e.a + kLength * direction.normalized();
  e.lambda = beam_frame(e.a, e.b, orientation, "tube");
  e.local = tube_local_fluid_matrices(BeamShape(kLength, 0, 0));
  return e;
}
TubeFluidElement fluid_terms(const Element& e, bool path_starts = false, bool path_ends = false) {
  return tube_fluid_element(tube(path_starts, path_ends), e.local, e.lambda, e.a, e.b);
}

const Vector3 kSkew = Vector3(1, 2, -0.5);

TEST(TubeElement, FluidMassOfARigidTranslationIsRhoFAfL) {
  const Element e = element_along(kSkew, Vector3::UnitZ());
  const Matrix12 mass = fluid_terms(e).mass;
  for (const Vector3& d : {Vector3(Vector3::UnitX()), Vector3(Vector3::UnitY()), Vector3(Vector3::UnitZ()),
                           Vector3(0.3, -0.4, 1.2)}) {
    Vector12 translation = Vector12::Zero();
    translation.segment<3>(0) = d;
    translation.segment<3>(6) = d;
    EXPECT_NEAR(translation.dot(mass * translation), kFluidDensity * kBore * kLength * d.squaredNorm(),
                1e-13 * kFluidDensity * kBore * kLength);
  }
  EXPECT_LT((mass - mass.transpose()).norm(), 1e-15 * mass.norm());
}

TEST(TubeElement, CoriolisIsSkewSymmetricApartFromTheEndTerms) {
  // C1,e + C1,e^T = 2 [N^T N] from s = 0 to L = 2 (E_b^T E_b - E_a^T E_a): the node translations.
  const Element e = element_along(kSkew, Vector3::UnitZ());
  const Matrix12 coriolis = fluid_terms(e).coriolis;
  Matrix12 end_terms = Matrix12::Zero();
  end_terms.block<3, 3>(0, 0) = -2 * kFlowFraction * Matrix3::Identity();
  end_terms.block<3, 3>(6, 6) = 2 * kFlowFraction * Matrix3::Identity();
  EXPECT_LT((coriolis + coriolis.transpose() - end_terms).norm(), 1e-14 * coriolis.norm());
  EXPECT_GT(coriolis.norm(), 1.0);  // not trivially zero
}

TEST(TubeElement, CentrifugalMatrixIsTheHermiteIntegral) {
  // Along x with y = local y: the global matrix is the local one. -int N'^T N' for Hermite cubics
  // on (v1, rz1, v2, rz2) is -[6/(5L) 1/10 -6/(5L) 1/10; 1/10 2L/15 -1/10 -L/30; ...]; on
  // (w1, ry1, w2, ry2) the same with the rotation signs flipped (ry = -dw/dx); axial -(1/L)[1 -1; -1 1].
  const Element e = element_along(Vector3::UnitX(), Vector3::UnitY());
  const double L = kLength;
  Eigen::Matrix4d bending;
  bending << 6 / (5 * L), 0.1, -6 / (5 * L), 0.1,  //
      0.1, 2 * L / 15, -0.1, -L / 30,              //
      -6 / (5 * L), -0.1, 6 / (5 * L), -0.1,       //
      0.1, -L / 30, -0.1, 2 * L / 15;
  const Eigen::Vector4d flip(1, -1, 1, -1);
  const int xy[4] = {1, 5, 7, 11}, xz[4] = {2, 4, 8, 10}, axial[2] = {0, 6};
  Matrix12 expected = Matrix12::Zero();  // -int N'^T N' ds
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      expected(xy[i], xy[j]) = -bending(i, j);
      expected(xz[i], xz[j]) = -flip[i] * flip[j] * bending(i, j);
    }
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      expected(axial[i], axial[j]) = -(i == j ? 1.0 : -1.0) / L;

  const TubeFluidElement f = fluid_terms(e);
  const double per_flow_squared = kFlowFraction * kFlowFraction / (kFluidDensity * kBore);
  EXPECT_LT((f.pressure_stiffness - kBore * expected).norm(), 1e-13 * kBore * expected.norm());
  EXPECT_LT((f.flow_stiffness - per_flow_squared * expected).norm(),
            1e-13 * per_flow_squared * expected.norm());
}

TEST(TubeElement, EndTermsCancelTheSteadyLoadOfAFreeEnd) {
  // F = -N X = P (E_b^T t - E_a^T t) on an element inside the path (§8.5: its neighbours cancel
  // it at the nodes); where the path starts and ends the boundary terms cancel it.
  const Element e = element_along(kSkew, Vector3::UnitZ());
  const Vector3 t = kSkew.normalized();
  Vector12 chord_pull = Vector12::Zero();
  chord_pull.segment<3>(0) = -t;
  chord_pull.segment<3>(6) = t;
  const double per_flow_squared = kFlowFraction * kFlowFraction / (kFluidDensity * kBore);

  const TubeFluidElement inside = fluid_terms(e);
  EXPECT_LT((inside.steady_pressure_load - kBore * chord_pull).norm(), 1e-13 * kBore);
  EXPECT_LT((inside.steady_flow_load - per_flow_squared * chord_pull).norm(), 1e-13 * per_flow_squared);

  const TubeFluidElement lone = fluid_terms(e, true, true);
  EXPECT_LT(lone.steady_pressure_load.norm(), 1e-13 * kBore);
  EXPECT_LT(lone.steady_flow_load.norm(), 1e-13 * per_flow_squared);
  // Only the start: the load at a is cancelled, the pull +P t at b remains.
  const TubeFluidElement first = fluid_terms(e, true, false);
  EXPECT_LT(first.steady_pressure_load.head<6>().norm(), 1e-13 * kBore);
  EXPECT_LT((first.steady_pressure_load.segment<3>(6) - kBore * t).norm(), 1e-13 * kBore);
}

TEST(TubeElement, PropertiesMarkWherePathsStartAndEnd) {
  // a -> b -> c with a second tube from b to d: one start (a), two ends (c, d).
  Model model;
  const std::size_t a = model.add_node("a", Vector3(0, 0, 0)), b = model.add_node("b", Vector3(0.1, 0, 0));
  const std::size_t c = model.add_node("c", Vector3(0.2, 0, 0)),
                    d = model.add_node("d", Vector3(0.1, 0.1, 0));
  const std::size_t steel = model.add_material(cmfm::test::steel());
  const std::size_t pipe = model.add_section(Section::circular_tube("pipe", 0.01, 0.001));
  const std::size_t water = model.add_fluid(Fluid{"water", 1000, 0});
  model.add_tube({"ab", {a, b}, pipe, steel, Vector3::UnitZ()}, water);
  model.add_tube({"bc", {b, c}, pipe, steel, Vector3::UnitZ()}, water, 0.5);
  model.add_tube({"bd", {b, d}, pipe, steel, Vector3::UnitZ()}, water, 0.5);
  const std::vector<TubeFluidProperties> p = TubeFluidProperties::of(model);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_TRUE(p[0].path_starts);
  EXPECT_FALSE(p[0].path_ends);
  for (int i = 1; i < 3; ++i) {
    EXPECT_FALSE(p[i].path_starts);
    EXPECT_TRUE(p[i].path_ends);
    EXPECT_EQ(p[i].flow_fraction, 0.5);
  }
  EXPECT_EQ(p[0].fluid_density, 1000);
  EXPECT_EQ(p[0].bore_area, model.sections()[pipe].bore_area());
}

}  // namespace
}  // namespace cmfm::test
