// Rejection paths of the model API: every bad value, unknown reference, duplicate name and
// inconsistent constraint must throw cmfm::InputError whose what() names the entity that holds the
// bad value ("node 'n3'", "section 'tube'", "tube 'e4'", ...) and says what to do about it.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <typeinfo>
#include <vector>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

#define AT __FILE__, __LINE__

// Runs `statement`; expects an exception of type Expected (exactly that type or a subclass), whose
// what() contains every one of `parts`, with a non-empty where() and fix() (the "what to do").
template <class Expected = InputError>
void expect_rejected(const char* file, int line, const std::function<void()>& statement,
                     const std::vector<std::string>& parts) {
  const testing::ScopedTrace trace(file, line, "expected rejection");
  try {
    statement();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(dynamic_cast<const Expected*>(&e), nullptr)
        << "wrong exception type " << typeid(e).name() << ": " << message;
    for (const std::string& part : parts) {
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' is not in: " << message;
    }
    EXPECT_FALSE(e.where().empty()) << "no 'where' in: " << message;
    EXPECT_FALSE(e.fix().empty()) << "no fix (what to do) in: " << message;
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-cmfm exception " << typeid(e).name() << ": " << e.what();
    return;
  } catch (...) {
    ADD_FAILURE() << "threw something that is not a std::exception";
    return;
  }
  ADD_FAILURE() << "did not throw";
}

// A small valid model to which the tests add one bad entity: three nodes on the x axis, one
// steel material, a tube section, a generic solid section and water.
struct Fixture {
  Model model;
  std::size_t n0, n1, n2, steel_index, tube_section, solid_section, water;
  Fixture() {
    n0 = model.add_node("n0", {0, 0, 0});
    n1 = model.add_node("n1", {0.1, 0, 0});
    n2 = model.add_node("n2", {0.2, 0, 0});
    steel_index = model.add_material(steel());
    tube_section = model.add_section(Section::circular_tube("tube", 6e-3, 0.5e-3));
    solid_section = model.add_section(Section::generic("solid", 1e-5, 1e-11, 2e-11, 3e-11));
    water = model.add_fluid({"water", 998.0, 0.0});
  }
  Beam beam(const std::string& name, std::size_t a, std::size_t b) const {
    return Beam{name, {a, b}, tube_section, steel_index, Vector3::UnitZ()};
  }
};

// ---- Materials ------------------------------------------------------------------------------

TEST(BadInputMaterial, YoungsModulus) {
  for (double e : {0.0, -1e9, kNaN, kInf, -kInf}) {
    SCOPED_TRACE(e);
    expect_rejected(AT, [&] { Material::from_poisson("alu", e, 0.33, 2700); },
                    {"material 'alu'", "Young's modulus", "positive"});
    Model model;
    expect_rejected(AT,
                    [&] {
                      model.add_material({"alu", e, 26e9, 2700});
                    },
                    {"material 'alu'", "Young's modulus"});
    EXPECT_TRUE(model.materials().empty());
  }
}

TEST(BadInputMaterial, ShearModulus) {
  for (double g : {0.0, -26e9, kNaN, kInf}) {
    SCOPED_TRACE(g);
    Model model;
    expect_rejected(AT,
                    [&] {
                      model.add_material({"alu", 70e9, g, 2700});
                    },
                    {"material 'alu'", "shear modulus"});
  }
}

TEST(BadInputMaterial, Density) {
  for (double rho : {-1.0, -7800.0, kNaN, kInf}) {
    SCOPED_TRACE(rho);
    expect_rejected(AT, [&] { Material::from_poisson("alu", 70e9, 0.33, rho); },
                    {"material 'alu'", "density"});
    Model model;
    expect_rejected(AT, [&] { model.add_material({"alu", 70e9, 26e9, rho}); }, {"material 'alu'", "density"});
  }
  // Zero density is documented as valid (a massless member).
  EXPECT_NO_THROW(Material::from_poisson("massless", 70e9, 0.33, 0.0));
}

TEST(BadInputMaterial, PoissonRatioOutsideOpenInterval) {
  for (double nu : {-1.0, -1.5, 0.5, 0.5000001, 0.7, kNaN, kInf, -kInf}) {
    SCOPED_TRACE(nu);
    expect_rejected(AT, [&] { Material::from_poisson("rubber", 1e6, nu, 1100); },
                    {"material 'rubber'", "Poisson's ratio", "(-1, 0.5)"});
  }
  EXPECT_NO_THROW(Material::from_poisson("auxetic", 1e6, -0.999, 1100));
  EXPECT_NO_THROW(Material::from_poisson("rubber", 1e6, 0.4999, 1100));
}

// A Material given by E and G has nu = E / (2 G) - 1. G < E / 3 means nu > 0.5, which no stable
// isotropic material has (the shear factor of circular tubes uses this nu): add_material refuses
// it as from_poisson refuses the same material.
TEST(BadInputMaterial, PoissonRatioFromShearModulusAboveOneHalf) {
  const Material soft{"soft", 200e9, 50e9, 7800};  // nu = 1.0
  ASSERT_DOUBLE_EQ(soft.poisson_ratio(), 1.0);
  Model model;
  expect_rejected(AT, [&] { model.add_material(soft); }, {"material 'soft'", "Poisson"});
}

TEST(BadInputMaterial, EmptyAndDuplicateName) {
  Model model;
  model.add_material(steel());
  expect_rejected(AT, [&] { model.add_material(steel()); },
                  {"material 'steel'", "used twice", "unique name"});
  expect_rejected(AT, [&] { model.add_material({"", 200e9, 80e9, 7800}); }, {"material", "no name"});
  EXPECT_EQ(model.materials().size(), 1u);
}

// ---- Fluids ---------------------------------------------------------------------------------

TEST(BadInputFluid, DensityPressureAndNames) {
  Model model;
  for (double rho : {0.0, -998.0, kNaN, kInf}) {
    SCOPED_TRACE(rho);
    expect_rejected(AT, [&] { model.add_fluid({"water", rho, 0.0}); }, {"fluid 'water'", "density"});
  }
  for (double p : {kNaN, kInf, -kInf}) {
    SCOPED_TRACE(p);
    expect_rejected(AT, [&] { model.add_fluid({"water", 998.0, p}); }, {"fluid 'water'", "pressure"});
  }
  EXPECT_NO_THROW(model.add_fluid({"water", 998.0, -1e5}));  // any finite gauge pressure
  expect_rejected(AT, [&] { model.add_fluid({"water", 998.0, 0.0}); }, {"fluid 'water'", "used twice"});
  expect_rejected(AT, [&] { model.add_fluid({"", 998.0, 0.0}); }, {"fluid", "no name"});
}

// ---- Sections -------------------------------------------------------------------------------

TEST(BadInputSection, TubeDiameterAndWall) {
  for (double bad : {0.0, -6e-3, kNaN, kInf, -kInf}) {
    SCOPED_TRACE(bad);
    expect_rejected(AT, [&] { Section::circular_tube("tube", bad, 0.5e-3); },
                    {"section 'tube'", "outer diameter"});
    expect_rejected(AT, [&] { Section::circular_tube("tube", 6e-3, bad); }, {"section 'tube'", "wall"});
    expect_rejected(AT, [&] { Section::circular_rod("rod", bad); }, {"section 'rod'", "diameter"});
  }
}

TEST(BadInputSection, WallOfHalfTheDiameterOrMore) {
  // wall = D/2 leaves no bore; wall > D/2 is a bore larger than the outer diameter (negative bore).
  expect_rejected(AT, [&] { Section::circular_tube("tube", 6e-3, 3e-3); },
                  {"section 'tube'", "half the outer diameter", "thinner than D/2"});
  expect_rejected(AT, [&] { Section::circular_tube("tube", 6e-3, 4e-3); },
                  {"section 'tube'", "half the outer diameter", "bore would be -0.002 m"});
  EXPECT_NO_THROW(Section::circular_tube("tube", 6e-3, 2.999e-3));
}

TEST(BadInputSection, GenericSizes) {
  for (double bad : {0.0, -1.0, kNaN, kInf}) {
    SCOPED_TRACE(bad);
    expect_rejected(AT, [&] { Section::generic("bar", bad, 1e-11, 1e-11, 2e-11); },
                    {"section 'bar'", "area A"});
    expect_rejected(AT, [&] { Section::generic("bar", 1e-5, bad, 1e-11, 2e-11); }, {"section 'bar'", "Iy"});
    expect_rejected(AT, [&] { Section::generic("bar", 1e-5, 1e-11, bad, 2e-11); }, {"section 'bar'", "Iz"});
    expect_rejected(AT, [&] { Section::generic("bar", 1e-5, 1e-11, 1e-11, bad); },
                    {"section 'bar'", "torsion constant J"});
  }
  // Shear and bore areas may be zero (rigid in shear, solid) but not negative or non-finite.
  for (double bad : {-1e-6, kNaN, kInf}) {
    SCOPED_TRACE(bad);
    expect_rejected(AT, [&] { Section::generic("bar", 1e-5, 1e-11, 1e-11, 2e-11, bad, 0, 0); },
                    {"section 'bar'", "A_sy"});
    expect_rejected(AT, [&] { Section::generic("bar", 1e-5, 1e-11, 1e-11, 2e-11, 0, bad, 0); },
                    {"section 'bar'", "A_sz"});
    expect_rejected(AT, [&] { Section::generic("bar", 1e-5, 1e-11, 1e-11, 2e-11, 0, 0, bad); },
                    {"section 'bar'", "bore area"});
  }
  EXPECT_NO_THROW(Section::generic("bar", 1e-5, 1e-11, 1e-11, 2e-11, 0, 0, 0));
}

TEST(BadInputSection, AddSectionValidatesEverySection) {
  Model model;
  // Tiny sizes underflow to I = 0 in the factory; add_section catches it.
  const Section tiny = Section::circular_rod("hair", 1e-90);
  expect_rejected(AT, [&] { model.add_section(tiny); }, {"section 'hair'", "Iy"});
  expect_rejected(AT, [&] { model.add_section(Section{}); }, {"section", "no name"});
  model.add_section(Section::circular_tube("tube", 6e-3, 0.5e-3));
  expect_rejected(AT, [&] { model.add_section(Section::circular_rod("tube", 1e-2)); },
                  {"section 'tube'", "used twice"});
  EXPECT_EQ(model.sections().size(), 1u);
}

// ---- Nodes ----------------------------------------------------------------------------------

TEST(BadInputNode, PositionNamesAndLookup) {
  Model model;
  for (double bad : {kNaN, kInf, -kInf}) {
    SCOPED_TRACE(bad);
    expect_rejected(AT, [&] { model.add_node("n3", {0, bad, 0}); }, {"node 'n3'", "position", "finite"});
  }
  model.add_node("n3", {0, 0, 0});
  expect_rejected(AT, [&] { model.add_node("n3", {1, 0, 0}); }, {"node 'n3'", "used twice", "unique name"});
  expect_rejected(AT, [&] { model.add_node("", {1, 0, 0}); }, {"node 1", "no name"});
  EXPECT_EQ(model.nodes().size(), 1u);
  expect_rejected(AT, [&] { model.node_index("n4"); }, {"node 'n4'", "not defined", "define the node"});
  expect_rejected(AT, [&] { model.fix("n4"); }, {"node 'n4'", "not defined"});
  expect_rejected(AT, [&] { model.fix("n4", {Direction::ux}); }, {"node 'n4'", "not defined"});
  EXPECT_EQ(model.node_index("n3"), 0u);
}

TEST(BadInputNode, SupportAndCasingOfUndefinedIndex) {
  Fixture f;
  expect_rejected(AT, [&] { f.model.fix(3); }, {"support", "node index 3", "not defined", "3 nodes"});
  expect_rejected(AT, [&] { f.model.fix(99, {Direction::rz}); }, {"support", "node index 99"});
  expect_rejected(AT, [&] { f.model.attach_to_casing(7); }, {"casing", "node index 7", "not defined"});
  for (const auto& fixed : f.model.fixed_dofs())
    for (bool d : fixed)
      EXPECT_FALSE(d);
}

// A Direction outside its six enumerators (a value cast from an int read from an input file) must
// be rejected: unchecked, fix(n0, Direction(6)) would write fixed_[n0][6], i.e. n1's ux flag.
// The three-node fixture keeps such a stray write inside the vector's storage.
TEST(BadInputNode, DirectionOutOfRange) {
  Fixture f;
  expect_rejected(AT, [&] { f.model.fix(f.n0, {static_cast<Direction>(6)}); }, {"direction"});
  EXPECT_FALSE(f.model.fixed_dofs()[f.n1][0]) << "fix(n0, Direction(6)) fixed n1.ux";
}

// ---- Beams, tubes, trusses: references, lengths, orientation -------------------------------

TEST(BadInputElement, UndefinedNodeSectionMaterialFluid) {
  Fixture f;
  Beam beam = f.beam("e4", f.n0, 17);
  expect_rejected(AT, [&] { f.model.add_beam(beam); }, {"beam 'e4'", "node index 17", "not defined"});
  expect_rejected(AT, [&] { f.model.add_tube(beam, f.water); }, {"tube 'e4'", "node index 17"});
  beam = f.beam("e4", 3, f.n1);
  expect_rejected(AT, [&] { f.model.add_beam(beam); }, {"beam 'e4'", "node index 3"});

  beam = f.beam("e4", f.n0, f.n1);
  beam.section = 2;
  expect_rejected(AT, [&] { f.model.add_beam(beam); }, {"beam 'e4'", "undefined section", "add the section"});
  expect_rejected(AT, [&] { f.model.add_tube(beam, f.water); }, {"tube 'e4'", "undefined section"});
  beam.section = f.tube_section;
  beam.material = 1;
  expect_rejected(AT, [&] { f.model.add_beam(beam); },
                  {"beam 'e4'", "undefined material", "add the material"});
  expect_rejected(AT, [&] { f.model.add_tube(beam, f.water); }, {"tube 'e4'", "undefined material"});
  beam.material = f.steel_index;
  expect_rejected(AT, [&] { f.model.add_tube(beam, 1); }, {"tube 'e4'", "undefined fluid", "add the fluid"});

  expect_rejected(AT,
                  [&] {
                    f.model.add_truss({"t4", {f.n0, 5}, f.solid_section, f.steel_index});
                  },
                  {"truss 't4'", "node index 5"});
  expect_rejected(AT,
                  [&] {
                    f.model.add_truss({"t4", {f.n0, f.n1}, 9, f.steel_index});
                  },
                  {"truss 't4'", "undefined section"});
  expect_rejected(AT,
                  [&] {
                    f.model.add_truss({"t4", {f.n0, f.n1}, f.solid_section, 9});
                  },
                  {"truss 't4'", "undefined material"});
  // Nothing was added, so the names are still free.
  EXPECT_TRUE(f.model.beams().empty() && f.model.tubes().empty() && f.model.trusses().empty());
  EXPECT_NO_THROW(f.model.add_tube(f.beam("e4", f.n0, f.n1), f.water));
}

TEST(BadInputElement, ZeroLengthBeamTubeTruss) {
  Fixture f;
  const std::size_t twin = f.model.add_node("n1b", {0.1, 0, 0});  // coincides with n1
  expect_rejected(AT, [&] { f.model.add_beam(f.beam("e4", f.n1, twin)); },
                  {"beam 'e4'", "zero length", "'n1'", "'n1b'", "rigid link"});
  expect_rejected(AT, [&] { f.model.add_tube(f.beam("e4", f.n1, twin), f.water); },
                  {"tube 'e4'", "zero length"});
  expect_rejected(AT, [&] { f.model.add_beam(f.beam("e4", f.n1, f.n1)); }, {"beam 'e4'", "zero length"});
  expect_rejected(AT,
                  [&] {
                    f.model.add_truss({"t4", {f.n1, twin}, f.solid_section, f.steel_index});
                  },
                  {"truss 't4'", "zero length", "distinct points"});
  expect_rejected(AT,
                  [&] {
                    f.model.add_truss({"t4", {f.n2, f.n2}, f.solid_section, f.steel_index});
                  },
                  {"truss 't4'", "zero length"});
}

// Two nodes 2e-16 m apart at coordinates of order 0.1 m differ by one unit of round-off: the
// element axis is noise and EI/L^3 ~ 1e39. An exact |b - a| == 0 test accepts the element; a
// relative one (|b - a| <= ~1e-12 max(|a|, |b|)) rejects it.
TEST(BadInputElement, RoundOffLength) {
  Fixture f;
  const std::size_t almost = f.model.add_node("n1b", {std::nextafter(0.1, 1.0), 0, 0});
  expect_rejected(AT, [&] { f.model.add_beam(f.beam("e4", f.n1, almost)); }, {"beam 'e4'", "length"});
}

TEST(BadInputElement, OrientationParallelOrZero) {
  Fixture f;
  for (const Vector3& o : {Vector3(1, 0, 0), Vector3(-3, 0, 0), Vector3(1, 1e-8, 0), Vector3(0, 0, 0)}) {
    SCOPED_TRACE(o.transpose());
    Beam beam = f.beam("e4", f.n0, f.n1);
    beam.orientation = o;
    expect_rejected(AT, [&] { f.model.add_beam(beam); },
                    {"beam 'e4'", "orientation", "parallel", "not parallel"});
    expect_rejected(AT, [&] { f.model.add_tube(beam, f.water); }, {"tube 'e4'", "orientation"});
  }
  Beam beam = f.beam("e4", f.n0, f.n1);
  beam.orientation = Vector3(0, kNaN, 1);
  expect_rejected(AT, [&] { f.model.add_beam(beam); }, {"beam 'e4'", "orientation", "finite"});
  beam.orientation = Vector3(1, 1e-4, 0);  // 1e-4 rad off the axis: allowed (threshold 1e-6)
  EXPECT_NO_THROW(f.model.add_beam(beam));
}

TEST(BadInputElement, TubeOnSectionWithoutBore) {
  Fixture f;
  expect_rejected(AT,
                  [&] {
                    Beam beam = f.beam("e4", f.n0, f.n1);
                    beam.section = f.solid_section;
                    f.model.add_tube(beam, f.water);
                  },
                  {"tube 'e4'", "section 'solid'", "no bore", "bore area"});
  const std::size_t rod = f.model.add_section(Section::circular_rod("rod", 5e-3));
  expect_rejected(AT,
                  [&] {
                    Beam beam = f.beam("e4", f.n0, f.n1);
                    beam.section = rod;
                    f.model.add_tube(beam, f.water);
                  },
                  {"tube 'e4'", "section 'rod'", "no bore"});
  // A generic section with a bore area conveys fluid.
  const std::size_t channel =
      f.model.add_section(Section::generic("channel", 1e-5, 1e-11, 1e-11, 2e-11, 0, 0, 2e-5));
  Beam beam = f.beam("e4", f.n0, f.n1);
  beam.section = channel;
  EXPECT_NO_THROW(f.model.add_tube(beam, f.water));
}

TEST(BadInputElement, TubeFlowFraction) {
  Fixture f;
  for (double bad : {-0.5, kNaN, kInf}) {
    SCOPED_TRACE(bad);
    expect_rejected(AT, [&] { f.model.add_tube(f.beam("e4", f.n0, f.n1), f.water, bad); },
                    {"tube 'e4'", "flow fraction"});
  }
}

TEST(BadInputElement, DuplicateNamesAcrossAllElementKinds) {
  Fixture f;
  f.model.add_beam(f.beam("e1", f.n0, f.n1));
  const std::vector<std::string> twice{"element 'e1'", "used twice", "unique name"};
  expect_rejected(
      AT, [&] { f.model.add_beam(f.beam("e1", f.n1, f.n2)); }, twice);
  expect_rejected(
      AT, [&] { f.model.add_tube(f.beam("e1", f.n1, f.n2), f.water); }, twice);
  expect_rejected(
      AT,
      [&] {
        f.model.add_truss({"e1", {f.n1, f.n2}, f.solid_section, f.steel_index});
      },
      twice);
  expect_rejected(
      AT,
      [&] {
        f.model.add_rigid_body({"e1", f.n2, 1.0});
      },
      twice);
  Bushing bushing;
  bushing.name = "e1";
  bushing.nodes = {f.n1, f.n2};
  expect_rejected(
      AT, [&] { f.model.add_bushing(bushing); }, twice);
  expect_rejected(
      AT,
      [&] {
        f.model.add_rigid_link({"e1", f.n1, f.n2});
      },
      twice);
  // ... and the other way round: a tube name blocks a beam, a link name blocks a body.
  f.model.add_tube(f.beam("tube1", f.n1, f.n2), f.water);
  expect_rejected(AT, [&] { f.model.add_beam(f.beam("tube1", f.n0, f.n2)); },
                  {"element 'tube1'", "used twice"});
  f.model.add_rigid_link({"link1", f.n0, f.model.add_node("n3", {0, 0.1, 0})});
  expect_rejected(AT,
                  [&] {
                    f.model.add_rigid_body({"link1", f.n0, 1.0});
                  },
                  {"element 'link1'", "used twice"});
  expect_rejected(AT, [&] { f.model.add_beam(f.beam("", f.n0, f.n2)); }, {"element", "no name"});
  EXPECT_EQ(f.model.beams().size(), 1u);
  EXPECT_EQ(f.model.tubes().size(), 1u);
  EXPECT_TRUE(f.model.trusses().empty() && f.model.rigid_bodies().empty() && f.model.bushings().empty());
  EXPECT_EQ(f.model.rigid_links().size(), 1u);
}

// ---- Rigid bodies ---------------------------------------------------------------------------

TEST(BadInputRigidBody, MassInertiaAndCentre) {
  Fixture f;
  for (double m : {-1e-3, kNaN, kInf}) {
    SCOPED_TRACE(m);
    expect_rejected(AT,
                    [&] {
                      f.model.add_rigid_body({"magnet", f.n1, m});
                    },
                    {"rigid body 'magnet'", "mass"});
  }
  expect_rejected(AT,
                  [&] {
                    f.model.add_rigid_body({"magnet", 3, 1.0});
                  },
                  {"rigid body 'magnet'", "node index 3"});

  RigidBody body{"magnet", f.n1, 0.01, Matrix3::Zero(), Vector3::Zero()};
  body.inertia << 1e-6, 2e-7, 0, 0, 1e-6, 0, 0, 0, 1e-6;  // I(0,1) != I(1,0)
  expect_rejected(AT, [&] { f.model.add_rigid_body(body); },
                  {"rigid body 'magnet'", "not symmetric", "symmetric 3x3"});
  body.inertia = Vector3(1e-6, -1e-7, 1e-6).asDiagonal();  // a negative principal moment
  expect_rejected(AT, [&] { f.model.add_rigid_body(body); },
                  {"rigid body 'magnet'", "negative principal moment"});
  body.inertia << 1e-6, 2e-6, 0, 2e-6, 1e-6, 0, 0, 0, 1e-6;  // symmetric, eigenvalues 3e-6, -1e-6, 1e-6
  expect_rejected(AT, [&] { f.model.add_rigid_body(body); },
                  {"rigid body 'magnet'", "negative principal moment"});
  body.inertia = Matrix3::Identity() * 1e-6;
  body.inertia(2, 2) = kNaN;
  expect_rejected(AT, [&] { f.model.add_rigid_body(body); }, {"rigid body 'magnet'", "not finite"});
  body.inertia = Matrix3::Identity() * 1e-6;
  body.center_of_mass = Vector3(0, kInf, 0);
  expect_rejected(AT, [&] { f.model.add_rigid_body(body); }, {"rigid body 'magnet'", "not finite"});
  EXPECT_TRUE(f.model.rigid_bodies().empty());
  body.center_of_mass = Vector3(0, 0.01, 0);
  EXPECT_NO_THROW(f.model.add_rigid_body(body));
}

// ---- Bushings -------------------------------------------------------------------------------

TEST(BadInputBushing, StiffnessDampingFrameAndNodes) {
  Fixture f;
  Bushing good;
  good.name = "mount";
  good.nodes = {f.n0, f.n1};
  good.stiffness = (Eigen::Matrix<double, 6, 1>() << 1e5, 1e5, 2e5, 10, 10, 20).finished().asDiagonal();
  good.damping = 1e-4 * good.stiffness;

  Bushing b = good;
  b.stiffness(0, 1) = 1e3;  // not symmetric
  expect_rejected(AT, [&] { f.model.add_bushing(b); },
                  {"bushing 'mount'", "stiffness matrix is not symmetric", "symmetric 6x6"});
  b = good;
  b.stiffness(3, 3) = -10;  // indefinite
  expect_rejected(AT, [&] { f.model.add_bushing(b); },
                  {"bushing 'mount'", "stiffness matrix is not positive semi-definite"});
  b = good;
  b.stiffness(0, 1) = b.stiffness(1, 0) = 2e5;  // symmetric, eigenvalue 1e5 - 2e5 < 0
  expect_rejected(AT, [&] { f.model.add_bushing(b); },
                  {"bushing 'mount'", "stiffness matrix is not positive semi-definite"});
  b = good;
  b.damping(2, 4) = 1.0;
  expect_rejected(AT, [&] { f.model.add_bushing(b); },
                  {"bushing 'mount'", "damping matrix is not symmetric"});
  b = good;
  b.damping = -good.damping;
  expect_rejected(AT, [&] { f.model.add_bushing(b); },
                  {"bushing 'mount'", "damping matrix is not positive semi-definite"});
  b = good;
  b.stiffness(5, 5) = kNaN;
  expect_rejected(AT, [&] { f.model.add_bushing(b); }, {"bushing 'mount'", "non-finite"});

  b = good;
  b.frame = Vector3(1, 1, -1).asDiagonal();  // orthonormal but a reflection
  expect_rejected(AT, [&] { f.model.add_bushing(b); },
                  {"bushing 'mount'", "frame is not a rotation", "right-handed"});
  b.frame = 2.0 * Matrix3::Identity();  // not orthonormal
  expect_rejected(AT, [&] { f.model.add_bushing(b); }, {"bushing 'mount'", "frame is not a rotation"});
  b.frame << 1, 0.1, 0, 0, 1, 0, 0, 0, 1;  // sheared
  expect_rejected(AT, [&] { f.model.add_bushing(b); }, {"bushing 'mount'", "frame is not a rotation"});

  b = good;
  b.location = Vector3(kNaN, 0, 0);
  expect_rejected(AT, [&] { f.model.add_bushing(b); }, {"bushing 'mount'", "location is not finite"});
  b = good;
  b.nodes = {f.n1, f.n1};
  expect_rejected(AT, [&] { f.model.add_bushing(b); }, {"bushing 'mount'", "itself", "two different nodes"});
  b.nodes = {f.n1, 4};
  expect_rejected(AT, [&] { f.model.add_bushing(b); }, {"bushing 'mount'", "node index 4"});
  EXPECT_TRUE(f.model.bushings().empty());
  b = good;
  b.frame = Eigen::AngleAxisd(0.3, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NO_THROW(f.model.add_bushing(b));
}

// ---- Rigid links, supports, casing ----------------------------------------------------------

TEST(BadInputRigidLink, ReferencesSelfAndTwoMasters) {
  Fixture f;
  expect_rejected(AT, [&] { f.model.add_rigid_link({"L1", f.n0, 3}); }, {"rigid link 'L1'", "node index 3"});
  expect_rejected(AT, [&] { f.model.add_rigid_link({"L1", 8, f.n0}); }, {"rigid link 'L1'", "node index 8"});
  expect_rejected(AT, [&] { f.model.add_rigid_link({"L1", f.n1, f.n1}); }, {"rigid link 'L1'", "itself"});
  f.model.add_rigid_link({"L1", f.n0, f.n2});
  expect_rejected(AT,
                  [&] {
                    f.model.add_rigid_link({"L2", f.n1, f.n2});
                  },
                  {"rigid link 'L2'", "node 'n2'", "already the slave of rigid link 'L1'", "one master"});
  EXPECT_EQ(f.model.rigid_links().size(), 1u);
}

// A clamped beam n0-n1 whose tip carries the given links; errors of the DofMap surface from
// assemble().
Model linked_model(const std::vector<RigidLink>& links, const std::function<void(Model&)>& extra = {}) {
  Model model;
  const std::size_t mat = model.add_material(steel());
  const std::size_t sec = model.add_section(Section::circular_rod("rod", 0.01));
  model.add_node("n0", {0, 0, 0});
  model.add_node("n1", {0.1, 0, 0});
  model.add_node("s1", {0.1, 0.05, 0});
  model.add_node("s2", {0.1, 0.05, 0.05});
  model.add_node("s3", {0.1, 0, 0.05});
  model.add_beam({"e1", {0, 1}, sec, mat, Vector3::UnitZ()});
  model.fix("n0");
  for (const RigidLink& link : links)
    model.add_rigid_link(link);
  if (extra)
    extra(model);
  return model;
}

TEST(BadInputRigidLink, LoopsAreRejectedByAssembly) {
  // s1 -> s2 -> s3 -> s1: every node of the loop is a slave, no chain ends.
  const Model loop = linked_model({{"L1", 2, 3}, {"L2", 3, 4}, {"L3", 4, 2}});
  expect_rejected(AT, [&] { DofMap dofs(loop); }, {"loop of rigid links", "tree"});
  expect_rejected(AT, [&] { assemble(loop); }, {"node 's", "loop of rigid links"});
  // A two-node loop: s1 <-> s2.
  const Model two = linked_model({{"L1", 2, 3}, {"L2", 3, 2}});
  expect_rejected(AT, [&] { assemble(two); }, {"loop of rigid links"});
  // A chain is fine: n1 -> s1 -> s2 -> s3.
  EXPECT_NO_THROW(assemble(linked_model({{"L1", 1, 2}, {"L2", 2, 3}, {"L3", 3, 4}})));
}

TEST(BadInputRigidLink, SlaveFixedOrOnCasing) {
  const Model fixed = linked_model({{"L1", 1, 2}}, [](Model& m) { m.fix("s1", {Direction::uy}); });
  expect_rejected(AT, [&] { assemble(fixed); },
                  {"node 's1'", "slave of a rigid link", "fixed", "master node instead"});
  const Model casing = linked_model({{"L1", 1, 2}}, [](Model& m) { m.attach_to_casing(2); });
  expect_rejected(AT, [&] { assemble(casing); }, {"node 's1'", "slave of a rigid link", "casing"});
  // Deeper in a chain: s2 follows s1 follows n1, and s2 is fixed.
  const Model chain = linked_model({{"L1", 1, 2}, {"L2", 2, 3}}, [](Model& m) { m.fix("s2"); });
  expect_rejected(AT, [&] { assemble(chain); }, {"node 's2'", "slave"});
}

TEST(BadInputSupport, NodeBothFixedAndOnCasing) {
  const Model both = linked_model({}, [](Model& m) {
    m.attach_to_casing(0);  // n0 is already fixed
  });
  expect_rejected(AT, [&] { DofMap dofs(both); },
                  {"node 'n0'", "both attached to the casing and fixed", "remove the support or the casing"});
  expect_rejected(AT, [&] { assemble(both); }, {"node 'n0'", "casing", "fixed"});
  const Model partial = linked_model({}, [](Model& m) {
    m.attach_to_casing(1);
    m.fix(1, {Direction::rz});
  });
  expect_rejected(AT, [&] { assemble(partial); }, {"node 'n1'", "both attached to the casing and fixed"});
}

TEST(BadInputModel, CasingReferenceAndRayleighDamping) {
  Model model;
  for (double bad : {kNaN, kInf}) {
    SCOPED_TRACE(bad);
    expect_rejected(AT,
                    [&] {
                      model.set_casing_reference({0, 0, bad});
                    },
                    {"casing", "reference point", "finite"});
    expect_rejected(AT, [&] { model.set_rayleigh_damping(bad, 0.0); }, {"Rayleigh damping", "alpha"});
    expect_rejected(AT, [&] { model.set_rayleigh_damping(0.0, bad); }, {"Rayleigh damping", "beta"});
  }
  expect_rejected(AT, [&] { model.set_rayleigh_damping(-1.0, 0.0); },
                  {"Rayleigh damping", "alpha", "non-negative"});
  expect_rejected(AT, [&] { model.set_rayleigh_damping(0.0, -1e-5); }, {"Rayleigh damping", "beta"});
  EXPECT_EQ(model.rayleigh_alpha(), 0.0);
  EXPECT_EQ(model.rayleigh_beta(), 0.0);
  EXPECT_TRUE(model.casing_reference().isZero(0.0));
}

// ---- Undamped modes -------------------------------------------------------------------------

System small_cantilever() {
  // 4 elements, clamped: 24 free DOFs.
  StraightMember m =
      straight_member(0.5, 4, Section::circular_rod("rod", 0.01), steel(), End::clamped, End::free);
  return assemble(m.model);
}

TEST(BadInputModal, CountOutOfRange) {
  const System system = small_cantilever();
  ASSERT_EQ(system.size(), 24u);
  for (int count : {0, -3, 24, 25, 1000}) {
    SCOPED_TRACE(count);
    ModalOptions options;
    options.count = count;
    expect_rejected(
        AT, [&] { undamped_modes(system, options); },
        {"undamped modes", "asked for " + std::to_string(count) + " modes", "24 free DOFs", "at least 1"});
  }
  ModalOptions options;
  options.count = 23;  // n - 1 is the largest legal count
  EXPECT_NO_THROW(undamped_modes(system, options));
}

TEST(BadInputModal, NonFiniteShiftFlowPressure) {
  const System system = small_cantilever();
  for (double bad : {kNaN, kInf, -kInf}) {
    SCOPED_TRACE(bad);
    ModalOptions options;
    options.count = 4;
    options.shift = bad;
    expect_rejected(AT, [&] { undamped_modes(system, options); }, {"undamped modes", "not finite"});
    options.shift = -1;
    options.mass_flow = bad;
    expect_rejected(AT, [&] { undamped_modes(system, options); }, {"undamped modes", "not finite"});
    options.mass_flow = 0;
    options.pressure = bad;
    expect_rejected(AT, [&] { undamped_modes(system, options); }, {"undamped modes", "not finite"});
  }
}

// ModalOptions::tolerance must be positive and finite. Unchecked, an infinite tolerance makes
// every Ritz value "converged" after the first restart: unconverged values come back as modes
// without any error (the 12th eigenvalue of a 200-element cantilever 4e-4 off, checked below),
// and a NaN tolerance can never be met and ends in a NumericalError instead of an InputError.
TEST(BadInputModal, NonFiniteTolerance) {
  const System system = small_cantilever();
  for (double bad : {kNaN, kInf}) {
    SCOPED_TRACE(bad);
    ModalOptions options;
    options.count = 4;
    options.tolerance = bad;
    options.max_iterations = 3;  // keep the NaN case (which can never converge) fast
    expect_rejected(AT, [&] { undamped_modes(system, options); }, {"undamped modes", "tolerance"});
  }
  // What an accepted infinite tolerance returns on a larger model: values of the first restart.
  const System large = assemble(
      straight_member(1.0, 200, Section::circular_rod("rod", 0.01), steel(), End::clamped, End::free).model);
  ModalOptions options;
  options.count = 12;
  const ModalBasis converged = undamped_modes(large, options);
  options.tolerance = kInf;
  try {
    const ModalBasis unconverged = undamped_modes(large, options);
    for (int i = 0; i < options.count; ++i) {
      EXPECT_NEAR(unconverged.eigenvalues[i] / converged.eigenvalues[i], 1.0, 1e-9)
          << "mode " << i + 1 << " returned unconverged with tolerance = inf";
    }
  } catch (const InputError&) {
    // rejected: fine
  }
}

// A NaN zero_eigenvalue makes |omega^2| < threshold false for every mode: unchecked, a mechanism
// that the default threshold reports (a hinge free in rz between two beams) passes silently.
TEST(BadInputModal, NonFiniteZeroEigenvalue) {
  const System system = assemble(hinged_beam_pair());
  ModalOptions options;
  options.count = 4;
  expect_rejected<MechanismError>(AT, [&] { undamped_modes(system, options); },
                                  {"zero-frequency", "'c' (rz)"});
  options.zero_eigenvalue = kNaN;
  expect_rejected(AT, [&] { undamped_modes(system, options); }, {"undamped modes", "zero"});
}

// The NumericalError of a non-converged eigensolve must show the tolerance legibly: printed with
// std::to_string ("%f"), the default 1e-10 read "tolerance 0.000000".
TEST(BadInputModal, NonConvergenceMessageShowsTheTolerance) {
  const System system = assemble(
      straight_member(1.0, 200, Section::circular_rod("rod", 0.01), steel(), End::clamped, End::free).model);
  ModalOptions options;
  options.count = 12;
  options.tolerance = 1e-300;  // finite and positive, but below round-off: cannot be met
  options.max_iterations = 2;
  expect_rejected<NumericalError>(AT, [&] { undamped_modes(system, options); },
                                  {"undamped modes", "did not converge", "1e-300", "max_iterations"});
}

// max_iterations < 1 is an invalid argument: unchecked, Spectra reports non-convergence, a
// NumericalError ("raise ModalOptions::max_iterations").
TEST(BadInputModal, NonPositiveMaxIterations) {
  const System system = small_cantilever();
  ModalOptions options;
  options.count = 4;
  options.max_iterations = 0;
  expect_rejected(AT, [&] { undamped_modes(system, options); }, {"undamped modes", "iterations"});
}

}  // namespace
}  // namespace cmfm::test
