// Effective modal masses and the rigid-body mass of the casing motion (cmfm/modal/undamped_modes.hpp)
// against closed forms: the total mass of a beam carried by the casing, and the completeness of the
// modes (over all modes of a model, sum_i Gamma_id^2 = diag(R^T M11 R + R^T M12 + M12^T R +
// M12^T M11^-1 M12)), with the modes of an independent dense generalised eigensolve.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

// A cantilever of 4 beams on the casing, along x, its root 0.05 m from the casing reference point.
System cantilever_on_casing() {
  StraightMember member =
      straight_member(0.4, 4, Section::circular_tube("tube", 0.01, 0.001), steel(), End::free, End::free,
                      BeamTheory::euler_bernoulli, Vector3::UnitX());
  member.model.set_casing_reference(Vector3(-0.05, 0.0, 0.0));
  member.model.attach_to_casing(member.nodes.front());
  return assemble(member.model);
}

TEST(EffectiveModalMass, RigidBodyMassIsTheBeamsMassAndInertia) {
  const System system = cantilever_on_casing();
  const Matrix6 rigid = rigid_body_mass(system);
  // m = rho A L; consistent mass matrices integrate the translation exactly (1e-12: round-off).
  const Section tube = Section::circular_tube("tube", 0.01, 0.001);
  const double mass = 7800 * tube.area() * 0.4;
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(rigid(d, d), mass, 1e-12 * mass) << d;
  // Rotation about z through the reference point: the beam from x = 0 to 0.4 about x = -0.05 has
  // m (0.05^2 + 0.05 * 0.4 + 0.4^2 / 3) of translation plus the rotary inertia rho Iz L of its
  // sections (the consistent mass includes it).
  const double about_z =
      mass * (0.05 * 0.05 + 0.05 * 0.4 + 0.4 * 0.4 / 3) + 7800 * tube.second_moment_z() * 0.4;
  EXPECT_NEAR(rigid(5, 5), about_z, 1e-10 * about_z);
}

TEST(EffectiveModalMass, AllModesSumToTheCompletenessBound) {
  const System system = cantilever_on_casing();
  const Eigen::MatrixXd mass(system.mass.free), stiffness(system.stiffness.free);
  // Every mode, from a dense solve (M-normalised eigenvectors: V^T M V = I).
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(stiffness, mass);
  ASSERT_EQ(dense.info(), Eigen::Success);
  ModalBasis modes;
  modes.eigenvalues = dense.eigenvalues();
  modes.shapes = dense.eigenvectors();
  const Eigen::Matrix<double, Eigen::Dynamic, 6> effective = effective_modal_masses(system, modes);
  ASSERT_EQ(effective.rows(), mass.rows());

  const Eigen::MatrixXd influence = system.rigid_influence, coupling(system.mass.casing);
  const Eigen::MatrixXd bound = influence.transpose() * mass * influence + influence.transpose() * coupling +
                                coupling.transpose() * influence +
                                coupling.transpose() * mass.ldlt().solve(coupling);
  for (int d = 0; d < 6; ++d) {
    // 1e-9 relative: the dense solve's eigenvectors are M-orthonormal to ~1e-13, and the sum
    // adds 30 squares of sizes up to the whole bound.
    EXPECT_NEAR(effective.col(d).sum(), bound(d, d), 1e-9 * bound(d, d)) << d;
    EXPECT_GE(effective.col(d).minCoeff(), 0.0);
  }
}

}  // namespace
}  // namespace cmfm::test
