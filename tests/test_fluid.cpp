// Verification of the fluid-conveying tube (docs/formulation.md, section 8) against closed forms
// and published results: Paidoussis' straight pipes (flow and pressure divergence), a clamped
// semicircular pipe with and without the steady combined force, the skew-symmetry of C1, filled-
// tube frequencies, cantilever flutter (Gregory & Paidoussis 1966) and flow fractions.
//
// Notation: u = U L sqrt(rho_f A_f / EI) with U = Phi / (rho_f A_f), i.e. Phi = u sqrt(rho_f A_f EI) / L.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <iostream>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A 10 mm x 1 mm steel tube (L / r_g = 310 for L = 1 m: slender, Euler-Bernoulli is apt).
const Section kTube = Section::circular_tube("tube", 0.01, 0.001);
constexpr double kWater = 1000.0;  // rho_f [kg/m^3]

Fluid fluid_of(double density) {
  return Fluid{"fluid", density, 0.0};
}
double flexural_rigidity(const Section& s, const Material& m) {
  return m.youngs_modulus * s.second_moment_z();
}

// Phi for a dimensionless flow velocity u.
double mass_flow_for(double u, double length, double fluid_density, const Section& s, const Material& m) {
  return u * std::sqrt(fluid_density * s.bore_area() * flexural_rigidity(s, m)) / length;
}

// Measured values are printed for the record (8 significant digits).
std::ostream& report() {
  std::cout.precision(8);
  return std::cout << "[ measured ] ";
}

MatrixXd dense(const SparseMatrix& a) {
  return MatrixXd(a);
}
MatrixXd symmetric_part(const MatrixXd& a) {
  return 0.5 * (a + a.transpose());
}

// All eigenvalues (ascending) of k v = lambda m v, k symmetric, m symmetric positive definite.
VectorXd generalized_eigenvalues(const MatrixXd& k, const MatrixXd& m) {
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> solver(k, m, Eigen::EigenvaluesOnly | Eigen::Ax_lBx);
  EXPECT_EQ(solver.info(), Eigen::Success);
  return solver.eigenvalues();
}
double lowest_eigenvalue(const MatrixXd& k, const MatrixXd& m) {
  return generalized_eigenvalues(k, m)(0);
}

// The free DOFs whose direction (0..5 = ux..rz) is in `directions`.
std::vector<long> free_dofs_of(const System& system, std::initializer_list<int> directions) {
  std::vector<long> out;
  for (std::size_t dof = 0; dof < system.size(); ++dof)
    for (int d : directions)
      if (system.dofs.direction_of(dof) == d)
        out.push_back(static_cast<long>(dof));
  return out;
}
// The complement of `dofs` among the free DOFs.
std::vector<long> other_dofs(const System& system, const std::vector<long>& dofs) {
  std::vector<bool> in(system.size(), false);
  for (long d : dofs)
    in[static_cast<std::size_t>(d)] = true;
  std::vector<long> out;
  for (std::size_t d = 0; d < system.size(); ++d)
    if (!in[d])
      out.push_back(static_cast<long>(d));
  return out;
}
MatrixXd block(const MatrixXd& a, const std::vector<long>& rows, const std::vector<long>& columns) {
  MatrixXd out(static_cast<long>(rows.size()), static_cast<long>(columns.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < columns.size(); ++j)
      out(static_cast<long>(i), static_cast<long>(j)) = a(rows[i], columns[j]);
  return out;
}

// Bisection of a sign change, f(positive) > 0 >= f(negative), to `tolerance` in the argument.
double bisect(const std::function<double(double)>& f, double positive, double negative, double tolerance) {
  while (std::abs(negative - positive) > tolerance) {
    const double middle = 0.5 * (positive + negative);
    (f(middle) > 0 ? positive : negative) = middle;
  }
  return 0.5 * (positive + negative);
}
// The first argument in (start, end] where f turns non-positive: scan with `step`, then bisect.
// NaN when f stays positive.
double first_crossing(const std::function<double(double)>& f, double start, double end, double step,
                      double tolerance) {
  for (double x = start; x < end + 0.5 * step; x += step) {
    const double next = std::min(x + step, end);
    if (f(next) <= 0)
      return bisect(f, x, next, tolerance);
    if (next >= end)
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// ---------------------------------------------------------------------------------------------
// 1, 2. Straight pipes: Paidoussis (2014, vol. 1, sec. 3.3) and formulation.md sec. 8.5.
//
// With P = Phi^2 / (rho_f A_f) + p A_f acting like a compressive axial force, a straight pipe
// with supported ends diverges where the Euler load is reached: P L^2 / EI = pi^2 (pinned-pinned)
// and 4 pi^2 (clamped-clamped), i.e. u = pi and 2 pi at p = 0. Tolerance 0.5 % (the brief's): 20
// cubic Hermite elements reproduce Euler loads to about 1e-5 (h^4 convergence of the eigenvalue;
// measured 4e-7 pinned, 7e-6 clamped), so 0.5 % is a loose bound that still catches any wrong
// factor in N (a factor 2 in P moves u by 41 %, a wrong sign makes the pipe stiffer). Both force
// models must agree: a straight pipe has no steady load.

System straight_pipe(End start, End finish, int elements, FluidForceModel forces,
                     double fluid_density = kWater, bool rotary_inertia = true, double length = 1.0) {
  const Fluid fluid = fluid_of(fluid_density);
  StraightMember member =
      straight_member(length, elements, kTube, steel(), start, finish, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), &fluid, rotary_inertia);
  return assemble(member.model, {forces});
}

// Lowest eigenvalue of K + sym(Phi^2 N2 + p Np) against M, from operating_stiffness.
double lowest_operating_eigenvalue(const System& system, const MatrixXd& mass, double mass_flow,
                                   double pressure) {
  return lowest_eigenvalue(symmetric_part(dense(system.operating_stiffness(mass_flow, pressure))), mass);
}

double critical_u(const System& system, double length, double below, double above) {
  const MatrixXd mass = dense(system.mass.free);
  auto f = [&](double u) {
    return lowest_operating_eigenvalue(system, mass, mass_flow_for(u, length, kWater, kTube, steel()), 0.0);
  };
  EXPECT_GT(f(below), 0) << "bracket";
  EXPECT_LT(f(above), 0) << "bracket";
  return bisect(f, below, above, 1e-9);
}

TEST(FluidStraightPipe, PinnedPinnedDivergesAtUEqualsPi) {
  for (FluidForceModel forces : {FluidForceModel::combined, FluidForceModel::conventional}) {
    const System system = straight_pipe(End::pinned, End::pinned, 20, forces);
    const double u = critical_u(system, 1.0, 0.5 * M_PI, 1.5 * M_PI);
    report() << "pinned-pinned u_cr / pi = " << u / M_PI
             << (forces == FluidForceModel::combined ? " (combined)" : " (conventional)") << "\n";
    EXPECT_NEAR(u / M_PI, 1.0, 5e-3);
  }
}

TEST(FluidStraightPipe, ClampedClampedDivergesAtUEqualsTwoPi) {
  for (FluidForceModel forces : {FluidForceModel::combined, FluidForceModel::conventional}) {
    const System system = straight_pipe(End::clamped, End::clamped, 20, forces);
    const double u = critical_u(system, 1.0, 1.5 * M_PI, 2.5 * M_PI);
    report() << "clamped-clamped u_cr / (2 pi) = " << u / (2 * M_PI)
             << (forces == FluidForceModel::combined ? " (combined)" : " (conventional)") << "\n";
    EXPECT_NEAR(u / (2 * M_PI), 1.0, 5e-3);
  }
}

// The dense eigenvalues above and cmfm::undamped_modes (Spectra, shift-invert; UMFPACK beyond the
// divergence) solve the same problem (K + N_sym) v = omega^2 M v. Spectra converges the Ritz values
// to 1e-10 relative; 1e-8 leaves a margin for the dense solver's round-off on eigenvalues that are
// 1e4 times smaller than the largest ones.
TEST(FluidStraightPipe, UndampedModesAgreeWithDenseSolutionBelowAndBeyondDivergence) {
  const System system = straight_pipe(End::pinned, End::pinned, 20, FluidForceModel::combined);
  const MatrixXd mass = dense(system.mass.free);
  for (double u : {0.5 * M_PI, 0.9 * M_PI, 1.1 * M_PI}) {
    const double phi = mass_flow_for(u, 1.0, kWater, kTube, steel());
    const VectorXd expected =
        generalized_eigenvalues(symmetric_part(dense(system.operating_stiffness(phi, 0.0))), mass);
    ModalOptions options;
    options.count = 4;
    options.mass_flow = phi;
    const ModalBasis modes = undamped_modes(system, options);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(modes.eigenvalues[i] / expected[i], 1.0, 1e-8) << "u / pi = " << u / M_PI << ", mode " << i;
    }
    if (u > M_PI) {
      EXPECT_LT(modes.eigenvalues[0], 0) << "beyond the divergence";
    }
  }
}

// The library's verdict at an operating point (cmfm::assess_operating_point) on the pinned-pinned
// pipe, whose divergence at u = pi is verified above: below it stable; beyond it unstable with a
// real eigenvalue (a divergence) on a basis that holds the first bending pair; and unstable from
// the full stiffness test alone on a basis without that pair (modes 3-6), whose spectrum cannot
// show the divergence.
TEST(FluidStraightPipe, OperatingPointVerdictBelowAndBeyondDivergence) {
  const System system = straight_pipe(End::pinned, End::pinned, 20, FluidForceModel::combined);
  ModalOptions options;
  options.count = 6;
  const ModalBasis modes = undamped_modes(system, options);
  const ReducedModel full_basis = reduce(system, modes.shapes);
  const ReducedModel without_first_pair = reduce(system, modes.shapes.rightCols(4));
  const double below = mass_flow_for(0.9 * M_PI, 1.0, kWater, kTube, steel());
  const double beyond = mass_flow_for(1.1 * M_PI, 1.0, kWater, kTube, steel());

  const OperatingPointStability stable =
      assess_operating_point(system, full_basis, {below, 0.0}, 0.0, "test");
  EXPECT_TRUE(stable.stability.stable);
  EXPECT_TRUE(stable.stiffness_positive_definite);
  EXPECT_EQ(describe_instability(stable), "");
  EXPECT_EQ(stable.basis_size, 6);

  const OperatingPointStability diverged =
      assess_operating_point(system, full_basis, {beyond, 0.0}, 0.0, "test");
  EXPECT_FALSE(diverged.stability.stable);
  EXPECT_FALSE(diverged.stiffness_positive_definite);
  EXPECT_FALSE(diverged.divergence_outside_basis);
  ASSERT_FALSE(diverged.stability.unstable.empty());
  EXPECT_EQ(diverged.stability.unstable.front().kind, UnstableEigenvalue::Kind::divergence);
  EXPECT_EQ(describe_instability(diverged).rfind("divergence, s = ", 0), 0u)
      << describe_instability(diverged);
  const control::StabilityRecord record = stability_record(diverged);
  EXPECT_FALSE(record.stable);
  EXPECT_EQ(record.unstable_eigenvalues.size(), diverged.stability.unstable.size());
  EXPECT_EQ(record.max_growth_rate_1_s, diverged.stability.max_growth_rate);

  const OperatingPointStability missed =
      assess_operating_point(system, without_first_pair, {beyond, 0.0}, 0.0, "test");
  EXPECT_TRUE(missed.stability.unstable.empty());
  EXPECT_TRUE(missed.divergence_outside_basis);
  EXPECT_FALSE(missed.stability.stable);
  EXPECT_NE(describe_instability(missed).find("missed the diverged modes"), std::string::npos);
}

// The pressure term: P = p A_f alone gives p_cr A_f L^2 / EI = 4 pi^2 for clamped ends (0.5 %,
// as above); with both, the divergence is at u^2 + p A_f L^2 / EI = 4 pi^2, since N = Phi^2 N2 + p Np
// and for a straight pipe of fraction 1 both are the same operator times 1 / (rho_f A_f) and A_f.
TEST(FluidStraightPipe, PressureActsLikeTheCentrifugalTerm) {
  const Material material = steel();
  const double ei = flexural_rigidity(kTube, material), af = kTube.bore_area();
  const System system = straight_pipe(End::clamped, End::clamped, 20, FluidForceModel::combined);
  const MatrixXd mass = dense(system.mass.free);

  // Np = rho_f A_f^2 N2 and operating_stiffness = K + Phi^2 N2 + p Np, to round-off.
  const MatrixXd n2 = dense(system.flow_stiffness.free), np = dense(system.pressure_stiffness.free);
  EXPECT_LT((kWater * af * af * n2 - np).norm(), 1e-12 * np.norm());
  // Adding N to K rounds at eps |K| (|K| / |N| ~ 1e5 here), hence the bound relative to |K|.
  const double phi = 0.3, p = 1e6;
  const MatrixXd k = dense(system.stiffness.free);
  EXPECT_LT((dense(system.operating_stiffness(phi, p)) - (k + phi * phi * n2 + p * np)).norm(),
            1e-14 * k.norm());

  const double unit = ei / (af * 1.0 * 1.0);  // p of p A_f L^2 / EI = 1
  auto pressure_only = [&](double pi_p) {
    return lowest_operating_eigenvalue(system, mass, 0.0, pi_p * unit);
  };
  const double pi_cr = bisect(pressure_only, 2 * M_PI * M_PI, 6 * M_PI * M_PI, 1e-9);
  report() << "clamped-clamped p_cr A_f L^2 / (4 pi^2 EI) = " << pi_cr / (4 * M_PI * M_PI) << "\n";
  EXPECT_NEAR(pi_cr / (4 * M_PI * M_PI), 1.0, 5e-3);

  // Half the critical pressure leaves u^2 = 2 pi^2.
  const double half = 2 * M_PI * M_PI * unit;
  auto with_pressure = [&](double u) {
    return lowest_operating_eigenvalue(system, mass, mass_flow_for(u, 1.0, kWater, kTube, material), half);
  };
  const double u = bisect(with_pressure, 1.0, 2.0 * M_PI, 1e-9);
  report() << "u_cr at p = p_cr / 2: u / (sqrt(2) pi) = " << u / (std::sqrt(2.0) * M_PI) << "\n";
  EXPECT_NEAR(u / (std::sqrt(2.0) * M_PI), 1.0, 5e-3);
}

// 4 (simple form). A straight pipe carries no steady load (F = P (t_in - t_out) = 0 at every node),
// so the geometric stiffness of the combined model vanishes and both models give the same N2 and
// Np. The load is zero only to round-off of the nodal coordinates (x_i = i L / n), which gives
// axial forces of order 1e-16 N: 1e-14 relative is round-off, not physics.
TEST(FluidStraightPipe, CombinedEqualsConventionalWithoutSteadyLoad) {
  for (End finish : {End::clamped, End::free}) {
    const System combined = straight_pipe(End::clamped, finish, 20, FluidForceModel::combined);
    const System conventional = straight_pipe(End::clamped, finish, 20, FluidForceModel::conventional);
    const MatrixXd a = dense(combined.flow_stiffness.free), b = dense(conventional.flow_stiffness.free);
    const MatrixXd pa = dense(combined.pressure_stiffness.free),
                   pb = dense(conventional.pressure_stiffness.free);
    report() << "straight pipe |N2(combined) - N2(conventional)| / |N2| = " << (a - b).norm() / b.norm()
             << ", Np: " << (pa - pb).norm() / pb.norm() << "\n";
    EXPECT_LE((a - b).norm(), 1e-14 * b.norm());
    EXPECT_LE((pa - pb).norm(), 1e-14 * pb.norm());
  }
}

// The same for a free-floating straight pipe (no supports, six rigid-body modes): formulation.md
// 8.5 says a straight pipe has no steady load, so the combined model needs no static solve and must
// assemble like the conventional one. The nodal loads are zero only to round-off (here ~1e-17 N
// from the oblique axis), so an exact "load != 0" test makes assemble() attempt the Cholesky
// factorisation of the singular K11: it throws NumericalError for some meshes (this one: 3
// elements, L = 1 m along (1, 1, 0); also 5 elements, L = 0.3 m) and, where CHOLMOD happens to
// factorise the singular matrix, adds a K_G from a meaningless static solution (1e-10 of N2 for 5
// elements, L = 1 m). This test fails until the steady load is compared with a scale
// (e.g. eps times the sum of the element load magnitudes).
TEST(FluidStraightPipe, FreeFloatingStraightPipeNeedsNoStaticSolve) {
  const Fluid fluid = fluid_of(kWater);
  for (auto [elements, length] : {std::pair<int, double>{3, 1.0}, {5, 0.3}, {5, 1.0}}) {
    StraightMember member =
        straight_member(length, elements, kTube, steel(), End::free, End::free, BeamTheory::euler_bernoulli,
                        Vector3(1, 1, 0), Vector3::UnitZ(), &fluid);
    const System conventional = assemble(member.model, {FluidForceModel::conventional});
    try {
      const System combined = assemble(member.model, {FluidForceModel::combined});
      const MatrixXd a = dense(combined.flow_stiffness.free), b = dense(conventional.flow_stiffness.free);
      EXPECT_LE((a - b).norm(), 1e-14 * b.norm()) << elements << " elements, L = " << length;
    } catch (const Error& error) {
      ADD_FAILURE() << elements << " elements, L = " << length << ": " << error.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 3, 4. Clamped-clamped semicircle of radius R in the x-y plane (arc length L = pi R), made of n
// straight tube elements whose nodes lie on the arc.

constexpr double kRadius = 0.1;  // L = 0.314 m, L / r_g = 98: slender

Model semicircle_model(int elements) {
  Model model;
  const std::size_t sec = model.add_section(kTube);
  const std::size_t mat = model.add_material(steel());
  const std::size_t fl = model.add_fluid(fluid_of(kWater));
  std::vector<std::size_t> nodes;
  for (int i = 0; i <= elements; ++i) {
    const double angle = M_PI * i / elements;
    nodes.push_back(
        model.add_node("n" + std::to_string(i), kRadius * Vector3(std::cos(angle), std::sin(angle), 0)));
  }
  for (int i = 0; i < elements; ++i) {
    model.add_tube(Beam{"t" + std::to_string(i), {nodes[i], nodes[i + 1]}, sec, mat, Vector3::UnitZ()}, fl);
  }
  model.fix(nodes.front());
  model.fix(nodes.back());
  return model;
}

struct Semicircle {
  Semicircle(int elements, FluidForceModel forces)
      : model(semicircle_model(elements)), system(assemble(model, {forces})), length(M_PI * kRadius) {}
  Model model;
  System system;
  double length;
};

Semicircle semicircle(int elements, FluidForceModel forces) {
  return Semicircle(elements, forces);
}

// In-plane (ux, uy, rz) and out-of-plane (uz, rx, ry) motion of a planar structure decouple.
const std::initializer_list<int> kInPlane = {0, 1, 5};
const std::initializer_list<int> kOutOfPlane = {2, 3, 4};

// K, sym(N2) and M of one plane, dense.
struct PlaneProblem {
  MatrixXd stiffness, flow, mass;
  double mass_flow_per_u = 0;
  VectorXd eigenvalues(double u) const {
    const double phi = u * mass_flow_per_u;
    return generalized_eigenvalues(stiffness + phi * phi * flow, mass);
  }
  double lowest(double u) const { return eigenvalues(u)(0); }
};

PlaneProblem plane_problem(const Semicircle& s, std::initializer_list<int> directions) {
  const std::vector<long> dofs = free_dofs_of(s.system, directions);
  PlaneProblem p;
  p.stiffness = block(dense(s.system.stiffness.free), dofs, dofs);
  p.flow = block(symmetric_part(dense(s.system.flow_stiffness.free)), dofs, dofs);
  p.mass = block(dense(s.system.mass.free), dofs, dofs);
  p.mass_flow_per_u = mass_flow_for(1.0, s.length, kWater, kTube, steel());
  return p;
}

// The two planes decouple exactly: the model is symmetric about z = 0 (elements in the plane,
// orientation normal to it, Iy = Iz), so every coupling term is zero up to round-off.
void expect_planes_decouple(const Semicircle& s) {
  const std::vector<long> in = free_dofs_of(s.system, kInPlane), out = free_dofs_of(s.system, kOutOfPlane);
  for (const SparseMatrix* m : {&s.system.stiffness.free, &s.system.mass.free, &s.system.flow_stiffness.free,
                                &s.system.coriolis.free}) {
    const MatrixXd a = dense(*m);
    EXPECT_LE(block(a, in, out).norm(), 1e-12 * a.norm());
    EXPECT_LE(block(a, out, in).norm(), 1e-12 * a.norm());
  }
}

// The conventional model (no steady axial force): -P int u'^2 destabilises the bending of the arc
// as it does for a straight pipe, and the arc diverges. Misra, Paidoussis & Van (1988a) and
// Paidoussis (2014, sec. 6.4) report this divergence of the conventional inextensible theory as
// spurious. First crossing of zero of the lowest eigenvalue of each plane, u < 6 pi.
//
// References, conventional inextensible theory of a clamped-clamped semicircle (L = pi R):
// - In-plane: with inextensibility u_t' = u_n / R, |u'| is the rotation psi of the tangent and the
//   bending strain is psi', so P_cr = min EI int psi'^2 / int psi^2 over psi(0) = psi(pi R) = 0
//   with psi orthogonal to sin(s/R) and cos(s/R) (so that u_t, u_n vanish at both clamps).
//   psi = sin(3 s / R) is the minimiser (the antisymmetric family starts at 3.78 / R), so
//   P_cr R^2 / EI = 9 and u_cr = 3 pi exactly.
// - Out-of-plane (deflection w, twist beta; Love's ring strains w'' - beta / R and
//   beta' + w' / R): P_cr = min [EI int (w'' - beta/R)^2 + GJ int (beta' + w'/R)^2] / int w'^2 with
//   w = w' = beta = 0 at both ends. No closed form; a 20-term Legendre-Galerkin solution (computed
//   for this test, converged to 1e-12) gives P_cr R^2 / EI = 2.466267 for GJ / EI = 1 / (1 + nu)
//   = 1 / 1.3, i.e. u_cr = 1.570435 pi.
// The FE model is extensible and uses a chord polygon: its values converge as O(h^2), so the
// Richardson extrapolation u_64 + (u_64 - u_32) / 3 is compared with these, within 1e-3 (the
// extensibility correction is O((r_g / R)^2) = 1e-3 relative at most; inextensible modes make it
// smaller).
constexpr double kInPlaneConventional = 3.0 * M_PI;
constexpr double kOutOfPlaneConventional = 1.570435 * M_PI;

double conventional_divergence(const PlaneProblem& p) {
  return first_crossing([&](double u) { return p.lowest(u); }, 0.0, 6 * M_PI, 0.25, 1e-7);
}

TEST(FluidSemicircle, ConventionalModelDivergesAndConvergesWithRefinement) {
  const int meshes[] = {16, 32, 64};
  double in_plane[3], out_of_plane[3];
  for (int k = 0; k < 3; ++k) {
    const Semicircle s = semicircle(meshes[k], FluidForceModel::conventional);
    expect_planes_decouple(s);
    in_plane[k] = conventional_divergence(plane_problem(s, kInPlane));
    out_of_plane[k] = conventional_divergence(plane_problem(s, kOutOfPlane));
    report() << "conventional semicircle, " << meshes[k] << " elements: u_cr in-plane = " << in_plane[k]
             << " (" << in_plane[k] / M_PI << " pi), out-of-plane = " << out_of_plane[k] << " ("
             << out_of_plane[k] / M_PI << " pi)\n";
  }
  for (const double* u : {in_plane, out_of_plane}) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::isfinite(u[k])) << "the conventional model should diverge below u = 6 pi";
      EXPECT_GT(u[k], 0.5);
    }
    // The chord polygon approximates the arc to O(h^2) (sagitta and kink angles), so the error
    // should drop about 4x per halving; at least 2x leaves room for pre-asymptotic behaviour.
    // The 32 -> 64 change bounds the remaining error: below 1 %.
    const double coarse = std::abs(u[1] - u[0]), fine = std::abs(u[2] - u[1]);
    EXPECT_LT(fine, 0.5 * coarse);
    EXPECT_LT(fine / u[2], 1e-2);
  }
  const double in_extrapolated = in_plane[2] + (in_plane[2] - in_plane[1]) / 3;
  const double out_extrapolated = out_of_plane[2] + (out_of_plane[2] - out_of_plane[1]) / 3;
  report() << "conventional semicircle, extrapolated: u_cr in-plane = " << in_extrapolated / M_PI
           << " pi (reference 3 pi), out-of-plane = " << out_extrapolated / M_PI
           << " pi (reference 1.570435 pi)\n";
  EXPECT_NEAR(in_extrapolated / kInPlaneConventional, 1.0, 1e-3);
  EXPECT_NEAR(out_extrapolated / kOutOfPlaneConventional, 1.0, 1e-3);
}

// The combined model (steady axial force included): N2 + K_G has the coefficient (n_e - P) on the
// transverse part of u', so what remains of the destabilising operator is
//   (a) -P int (u' . t)^2 ds: P times the squared axial strain, which lowers the extensional strain
//       energy EA int (u' . t)^2 by the fraction P / EA = u^2 r_g^2 / L^2 = 0.037 at u = 6 pi;
//   (b) (n_e - P) int |u'_perp|^2 ds with 1 - n_e / P <= H / P = 0.0069 (see the next test), i.e.
//       at most 0.0069 of the conventional destabilisation, which at u = 6 pi is
//       (6 / 1.57)^2 = 15 times the out-of-plane stiffness it cancels at the conventional divergence
//       (u = 1.57 pi): a reduction of at most ~10 %.
// So the lowest eigenvalue stays above ~1 - 0.04 - 0.10 = 0.86 of its zero-flow value; criterion:
// above 80 % for all u <= 6 pi (the conventional model reaches 0 at 1.57 pi and 3 pi), which also
// excludes divergence by a wide margin (Misra, Paidoussis & Van 1988b: no divergence of clamped
// curved pipes in the extensible and modified inextensible theories).
// (Coriolis forces, which do lower the frequencies of the gyroscopic system, are not in this
// eigenproblem; with K + N_sym positive definite and N symmetric, the gyroscopic system is stable.)
TEST(FluidSemicircle, CombinedModelDoesNotDiverge) {
  ASSERT_EQ(AssemblyOptions{}.fluid_forces, FluidForceModel::combined) << "combined is the default";
  const Semicircle s = semicircle(32, FluidForceModel::combined);
  expect_planes_decouple(s);
  for (auto directions : {kInPlane, kOutOfPlane}) {
    const PlaneProblem p = plane_problem(s, directions);
    const double at_rest = p.lowest(0.0);
    double smallest_ratio = 1e300;
    for (int step = 0; step <= 24; ++step) {
      const double u = 6 * M_PI * step / 24;
      const double ratio = p.lowest(u) / at_rest;
      smallest_ratio = std::min(smallest_ratio, ratio);
      EXPECT_GT(ratio, 0.8) << "u / pi = " << u / M_PI;
    }
    report() << "combined semicircle (32 elements), "
             << (directions.begin() == kInPlane.begin() ? "in-plane" : "out-of-plane")
             << ": min over u <= 6 pi of lambda_1(u) / lambda_1(0) = " << smallest_ratio
             << ", at 6 pi: " << p.lowest(6 * M_PI) / at_rest << "\n";
  }
}

// The combined model's frequencies at u = 3 pi converge under refinement (16, 32, 64 elements):
// O(h^2) for the chord polygon, so the 32 -> 64 change is less than half the 16 -> 32 change and
// below 0.5 % (h^2 error of the 32-element polygon: (pi / 32)^2 / 2 ~ 0.5 %, with the 64-element
// change a quarter of that).
TEST(FluidSemicircle, CombinedModelFrequenciesConvergeAtThreePi) {
  const int meshes[] = {16, 32, 64};
  constexpr int kModes = 3;
  std::vector<VectorXd> in_plane, out_of_plane;
  for (int n : meshes) {
    const Semicircle s = semicircle(n, FluidForceModel::combined);
    in_plane.push_back(plane_problem(s, kInPlane).eigenvalues(3 * M_PI).head(kModes).cwiseSqrt());
    out_of_plane.push_back(plane_problem(s, kOutOfPlane).eigenvalues(3 * M_PI).head(kModes).cwiseSqrt());
    report() << "combined semicircle, " << n
             << " elements, u = 3 pi: omega in-plane = " << in_plane.back().transpose()
             << " rad/s, out-of-plane = " << out_of_plane.back().transpose() << "\n";
  }
  for (const auto* omegas : {&in_plane, &out_of_plane}) {
    for (int i = 0; i < kModes; ++i) {
      const double coarse = std::abs((*omegas)[1][i] - (*omegas)[0][i]);
      const double fine = std::abs((*omegas)[2][i] - (*omegas)[1][i]);
      EXPECT_LT(fine, 0.5 * coarse) << "mode " << i;
      EXPECT_LT(fine / (*omegas)[2][i], 5e-3) << "mode " << i;
    }
  }
}

// undamped_modes with mass_flow returns the same modes, each purely in-plane or out-of-plane
// (identified by its eigenvector components), and its lowest mode of each plane is the dense one.
TEST(FluidSemicircle, UndampedModesSeparateThePlanes) {
  const Semicircle s = semicircle(32, FluidForceModel::combined);
  ModalOptions options;
  options.count = 6;
  options.mass_flow = 3 * M_PI * mass_flow_for(1.0, s.length, kWater, kTube, steel());
  const ModalBasis modes = undamped_modes(s.system, options);
  const std::vector<long> out = free_dofs_of(s.system, kOutOfPlane);
  double lowest[2] = {-1, -1};  // in-plane, out-of-plane
  for (int i = 0; i < modes.count(); ++i) {
    double out_share = 0;
    for (long d : out)
      out_share += modes.shapes(d, i) * modes.shapes(d, i);
    out_share /= modes.shapes.col(i).squaredNorm();
    // Exact decoupling: a mode is one plane's to the solver's tolerance.
    EXPECT_TRUE(out_share < 1e-8 || out_share > 1 - 1e-8)
        << "mode " << i << " out-of-plane share " << out_share;
    const int plane = out_share > 0.5 ? 1 : 0;
    if (lowest[plane] < 0)
      lowest[plane] = modes.eigenvalues[i];
  }
  ASSERT_GT(lowest[0], 0);
  ASSERT_GT(lowest[1], 0);
  EXPECT_NEAR(lowest[0] / plane_problem(s, kInPlane).lowest(3 * M_PI), 1.0, 1e-8);
  EXPECT_NEAR(lowest[1] / plane_problem(s, kOutOfPlane).lowest(3 * M_PI), 1.0, 1e-8);
}

// 4. The tension the combined assembly uses: N2(combined) - N2(conventional) must be
// sum_e n_e K_G,e (beam_local_geometric_stiffness per unit force, rotated to global) with n_e the
// axial force per (kg/s)^2. A least-squares fit of n_e recovers them (residual: round-off, 1e-10).
//
// Expected n_e: the kink loads P (t_in - t_out) are carried by the membrane state n = P exactly,
// except that the membrane strain P / EA would widen the span by 2 R P / EA, which the clamps
// prevent. They do it with a horizontal thrust H (and end moments M0); for a free body from an end
// to the angle theta, H adds H . t = -H sin(theta) to the axial force: n = P - H sin(theta).
// Compatibility of the clamped semicircle in bending (unit-load method, M = M0 + H R sin(theta),
// zero end rotation gives M0 = -2 H R / pi; span change (R^3 H / EI)(pi/2 - 4/pi) = 2 R P / EA):
//   H / P = 2 (r_g / R)^2 / (pi/2 - 4/pi) = 6.72 (r_g / R)^2 = 0.0069 for this tube (r_g/R = 0.032).
// Tolerance on n_e / P: 2 % of H / P (1.4e-4). The closed form neglects the axial and polygon
// flexibility, relative corrections O((r_g / R)^2 / 0.3) = 0.3 % and O(h^2); a wrong factor (flow
// fraction, 1 / (rho_f A_f), sign, missing static solve) is off by 100 % of P or more.
// (formulation.md says "n_e / P = 0.999-1.000" for a slender 80-element semicircle: that is this
// (r_g / R)^2 effect for a more slender arc; here it is 0.993-1.000 for 32 and 80 elements alike.)
TEST(FluidSemicircle, SteadyAxialForceIsThePipeForce) {
  constexpr int kElements = 32;
  const Semicircle combined = semicircle(kElements, FluidForceModel::combined);
  const Semicircle conventional = semicircle(kElements, FluidForceModel::conventional);
  const MatrixXd delta =
      dense(combined.system.flow_stiffness.free) - dense(conventional.system.flow_stiffness.free);

  const System& system = combined.system;
  const long n = static_cast<long>(system.size());
  std::vector<MatrixXd> unit;  // K_G,e per unit axial force on the free DOFs
  for (const Tube& tube : combined.model.tubes()) {
    const Beam& beam = tube.beam;
    const BeamProperties p = BeamProperties::of(combined.model, beam);
    const auto& nodes = combined.model.nodes();
    const Matrix3 lambda =
        beam_frame(nodes[beam.nodes[0]].position, nodes[beam.nodes[1]].position, beam.orientation, beam.name);
    const Matrix12 kg = rotate_to_global(beam_local_geometric_stiffness(p, 1.0), lambda);
    MatrixXd g = MatrixXd::Zero(n, n);
    for (int i = 0; i < 12; ++i) {
      const long row = system.dofs.free_dof(beam.nodes[i / 6], i % 6);
      if (row < 0)
        continue;
      for (int j = 0; j < 12; ++j) {
        const long column = system.dofs.free_dof(beam.nodes[j / 6], j % 6);
        if (column >= 0)
          g(row, column) += kg(i, j);
      }
    }
    unit.push_back(g);
  }
  MatrixXd normal(kElements, kElements);
  VectorXd rhs(kElements);
  for (int i = 0; i < kElements; ++i) {
    rhs[i] = (unit[i].array() * delta.array()).sum();
    for (int j = 0; j < kElements; ++j)
      normal(i, j) = (unit[i].array() * unit[j].array()).sum();
  }
  const VectorXd force = normal.ldlt().solve(rhs);
  MatrixXd fitted = MatrixXd::Zero(n, n);
  for (int i = 0; i < kElements; ++i)
    fitted += force[i] * unit[i];
  EXPECT_LT((delta - fitted).norm(), 1e-10 * delta.norm()) << "N2 difference is not a sum of axial-force K_G";

  const double pipe_force = 1.0 / (kWater * kTube.bore_area());  // P per (kg/s)^2
  const double radius_of_gyration_squared = kTube.second_moment_z() / kTube.area();
  const double thrust =
      2 * radius_of_gyration_squared / (kRadius * kRadius) / (M_PI / 2 - 4 / M_PI);  // H / P
  const VectorXd ratio = force / pipe_force;
  report() << "semicircle (" << kElements << " elements) n_e / P: min " << ratio.minCoeff() << ", max "
           << ratio.maxCoeff() << "; closed form 1 - H sin(theta)/P with H / P = " << thrust
           << ", crown: " << 1 - thrust * std::cos(M_PI / (2 * kElements)) << "\n";
  for (int i = 0; i < kElements; ++i) {
    const double theta = M_PI * (i + 0.5) / kElements;  // element midpoint direction
    EXPECT_NEAR(ratio[i], 1.0 - thrust * std::sin(theta), 0.02 * thrust) << "element " << i;
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Coriolis matrix. C1 + C1^T = 2 (E_out^T E_out - E_in^T E_in) (formulation.md 8.3): between
// fixed ends the free partition is skew-symmetric; at a free outlet C11 + C11^T = 2 E_out^T E_out.
// Both hold to round-off (1e-12 of |C1|) for any path, kinks and element orientations included.

// A 3D tube path with four kinks, rotated arbitrarily, 3 elements per segment, each element with
// its own orientation vector.
Model bent_tube(double fluid_density, bool free_outlet) {
  Model model;
  const std::size_t sec = model.add_section(kTube);
  const std::size_t mat = model.add_material(steel());
  const std::size_t fl = model.add_fluid(fluid_of(fluid_density));
  const Matrix3 rotation = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<Vector3> corners = {{0, 0, 0},       {0.2, 0, 0},      {0.25, 0.15, 0.05},
                                        {0.1, 0.3, 0.2}, {0.1, 0.3, 0.45}, {-0.1, 0.35, 0.5}};
  std::vector<std::size_t> nodes;
  nodes.push_back(model.add_node("n0", rotation * corners[0]));
  for (std::size_t c = 1; c < corners.size(); ++c) {
    for (int k = 1; k <= 3; ++k) {
      const Vector3 x = corners[c - 1] + (corners[c] - corners[c - 1]) * (k / 3.0);
      nodes.push_back(model.add_node("n" + std::to_string(nodes.size()), rotation * x));
    }
  }
  for (std::size_t e = 0; e + 1 < nodes.size(); ++e) {
    const Vector3 axis = model.nodes()[nodes[e + 1]].position - model.nodes()[nodes[e]].position;
    const Vector3 orientation =
        axis.cross(Vector3(0.31, -0.47, 0.83 + 0.1 * static_cast<double>(e))) + 0.2 * axis;
    model.add_tube(Beam{"t" + std::to_string(e), {nodes[e], nodes[e + 1]}, sec, mat, orientation}, fl);
  }
  model.fix(nodes.front());
  if (!free_outlet)
    model.fix(nodes.back());
  return model;
}

TEST(FluidCoriolis, SkewSymmetricBetweenFixedEnds) {
  const System system = assemble(bent_tube(kWater, false));
  const MatrixXd c = dense(system.coriolis.free);
  ASSERT_GT(c.norm(), 0);
  report() << "fixed ends |C1 + C1^T| / |C1| = " << (c + c.transpose()).norm() / c.norm() << "\n";
  EXPECT_LT((c + c.transpose()).norm(), 1e-12 * c.norm());
}

TEST(FluidCoriolis, FreeOutletBreaksSkewSymmetryByTheJetTerm) {
  const Model model = bent_tube(kWater, true);
  const System system = assemble(model);
  const MatrixXd c = dense(system.coriolis.free);
  const double asymmetry = (c + c.transpose()).norm() / c.norm();
  report() << "free outlet |C1 + C1^T| / |C1| = " << asymmetry << "\n";
  EXPECT_GT(asymmetry, 1e-3);
  // Exactly 2 on the outlet's three translations, zero elsewhere.
  MatrixXd expected = MatrixXd::Zero(c.rows(), c.cols());
  const std::size_t outlet = model.nodes().size() - 1;
  for (int d = 0; d < 3; ++d) {
    const long dof = system.dofs.free_dof(outlet, d);
    ASSERT_GE(dof, 0);
    expected(dof, dof) = 2.0;
  }
  EXPECT_LT((c + c.transpose() - expected).norm(), 1e-12 * c.norm());
}

// C1 = 2 sum_e f_e int N^T N' ds contains no density (C = Phi C1 with Phi a mass flow). It is the
// same arithmetic for any rho_f, so the matrices must agree to the last bit; 1e-15 relative
// only tolerates a reordering of the same operations.
TEST(FluidCoriolis, IndependentOfFluidDensity) {
  for (bool free_outlet : {false, true}) {
    const System light = assemble(bent_tube(1.0, free_outlet));
    const System heavy = assemble(bent_tube(1000.0, free_outlet));
    const MatrixXd a = dense(light.coriolis.free), b = dense(heavy.coriolis.free);
    EXPECT_LE((a - b).norm(), 1e-15 * a.norm());
    // N2 does depend on it: P = Phi^2 / (rho_f A_f) per (kg/s)^2 (conventional: exactly 1000x).
    const System light_conventional = assemble(bent_tube(1.0, free_outlet), {FluidForceModel::conventional});
    const System heavy_conventional =
        assemble(bent_tube(1000.0, free_outlet), {FluidForceModel::conventional});
    const MatrixXd na = dense(light_conventional.flow_stiffness.free),
                   nb = dense(heavy_conventional.flow_stiffness.free);
    EXPECT_LT((na - 1000.0 * nb).norm(), 1e-12 * na.norm());
  }
}

// ---------------------------------------------------------------------------------------------
// 6. Filled tube at Phi = 0: omega_filled / omega_empty = sqrt(m_p / (m_p + m_f)), m_p = rho A,
// m_f = rho_f A_f (formulation.md sec. 11). Without rotary inertia the structural mass is
// rho A int N^T N (translations only) and the fluid adds rho_f A_f int N^T N, so
// M_filled = (1 + m_f / m_p) M_empty exactly while K is unchanged: every eigenvalue scales by the
// same factor, and the ratio holds to the eigensolver's tolerance (1e-10 on Ritz values; 1e-9).
// With rotary inertia the tube's mass has a rho I part that the fluid does not scale (plug flow
// carries no rotary inertia, formulation.md 8.2), so M_filled is no longer a multiple of M_empty
// and the ratio is off by O(beta r_g^2 k^2) ~ 1e-5 for the first modes.

std::vector<double> clamped_omegas(bool filled, bool rotary_inertia, int count) {
  const Fluid water = fluid_of(kWater);
  StraightMember member =
      straight_member(1.0, 20, kTube, steel(), End::clamped, End::clamped, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), filled ? &water : nullptr, rotary_inertia);
  ModalOptions options;
  options.count = count;
  const ModalBasis modes = undamped_modes(assemble(member.model), options);
  std::vector<double> out;
  for (int i = 0; i < count; ++i)
    out.push_back(modes.omega(i));
  return out;
}

TEST(FluidFilledTube, FrequencyRatioIsTheMassRatio) {
  const Material material = steel();
  const double mp = material.density * kTube.area(), mf = kWater * kTube.bore_area();
  const double expected = std::sqrt(mp / (mp + mf));
  constexpr int kCount = 8;  // four bending pairs
  const std::vector<double> empty = clamped_omegas(false, false, kCount),
                            filled = clamped_omegas(true, false, kCount);
  for (int i = 0; i < kCount; ++i) {
    EXPECT_NEAR(filled[i] / empty[i] / expected, 1.0, 1e-9) << "mode " << i;
  }
  // The filled first pair against Euler-Bernoulli with mass m_p + m_f, (4.7300)^2 sqrt(EI / (m L^4)):
  // 20 elements are within 5e-4 (test_beams.cpp uses the same bound with 40 elements for 5 modes).
  const double eb = 4.730040745 * 4.730040745 * std::sqrt(flexural_rigidity(kTube, material) / (mp + mf));
  EXPECT_NEAR(filled[0] / eb, 1.0, 5e-4);
  EXPECT_NEAR(filled[1] / eb, 1.0, 5e-4);

  // With rotary inertia the ratio is no longer exact (but still close).
  const std::vector<double> empty_r = clamped_omegas(false, true, 2),
                            filled_r = clamped_omegas(true, true, 2);
  const double deviation = std::abs(filled_r[0] / empty_r[0] / expected - 1.0);
  report() << "filled/empty ratio error: rotary inertia off "
           << std::abs(filled[0] / empty[0] / expected - 1.0) << ", on " << deviation << "\n";
  EXPECT_GT(deviation, 1e-7);
  EXPECT_LT(deviation, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// 7. Cantilevered pipe (clamped inlet, free outlet): flutter (Gregory & Paidoussis 1966a;
// Paidoussis 2014, vol. 1, sec. 3.5, Fig. 3.27: for beta = m_f / (m_f + m_p) = 0.2 the second mode
// loses stability by a Hopf bifurcation at u_cf ~ 5.6).
//
// The full quadratic eigenproblem (M lambda^2 + Phi C1 lambda + K + Phi^2 N2) v = 0 is solved in
// the x-y bending plane of a straight pipe along x (DOFs uy, rz), which decouples exactly from the
// other DOFs; that also removes the twist DOFs, which have no mass with rotary_inertia = false.

// beta = m_f / (m_f + m_p): rho_f = beta m_p / ((1 - beta) A_f).
double fluid_density_for(double beta) {
  return beta * steel().density * kTube.area() / ((1 - beta) * kTube.bore_area());
}

struct Cantilever {
  Cantilever(int elements, double beta)
      : fluid_density(fluid_density_for(beta)),
        system(straight_pipe(End::clamped, End::free, elements, FluidForceModel::conventional, fluid_density,
                             false)),
        plane(free_dofs_of(system, {1, 5})),
        omega_scale(
            std::sqrt(flexural_rigidity(kTube, steel()) / (steel().density * kTube.area() / (1 - beta)))),
        mass_flow_per_u(mass_flow_for(1.0, 1.0, fluid_density, kTube, steel())),
        k(block(dense(system.stiffness.free), plane, plane)),
        n2(block(dense(system.flow_stiffness.free), plane, plane)),
        c1(block(dense(system.coriolis.free), plane, plane)),
        m(block(dense(system.mass.free), plane, plane)) {}
  double fluid_density;
  System system;
  std::vector<long> plane;  // the x-y bending DOFs (uy, rz)
  double omega_scale;       // sqrt(EI / (m_p + m_f)) / L^2 [rad/s], L = 1 m
  double mass_flow_per_u;
  MatrixXd k, n2, c1, m;  // K, N2, C1, M of the bending plane
};

Cantilever cantilever(int elements, double beta) {
  return Cantilever(elements, beta);
}

// Eigenvalues lambda of the quadratic problem in the bending plane, via the companion pencil
// [0 I; -(K + Phi^2 N2) -Phi C1] z = lambda [I 0; 0 M] z, z = [v; lambda v], scaled by omega_scale.
Eigen::VectorXcd quadratic_eigenvalues(const Cantilever& c, double u) {
  const MatrixXd &k = c.k, &n2 = c.n2, &c1 = c.c1, &m = c.m;
  const double phi = u * c.mass_flow_per_u;
  const long n = k.rows();
  MatrixXd a = MatrixXd::Zero(2 * n, 2 * n), b = MatrixXd::Zero(2 * n, 2 * n);
  a.topRightCorner(n, n).setIdentity();
  a.bottomLeftCorner(n, n) = -(k + phi * phi * n2);
  a.bottomRightCorner(n, n) = -phi * c1;
  b.topLeftCorner(n, n).setIdentity();
  b.bottomRightCorner(n, n) = m;
  Eigen::GeneralizedEigenSolver<MatrixXd> solver(a, b, false);
  EXPECT_EQ(solver.info(), Eigen::Success);
  return solver.eigenvalues() / c.omega_scale;
}

double largest_growth_rate(const Cantilever& c, double u) {
  return quadratic_eigenvalues(c, u).real().maxCoeff();
}

TEST(FluidCantilever, CentrifugalMatrixIsNotSymmetric) {
  const Cantilever c = cantilever(20, 0.2);
  const MatrixXd n2 = dense(c.system.flow_stiffness.free);
  const double asymmetry = (n2 - n2.transpose()).norm() / n2.norm();
  report() << "cantilever |N2 - N2^T| / |N2| = " << asymmetry << "\n";
  EXPECT_GT(asymmetry, 1e-3);
  // The bending plane decouples from the rest exactly (straight pipe, Iy = Iz).
  const std::vector<long> rest = other_dofs(c.system, c.plane);
  for (const SparseMatrix* m : {&c.system.stiffness.free, &c.system.mass.free, &c.system.flow_stiffness.free,
                                &c.system.coriolis.free}) {
    const MatrixXd a = dense(*m);
    EXPECT_LE(block(a, c.plane, rest).norm(), 1e-12 * a.norm());
    EXPECT_LE(block(a, rest, c.plane).norm(), 1e-12 * a.norm());
  }
}

// At u = 0 the companion form gives +-i omega with the cantilever's omega_1 = 1.8751^2 (5e-4 as in
// test_beams.cpp): a check of the linearisation itself.
TEST(FluidCantilever, CompanionFormAtZeroFlowGivesCantileverFrequencies) {
  const Cantilever c = cantilever(20, 0.2);
  const Eigen::VectorXcd lambda = quadratic_eigenvalues(c, 0.0);
  double lowest = 1e300;
  for (long i = 0; i < lambda.size(); ++i) {
    EXPECT_LT(std::abs(lambda[i].real()), 1e-8 * std::abs(lambda[i]));
    lowest = std::min(lowest, std::abs(lambda[i].imag()));
  }
  EXPECT_NEAR(lowest / (1.875104069 * 1.875104069), 1.0, 5e-4);
}

// Flow damps all modes at small u (the jet carries energy away); the second mode turns unstable
// at u_cf. Reference: u_cf ~ 5.6 for beta = 0.2 (Paidoussis 2014, p. 112, from the exact analysis of
// Gregory & Paidoussis 1966a), quoted to two significant figures (+-0.05, 0.9 %). The 20-element
// discretisation error is checked against 40 elements (below 0.1 %). Tolerance: 2 % = the reading
// precision of the reference plus a margin, an order of magnitude below the effect of a wrong
// outlet term (without it there is no flutter at all; a wrong C1 factor moves u_cf by tens of %).
TEST(FluidCantilever, FlutterOfSecondModeMatchesGregoryPaidoussis) {
  const Cantilever coarse = cantilever(20, 0.2);
  // Damped below: every eigenvalue has a negative real part for 0 < u < u_cf.
  for (double u : {0.5, 2.0, 4.0, 5.0})
    EXPECT_LT(largest_growth_rate(coarse, u), 0) << "u = " << u;
  auto stable = [](const Cantilever& c) {
    return [pipe = &c](double u) { return -largest_growth_rate(*pipe, u); };
  };
  const double critical = first_crossing(stable(coarse), 1.0, 10.0, 0.25, 1e-6);
  ASSERT_TRUE(std::isfinite(critical)) << "no flutter up to u = 10";
  // The frequency of the mode that crosses (dimensionless omega = Im lambda / omega_scale).
  const Eigen::VectorXcd lambda = quadratic_eigenvalues(coarse, critical + 1e-4);
  long unstable = 0;
  lambda.real().maxCoeff(&unstable);
  report() << "cantilever beta = 0.2, 20 elements: u_cf = " << critical
           << ", omega_cf = " << std::abs(lambda[unstable].imag()) << "\n";
  EXPECT_NEAR(critical / 5.6, 1.0, 2e-2);

  // Discretisation error: 40 elements, bisected in a bracket of +-0.05 around the 20-element value.
  const Cantilever fine = cantilever(40, 0.2);
  ASSERT_GT(stable(fine)(critical - 0.05), 0);
  ASSERT_LT(stable(fine)(critical + 0.05), 0);
  const double refined = bisect(stable(fine), critical - 0.05, critical + 0.05, 1e-6);
  report() << "cantilever beta = 0.2, 40 elements: u_cf = " << refined << "\n";
  EXPECT_LT(std::abs(refined / critical - 1.0), 1e-3);
}

// ---------------------------------------------------------------------------------------------
// 8. Flow fractions: C = Phi sum_e f_e C1,e and P_e = (f_e Phi)^2 / (rho_f A_f), so a tube carrying
// half the flow has C1 halved and N2 quartered (also the geometric stiffness of its steady load,
// which scales with P_e). Two identical (mirror-image) bent tubes between a common clamped inlet
// and outlet, each with fraction 0.5, against one of them alone with fraction 1: the block of each
// tube's DOFs. Conventional: exact scalings by 1/2 and 1/4 (powers of two), round-off 1e-13;
// combined: also a static solve, whose round-off is cond(K) eps ~ 1e-10 at most (1e-9).

Model parallel_tubes(const std::vector<int>& sides, double fraction) {
  Model model;
  const std::size_t sec = model.add_section(kTube);
  const std::size_t mat = model.add_material(steel());
  const std::size_t fl = model.add_fluid(fluid_of(kWater));
  const std::size_t inlet = model.add_node("inlet", {0, 0, 0});
  const std::size_t outlet = model.add_node("outlet", {0.2, 0, 0});
  for (int side : sides) {
    const std::vector<Vector3> corners = {
        {0, 0, 0}, {0, 0.15, side * 0.05}, {0.1, 0.25, side * 0.05}, {0.2, 0.15, side * 0.05}, {0.2, 0, 0}};
    std::vector<std::size_t> path = {inlet};
    for (std::size_t c = 1; c < corners.size(); ++c) {
      for (int k = 1; k <= 2; ++k) {
        if (c + 1 == corners.size() && k == 2)
          break;
        const Vector3 x = corners[c - 1] + (corners[c] - corners[c - 1]) * (k / 2.0);
        path.push_back(model.add_node("s" + std::to_string(side) + "_" + std::to_string(path.size()), x));
      }
    }
    path.push_back(outlet);
    for (std::size_t e = 0; e + 1 < path.size(); ++e) {
      model.add_tube(Beam{"t" + std::to_string(side) + "_" + std::to_string(e),
                          {path[e], path[e + 1]},
                          sec,
                          mat,
                          Vector3(0.3, 0.4, 1.0)},
                     fl, fraction);
    }
  }
  model.fix(inlet);
  model.fix(outlet);
  return model;
}

// Free DOFs of the nodes of one side, in the same order in both models.
std::vector<long> side_dofs(const Model& model, const System& system, int side) {
  std::vector<long> out;
  for (std::size_t node = 0; node < model.nodes().size(); ++node) {
    if (model.nodes()[node].name.rfind("s" + std::to_string(side) + "_", 0) != 0)
      continue;
    for (int d = 0; d < 6; ++d)
      out.push_back(system.dofs.free_dof(node, d));
  }
  return out;
}

TEST(FluidFlowFraction, HalfTheFlowHalvesC1AndQuartersN2) {
  for (FluidForceModel forces : {FluidForceModel::conventional, FluidForceModel::combined}) {
    const double tolerance = forces == FluidForceModel::conventional ? 1e-13 : 1e-9;
    const Model pair = parallel_tubes({+1, -1}, 0.5);
    const System both = assemble(pair, {forces});
    const MatrixXd c_both = dense(both.coriolis.free), n_both = dense(both.flow_stiffness.free);
    const MatrixXd k_both = dense(both.stiffness.free), m_both = dense(both.mass.free);
    const std::vector<long> plus = side_dofs(pair, both, +1), minus = side_dofs(pair, both, -1);
    // The tubes meet only at fixed nodes: no coupling.
    EXPECT_EQ(block(c_both, plus, minus).norm(), 0.0);
    EXPECT_EQ(block(n_both, plus, minus).norm(), 0.0);
    for (int side : {+1, -1}) {
      const Model single_model = parallel_tubes({side}, 1.0);
      const System single = assemble(single_model, {forces});
      const std::vector<long> own = side_dofs(single_model, single, side);
      const std::vector<long> in_pair = side == 1 ? plus : minus;
      ASSERT_EQ(own.size(), in_pair.size());
      const MatrixXd c1 = block(dense(single.coriolis.free), own, own);
      const MatrixXd n2 = block(dense(single.flow_stiffness.free), own, own);
      const double c_error = (block(c_both, in_pair, in_pair) - 0.5 * c1).norm() / c1.norm();
      const double n_error = (block(n_both, in_pair, in_pair) - 0.25 * n2).norm() / n2.norm();
      report() << (forces == FluidForceModel::combined ? "combined" : "conventional") << ", side " << side
               << ": |C1 - C1_single / 2| / |C1_single| = " << c_error
               << ", |N2 - N2_single / 4| / |N2_single| = " << n_error << "\n";
      EXPECT_LT(c_error, tolerance);
      EXPECT_LT(n_error, tolerance);
      // Structure and fluid mass do not depend on the fraction.
      const MatrixXd k = block(dense(single.stiffness.free), own, own),
                     m = block(dense(single.mass.free), own, own);
      EXPECT_LT((block(k_both, in_pair, in_pair) - k).norm(), 1e-13 * k.norm());
      EXPECT_LT((block(m_both, in_pair, in_pair) - m).norm(), 1e-13 * m.norm());
    }
  }
}

}  // namespace
}  // namespace cmfm::test
