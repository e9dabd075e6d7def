// Verification of the DOF map, rigid links, casing partitions, damping, exact symmetry and the
// MatrixMarket export (docs/formulation.md, sections 6, 7 and 9).
//
// The partitions are checked against matrices built independently in the test: the same model
// assembled without any constraint (every node independent) gives the full M and K, and the test
// forms T and R0 of u_full = T q + R0 x0 from the node positions alone, so that
// A11 = T^T A T, A12 = T^T A R0 and A22 = R0^T A R0 can be compared with the assembly.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <unsupported/Eigen/SparseExtra>
#include <vector>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;

// [v]x of the test's own, so that no transfer matrix comes from the library.
Matrix3 skew(const Vector3& v) {
  Matrix3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Motion at `to` of a rigid motion given at `from`: u_to = u_from + theta x (to - from).
Matrix6 rigid(const Vector3& from, const Vector3& to) {
  Matrix6 g = Matrix6::Identity();
  g.topRightCorner<3, 3>() = -skew(to - from);
  return g;
}

MatrixXd dense(const SparseMatrix& a) {
  return MatrixXd(a);
}

// A number for RecordProperty (std::to_string would print 1e-14 as 0.000000).
std::string sci(double value) {
  std::ostringstream out;
  out.precision(3);
  out << std::scientific << value;
  return out.str();
}

double relative(const MatrixXd& a, const MatrixXd& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale == 0.0 ? 0.0 : (a - b).norm() / scale;
}

std::map<std::string, long> label_index(const DofMap& dofs) {
  std::map<std::string, long> out;
  for (std::size_t i = 0; i < dofs.size(); ++i)
    out[dofs.label(i)] = static_cast<long>(i);
  return out;
}

Matrix6 spd6(double translation, double rotation, unsigned seed) {
  // A full symmetric positive definite 6x6 with the given diagonal scales.
  std::srand(seed);
  Matrix6 a = Matrix6::Random();
  Eigen::Matrix<double, 6, 1> scale;
  scale << translation, translation, translation, rotation, rotation, rotation;
  scale = scale.cwiseSqrt();
  Matrix6 m = scale.asDiagonal() * (0.3 * a * a.transpose() + Matrix6::Identity()) * scale.asDiagonal();
  return 0.5 * (m + m.transpose());
}

// ---- A model with every node kind -----------------------------------------------------------
//
//   a (fixed)  -- e1 -- b -- e2 -- c (uz, rx fixed) -- e3 -- k (casing)
//                       |  \__ s1 (slave of b) -- e5 -- c
//                       |      \__ s2 (slave of s1, i.e. of b) -- e4 -- d -- bushing -- ks
//                       +-- truss -- d                                 ks: slave of k (casing)
//   u: unused. Rigid bodies on s2 (a slave) and ks (a casing node).
//
// constrained = false gives the same elements with no support, link or casing: the reference.
struct Mixed {
  Model model;
  Vector3 reference{0.1, 0.2, 0.3};
};

Mixed mixed_model(bool constrained, double alpha = 0.0, double beta = 0.0, bool bushing_damping = false) {
  Mixed out;
  Model& m = out.model;
  const std::size_t mat = m.add_material(steel());
  const std::size_t rod = m.add_section(Section::circular_rod("rod", 8e-3));
  const std::size_t wire = m.add_section(Section::generic("wire", 2e-6, 1e-13, 1e-13, 2e-13));
  const std::size_t a = m.add_node("a", {0, 0, 0});
  const std::size_t b = m.add_node("b", {0.4, 0, 0});
  const std::size_t c = m.add_node("c", {0.8, 0, 0});
  const std::size_t s1 = m.add_node("s1", {0.4, 0.1, 0});
  const std::size_t s2 = m.add_node("s2", {0.45, 0.1, 0.2});
  const std::size_t k = m.add_node("k", {1.2, 0, 0});
  const std::size_t ks = m.add_node("ks", {1.2, 0.3, 0.1});
  m.add_node("u", {5, 5, 5});
  const std::size_t d = m.add_node("d", {0.8, 0.2, 0.1});
  m.add_beam({"e1", {a, b}, rod, mat, Vector3::UnitZ()});
  m.add_beam({"e2", {b, c}, rod, mat, Vector3::UnitZ(), BeamTheory::timoshenko});
  m.add_beam({"e3", {c, k}, rod, mat, Vector3::UnitY()});
  m.add_beam({"e4", {s2, d}, rod, mat, Vector3::UnitZ()});
  m.add_beam({"e5", {s1, c}, rod, mat, Vector3(0.2, 0.3, 1.0)});
  m.add_truss({"brace", {b, d}, wire, mat});
  Bushing mount;
  mount.name = "mount";
  mount.nodes = {d, ks};
  mount.stiffness = spd6(2e5, 50, 1);
  if (bushing_damping)
    mount.damping = spd6(20, 5e-3, 2);
  mount.frame = Eigen::AngleAxisd(0.4, Vector3(1, -2, 0.5).normalized()).toRotationMatrix();
  mount.location = Vector3(1.0, 0.25, 0.1);
  m.add_bushing(mount);
  Matrix3 inertia = Vector3(2e-6, 3e-6, 4e-6).asDiagonal();
  m.add_rigid_body({"coil", s2, 0.03, inertia, Vector3(0.01, -0.02, 0.005)});
  m.add_rigid_body({"magnet", ks, 0.05, inertia, Vector3(0, 0.01, 0)});
  m.set_casing_reference(out.reference);
  if (alpha != 0.0 || beta != 0.0)
    m.set_rayleigh_damping(alpha, beta);
  if (constrained) {
    m.fix("a");
    m.fix(c, {Direction::uz, Direction::rx});
    m.add_rigid_link({"L1", b, s1});
    m.add_rigid_link({"L2", s1, s2});
    m.add_rigid_link({"L3", k, ks});
    m.attach_to_casing(k);
  }
  return out;
}

TEST(ConstraintsDofMap, KindsSizesLabelsAndNumbering) {
  const Mixed mixed = mixed_model(true);
  const Model& model = mixed.model;
  const DofMap dofs(model);
  using Kind = DofMap::NodeKind;
  const auto node = [&](const char* name) { return model.node_index(name); };

  EXPECT_EQ(dofs.kind(node("a")), Kind::independent);
  EXPECT_EQ(dofs.kind(node("b")), Kind::independent);
  EXPECT_EQ(dofs.kind(node("c")), Kind::independent);
  EXPECT_EQ(dofs.kind(node("d")), Kind::independent);
  EXPECT_EQ(dofs.kind(node("s1")), Kind::slave);
  EXPECT_EQ(dofs.kind(node("s2")), Kind::slave);
  EXPECT_EQ(dofs.kind(node("k")), Kind::casing);
  EXPECT_EQ(dofs.kind(node("ks")), Kind::casing);  // a slave of a casing node moves with the casing
  EXPECT_EQ(dofs.kind(node("u")), Kind::unused);
  EXPECT_EQ(dofs.master(node("s1")), node("b"));
  EXPECT_EQ(dofs.master(node("s2")), node("b"));  // the chain s2 -> s1 -> b is composed
  EXPECT_EQ(dofs.master(node("b")), node("b"));
  EXPECT_TRUE(dofs.grounded());

  // Free DOFs, node by node in node order: a none, b six, c four (uz, rx fixed), d six.
  const std::vector<std::string> expected = {"b.ux", "b.uy", "b.uz", "b.rx", "b.ry", "b.rz", "c.ux", "c.uy",
                                             "c.ry", "c.rz", "d.ux", "d.uy", "d.uz", "d.rx", "d.ry", "d.rz"};
  ASSERT_EQ(dofs.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(dofs.label(i), expected[i]);
    EXPECT_EQ(model.nodes()[dofs.node_of(i)].name + "." + direction_name(dofs.direction_of(i)), expected[i]);
    EXPECT_EQ(dofs.free_dof(dofs.node_of(i), dofs.direction_of(i)), static_cast<long>(i));
  }
  const long c_expected[6] = {6, 7, -1, -1, 8, 9};
  for (int dir = 0; dir < 6; ++dir) {
    EXPECT_EQ(dofs.free_dof(node("a"), dir), -1);
    EXPECT_EQ(dofs.free_dof(node("b"), dir), dir);
    EXPECT_EQ(dofs.free_dof(node("c"), dir), c_expected[dir]);
    EXPECT_EQ(dofs.free_dof(node("d"), dir), 10 + dir);
    for (const char* none : {"s1", "s2", "k", "ks", "u"})
      EXPECT_EQ(dofs.free_dof(node(none), dir), -1) << none;
  }

  // Transfers: slaves from their root, casing nodes from the casing reference point.
  const auto& x = [&](const char* name) { return model.nodes()[node(name)].position; };
  EXPECT_LT((dofs.transfer(node("s1")) - rigid(x("b"), x("s1"))).norm(), 1e-15);
  EXPECT_LT((dofs.transfer(node("s2")) - rigid(x("b"), x("s2"))).norm(), 1e-15);
  EXPECT_LT((dofs.transfer(node("k")) - rigid(mixed.reference, x("k"))).norm(), 1e-15);
  EXPECT_LT((dofs.transfer(node("ks")) - rigid(mixed.reference, x("ks"))).norm(), 1e-15);
  EXPECT_TRUE(dofs.transfer(node("b")).isIdentity(0.0));
  EXPECT_TRUE(dofs.transfer(node("d")).isIdentity(0.0));

  EXPECT_EQ(dofs.describe({0, 1, 6, 9}), "'b' (ux,uy), 'c' (ux,rz)");
  EXPECT_EQ(dofs.describe({15, 2}), "'b' (uz), 'd' (rz)");

  const System system = assemble(model);
  EXPECT_EQ(system.size(), 16u);
  for (const PartitionedMatrix* a : {&system.mass, &system.stiffness, &system.damping, &system.coriolis}) {
    EXPECT_EQ(a->free.rows(), 16);
    EXPECT_EQ(a->free.cols(), 16);
    EXPECT_EQ(a->casing.rows(), 16);
    EXPECT_EQ(a->casing.cols(), 6);
  }
  EXPECT_EQ(system.rigid_influence.rows(), 16);
}

TEST(ConstraintsDofMap, GroundedOnlyWithSupportOrCasing) {
  EXPECT_FALSE(DofMap(mixed_model(false).model).grounded());
  Mixed casing_only = mixed_model(false);
  casing_only.model.attach_to_casing(casing_only.model.node_index("k"));
  EXPECT_TRUE(DofMap(casing_only.model).grounded());
  Mixed one_support = mixed_model(false);
  one_support.model.fix("d", {Direction::rz});
  EXPECT_TRUE(DofMap(one_support.model).grounded());
  // A support of an unused node grounds nothing.
  Mixed unused = mixed_model(false);
  unused.model.fix("u");
  EXPECT_FALSE(DofMap(unused.model).grounded());
}

// T (reference DOFs x free DOFs) and R0 (reference DOFs x 6) of the mixed model, from positions.
struct Transformation {
  MatrixXd t, r0;
};

Transformation mixed_transformation(const Model& reference_model, const DofMap& reference,
                                    const DofMap& constrained, const Vector3& casing_reference) {
  const auto free = label_index(constrained);
  const std::map<std::string, std::string> root = {{"s1", "b"}, {"s2", "b"}};
  const std::map<std::string, bool> casing = {{"k", true}, {"ks", true}};
  Transformation out{
      MatrixXd::Zero(static_cast<long>(reference.size()), static_cast<long>(constrained.size())),
      MatrixXd::Zero(static_cast<long>(reference.size()), 6)};
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const Node& node = reference_model.nodes()[reference.node_of(i)];
    const int dir = reference.direction_of(i);
    const long row = static_cast<long>(i);
    if (casing.count(node.name)) {
      out.r0.row(row) = rigid(casing_reference, node.position).row(dir);
    } else if (root.count(node.name)) {
      const std::string& master = root.at(node.name);
      const Matrix6 g =
          rigid(reference_model.nodes()[reference_model.node_index(master)].position, node.position);
      for (int k = 0; k < 6; ++k) {
        const auto it = free.find(master + "." + direction_name(k));
        if (it != free.end())
          out.t(row, it->second) = g(dir, k);
      }
    } else {
      const auto it = free.find(reference.label(i));
      if (it != free.end())
        out.t(row, it->second) = 1.0;  // else: a fixed DOF, a zero row
    }
  }
  return out;
}

// Eq. (2.1) partitions: A11 = T^T A T, A12 = T^T A R0, A22 = R0^T A R0 for M, K and D, with
// supports, a rigid-link chain, a casing node and a slave of a casing node.
TEST(ConstraintsDofMap, PartitionsEqualTheTransformedUnconstrainedMatrices) {
  const double alpha = 2.5, beta = 3e-5;
  const Mixed constrained = mixed_model(true, alpha, beta, true);
  const Mixed unconstrained = mixed_model(false, alpha, beta, true);
  const System system = assemble(constrained.model);
  const System full = assemble(unconstrained.model);
  ASSERT_EQ(full.size(), 48u);  // eight used nodes, nothing eliminated
  ASSERT_FALSE(full.dofs.grounded());
  const Transformation tr =
      mixed_transformation(unconstrained.model, full.dofs, system.dofs, constrained.reference);

  const std::pair<const char*, std::pair<const PartitionedMatrix*, const PartitionedMatrix*>> cases[] = {
      {"M", {&system.mass, &full.mass}},
      {"K", {&system.stiffness, &full.stiffness}},
      {"D", {&system.damping, &full.damping}}};
  for (const auto& [name, pair] : cases) {
    SCOPED_TRACE(name);
    const MatrixXd a = dense(pair.second->free);
    // 1e-13: the assembly multiplies each element matrix by its 6x6 transfers, the test the sum;
    // they differ by the round-off of a few products and sums of O(1e-16) relative.
    EXPECT_LT(relative(dense(pair.first->free), tr.t.transpose() * a * tr.t), 1e-13);
    EXPECT_LT(relative(dense(pair.first->casing), tr.t.transpose() * a * tr.r0), 1e-13);
    EXPECT_LT(relative(pair.first->casing_casing, tr.r0.transpose() * a * tr.r0), 1e-13);
    EXPECT_GT(pair.first->casing.norm(), 0.0);
  }
  // R: the rigid-body motion of the free DOFs, rows of G about the casing reference.
  for (std::size_t i = 0; i < system.size(); ++i) {
    const Vector3& x = constrained.model.nodes()[system.dofs.node_of(i)].position;
    const Eigen::Matrix<double, 1, 6> expected =
        rigid(constrained.reference, x).row(system.dofs.direction_of(i));
    EXPECT_LT((system.rigid_influence.row(static_cast<long>(i)) - expected).norm(), 1e-15)
        << system.dofs.label(i);
  }
}

// ---- Rigid links: frequencies ---------------------------------------------------------------

// An L-shaped cantilever of 8 elements: n0 (clamped) to n4 along x, then n4 to n8 along y, with a
// rigid body at the corner. Unless `joint` is merged, the second leg starts at a separate node
// "n4s" at `offset` from n4, joined to it by a rigid link, a stiff massless beam, or nothing.
enum class Joint { merged, rigid_link, stiff_beam, none };

Model corner_frame(Joint joint, const Vector3& offset = Vector3::Zero(), double stiffness_factor = 1.0) {
  Model m;
  const std::size_t mat = m.add_material(steel());
  const std::size_t rod = m.add_section(Section::circular_rod("rod", 10e-3));
  std::vector<std::size_t> nodes;
  for (int i = 0; i <= 4; ++i)
    nodes.push_back(m.add_node("n" + std::to_string(i), {0.1 * i, 0, 0}));
  std::size_t corner = nodes.back();
  if (joint != Joint::merged) {
    corner = m.add_node("n4s", m.nodes()[nodes.back()].position + offset);
  }
  const Vector3 start = m.nodes()[corner].position;
  std::vector<std::size_t> leg{corner};
  for (int i = 1; i <= 4; ++i)
    leg.push_back(m.add_node("n" + std::to_string(4 + i), start + Vector3(0, 0.1 * i, 0)));
  for (int i = 0; i < 4; ++i)
    m.add_beam({"a" + std::to_string(i), {nodes[i], nodes[i + 1]}, rod, mat, Vector3::UnitZ()});
  for (int i = 0; i < 4; ++i)
    m.add_beam({"b" + std::to_string(i), {leg[i], leg[i + 1]}, rod, mat, Vector3::UnitZ()});
  m.add_rigid_body({"tip", corner, 0.2, Vector3(1e-5, 2e-5, 3e-5).asDiagonal(), Vector3(0.01, 0.0, 0.02)});
  if (joint == Joint::rigid_link)
    m.add_rigid_link({"joint", nodes.back(), corner});
  if (joint == Joint::none) {
    // No mechanical joint: a bushing of zero stiffness and damping adds exact zeros to K and D
    // but keeps the model one part for assemble()'s connectivity check.
    Bushing nothing;
    nothing.name = "joint";
    nothing.nodes = {nodes.back(), corner};
    m.add_bushing(nothing);
  }
  if (joint == Joint::stiff_beam) {
    const Material base = steel();
    const std::size_t stiff = m.add_material({"stiff", stiffness_factor * base.youngs_modulus,
                                              stiffness_factor * base.shear_modulus, 0.0});  // massless
    Beam beam{"joint", {nodes.back(), corner}, rod, stiff, Vector3::UnitZ()};
    if (std::abs(offset.normalized().dot(Vector3::UnitZ())) > 0.9)
      beam.orientation = Vector3::UnitX();
    beam.rotary_inertia = false;
    m.add_beam(beam);
  }
  m.fix("n0");
  return m;
}

ModalBasis modes_of(const System& system, int count) {
  ModalOptions options;
  options.count = count;
  return undamped_modes(system, options);
}

// A slave coincident with its master is the same node: the matrices are bitwise those of the
// merged model (the transfer is the identity), and so are the frequencies.
TEST(ConstraintsRigidLink, CoincidentSlaveEqualsMergedNode) {
  const System merged = assemble(corner_frame(Joint::merged));
  const System linked = assemble(corner_frame(Joint::rigid_link));
  ASSERT_EQ(merged.size(), linked.size());
  for (std::size_t i = 0; i < merged.size(); ++i)
    EXPECT_EQ(merged.dofs.label(i), linked.dofs.label(i));
  EXPECT_TRUE(dense(merged.stiffness.free) == dense(linked.stiffness.free));
  EXPECT_TRUE(dense(merged.mass.free) == dense(linked.mass.free));
  const ModalBasis a = modes_of(merged, 10), b = modes_of(linked, 10);
  for (int i = 0; i < 10; ++i)
    EXPECT_NEAR(b.omega(i) / a.omega(i), 1.0, 1e-10) << "mode " << i + 1;
}

// An offset slave: the linked model equals T^T K T of the same model without the link (the legs
// unjoined, every node independent), T from u_s = u_m + theta_m x (x_s - x_m), theta_s = theta_m.
TEST(ConstraintsRigidLink, OffsetSlaveEqualsTransformedModel) {
  const Vector3 offset(0.02, 0.05, 0.03);
  const Model linked_model = corner_frame(Joint::rigid_link, offset);
  const Model separate_model = corner_frame(Joint::none, offset);
  const System linked = assemble(linked_model);
  const System separate = assemble(separate_model);
  ASSERT_EQ(separate.size(), linked.size() + 6);
  const auto free_index = label_index(linked.dofs);
  MatrixXd t = MatrixXd::Zero(static_cast<long>(separate.size()), static_cast<long>(linked.size()));
  const Matrix6 g = rigid(linked_model.nodes()[linked_model.node_index("n4")].position,
                          linked_model.nodes()[linked_model.node_index("n4s")].position);
  for (std::size_t i = 0; i < separate.size(); ++i) {
    const std::string& label = separate.dofs.label(i);
    const int dir = separate.dofs.direction_of(i);
    if (label.rfind("n4s.", 0) == 0) {
      for (int k = 0; k < 6; ++k)
        t(static_cast<long>(i), free_index.at(std::string("n4.") + direction_name(k))) = g(dir, k);
    } else {
      t(static_cast<long>(i), free_index.at(label)) = 1.0;
    }
  }
  const MatrixXd k = t.transpose() * dense(separate.stiffness.free) * t;
  const MatrixXd m = t.transpose() * dense(separate.mass.free) * t;
  EXPECT_LT(relative(dense(linked.stiffness.free), k), 1e-13);
  EXPECT_LT(relative(dense(linked.mass.free), m), 1e-13);

  const Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> reference(k, m);
  ASSERT_EQ(reference.info(), Eigen::Success);
  const ModalBasis modes = modes_of(linked, 10);
  for (int i = 0; i < 10; ++i) {
    // Spectra's relative tolerance 1e-10 on the Ritz values; dense LAPACK-style to ~1e-14.
    EXPECT_NEAR(modes.eigenvalues[i] / reference.eigenvalues()[i], 1.0, 1e-9) << "mode " << i + 1;
  }
}

// The rigid link is the limit of an ever stiffer (massless) beam: the frequency difference falls
// like 1/E_joint (the joint's compliance), so a factor 100 in stiffness gives a factor ~100 less.
TEST(ConstraintsRigidLink, OffsetSlaveIsTheLimitOfAStiffBeam) {
  const Vector3 offset(0.02, 0.05, 0.03);
  const ModalBasis link = modes_of(assemble(corner_frame(Joint::rigid_link, offset)), 8);
  auto difference = [&](double factor) {
    const ModalBasis beam = modes_of(assemble(corner_frame(Joint::stiff_beam, offset, factor)), 8);
    double worst = 0.0;
    for (int i = 0; i < 8; ++i)
      worst = std::max(worst, std::abs(beam.omega(i) / link.omega(i) - 1.0));
    return worst;
  };
  const double d2 = difference(1e2), d4 = difference(1e4);
  RecordProperty("difference_1e2", sci(d2));
  RecordProperty("difference_1e4", sci(d4));
  // The joint (0.062 m of steel rod) against the legs (0.4 m each, with the same rod) changes the
  // frequencies by ~0.14 at 1 x steel, so by ~1.4e-3 at 100 x and ~1.4e-5 at 1e4 x: d * factor is
  // constant to within the O(1/factor^2) term. The bound on d4 follows from that, with a margin.
  EXPECT_LT(d4, 2e-5) << "d(1e2) = " << d2 << ", d(1e4) = " << d4;
  EXPECT_NEAR(d2 / d4, 100.0, 2.0) << "d(1e2) = " << d2 << ", d(1e4) = " << d4;
}

// ---- Casing ---------------------------------------------------------------------------------
//
// A U-shaped tube (three legs of four Timoshenko tube elements, filled with water) held only by
// the casing at its two ends, with: a rigid body with an offset centre of mass at the top; a
// second body on a rigid-link slave of the top node; a truss brace between the legs; a beam from a
// slave of a casing node to the right leg; a bushing from the right leg to a separate casing
// mount. attached = false gives the same model floating freely (every node independent).
Model casing_frame(const Vector3& reference, bool attached = true) {
  Model m;
  const std::size_t mat = m.add_material(steel());
  const std::size_t tube = m.add_section(Section::circular_tube("tube", 10e-3, 1e-3));
  const std::size_t rod = m.add_section(Section::circular_rod("rod", 4e-3));
  const std::size_t wire = m.add_section(Section::generic("wire", 1e-6, 1e-13, 1e-13, 2e-13));
  const std::size_t water = m.add_fluid({"water", 998.0, 2e5});
  const Vector3 corners[4] = {{0, 0, 0}, {0, 0, 0.2}, {0.15, 0, 0.2}, {0.15, 0, 0}};
  std::vector<std::size_t> t{m.add_node("t0", corners[0])};
  for (int leg = 0; leg < 3; ++leg)
    for (int i = 1; i <= 4; ++i)
      t.push_back(m.add_node("t" + std::to_string(t.size()),
                             corners[leg] + (corners[leg + 1] - corners[leg]) * (i / 4.0)));
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    m.add_tube(
        {"tube" + std::to_string(i), {t[i], t[i + 1]}, tube, mat, Vector3::UnitY(), BeamTheory::timoshenko},
        water);
  }
  RigidBody magnet{"magnet", t[6], 0.05, Matrix3::Zero(), Vector3(0.01, 0.02, -0.01)};
  const Matrix3 turn = Eigen::AngleAxisd(0.7, Vector3(1, 1, 0).normalized()).toRotationMatrix();
  magnet.inertia = turn * Vector3(1e-5, 2e-5, 3e-5).asDiagonal() * turn.transpose();
  magnet.inertia = 0.5 * (magnet.inertia + magnet.inertia.transpose()).eval();
  m.add_rigid_body(magnet);
  const std::size_t coil = m.add_node("coil", {0.075, 0.03, 0.22});
  m.add_rigid_link({"L1", t[6], coil});
  m.add_rigid_body({"coil_mass", coil, 0.02, 1e-6 * Matrix3::Identity(), Vector3(0, 0.005, 0)});
  m.add_truss({"brace", {t[2], t[10]}, wire, mat});
  const std::size_t ks = m.add_node("ks", {0.2, 0.05, 0});
  m.add_rigid_link({"L2", t[12], ks});
  m.add_beam({"arm", {ks, t[11]}, rod, mat, Vector3::UnitY()});
  const std::size_t mount = m.add_node("mount", {0.3, 0.1, 0});
  Bushing bushing;
  bushing.name = "suspension";
  bushing.nodes = {t[9], mount};
  bushing.stiffness = spd6(1e5, 20, 3);
  bushing.damping = spd6(10, 2e-3, 4);
  bushing.frame = Eigen::AngleAxisd(-0.5, Vector3(0.3, 1, 0.2).normalized()).toRotationMatrix();
  bushing.location = Vector3(0.2, 0.05, 0.15);
  m.add_bushing(bushing);
  m.set_casing_reference(reference);
  m.set_rayleigh_damping(1.5, 2e-5);
  if (attached) {
    m.attach_to_casing(t[0]);
    m.attach_to_casing(t[12]);
    m.attach_to_casing(mount);
  }
  return m;
}

// The rigid-body mass of the whole model about `p`, [m I, -[S]x; [S]x, J], S = sum m_i (x_i - p),
// computed from the model's entities: line masses (structure plus fluid) with their rotary inertia,
// the truss line mass and the rigid bodies. Consistent element masses reproduce a rigid motion
// (linear translation field, constant rotation) exactly, so the assembled M must give this.
Matrix6 rigid_body_mass_about(const Model& model, const Vector3& p) {
  double mass = 0.0;
  Vector3 first = Vector3::Zero();
  Matrix3 inertia = Matrix3::Zero();
  const auto line = [&](const Vector3& a, const Vector3& b, double per_length) {
    const double length = (b - a).norm();
    const Vector3 r = 0.5 * (a + b) - p, t = (b - a) / length;
    mass += per_length * length;
    first += per_length * length * r;
    inertia += per_length * length * (r.squaredNorm() * Matrix3::Identity() - r * r.transpose()) +
               per_length * std::pow(length, 3) / 12.0 * (Matrix3::Identity() - t * t.transpose());
  };
  const auto section_rotary = [&](const Beam& beam) {
    if (!beam.rotary_inertia)
      return;
    const Section& s = model.sections()[beam.section];
    const double rho = model.materials()[beam.material].density;
    const Vector3 a = model.nodes()[beam.nodes[0]].position, b = model.nodes()[beam.nodes[1]].position;
    const Vector3 ex = (b - a).normalized();
    const Vector3 ey = (beam.orientation - beam.orientation.dot(ex) * ex).normalized();
    const Vector3 ez = ex.cross(ey);
    inertia += (b - a).norm() * rho *
               ((s.second_moment_y() + s.second_moment_z()) * ex * ex.transpose() +
                s.second_moment_y() * ey * ey.transpose() + s.second_moment_z() * ez * ez.transpose());
  };
  const auto& x = [&](std::size_t node) { return model.nodes()[node].position; };
  for (const Beam& beam : model.beams()) {
    line(x(beam.nodes[0]), x(beam.nodes[1]),
         model.materials()[beam.material].density * model.sections()[beam.section].area());
    section_rotary(beam);
  }
  for (const Tube& tube : model.tubes()) {
    const Beam& beam = tube.beam;
    const Section& s = model.sections()[beam.section];
    line(x(beam.nodes[0]), x(beam.nodes[1]),
         model.materials()[beam.material].density * s.area() +
             model.fluids()[tube.fluid].density * s.bore_area());
    section_rotary(beam);
  }
  for (const Truss& truss : model.trusses()) {
    line(x(truss.nodes[0]), x(truss.nodes[1]),
         model.materials()[truss.material].density * model.sections()[truss.section].area());
  }
  for (const RigidBody& body : model.rigid_bodies()) {
    const Vector3 r = x(body.node) + body.center_of_mass - p;
    mass += body.mass;
    first += body.mass * r;
    inertia += body.inertia + body.mass * (r.squaredNorm() * Matrix3::Identity() - r * r.transpose());
  }
  Matrix6 out;
  out.topLeftCorner<3, 3>() = mass * Matrix3::Identity();
  out.topRightCorner<3, 3>() = -skew(first);
  out.bottomLeftCorner<3, 3>() = skew(first);
  out.bottomRightCorner<3, 3>() = inertia;
  return out;
}

// R^T A11 R + R^T A12 + A12^T R + A22 = G^T A G: the whole model's matrix under rigid casing motion.
Matrix6 rigid_projection(const System& s, const PartitionedMatrix& a) {
  const MatrixXd r = s.rigid_influence;
  const MatrixXd a12 = dense(a.casing);
  return r.transpose() * dense(a.free) * r + r.transpose() * a12 + a12.transpose() * r + a.casing_casing;
}

const Vector3 kReference(0.3, -0.2, 0.7);

TEST(ConstraintsCasing, RigidInfluenceIsTheRigidBodyField) {
  const Model model = casing_frame(kReference);
  const System system = assemble(model);
  // Free: 11 tube nodes and the coil's master already counted; t0, t12, ks, mount on the casing.
  EXPECT_EQ(system.size(), 6u * 11u);
  EXPECT_TRUE(system.dofs.grounded());
  EXPECT_EQ(system.dofs.kind(model.node_index("ks")), DofMap::NodeKind::casing);
  EXPECT_EQ(system.dofs.kind(model.node_index("coil")), DofMap::NodeKind::slave);
  for (std::size_t i = 0; i < system.size(); ++i) {
    const Vector3& x = model.nodes()[system.dofs.node_of(i)].position;
    const Eigen::Matrix<double, 1, 6> expected = rigid(kReference, x).row(system.dofs.direction_of(i));
    EXPECT_LT((system.rigid_influence.row(static_cast<long>(i)) - expected).norm(), 1e-15)
        << system.dofs.label(i);
  }
}

// A rigid casing motion stores no strain energy: K11 R + K12 = T^T K G = 0, including the bushing
// (no force under rigid motion, wherever it acts), the slave of the casing node and the truss.
TEST(ConstraintsCasing, StiffnessAnnihilatesTheRigidInfluence) {
  const System system = assemble(casing_frame(kReference));
  const MatrixXd k12 = dense(system.stiffness.casing);
  const MatrixXd residual = dense(system.stiffness.free) * system.rigid_influence + k12;
  ASSERT_GT(k12.norm(), 0.0);
  EXPECT_LT(residual.norm(), 1e-10 * k12.norm()) << residual.norm() / k12.norm();
  EXPECT_LT(rigid_projection(system, system.stiffness).norm(), 1e-10 * system.stiffness.casing_casing.norm());
  RecordProperty("k11_r_plus_k12_relative", sci(residual.norm() / k12.norm()));
}

// M11 R + M12 is the inertia load of a unit casing acceleration. Its projection
// R^T (M11 R + M12) + M12^T R + M22 = G^T M G is the rigid-body mass of the whole model about the
// reference point, computed independently: total mass, first moment and inertia tensor.
TEST(ConstraintsCasing, InertiaLoadGivesTheRigidBodyMass) {
  for (const Vector3& reference : {kReference, Vector3(0, 0, 0), Vector3(-0.5, 0.4, 0.1)}) {
    SCOPED_TRACE(reference.transpose());
    const Model model = casing_frame(reference);
    const System system = assemble(model);
    const Matrix6 computed = rigid_projection(system, system.mass);
    const Matrix6 expected = rigid_body_mass_about(model, reference);
    const double total = expected(0, 0);
    EXPECT_NEAR(total, 0.2285, 1e-3);  // tubes 0.149 kg with water, bodies 0.07, arm 0.0085, brace 0.0012
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(computed(i, i), total, 1e-13 * total);
    const Matrix3 tt = computed.topLeftCorner<3, 3>(), tr = computed.topRightCorner<3, 3>();
    const Matrix3 rt = computed.bottomLeftCorner<3, 3>(), rr = computed.bottomRightCorner<3, 3>();
    const Matrix3 first_moment = expected.topRightCorner<3, 3>(),
                  inertia = expected.bottomRightCorner<3, 3>();
    EXPECT_LT((tt - expected.topLeftCorner<3, 3>()).norm(), 1e-13 * total);
    EXPECT_LT((tr - first_moment).norm(), 1e-12 * first_moment.norm());
    EXPECT_LT((rt + first_moment).norm(), 1e-12 * first_moment.norm());  // [S]x = -(-[S]x)
    EXPECT_LT((rr - inertia).norm(), 1e-12 * inertia.norm()) << "computed\n"
                                                             << rr << "\nexpected\n"
                                                             << inertia;
    RecordProperty("inertia_relative_error", sci((rr - inertia).norm() / inertia.norm()));
    RecordProperty("first_moment_relative_error", sci((tr - first_moment).norm() / first_moment.norm()));
    RecordProperty("total_mass_kg", sci(total));
  }
}

// The inertia load itself, row by row: M11 R + M12 = T^T M G equals (M G) of the same model
// floating freely (every node independent), at the DOFs that are free in the attached model.
TEST(ConstraintsCasing, InertiaLoadEqualsThatOfTheFreeModel) {
  const Model attached_model = casing_frame(kReference, true);
  const Model floating_model = casing_frame(kReference, false);
  AssemblyOptions conventional;  // a floating model cannot carry the steady fluid load
  conventional.fluid_forces = FluidForceModel::conventional;
  const System attached = assemble(attached_model);
  const System floating = assemble(floating_model, conventional);
  ASSERT_FALSE(floating.dofs.grounded());
  ASSERT_EQ(floating.size(), attached.size() + 3 * 6);  // t0, t12 (ks is a slave), mount
  const MatrixXd load = dense(attached.mass.free) * attached.rigid_influence + dense(attached.mass.casing);
  const MatrixXd free_load = dense(floating.mass.free) * floating.rigid_influence;
  const auto rows = label_index(floating.dofs);
  MatrixXd expected(load.rows(), 6);
  for (std::size_t i = 0; i < attached.size(); ++i)
    expected.row(static_cast<long>(i)) = free_load.row(rows.at(attached.dofs.label(i)));
  EXPECT_LT(relative(load, expected), 1e-13);
  // The free model's R is its rigid-body field: K R = 0 and R^T M R the rigid-body mass.
  const MatrixXd kr = dense(floating.stiffness.free) * floating.rigid_influence;
  EXPECT_LT(kr.norm(), 1e-10 * dense(floating.stiffness.free).norm());
  const MatrixXd rmr =
      floating.rigid_influence.transpose() * dense(floating.mass.free) * floating.rigid_influence;
  EXPECT_LT(relative(rmr, rigid_body_mass_about(floating_model, kReference)), 1e-12);
}

// Moving the reference point from p to p' is the rigid transform H = [I, -[p - p']x; 0, I]:
// R' = R H, A12' = A12 H, A22' = H^T A22 H. Translation columns stay as they are; the free
// partitions do not change at all.
TEST(ConstraintsCasing, MovingTheReferencePointTransformsOnlyRotationColumns) {
  const Vector3 moved(-0.5, 0.4, 0.1);
  const System a = assemble(casing_frame(kReference));
  const System b = assemble(casing_frame(moved));
  const Matrix6 h = rigid(moved, kReference);
  EXPECT_TRUE(b.rigid_influence.leftCols<3>() == a.rigid_influence.leftCols<3>());
  EXPECT_LT(relative(b.rigid_influence, a.rigid_influence * h), 1e-15);
  EXPECT_GT((b.rigid_influence.rightCols<3>() - a.rigid_influence.rightCols<3>()).norm(), 0.1);
  for (const auto& [name, pa, pb] :
       {std::tuple{"M", &a.mass, &b.mass}, std::tuple{"K", &a.stiffness, &b.stiffness},
        std::tuple{"D", &a.damping, &b.damping}, std::tuple{"C1", &a.coriolis, &b.coriolis}}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(dense(pa->free) == dense(pb->free)) << "free partition changed with the reference point";
    const MatrixXd a12 = dense(pa->casing), b12 = dense(pb->casing);
    EXPECT_LT(relative(b12.leftCols<3>(), a12.leftCols<3>()), 1e-15);
    EXPECT_LT(relative(b12, a12 * h), 1e-13);
    EXPECT_LT(relative(pb->casing_casing, h.transpose() * pa->casing_casing * h), 1e-12);
  }
}

// ---- Damping --------------------------------------------------------------------------------

// D = alpha M + beta K: on the free partition entry by entry, bitwise (same pattern, same
// expression); on the casing coupling to rounding (its triplets are summed in another order).
TEST(ConstraintsDamping, RayleighIsExactOnTheFreePartition) {
  const double alpha = 3.7, beta = 2.3e-5;
  const System system = assemble(mixed_model(true, alpha, beta, false).model);
  const MatrixXd m = dense(system.mass.free), k = dense(system.stiffness.free);
  const MatrixXd expected = alpha * m + beta * k;
  EXPECT_TRUE(dense(system.damping.free) == expected)
      << "max |D - (aM + bK)| = " << (dense(system.damping.free) - expected).cwiseAbs().maxCoeff();
  EXPECT_GT(expected.norm(), 0.0);
  EXPECT_LT(relative(dense(system.damping.casing),
                     alpha * dense(system.mass.casing) + beta * dense(system.stiffness.casing)),
            1e-14);
  EXPECT_LT(relative(system.damping.casing_casing,
                     alpha * system.mass.casing_casing + beta * system.stiffness.casing_casing),
            1e-15);
  // Without Rayleigh damping and dampers, D is empty.
  const System undamped = assemble(mixed_model(true).model);
  EXPECT_EQ(dense(undamped.damping.free).norm(), 0.0);
  EXPECT_EQ(dense(undamped.damping.casing).norm(), 0.0);
  EXPECT_EQ(undamped.damping.casing_casing.norm(), 0.0);
}

// One damper between a clamped beam's tip and a fixed node, acting at an offset point in a
// rotated frame: D11 on the tip's DOFs is S^T Q D_b Q^T S with S = [I, -[p - x_tip]x; 0, I]
// (docs/formulation.md section 6; the fixed node's share leaves the free partition).
TEST(ConstraintsDamping, BushingDampingAppearsInD) {
  const Matrix6 db = spd6(40, 1e-2, 7);
  const Matrix3 frame = Eigen::AngleAxisd(0.9, Vector3(0.2, -1, 0.4).normalized()).toRotationMatrix();
  const Vector3 location(0.32, 0.05, 0.02);
  auto model = [&](double alpha, double beta, bool damper) {
    Model m;
    const std::size_t mat = m.add_material(steel());
    const std::size_t rod = m.add_section(Section::circular_rod("rod", 10e-3));
    const std::size_t root = m.add_node("root", {0, 0, 0});
    const std::size_t tip = m.add_node("tip", {0.3, 0, 0});
    const std::size_t ground = m.add_node("ground", {0.3, 0.1, 0.05});
    m.add_beam({"e1", {root, tip}, rod, mat, Vector3::UnitZ()});
    Bushing b;
    b.name = "damper";
    b.nodes = {ground, tip};
    b.stiffness = spd6(1e4, 10, 8);
    if (damper)
      b.damping = db;
    b.frame = frame;
    b.location = location;
    m.add_bushing(b);
    m.fix(root);
    m.fix(ground);
    if (alpha != 0.0 || beta != 0.0)
      m.set_rayleigh_damping(alpha, beta);
    return m;
  };
  Matrix6 q = Matrix6::Zero();
  q.topLeftCorner<3, 3>() = frame;
  q.bottomRightCorner<3, 3>() = frame;
  const Matrix6 s = rigid(Vector3(0.3, 0, 0), location);
  const Matrix6 expected = s.transpose() * q * db * q.transpose() * s;

  const System only = assemble(model(0, 0, true));
  ASSERT_EQ(only.size(), 6u);
  EXPECT_LT(relative(dense(only.damping.free), expected), 1e-13);
  const System none = assemble(model(0, 0, false));
  EXPECT_EQ(dense(none.damping.free).norm(), 0.0);

  const double alpha = 0.8, beta = 4e-5;
  const System both = assemble(model(alpha, beta, true));
  const MatrixXd rayleigh = alpha * dense(both.mass.free) + beta * dense(both.stiffness.free);
  EXPECT_LT(relative(dense(both.damping.free), rayleigh + expected), 1e-13);
  EXPECT_GT((dense(both.damping.free) - rayleigh).norm(), 0.1 * expected.norm());
}

// ---- Exact symmetry -------------------------------------------------------------------------

void expect_exactly_symmetric(const SparseMatrix& a, const char* name) {
  const MatrixXd d = dense(a);
  const double asymmetry = (d - d.transpose()).cwiseAbs().maxCoeff();
  EXPECT_EQ(asymmetry, 0.0) << name << ": max |A - A^T| = " << asymmetry
                            << " (max |A| = " << d.cwiseAbs().maxCoeff() << ")";
}

TEST(ConstraintsSymmetry, MassStiffnessDampingAreExactlySymmetric) {
  const System mixed = assemble(mixed_model(true, 2.5, 3e-5, true).model);
  const System casing = assemble(casing_frame(kReference));
  const System corner = assemble(corner_frame(Joint::rigid_link, Vector3(0.02, 0.05, 0.03)));
  for (const System* s : {&mixed, &casing, &corner}) {
    expect_exactly_symmetric(s->mass.free, "M");
    expect_exactly_symmetric(s->stiffness.free, "K");
    expect_exactly_symmetric(s->damping.free, "D");
  }
}

// An element whose two nodes follow the same master (here: a tube from a node to its own offset
// slave, and a beam between two slaves of that node) adds its four 6x6 blocks into one block of
// the master. Scattered block by block, entry (i, j) sums k00 + k10 + k01 + k11 and (j, i)
// k00 + k01 + k10 + k11, which round differently (by one ulp, 2e-19 in M, for the beam "bridge").
// The symmetry must still be exact.
TEST(ConstraintsSymmetry, ElementBetweenSlavesOfOneMasterIsExactlySymmetric) {
  Model m;
  const std::size_t mat = m.add_material(steel());
  const std::size_t rod = m.add_section(Section::circular_rod("rod", 10e-3));
  const std::size_t tube = m.add_section(Section::circular_tube("tube", 8e-3, 1e-3));
  const std::size_t water = m.add_fluid({"water", 998.0, 0.0});
  const std::size_t n0 = m.add_node("n0", {0, 0, 0});
  const std::size_t n1 = m.add_node("n1", {0.3, 0, 0});
  const std::size_t s1 = m.add_node("s1", {0.33, 0.07, 0.01});
  const std::size_t s2 = m.add_node("s2", {0.31, -0.03, 0.09});
  m.add_beam({"e1", {n0, n1}, rod, mat, Vector3::UnitZ()});
  m.add_tube({"loop", {n1, s1}, tube, mat, Vector3::UnitZ()}, water);
  m.add_beam({"bridge", {s1, s2}, rod, mat, Vector3::UnitX()});
  m.add_rigid_link({"L1", n1, s1});
  m.add_rigid_link({"L2", n1, s2});
  m.fix(n0);
  m.set_rayleigh_damping(1.0, 1e-5);
  AssemblyOptions options;
  options.fluid_forces = FluidForceModel::conventional;
  const System system = assemble(m, options);
  ASSERT_EQ(system.size(), 6u);
  expect_exactly_symmetric(system.mass.free, "M");
  expect_exactly_symmetric(system.stiffness.free, "K");
  expect_exactly_symmetric(system.damping.free, "D");
}

// ---- MatrixMarket export --------------------------------------------------------------------

// A fresh directory under the system's temporary directory, removed at the end of the test.
class ExportMatrixMarket : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    directory_ =
        fs::temp_directory_path() / ("cmfm_export_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(directory_, fs::perms::owner_all, fs::perm_options::add, ignored);
    fs::remove_all(directory_, ignored);
  }
  std::vector<std::string> partial_files() const { return test::partial_files(directory_); }
  fs::path directory_;
};

SparseMatrix load(const fs::path& path) {
  SparseMatrix out;
  EXPECT_TRUE(Eigen::loadMarket(out, path.string())) << path;
  return out;
}

std::vector<std::string> lines_of(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);)
    out.push_back(line);
  return out;
}

TEST_F(ExportMatrixMarket, RoundTripIsBitwiseAndDofsCsvHasOneRowPerDof) {
  const Model model = casing_frame(kReference);
  const System system = assemble(model);
  export_matrix_market(system, (directory_ / "out").string());
  const fs::path out = directory_ / "out";  // created by the export
  for (const char* file : {"M.mtx", "D.mtx", "K.mtx", "C1.mtx", "N2.mtx", "Np.mtx", "M12.mtx", "D12.mtx",
                           "K12.mtx", "C1_12.mtx", "N2_12.mtx", "Np_12.mtx", "R.mtx", "dofs.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
  EXPECT_TRUE(partial_files().empty());

  const std::pair<const char*, const SparseMatrix*> matrices[] = {
      {"M.mtx", &system.mass.free},
      {"K.mtx", &system.stiffness.free},
      {"D.mtx", &system.damping.free},
      {"C1.mtx", &system.coriolis.free},
      {"N2.mtx", &system.flow_stiffness.free},
      {"Np.mtx", &system.pressure_stiffness.free},
      {"M12.mtx", &system.mass.casing},
      {"K12.mtx", &system.stiffness.casing},
      {"C1_12.mtx", &system.coriolis.casing},
      {"Np_12.mtx", &system.pressure_stiffness.casing}};
  for (const auto& [file, matrix] : matrices) {
    SCOPED_TRACE(file);
    const SparseMatrix back = load(out / file);
    ASSERT_EQ(back.rows(), matrix->rows());
    ASSERT_EQ(back.cols(), matrix->cols());
    // Bitwise: 17 significant digits make every double round-trip.
    EXPECT_TRUE(dense(back) == dense(*matrix))
        << "max difference " << (dense(back) - dense(*matrix)).cwiseAbs().maxCoeff();
    const std::vector<std::string> lines = lines_of(out / file);
    ASSERT_GE(lines.size(), 2u);
    std::istringstream header(lines[0]);
    std::vector<std::string> tokens;
    for (std::string token; header >> token;)
      tokens.push_back(token);
    EXPECT_EQ(tokens, (std::vector<std::string>{"%%MatrixMarket", "matrix", "coordinate", "real", "general"}))
        << lines[0];
    std::istringstream sizes(lines[1]);
    long rows = 0, cols = 0, nnz = 0;
    sizes >> rows >> cols >> nnz;
    EXPECT_EQ(rows, matrix->rows());
    EXPECT_EQ(cols, matrix->cols());
    EXPECT_EQ(nnz, matrix->nonZeros());
    EXPECT_EQ(lines.size(), static_cast<std::size_t>(2 + nnz));
  }
  EXPECT_GT(system.mass.free.nonZeros(), 0);
  EXPECT_GT(system.coriolis.free.nonZeros(), 0);
  EXPECT_TRUE(MatrixXd(load(out / "R.mtx")) == MatrixXd(system.rigid_influence));

  const std::vector<std::string> csv = lines_of(out / "dofs.csv");
  ASSERT_EQ(csv.size(), system.size() + 1);
  EXPECT_EQ(csv[0], "index,node,direction");
  for (std::size_t i = 0; i < system.size(); ++i) {
    const std::string expected = std::to_string(i) + "," + model.nodes()[system.dofs.node_of(i)].name + "," +
                                 direction_name(system.dofs.direction_of(i));
    EXPECT_EQ(csv[i + 1], expected);
  }
}

TEST_F(ExportMatrixMarket, UnwritablePathsThrowAndLeaveNoPartialFile) {
  const System system = assemble(mixed_model(true).model);
  // The directory cannot be created: one of its parents is a regular file.
  { std::ofstream(directory_ / "plain") << "not a directory\n"; }
  const std::string below_file = (directory_ / "plain" / "out").string();
  try {
    export_matrix_market(system, below_file);
    ADD_FAILURE() << "export below a regular file did not throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("directory '" + below_file + "'"), std::string::npos) << e.what();
    EXPECT_FALSE(e.fix().empty());
  }
  // A file cannot be put in place: K.mtx exists as a non-empty directory, so the rename fails.
  const fs::path out = directory_ / "out";
  fs::create_directories(out / "K.mtx" / "keep");
  try {
    export_matrix_market(system, out.string());
    ADD_FAILURE() << "export onto a directory named K.mtx did not throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("K.mtx"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("could not be written"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(out / "K.mtx" / "keep"));
  EXPECT_TRUE(partial_files().empty()) << partial_files().front();

  // write_matrix_market into a directory that does not exist.
  const std::string missing = (directory_ / "missing" / "M.mtx").string();
  try {
    write_matrix_market(system.mass.free, missing);
    ADD_FAILURE() << "write into a missing directory did not throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("file '" + missing + "'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("could not be written"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(directory_ / "missing"));
  EXPECT_TRUE(partial_files().empty());
}

TEST_F(ExportMatrixMarket, ReadOnlyDirectoryThrowsAndLeavesNoPartialFile) {
  if (::geteuid() == 0)
    GTEST_SKIP() << "running as root: directory permissions do not stop writes";
  const System system = assemble(mixed_model(true).model);
  const fs::path out = directory_ / "readonly";
  fs::create_directories(out);
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(export_matrix_market(system, out.string()), InputError);
  // A missing permission is a failed write (IoError), not bad input (include/cmfm/io/atomic_file.hpp).
  EXPECT_THROW(write_matrix_market(system.mass.free, (out / "M.mtx").string()), IoError);
  fs::permissions(out, fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(out));
}

// A write that fails part-way (a full disk, here a file-size limit of 1 KiB: writes beyond it
// fail with EFBIG) must throw and leave no file. (Eigen::saveMarket ignores the stream state and
// always returns true: a writer built on it renames the truncated temporary into place.)
TEST_F(ExportMatrixMarket, WriteFailingMidwayThrowsAndLeavesNoFile) {
  const System system = assemble(casing_frame(kReference));
  const fs::path path = directory_ / "M.mtx";
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  void (*previous)(int) = std::signal(SIGXFSZ, SIG_IGN);
  rlimit limited = saved;
  limited.rlim_cur = 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);
  bool threw_io_error = false;
  std::string message;
  try {
    write_matrix_market(system.mass.free, path.string());
  } catch (const IoError& e) {
    threw_io_error = true;
    message = e.what();
  } catch (...) {
    message = "another exception";
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);  // restore before any output
  std::signal(SIGXFSZ, previous);
  EXPECT_TRUE(threw_io_error) << "no IoError (" << message << "); the file on disk has "
                              << (fs::exists(path) ? std::to_string(fs::file_size(path)) : std::string("no"))
                              << " bytes";
  EXPECT_FALSE(fs::exists(path)) << "a truncated M.mtx was left in place";
  EXPECT_TRUE(partial_files().empty());
}

// dofs.csv must stay three fields per row when a node name contains a comma (quoted, RFC 4180);
// written unquoted, the row would have four.
TEST_F(ExportMatrixMarket, DofsCsvSurvivesACommaInANodeName) {
  Model m;
  const std::size_t mat = m.add_material(steel());
  const std::size_t rod = m.add_section(Section::circular_rod("rod", 10e-3));
  const std::size_t a = m.add_node("root", {0, 0, 0});
  const std::size_t b = m.add_node("inlet,left", {0.2, 0, 0});
  m.add_beam({"e1", {a, b}, rod, mat, Vector3::UnitZ()});
  m.fix(a);
  const System system = assemble(m);
  export_matrix_market(system, directory_.string());
  const std::vector<std::string> csv = lines_of(directory_ / "dofs.csv");
  ASSERT_EQ(csv.size(), 7u);
  // Count the fields of a CSV row, honouring double quotes (RFC 4180).
  auto fields = [](const std::string& row) {
    int count = 1;
    bool quoted = false;
    for (char ch : row) {
      if (ch == '"')
        quoted = !quoted;
      if (ch == ',' && !quoted)
        ++count;
    }
    return count;
  };
  for (std::size_t i = 0; i < csv.size(); ++i)
    EXPECT_EQ(fields(csv[i]), 3) << csv[i];
}

}  // namespace
}  // namespace cmfm::test
