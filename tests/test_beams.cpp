// Verification of the beam, bar and rigid-body elements against closed forms.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

// Euler-Bernoulli: omega_n = (beta_n L)^2 sqrt(E I / (rho A L^4)).
double euler_bernoulli_omega(double beta_l, double length, const Section& s, const Material& m) {
  return beta_l * beta_l * std::sqrt(m.youngs_modulus * s.second_moment_z() / (m.density * s.area())) /
         (length * length);
}

// Bending frequencies of a slender rod: a planar model would give each once; in 3D a round rod
// bends alike in both planes, so every closed-form frequency appears twice. Torsion and axial
// modes of a slender rod lie far higher, so the lowest 10 modes are the 5 bending pairs.
void expect_bending_pairs(StraightMember member, const std::vector<double>& beta_l, double length,
                          const Section& section, const Material& material, double tolerance) {
  const System system = assemble(member.model);
  ModalOptions options;
  options.count = 2 * static_cast<int>(beta_l.size());
  const ModalBasis modes = undamped_modes(system, options);
  for (std::size_t k = 0; k < beta_l.size(); ++k) {
    const double expected = euler_bernoulli_omega(beta_l[k], length, section, material);
    for (int twin = 0; twin < 2; ++twin) {
      EXPECT_NEAR(modes.omega(static_cast<int>(2 * k) + twin) / expected, 1.0, tolerance)
          << "mode " << 2 * k + twin + 1;
    }
  }
}

const Section rod = Section::circular_rod("rod", 0.01);
constexpr double kLength = 1.0;

// 40 elements: the error of the 5th cantilever mode is about 3e-6 (h^4 convergence, see the
// convergence test), so 0.05 % is the bound with a wide margin.
TEST(EulerBernoulli, CantileverFirstFiveFrequencies) {
  expect_bending_pairs(
      straight_member(kLength, 40, rod, steel(), End::clamped, End::free, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), nullptr, false),
      {1.875104069, 4.694091133, 7.854757438, 10.99554073, 14.13716839}, kLength, rod, steel(), 5e-4);
}

TEST(EulerBernoulli, SimplySupportedFirstFiveFrequencies) {
  expect_bending_pairs(
      straight_member(kLength, 40, rod, steel(), End::pinned, End::pinned, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), nullptr, false),
      {M_PI, 2 * M_PI, 3 * M_PI, 4 * M_PI, 5 * M_PI}, kLength, rod, steel(), 5e-4);
}

TEST(EulerBernoulli, ClampedClampedFirstFiveFrequencies) {
  expect_bending_pairs(
      straight_member(kLength, 40, rod, steel(), End::clamped, End::clamped, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), nullptr, false),
      {4.730040745, 7.853204624, 10.99560784, 14.13716549, 17.27875966}, kLength, rod, steel(), 5e-4);
}

// ---- helpers ------------------------------------------------------------------------------

using Matrix4 = Eigen::Matrix4d;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// A root of cos(x) cosh(x) = sign near `guess` by Newton's method: sign = -1 gives the cantilever,
// sign = +1 the free-free (and clamped-clamped) beta_n L. Converges to rounding in a few steps,
// so the references below do not depend on tabulated digits.
double beam_root(double guess, double sign) {
  double x = guess;
  for (int i = 0; i < 50; ++i) {
    const double f = std::cos(x) * std::cosh(x) - sign;
    const double df = -std::sin(x) * std::cosh(x) + std::cos(x) * std::sinh(x);
    const double step = f / df;
    x -= step;
    if (std::abs(step) < 1e-15 * x)
      break;
  }
  return x;
}

ModalBasis modes_of(const System& system, int count, double shift = -1.0) {
  ModalOptions options;
  options.count = count;
  options.shift = shift;
  return undamped_modes(system, options);
}

// Fixes the given directions at every node of a straight member.
void fix_everywhere(StraightMember& member, const std::vector<Direction>& directions) {
  for (std::size_t node : member.nodes)
    member.model.fix(node, directions);
}

// max_ij |A_ij - B_ij| / sqrt(|B_ii B_jj|): the error of each entry relative to the scale of the
// two DOFs it couples (entries of a beam matrix span many orders of magnitude: EA/L against
// EI/L^3, rho A L against rho I / L), so that every entry is checked at the same relative level.
// Where B has a zero diagonal the entry is compared with the largest |B_kl| instead.
double scaled_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double largest = b.cwiseAbs().maxCoeff();
  double worst = 0;
  for (int i = 0; i < b.rows(); ++i)
    for (int j = 0; j < b.cols(); ++j) {
      double scale = std::sqrt(std::abs(b(i, i) * b(j, j)));
      if (scale == 0)
        scale = largest;
      worst = std::max(worst, std::abs(a(i, j) - b(i, j)) / scale);
    }
  return worst;
}

void place(Matrix12& k, const std::array<int, 4>& dofs, const Matrix4& block) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      k(dofs[i], dofs[j]) += block(i, j);
}

// S = diag(1, -1, 1, -1) maps an x-y bending block on (v1, rz1, v2, rz2) to its x-z counterpart on
// (w1, ry1, w2, ry2), since ry = -dw/dx while rz = +dv/dx.
Matrix4 to_xz(const Matrix4& xy) {
  const Matrix4 s = Eigen::Vector4d(1, -1, 1, -1).asDiagonal();
  return s * xy * s;
}

constexpr std::array<int, 4> kXyDofs = {1, 5, 7, 11};
constexpr std::array<int, 4> kXzDofs = {2, 4, 8, 10};

// Przemieniecki (1968), ch. 5: the shear-flexible 3D beam stiffness, written out entry by entry.
Matrix12 przemieniecki_stiffness(const BeamProperties& p) {
  const double E = p.youngs_modulus, G = p.shear_modulus, L = p.length;
  const double phi_y = 12 * E * p.second_moment_z / (G * p.shear_area_y * L * L);
  const double phi_z = 12 * E * p.second_moment_y / (G * p.shear_area_z * L * L);
  Matrix12 k = Matrix12::Zero();
  const double ea = E * p.area / L, gj = G * p.torsion_constant / L;
  k(0, 0) = k(6, 6) = ea;
  k(0, 6) = k(6, 0) = -ea;
  k(3, 3) = k(9, 9) = gj;
  k(3, 9) = k(9, 3) = -gj;
  auto bending = [L](double ei, double phi) {
    Matrix4 b;
    b << 12, 6 * L, -12, 6 * L,                               //
        6 * L, (4 + phi) * L * L, -6 * L, (2 - phi) * L * L,  //
        -12, -6 * L, 12, -6 * L,                              //
        6 * L, (2 - phi) * L * L, -6 * L, (4 + phi) * L * L;
    return Matrix4(ei / ((1 + phi) * L * L * L) * b);
  };
  place(k, kXyDofs, bending(E * p.second_moment_z, phi_y));
  place(k, kXzDofs, to_xz(bending(E * p.second_moment_y, phi_z)));
  return k;
}

// The classic consistent mass of the Hermite (phi = 0) element: translational rho A L / 420 [...],
// axial rho A L / 6 [2 1; 1 2], the twist rho (Iy + Iz) L / 6 [2 1; 1 2] and, with rotary
// inertia, rho I / (30 L) [...].
Matrix12 classic_consistent_mass(const BeamProperties& p) {
  const double rho = p.density, L = p.length, A = p.area;
  Matrix12 m = Matrix12::Zero();
  Matrix4 translational;
  translational << 156, 22 * L, 54, -13 * L,  //
      22 * L, 4 * L * L, 13 * L, -3 * L * L,  //
      54, 13 * L, 156, -22 * L,               //
      -13 * L, -3 * L * L, -22 * L, 4 * L * L;
  translational *= rho * A * L / 420;
  place(m, kXyDofs, translational);
  place(m, kXzDofs, to_xz(translational));
  m(0, 0) = m(6, 6) = 2 * rho * A * L / 6;
  m(0, 6) = m(6, 0) = rho * A * L / 6;
  if (p.rotary_inertia) {
    Matrix4 rotary;
    rotary << 36, 3 * L, -36, 3 * L,       //
        3 * L, 4 * L * L, -3 * L, -L * L,  //
        -36, -3 * L, 36, -3 * L,           //
        3 * L, -L * L, -3 * L, 4 * L * L;
    rotary /= 30 * L;
    place(m, kXyDofs, rho * p.second_moment_z * rotary);
    place(m, kXzDofs, to_xz(rho * p.second_moment_y * rotary));
  }
  // The twist inertia is kept in both cases (without it the rx DOFs would carry no mass).
  const double polar = rho * (p.second_moment_y + p.second_moment_z) * L / 6;
  m(3, 3) = m(9, 9) = 2 * polar;
  m(3, 9) = m(9, 3) = polar;
  return m;
}

// A generic section with unequal principal moments and shear areas, so that the two bending
// planes (and their shear parameters) differ and a swapped plane or axis would show.
Section generic_section() {
  return Section::generic("generic", 3e-4, 2e-8, 5e-8, 4e-8, 2.5e-4, 2.0e-4);
}

// The share of the modal mass v^T M v of mode `mode` that sits on DOFs of direction `direction`
// (meaningful where M does not couple that direction with the others, as for a straight member
// along x with the transverse DOFs fixed).
double modal_mass_share(const System& system, const ModalBasis& modes, int mode, int direction) {
  const Eigen::VectorXd v = modes.shapes.col(mode);
  const Eigen::VectorXd mv = system.mass.free * v;
  double share = 0;
  for (std::size_t dof = 0; dof < system.size(); ++dof)
    if (system.dofs.direction_of(dof) == direction)
      share += v[static_cast<long>(dof)] * mv[static_cast<long>(dof)];
  return share / v.dot(mv);
}

// Relative omega of a consistent-mass, linear-element fixed-free bar (or shaft) of n uniform
// elements: its discrete modes are exactly sin(k x_j), k = (2n - 1) pi / (2L) (a fixed-free chain is
// the symmetric half of a fixed-fixed chain of length 2L), with the dispersion relation
// omega_h = (c / h) sqrt(6 (1 - cos kh) / (2 + cos kh)). Returns omega_h / omega_exact, whose series
// is 1 + (kh)^2 / 24 + (kh)^4 / 1920 + ...
double linear_element_ratio(double kh) {
  return std::sqrt(6 * (1 - std::cos(kh)) / (2 + std::cos(kh))) / kh;
}

std::set<std::string> as_set(const std::vector<std::string>& labels) {
  return {labels.begin(), labels.end()};
}

// ---- 1. Euler-Bernoulli h^4 convergence ---------------------------------------------------

// Cubic Hermite elements with consistent mass: the eigenvalue error is O(h^(2(p + 1 - m))) =
// O(h^4) for p = 3, m = 2 (Strang & Fix), and from above (Rayleigh-Ritz). The observed order
// log2(e_h / e_{h/2}) must lie in 3.7..4.3: the h^6 term shifts it by O((beta h)^2) ~ 0.1 at the
// coarsest pair for mode 3 (beta h = 0.79). The order is only evaluated where the finer error is
// above 1e-8, i.e. 100 times the eigensolver's relative tolerance (1e-10 on omega^2, 5e-11 on
// omega), so the ratio of the two errors is accurate to 1 % or better (order to +-0.015).
TEST(EulerBernoulli, CantileverConvergesAtFourthOrder) {
  const Material material = steel();
  const std::array<double, 3> beta = {beam_root(1.875, -1), beam_root(4.694, -1), beam_root(7.855, -1)};
  EXPECT_NEAR(beta[0], 1.875104069, 1e-9);  // the tabulated values of the test above
  EXPECT_NEAR(beta[1], 4.694091133, 1e-9);
  EXPECT_NEAR(beta[2], 7.854757438, 1e-9);
  const std::array<int, 3> meshes = {10, 20, 40};
  double error[3][3];
  for (int m = 0; m < 3; ++m) {
    StraightMember member =
        straight_member(kLength, meshes[m], rod, material, End::clamped, End::free,
                        BeamTheory::euler_bernoulli, Vector3::UnitX(), Vector3::UnitZ(), nullptr, false);
    const ModalBasis modes = modes_of(assemble(member.model), 6);
    for (int k = 0; k < 3; ++k) {
      const double exact = euler_bernoulli_omega(beta[k], kLength, rod, material);
      error[m][k] = modes.omega(2 * k) / exact - 1;
      // The twin (other bending plane) of a round rod is the same frequency to solver accuracy.
      EXPECT_NEAR(modes.omega(2 * k + 1) / modes.omega(2 * k), 1.0, 1e-9);
      EXPECT_GT(error[m][k], 0) << "consistent mass gives upper bounds; mesh " << meshes[m] << " mode "
                                << k + 1;
      std::cout << "[ measured ] cantilever EB n=" << meshes[m] << " mode " << k + 1 << " rel. error "
                << error[m][k] << "\n";
    }
  }
  int checked = 0;
  for (int m = 0; m < 2; ++m)
    for (int k = 0; k < 3; ++k) {
      const double order = std::log2(error[m][k] / error[m + 1][k]);
      std::cout << "[ measured ] order " << meshes[m] << "->" << meshes[m + 1] << " mode " << k + 1 << ": "
                << order << "\n";
      if (error[m + 1][k] < 1e-8)
        continue;
      ++checked;
      EXPECT_GE(order, 3.7) << "mode " << k + 1 << ", " << meshes[m] << " -> " << meshes[m + 1]
                            << " elements";
      EXPECT_LE(order, 4.3) << "mode " << k + 1 << ", " << meshes[m] << " -> " << meshes[m + 1]
                            << " elements";
    }
  EXPECT_GE(checked, 4) << "too few error pairs above round-off to show the order";
}

// ---- 2. Rayleigh beam -----------------------------------------------------------------------

// Simply supported Rayleigh beam (rotary inertia, no shear): w = sin kx, k = n pi / L, gives
// rho A omega^2 + rho I k^2 omega^2 = E I k^4 exactly, omega^2 = (EI / rho A) k^4 / (1 + (I/A) k^2).
// L/d = 20, so the rotary term changes omega by 0.08 % (mode 1) to 1.9 % (mode 5), more than the
// 0.05 % tolerance: the test tells a Rayleigh beam from a bare Euler-Bernoulli one. 40 Hermite
// elements: the discretisation error of mode 5 (kh = 0.39) is O((kh)^4 / 1000) ~ 1e-5, far below
// 0.05 %. The axial DOFs and the twist are fixed everywhere: for this stubby rod the first torsion
// (9.9e3 rad/s) and axial (1.6e4 rad/s) modes fall between bending modes 4 and 5, and the
// straight member's bending does not couple to them.
TEST(Rayleigh, SimplySupportedFirstFiveFrequencies) {
  const Section stubby = Section::circular_rod("stubby", 0.05);
  const Material material = steel();
  StraightMember member =
      straight_member(kLength, 40, stubby, material, End::pinned, End::pinned, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), nullptr, true);
  fix_everywhere(member, {Direction::ux, Direction::rx});
  const ModalBasis modes = modes_of(assemble(member.model), 10);
  const double ei_rho_a =
      material.youngs_modulus * stubby.second_moment_z() / (material.density * stubby.area());
  const double i_over_a = stubby.second_moment_z() / stubby.area();
  for (int n = 1; n <= 5; ++n) {
    const double k = n * M_PI / kLength;
    const double rayleigh = std::sqrt(ei_rho_a * std::pow(k, 4) / (1 + i_over_a * k * k));
    const double bare = std::sqrt(ei_rho_a) * k * k;
    ASSERT_GT(bare / rayleigh - 1, 5e-4) << "the rotary term must exceed the tolerance";
    for (int twin = 0; twin < 2; ++twin) {
      const double ratio = modes.omega(2 * (n - 1) + twin) / rayleigh;
      EXPECT_NEAR(ratio, 1.0, 5e-4) << "mode " << n;
      if (twin == 0)
        std::cout << "[ measured ] Rayleigh SS mode " << n << " rel. error " << ratio - 1 << "\n";
    }
  }
}

// ---- 3. Timoshenko beam ---------------------------------------------------------------------

// Simply supported Timoshenko beam, w = W sin kx, psi = Psi cos kx, k = n pi / L, in
//   rho A w_tt = G A_s (w'' - psi'),    rho I psi_tt = E I psi'' + G A_s (w' - psi):
//   (G A_s k^2 - rho A omega^2) W - G A_s k Psi = 0,
//   -G A_s k W + (E I k^2 + G A_s - rho I omega^2) Psi = 0.
// The determinant, divided by G A_s, is the quadratic in omega^2
//   (rho^2 I A / (G A_s)) omega^4 - [rho A + rho I k^2 (1 + E A / (G A_s))] omega^2 + E I k^4 = 0
// (with A_s = kappa A this is the kappa form of docs/formulation.md sec. 11). Its lower root is the
// bending branch, the upper one the shear branch. Returns {lower, upper} omega^2.
std::array<double, 2> timoshenko_omega_squared(double k, const Section& s, const Material& m,
                                               double shear_area) {
  const double E = m.youngs_modulus, G = m.shear_modulus, rho = m.density, A = s.area(),
               I = s.second_moment_z();
  const double a = rho * rho * I * A / (G * shear_area);
  const double b = rho * A + rho * I * k * k * (1 + E * A / (G * shear_area));
  const double c = E * I * std::pow(k, 4);
  const double root = std::sqrt(b * b - 4 * a * c);
  return {2 * c / (b + root), (b + root) / (2 * a)};  // the lower root in the cancellation-free form
}

// A deep rod, L/d = 5, where shear and rotary inertia lower the frequencies by 4.5 % (mode 1) to
// 43 % (mode 5) against Euler-Bernoulli. Convergence: the interdependent-interpolation element
// has a constant shear strain per element, so the best approximation of the true (cos kx) shear
// strain is O(h) and the shear-energy part of the eigenvalue error is O(h^2), not the O(h^4) of
// the Hermite element (measured: the error falls by 4.0 per halving of h; at 40 elements it is
// 1.7e-5 for mode 1 and 3.6e-3 for mode 5, kh = 0.39). Hence three checks:
// - 40 elements within the 0.5 % (the worst mode sits at 0.36 %);
// - observed order log2(e_20 / e_40) in 1.8..2.2 (the h^4 term moves it by O((kh)^2) < 0.1), which
//   shows that the FE converges *to* the closed form rather than merely lying near it;
// - the Richardson extrapolation (4 omega_40 - omega_20) / 3, which removes the h^2 term, within
//   0.05 %: what is left is the h^4 term, of relative size about e_40 (kh)^2 <= 5.5e-4 at mode 5.
// Axial and twist DOFs are fixed at every node for the same reason as in the Rayleigh test (their
// modes interleave the bending ones).
TEST(Timoshenko, DeepSimplySupportedRodMatchesClosedForm) {
  const Section deep = Section::circular_rod("deep", 0.2);
  const Material material = steel();
  const double nu = material.poisson_ratio();
  const double shear_area = deep.shear_area(1, nu);
  // Cowper's factor of a solid circle, 6 (1 + nu) / (7 + 6 nu), computed independently.
  EXPECT_NEAR(shear_area / deep.area(), 6 * (1 + nu) / (7 + 6 * nu), 1e-14);
  EXPECT_DOUBLE_EQ(deep.shear_area(2, nu), shear_area);

  auto solve = [&](int elements, BeamTheory theory, bool rotary) {
    StraightMember member = straight_member(kLength, elements, deep, material, End::pinned, End::pinned,
                                            theory, Vector3::UnitX(), Vector3::UnitZ(), nullptr, rotary);
    fix_everywhere(member, {Direction::ux, Direction::rx});
    return modes_of(assemble(member.model), 10);
  };
  const ModalBasis modes = solve(40, BeamTheory::timoshenko, true);
  const ModalBasis coarse = solve(20, BeamTheory::timoshenko, true);
  const ModalBasis bare_modes = solve(40, BeamTheory::euler_bernoulli, false);

  // The first 10 computed modes are the bending branch n = 1..5 only if the shear branch starts
  // above its 5th mode.
  ASSERT_GT(timoshenko_omega_squared(M_PI / kLength, deep, material, shear_area)[1],
            timoshenko_omega_squared(5 * M_PI / kLength, deep, material, shear_area)[0]);
  const double ei_rho_a = material.youngs_modulus * deep.second_moment_z() / (material.density * deep.area());
  for (int n = 1; n <= 5; ++n) {
    const double k = n * M_PI / kLength;
    const double expected = std::sqrt(timoshenko_omega_squared(k, deep, material, shear_area)[0]);
    const double euler_bernoulli = std::sqrt(ei_rho_a) * k * k;
    for (int twin = 0; twin < 2; ++twin) {
      const int mode = 2 * (n - 1) + twin;
      EXPECT_NEAR(modes.omega(mode) / expected, 1.0, 5e-3) << "mode " << n;
      // Shear and rotary inertia both soften: Timoshenko below Euler-Bernoulli, closed form and FE.
      EXPECT_LT(modes.omega(mode), euler_bernoulli);
      EXPECT_LT(modes.omega(mode), bare_modes.omega(mode));
    }
    const int mode = 2 * (n - 1);
    const double e40 = modes.omega(mode) / expected - 1, e20 = coarse.omega(mode) / expected - 1;
    const double order = std::log2(e20 / e40);
    EXPECT_GE(order, 1.8) << "mode " << n;
    EXPECT_LE(order, 2.2) << "mode " << n;
    const double extrapolated = (4 * modes.omega(mode) - coarse.omega(mode)) / 3;
    EXPECT_NEAR(extrapolated / expected, 1.0, 5e-4) << "mode " << n;
    std::cout << "[ measured ] Timoshenko SS mode " << n << " rel. error (40 el.) " << e40 << ", order "
              << order << ", extrapolated " << extrapolated / expected - 1
              << ", omega_T / omega_EB = " << expected / euler_bernoulli << "\n";
  }
}

// ---- 4. Axial bar and torsion shaft --------------------------------------------------------

// Fixed-free bar and shaft: omega_n = (2n - 1) pi / (2L) sqrt(E / rho) and sqrt(G / rho) (J = Iy + Iz
// for a circle, so G J / (rho (Iy + Iz)) = G / rho). All transverse DOFs and bending rotations are
// fixed, so only ux and rx remain; both are linear elements with consistent mass, whose discrete
// frequencies are exactly linear_element_ratio(kh) times the continuum ones (checked to 1e-9, the
// eigensolver's accuracy with a margin). Against the continuum the error is (kh)^2 / 24 (1 +
// (kh)^2 / 80 + ...): the tolerance is that leading term with the (kh)^4 / 1920 term doubled,
// i.e. |error - (kh)^2/24| <= (kh)^4 / 960 + 1e-9. With 50 elements kh <= 9 pi / 100 for n <= 5,
// an error of at most 0.34 %.
TEST(AxialTorsion, FixedFreeBarAndShaftMatchClosedForms) {
  const Material material = steel();
  const int elements = 50;
  StraightMember member = straight_member(kLength, elements, rod, material, End::clamped, End::free);
  fix_everywhere(member, {Direction::uy, Direction::uz, Direction::ry, Direction::rz});
  const System system = assemble(member.model);
  // Torsion (c = 3.1e3 m/s) is the lower family: 12 modes hold 5 axial and 7 torsion modes.
  const ModalBasis modes = modes_of(system, 12);
  std::vector<double> axial, torsion;
  for (int i = 0; i < modes.count(); ++i) {
    const double share = modal_mass_share(system, modes, i, static_cast<int>(Direction::ux));
    // M and K do not couple ux and rx here, and no two frequencies coincide: every mode is pure.
    EXPECT_TRUE(share > 1 - 1e-8 || share < 1e-8) << "mode " << i + 1 << " mixes axial and twist: " << share;
    (share > 0.5 ? axial : torsion).push_back(modes.omega(i));
  }
  ASSERT_GE(axial.size(), 5u);
  ASSERT_GE(torsion.size(), 5u);
  const double h = kLength / elements;
  for (int family = 0; family < 2; ++family) {
    const std::vector<double>& found = family == 0 ? axial : torsion;
    const double speed =
        std::sqrt((family == 0 ? material.youngs_modulus : material.shear_modulus) / material.density);
    for (int n = 1; n <= 5; ++n) {
      const double k = (2 * n - 1) * M_PI / (2 * kLength);
      const double exact = k * speed;
      const double error = found[n - 1] / exact - 1;
      const double kh = k * h;
      EXPECT_NEAR(found[n - 1] / (exact * linear_element_ratio(kh)), 1.0, 1e-9)
          << (family ? "torsion" : "axial") << " mode " << n;
      EXPECT_NEAR(error, kh * kh / 24, std::pow(kh, 4) / 960 + 1e-9)
          << (family ? "torsion" : "axial") << " mode " << n;
      std::cout << "[ measured ] " << (family ? "torsion" : "axial") << " mode " << n << " rel. error "
                << error << " (kh^2/24 = " << kh * kh / 24 << ", vs discrete "
                << found[n - 1] / (exact * linear_element_ratio(kh)) - 1 << ")\n";
    }
  }
}

// ---- 5. Truss bar ---------------------------------------------------------------------------

// The same fixed-free bar of Truss elements (consistent mass rho A L / 6 [2 1; 1 2] per direction):
// the same closed form, discrete dispersion and tolerance as the axial test above.
TEST(Truss, FixedFreeBarMatchesClosedForm) {
  const Material material = steel();
  const int elements = 50;
  Model model;
  const std::size_t sec = model.add_section(rod);
  const std::size_t mat = model.add_material(material);
  std::vector<std::size_t> nodes;
  for (int i = 0; i <= elements; ++i)
    nodes.push_back(model.add_node("n" + std::to_string(i), {kLength * i / elements, 0, 0}));
  for (int i = 0; i < elements; ++i)
    model.add_truss({"t" + std::to_string(i), {nodes[i], nodes[i + 1]}, sec, mat});
  model.fix(nodes[0]);
  for (std::size_t node : nodes)
    model.fix(node, {Direction::uy, Direction::uz, Direction::rx, Direction::ry, Direction::rz});
  const System system = assemble(model);
  ASSERT_EQ(system.size(), static_cast<std::size_t>(elements));
  const ModalBasis modes = modes_of(system, 5);
  const double speed = std::sqrt(material.youngs_modulus / material.density);
  for (int n = 1; n <= 5; ++n) {
    const double k = (2 * n - 1) * M_PI / (2 * kLength);
    const double kh = k * kLength / elements;
    const double error = modes.omega(n - 1) / (k * speed) - 1;
    EXPECT_NEAR(modes.omega(n - 1) / (k * speed * linear_element_ratio(kh)), 1.0, 1e-9) << "mode " << n;
    EXPECT_NEAR(error, kh * kh / 24, std::pow(kh, 4) / 960 + 1e-9) << "mode " << n;
    std::cout << "[ measured ] truss mode " << n << " rel. error " << error << " (kh^2/24 = " << kh * kh / 24
              << ")\n";
  }
}

// ---- 6. Rotation invariance ------------------------------------------------------------------

// A rigid rotation R of the whole model changes no frequency. The rotated member runs along
// d = (1, 2, -0.7)/|.| and its orientation vector is R (e_z + 0.7 e_x), which is not perpendicular
// to the axis (beam_frame's Gram-Schmidt must remove the axial part) and maps the local y axis to
// R e_z. A generic Timoshenko section with Iy != Iz and unequal shear areas makes every local axis
// matter. Tolerance 1e-9: the eigensolver's 1e-10 relative tolerance on omega^2 with a margin;
// rounding in the rotated matrices is ~1e-15.
TEST(Invariance, CantileverAlongArbitraryDirectionHasSameFrequencies) {
  const Section section = generic_section();
  const Vector3 d = Vector3(1, 2, -0.7).normalized();
  const Matrix3 rotation =
      (Eigen::AngleAxisd(0.4, d) * Eigen::Quaterniond::FromTwoVectors(Vector3::UnitX(), d))
          .toRotationMatrix();
  ASSERT_LT((rotation * Vector3::UnitX() - d).norm(), 1e-14);
  StraightMember along_x = straight_member(kLength, 20, section, steel(), End::clamped, End::free,
                                           BeamTheory::timoshenko, Vector3::UnitX(), Vector3::UnitZ());
  StraightMember rotated =
      straight_member(kLength, 20, section, steel(), End::clamped, End::free, BeamTheory::timoshenko, d,
                      rotation * (Vector3::UnitZ() + 0.7 * Vector3::UnitX()));
  const ModalBasis reference = modes_of(assemble(along_x.model), 10);
  const ModalBasis turned = modes_of(assemble(rotated.model), 10);
  double worst = 0;
  for (int i = 0; i < 10; ++i) {
    EXPECT_NEAR(turned.omega(i) / reference.omega(i), 1.0, 1e-9) << "mode " << i + 1;
    worst = std::max(worst, std::abs(turned.omega(i) / reference.omega(i) - 1));
  }
  std::cout << "[ measured ] rotation invariance worst rel. difference " << worst << "\n";
  // The section really is anisotropic: the first two modes (weak and strong plane) differ.
  EXPECT_GT(reference.omega(1) / reference.omega(0), 1.5);
}

// ---- 7. Free-free beam ----------------------------------------------------------------------

// A free-free beam has exactly six rigid-body modes (|omega^2| below the library's round-off
// threshold) and then the bending pair beta L = 4.730040745 (cos beta L cosh beta L = 1). 40 elements:
// beta h = 0.12, discretisation error ~1e-7, far inside 0.05 %.
//
// With rotary_inertia = false this fails (library issue, see the report): beam_local_mass then
// drops the twist inertia rho (Iy + Iz) as well, so every rx DOF is massless. The rigid twist of
// the free beam is then in the null space of both K and M (K - sigma M is singular for every
// sigma, and the shift-invert operator maps the twist to zero), so it is silently lost: five zero
// modes are found, not six, and the bending pair appears as modes 6-7 instead of 7-8. The
// diagnostic below names the massless DOFs (docs/formulation.md sec. 10: "Spectra assumes M
// positive definite (every free DOF carries mass)").
void expect_free_free(bool rotary_inertia, double diameter) {
  const Section section = Section::circular_rod("slender", diameter);
  const Material material = steel();
  StraightMember member =
      straight_member(kLength, 40, section, material, End::free, End::free, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), nullptr, rotary_inertia);
  const System system = assemble(member.model);
  std::vector<std::string> massless;
  for (std::size_t j = 0; j < system.size(); ++j)
    if (system.mass.free.coeff(static_cast<long>(j), static_cast<long>(j)) == 0.0)
      massless.push_back(system.dofs.label(j));
  EXPECT_TRUE(massless.empty()) << massless.size() << " free DOFs have no mass, e.g. " << massless.front();
  ModalBasis modes;
  ASSERT_NO_THROW(modes = modes_of(system, 10));
  const double zero = default_zero_eigenvalue(system);
  int zeros = 0;
  for (int i = 0; i < modes.count(); ++i)
    if (std::abs(modes.eigenvalues[i]) < zero)
      ++zeros;
  EXPECT_EQ(zeros, 6) << "omega^2 = " << modes.eigenvalues.transpose() << ", zero threshold " << zero;
  const double beta = beam_root(4.73, 1);
  EXPECT_NEAR(beta, 4.730040745, 1e-9);
  const double expected = euler_bernoulli_omega(beta, kLength, section, material);
  for (int i = 6; i < 8; ++i) {
    EXPECT_NEAR(modes.omega(i) / expected, 1.0, 5e-4) << "mode " << i + 1;
    std::cout << "[ measured ] free-free (rotary " << rotary_inertia << ") mode " << i + 1 << " rel. error "
              << modes.omega(i) / expected - 1 << "\n";
  }
}

TEST(FreeFree, SixRigidModesThenFirstBendingPair) {
  expect_free_free(false, 0.01);
}

// The same with rotary inertia: L/d = 200, so the Rayleigh correction of this mode,
// about (I/A) (beta/L)^2 ~ 4e-5, stays well inside 0.05 % too.
TEST(FreeFree, SixRigidModesThenFirstBendingPairWithRotaryInertia) {
  expect_free_free(true, 0.005);
}

// A rigid motion of a free structure stores no energy: K11 R = 0 for the assembled stiffness of a
// bent 3D frame of arbitrarily oriented Timoshenko beams (R = rigid_influence). The products are
// sums of terms of size |K| |R| that cancel; 1e-9 of that bounds rounding (~1e-15) with a margin.
TEST(FreeFree, RigidMotionsOfAnAssembledFrameStoreNoEnergy) {
  Model model;
  const std::size_t sec = model.add_section(generic_section());
  const std::size_t mat = model.add_material(steel());
  const std::vector<Vector3> points = {
      {0, 0, 0}, {0.3, 0.1, -0.2}, {0.5, 0.4, 0.1}, {0.4, 0.9, 0.3}, {0.1, 1.1, 0.6}};
  for (std::size_t i = 0; i < points.size(); ++i)
    model.add_node("p" + std::to_string(i), points[i]);
  for (std::size_t i = 0; i + 1 < points.size(); ++i)
    model.add_beam({"b" + std::to_string(i),
                    {i, i + 1},
                    sec,
                    mat,
                    Vector3(0.2, -0.5, 1.0),
                    BeamTheory::timoshenko,
                    true});
  const System system = assemble(model);
  const Eigen::MatrixXd kr = system.stiffness.free * system.rigid_influence;
  const double scale = Eigen::MatrixXd(system.stiffness.free).norm() * system.rigid_influence.norm();
  EXPECT_LT(kr.norm(), 1e-9 * scale);
  std::cout << "[ measured ] |K R| / (|K| |R|) = " << kr.norm() / scale << "\n";
}

// ---- 8. Rigid body on bushings --------------------------------------------------------------

// Deterministic numbers in [-1, 1] (mt19937 is fully specified by the standard).
class Numbers {
 public:
  double next() { return 2.0 * static_cast<double>(engine_()) / 4294967295.0 - 1.0; }
  Vector3 vector() {
    const double x = next(), y = next(), z = next();
    return {x, y, z};
  }

 private:
  std::mt19937 engine_{20240611u};
};

// The quadratic form 1/2 q^T A q of `energy` by polarisation: A_ij = E(e_i + e_j) - E(e_i) - E(e_j).
// Exact (to rounding) for a quadratic energy.
Matrix6 hessian_of_quadratic(const std::function<double(const Vector6&)>& energy) {
  Matrix6 a;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const Vector6 ei = Vector6::Unit(i), ej = Vector6::Unit(j);
      a(i, j) = energy(ei + ej) - energy(ei) - energy(ej);
    }
  return a;
}

// One node carries a rigid body (mass, full inertia tensor about the centre of mass, offset centre
// of mass) held by three bushings (full 6x6 stiffness, rotated frames, acting at points away from
// every node; one with the body as its first node) to fixed ground nodes. The reference is the
// 6x6 generalised eigenproblem of the energies written directly, for q = [u; theta] of the node:
//   T = 1/2 m |u' + theta' x c|^2 + 1/2 theta'^T I_c theta',
//   V = sum 1/2 d_i^T K_i d_i,  d_i = [Q_i^T (u + theta x (p_i - x_node)); Q_i^T theta]
// (the ground side does not move). The library gives 5 modes at most for 6 free DOFs (nev < n), so
// the lowest five (shift below) and the highest five (shift above the spectrum) are compared.
// Tolerance 1e-9: the eigensolver's 1e-10 relative tolerance with a margin; the 6x6 reference
// is exact to ~1e-15.
TEST(RigidBody, OnBushingsMatchesSixBySixEigenproblem) {
  Numbers numbers;
  Model model;
  const Vector3 x_node(0.1, -0.2, 0.3);
  const std::size_t body_node = model.add_node("body", x_node);
  RigidBody body;
  body.name = "body";
  body.node = body_node;
  body.mass = 2.5;
  const Matrix3 principal_axes = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  body.inertia = principal_axes * Vector3(0.03, 0.05, 0.08).asDiagonal() * principal_axes.transpose();
  body.inertia = (0.5 * (body.inertia + body.inertia.transpose())).eval();
  body.center_of_mass = Vector3(0.05, -0.03, 0.08);
  ASSERT_GT(std::abs(body.inertia(0, 1)), 1e-3);  // really non-diagonal
  model.add_rigid_body(body);

  struct Spring {
    Matrix6 stiffness;
    Matrix3 frame;
    Vector3 location;
    bool body_first;
  };
  std::vector<Spring> springs;
  const Vector6 scale = (Vector6() << 300, 300, 300, 10, 10, 10).finished();
  for (int i = 0; i < 3; ++i) {
    Spring s;
    Matrix6 b;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        b(r, c) = numbers.next();
    s.stiffness = scale.asDiagonal() * (b * b.transpose() + 0.5 * Matrix6::Identity()) * scale.asDiagonal();
    s.stiffness = (0.5 * (s.stiffness + s.stiffness.transpose())).eval();
    s.frame = Eigen::AngleAxisd(0.5 + i, numbers.vector().normalized()).toRotationMatrix();
    s.location = x_node + 0.3 * numbers.vector();
    s.body_first = i == 1;
    springs.push_back(s);
    const std::size_t ground = model.add_node("ground" + std::to_string(i), x_node + numbers.vector());
    model.fix(ground);
    Bushing bushing;
    bushing.name = "mount" + std::to_string(i);
    bushing.nodes = s.body_first ? std::array<std::size_t, 2>{body_node, ground}
                                 : std::array<std::size_t, 2>{ground, body_node};
    bushing.stiffness = s.stiffness;
    bushing.frame = s.frame;
    bushing.location = s.location;
    model.add_bushing(bushing);
  }

  const auto kinetic = [&](const Vector6& rate) {
    const Vector3 u = rate.head<3>(), theta = rate.tail<3>();
    const Vector3 v_c = u + theta.cross(body.center_of_mass);
    return 0.5 * body.mass * v_c.dot(v_c) + 0.5 * theta.dot(body.inertia * theta);
  };
  const auto potential = [&](const Vector6& q) {
    const Vector3 u = q.head<3>(), theta = q.tail<3>();
    double v = 0;
    for (const Spring& s : springs) {
      const double sign = s.body_first ? -1.0 : 1.0;  // relative motion of nodes[1] w.r.t. nodes[0]
      Vector6 d;
      d.head<3>() = sign * s.frame.transpose() * (u + theta.cross(s.location - x_node));
      d.tail<3>() = sign * s.frame.transpose() * theta;
      v += 0.5 * d.dot(s.stiffness * d);
    }
    return v;
  };
  const Matrix6 m = hessian_of_quadratic(kinetic), k = hessian_of_quadratic(potential);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix6> reference(k, m);
  ASSERT_EQ(reference.info(), Eigen::Success);
  const Vector6 expected = reference.eigenvalues().cwiseSqrt();

  const System system = assemble(model);
  ASSERT_EQ(system.size(), 6u);
  const ModalBasis low = modes_of(system, 5, -1.0);
  const ModalBasis high = modes_of(system, 5, 2.0 * reference.eigenvalues()[5]);
  double worst = 0;
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(low.omega(i) / expected[i], 1.0, 1e-9) << "mode " << i + 1;
    EXPECT_NEAR(high.omega(i) / expected[i + 1], 1.0, 1e-9) << "mode " << i + 2;
    worst = std::max(
        {worst, std::abs(low.omega(i) / expected[i] - 1), std::abs(high.omega(i) / expected[i + 1] - 1)});
  }
  std::cout << "[ measured ] rigid body on bushings: omega " << expected.transpose()
            << " rad/s, worst rel. error " << worst << "\n";
  // The six frequencies are distinct (a real test of the coupling, not a repeated value).
  for (int i = 0; i < 5; ++i)
    EXPECT_GT(expected[i + 1] / expected[i], 1.01);
}

// ---- 9. Lumped mass on a light cantilever ---------------------------------------------------

// A tip mass m on a cantilever (EB, no rotary inertia) whose own mass is m_b = 1e-4 m. Hermite
// elements represent the static deflection (a cubic) exactly, so the stiffness 3EI/L^3 has no
// discretisation error; the beam's mass adds, to first order (Rayleigh, static shape),
// 33/140 m_b to the tip mass, lowering omega by 33/280 * 1e-4 = 1.18e-5 below sqrt(3EI/(m L^3)).
// Tolerances: against the massless-beam formula 1.3e-5 (that bound plus 10 %) and the FE must lie
// below it; against the Rayleigh-corrected formula 1e-8 (the neglected term is second order in
// m_b/m, ~1e-8 or less, plus the solver's 5e-11).
TEST(LumpedMass, TipMassOnLightCantilever) {
  const Material heavy = steel();
  const double tip_mass = 0.5, mass_ratio = 1e-4;
  const double density = mass_ratio * tip_mass / (rod.area() * kLength);
  const Material light{"light", heavy.youngs_modulus, heavy.shear_modulus, density};
  StraightMember member =
      straight_member(kLength, 10, rod, light, End::clamped, End::free, BeamTheory::euler_bernoulli,
                      Vector3::UnitX(), Vector3::UnitZ(), nullptr, false);
  RigidBody mass;
  mass.name = "tip";
  mass.node = member.nodes.back();
  mass.mass = tip_mass;
  member.model.add_rigid_body(mass);
  const ModalBasis modes = modes_of(assemble(member.model), 4);
  const double ei = light.youngs_modulus * rod.second_moment_z(), l3 = std::pow(kLength, 3);
  const double massless = std::sqrt(3 * ei / (tip_mass * l3));
  const double corrected = std::sqrt(3 * ei / ((tip_mass + 33.0 / 140.0 * mass_ratio * tip_mass) * l3));
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(modes.omega(i) / massless, 1.0, 1.3e-5);
    EXPECT_LT(modes.omega(i), massless);
    EXPECT_NEAR(modes.omega(i) / corrected, 1.0, 1e-8);
  }
  std::cout << "[ measured ] tip mass: vs massless " << modes.omega(0) / massless - 1
            << ", vs Rayleigh-corrected " << modes.omega(0) / corrected - 1 << "\n";
}

// ---- 10. Orthogonality ----------------------------------------------------------------------

// V^T M V = I and V^T K V = diag(omega^2) for a Timoshenko cantilever whose modes come in exactly
// degenerate pairs (a round rod), the hardest case for orthogonality. The library normalises
// explicitly, so the diagonal of V^T M V is 1 to rounding and the off-diagonal terms are the
// M-orthogonality of the Lanczos basis (~1e-15); 1e-10 as the issue asks. V^T K V is compared
// entry by entry relative to the larger omega^2 of the two modes: a Ritz pair with relative
// residual eta <= 1e-10 (the solver's tolerance) gives errors of order eta omega^2 off the diagonal
// and eta^2 omega^2 on it, so 1e-9 bounds both with a margin of 10.
TEST(Orthogonality, ModesAreMassNormalisedAndStiffnessOrthogonal) {
  StraightMember member =
      straight_member(kLength, 20, rod, steel(), End::clamped, End::free, BeamTheory::timoshenko);
  const System system = assemble(member.model);
  const ModalBasis modes = modes_of(system, 10);
  const Eigen::MatrixXd& v = modes.shapes;
  const Eigen::MatrixXd vmv = v.transpose() * (system.mass.free * v);
  const Eigen::MatrixXd vkv = v.transpose() * (system.stiffness.free * v);
  double worst_m = 0, worst_k = 0;
  for (int i = 0; i < modes.count(); ++i)
    for (int j = 0; j < modes.count(); ++j) {
      EXPECT_NEAR(vmv(i, j), i == j ? 1.0 : 0.0, 1e-10) << i << "," << j;
      const double scale = std::max(modes.eigenvalues[i], modes.eigenvalues[j]);
      const double k_error = std::abs(vkv(i, j) - (i == j ? modes.eigenvalues[i] : 0.0)) / scale;
      EXPECT_LT(k_error, 1e-9) << i << "," << j;
      worst_m = std::max(worst_m, std::abs(vmv(i, j) - (i == j ? 1.0 : 0.0)));
      worst_k = std::max(worst_k, k_error);
    }
  std::cout << "[ measured ] |V^T M V - I|max = " << worst_m << ", |V^T K V - diag|/omega^2 max = " << worst_k
            << "\n";
}

// ---- 11. Element matrices --------------------------------------------------------------------

BeamProperties element_properties(BeamTheory theory, bool rotary_inertia) {
  BeamProperties p;
  p.length = 0.7;
  p.youngs_modulus = 200e9;
  p.shear_modulus = 77e9;
  p.density = 7800;
  p.area = 3e-4;
  p.second_moment_y = 2e-8;
  p.second_moment_z = 5e-8;
  p.torsion_constant = 4e-8;
  // Shear areas small enough that phi_y = 0.15 and phi_z = 0.04 are far from zero.
  p.shear_area_y = 12 * p.youngs_modulus * p.second_moment_z / (p.shear_modulus * 0.15 * p.length * p.length);
  p.shear_area_z = 12 * p.youngs_modulus * p.second_moment_y / (p.shear_modulus * 0.04 * p.length * p.length);
  p.theory = theory;
  p.rotary_inertia = rotary_inertia;
  return p;
}

// The quadrature (5-point Gauss, exact for these degree <= 6 integrands) must reproduce the
// closed forms to rounding: 1e-12 of each entry's DOF scale (scaled_difference) leaves a margin
// of ~1e3 over the 16-digit Gauss points and the summation.
TEST(Elements, TimoshenkoStiffnessIsPrzemieniecki) {
  const BeamProperties p = element_properties(BeamTheory::timoshenko, true);
  const Matrix12 k = beam_local_stiffness(p);
  const double error = scaled_difference(k, przemieniecki_stiffness(p));
  EXPECT_LT(error, 1e-12);
  EXPECT_LT(scaled_difference(Matrix12(k.transpose()), k), 1e-15);
  // Euler-Bernoulli: the same with phi = 0 (shear areas ignored).
  BeamProperties eb = p;
  eb.theory = BeamTheory::euler_bernoulli;
  BeamProperties rigid_shear = p;
  rigid_shear.shear_area_y = rigid_shear.shear_area_z = 1e300;  // phi -> 0 in the closed form
  const double eb_error = scaled_difference(beam_local_stiffness(eb), przemieniecki_stiffness(rigid_shear));
  EXPECT_LT(eb_error, 1e-12);
  std::cout << "[ measured ] stiffness vs Przemieniecki: Timoshenko " << error << ", EB " << eb_error << "\n";
}

TEST(Elements, HermiteMassIsClassicConsistentMass) {
  for (bool rotary : {false, true}) {
    const BeamProperties p = element_properties(BeamTheory::euler_bernoulli, rotary);
    const Matrix12 m = beam_local_mass(p);
    const double error = scaled_difference(m, classic_consistent_mass(p));
    EXPECT_LT(error, 1e-12) << "rotary inertia " << rotary;
    EXPECT_LT(scaled_difference(Matrix12(m.transpose()), m), 1e-15);
    std::cout << "[ measured ] mass vs classic (rotary " << rotary << "): " << error << "\n";
  }
  // Timoshenko mass (phi > 0) is at least symmetric and positive definite.
  const Matrix12 mt = beam_local_mass(element_properties(BeamTheory::timoshenko, true));
  EXPECT_LT(scaled_difference(Matrix12(mt.transpose()), mt), 1e-15);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix12>(mt).eigenvalues().minCoeff(), 0);
}

// Rigid motions of an arbitrarily oriented element (three translations, three small rotations
// about the origin: u_i = theta x x_i, theta_i = theta) give no force, |K q| <= 1e-9 |K| |q|
// (rounding is ~1e-16; the IIE represents a rigid rotation exactly).
TEST(Elements, RigidMotionsProduceNoForce) {
  const Vector3 a(0.3, -0.2, 0.5);
  const Vector3 b = a + 0.7 * Vector3(1, -2, 0.5).normalized();
  const Matrix3 lambda = beam_frame(a, b, Vector3(0.4, 0.3, 1.0), "arbitrary");
  EXPECT_LT((lambda * lambda.transpose() - Matrix3::Identity()).norm(), 1e-14);
  for (BeamTheory theory : {BeamTheory::euler_bernoulli, BeamTheory::timoshenko}) {
    const Matrix12 k = rotate_to_global(beam_local_stiffness(element_properties(theory, true)), lambda);
    double worst = 0;
    for (int d = 0; d < 6; ++d) {
      Vector12 q = Vector12::Zero();
      const Vector3 e = Vector3::Unit(d % 3);
      if (d < 3) {
        q.segment<3>(0) = q.segment<3>(6) = e;
      } else {
        q.segment<3>(0) = e.cross(a);
        q.segment<3>(3) = e;
        q.segment<3>(6) = e.cross(b);
        q.segment<3>(9) = e;
      }
      const double relative = (k * q).norm() / (k.norm() * q.norm());
      EXPECT_LT(relative, 1e-9) << "rigid motion " << d;
      worst = std::max(worst, relative);
    }
    std::cout << "[ measured ] rigid-motion force / (|K||q|): " << worst << "\n";
  }
}

// ---- 12. Mechanisms --------------------------------------------------------------------------

// A node hung from a cantilever's tip by one truss has no rotational stiffness at all: assembly
// must refuse it and name those rotations (and nothing of any other node).
TEST(Mechanism, NodeHeldOnlyByATrussIsNamedAtAssembly) {
  StraightMember member = straight_member(kLength, 5, rod, steel(), End::clamped, End::free);
  const std::size_t hanger = member.model.add_node("hanger", {1.3, 0.4, -0.5});
  member.model.add_truss({"hang", {member.nodes.back(), hanger}, 0, 0});
  try {
    assemble(member.model);
    FAIL() << "assemble accepted a node whose rotations have no stiffness";
  } catch (const MechanismError& e) {
    std::cout << "[ measured ] " << e.what() << "\n";
    const std::set<std::string> named = as_set(e.free_dofs());
    for (const char* dof : {"hanger.rx", "hanger.ry", "hanger.rz"})
      EXPECT_TRUE(named.count(dof)) << dof << " in " << e.what();
    for (const std::string& dof : named)
      EXPECT_EQ(dof.rfind("hanger.", 0), 0u) << dof;
    EXPECT_NE(std::string(e.what()).find("'hanger'"), std::string::npos) << e.what();
  }
}

// Two rod segments along x joined at coincident nodes "a" and "b" by a bushing that is stiff in
// everything but one rotation. Its frame's local z axis is the global x axis, so the zero is the
// relative twist: segment 2 can turn rigidly about the x axis. Assembly sees stiffness on every
// DOF (the beams twist), so the eigensolution must find the zero mode.
Model hinged_rods(bool clamped) {
  Model model;
  const std::size_t sec = model.add_section(rod);
  const std::size_t mat = model.add_material(steel());
  std::vector<std::size_t> first, second;
  for (int i = 0; i <= 4; ++i)
    first.push_back(model.add_node(i == 4 ? "a" : "p" + std::to_string(i), {0.125 * i, 0, 0}));
  for (int i = 0; i <= 4; ++i)
    second.push_back(model.add_node(i == 0 ? "b" : "q" + std::to_string(i), {0.5 + 0.125 * i, 0, 0}));
  for (int i = 0; i < 4; ++i) {
    model.add_beam({"s1e" + std::to_string(i), {first[i], first[i + 1]}, sec, mat, Vector3::UnitZ()});
    model.add_beam({"s2e" + std::to_string(i), {second[i], second[i + 1]}, sec, mat, Vector3::UnitZ()});
  }
  Bushing hinge;
  hinge.name = "hinge";
  hinge.nodes = {first.back(), second.front()};
  hinge.stiffness = (Vector6() << 1e7, 2e7, 3e7, 1e4, 2e4, 0).finished().asDiagonal();
  hinge.frame.col(0) = Vector3::UnitY();
  hinge.frame.col(1) = Vector3::UnitZ();
  hinge.frame.col(2) = Vector3::UnitX();
  model.add_bushing(hinge);
  if (clamped)
    model.fix(first.front());
  return model;
}

TEST(Mechanism, ZeroFrequencyModeOfSupportedModelNamesTheMovingNodes) {
  const Model model = hinged_rods(true);
  System system = [&] {
    try {
      return assemble(model);
    } catch (const MechanismError& e) {
      ADD_FAILURE() << "assembly should not see this mechanism: " << e.what();
      throw;
    }
  }();
  try {
    modes_of(system, 10);
    FAIL() << "undamped_modes accepted a supported model with a zero-frequency mode";
  } catch (const MechanismError& e) {
    std::cout << "[ measured ] " << e.what() << "\n";
    const std::set<std::string> expected = {"b.rx", "q1.rx", "q2.rx", "q3.rx", "q4.rx"};
    EXPECT_EQ(as_set(e.free_dofs()), expected) << e.what();
    EXPECT_NE(std::string(e.what()).find("supported model"), std::string::npos) << e.what();
  }
}

// The same pair of rods without support: six rigid-body modes plus the relative twist, one zero
// mode too many. After removing the rigid part the remaining motion is the two segments twisting
// against each other, so the twist of every node is named and nothing else.
TEST(Mechanism, SeventhZeroModeOfFreeModelIsReported) {
  const System system = assemble(hinged_rods(false));
  try {
    modes_of(system, 10);
    FAIL() << "undamped_modes accepted a free model with seven zero-frequency modes";
  } catch (const MechanismError& e) {
    std::cout << "[ measured ] " << e.what() << "\n";
    std::set<std::string> expected;
    for (const char* node : {"p0", "p1", "p2", "p3", "a", "b", "q1", "q2", "q3", "q4"})
      expected.insert(std::string(node) + ".rx");
    EXPECT_EQ(as_set(e.free_dofs()), expected) << e.what();
    EXPECT_NE(std::string(e.what()).find("7 zero-frequency modes in a free model"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cmfm::test
