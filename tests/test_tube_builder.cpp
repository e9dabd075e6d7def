// add_tube_path (cmfm/model/tube_builder.hpp): the nodes and elements it adds, the end conditions, the
// automatic orientation, and the parts its errors name.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cmfm/constants.hpp"
#include "cmfm/model/tube_builder.hpp"

namespace {

using cmfm::TubeEnd;
using cmfm::TubeRun;
using cmfm::TubeRunError;
using cmfm::Vector3;

// A model with a steel tube section (10 mm x 1 mm) and water, and a run of it along `corners`.
struct Fixture {
  cmfm::Model model;
  TubeRun run;
  explicit Fixture(std::vector<Vector3> corners, double radius = 0.0, double max_length = 0.1) {
    run.name = "t";
    run.material = model.add_material(cmfm::Material::from_poisson("steel", 200e9, 0.3, 7800));
    run.section = model.add_section(cmfm::Section::circular_tube("pipe", 10e-3, 1e-3));
    run.fluid = model.add_fluid({"water", 1000, 0});
    run.path.corners = std::move(corners);
    run.path.bend_radii.assign(run.path.corners.size() - 2, radius);
    run.path.max_element_length = max_length;
  }
};

// A straight metre in elements of at most 0.1 m: 11 nodes t.0 ... t.10, 10 tubes t[0] ... t[9].
TEST(TubeBuilder, StraightRunNodesAndElements) {
  Fixture f({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  f.run.flow_fraction = 0.5;
  f.run.theory = cmfm::BeamTheory::timoshenko;
  const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(f.model, f.run);
  ASSERT_EQ(mesh.nodes.size(), 11u);
  ASSERT_EQ(mesh.tubes.size(), 10u);
  ASSERT_EQ(f.model.nodes().size(), 11u);
  ASSERT_EQ(f.model.tubes().size(), 10u);
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
    const cmfm::Node& node = f.model.nodes()[mesh.nodes[i]];
    EXPECT_EQ(node.name, "t." + std::to_string(i));
    EXPECT_LT((node.position - Vector3(0.1 * i, 0, 0)).norm(), 1e-12);
  }
  for (std::size_t i = 0; i < mesh.tubes.size(); ++i) {
    const cmfm::Tube& tube = f.model.tubes()[mesh.tubes[i]];
    EXPECT_EQ(tube.beam.name, "t[" + std::to_string(i) + "]");
    EXPECT_EQ(tube.beam.nodes[0], mesh.nodes[i]);  // inlet to outlet: the flow's direction
    EXPECT_EQ(tube.beam.nodes[1], mesh.nodes[i + 1]);
    EXPECT_EQ(tube.flow_fraction, 0.5);
    EXPECT_EQ(tube.beam.theory, cmfm::BeamTheory::timoshenko);
  }
  // Free ends by default: nothing fixed, nothing on the casing.
  for (const auto& fixed : f.model.fixed_dofs())
    for (bool dof : fixed)
      EXPECT_FALSE(dof);
  for (bool attached : f.model.casing_attached())
    EXPECT_FALSE(attached);
}

TEST(TubeBuilder, EndConditions) {
  Fixture f({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  f.run.inlet.kind = TubeEnd::Kind::fixed;
  f.run.outlet.kind = TubeEnd::Kind::casing;
  const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(f.model, f.run);
  for (bool dof : f.model.fixed_dofs()[mesh.nodes.front()])
    EXPECT_TRUE(dof);
  EXPECT_FALSE(f.model.casing_attached()[mesh.nodes.front()]);
  EXPECT_TRUE(f.model.casing_attached()[mesh.nodes.back()]);
  for (bool dof : f.model.fixed_dofs()[mesh.nodes.back()])
    EXPECT_FALSE(dof);
  for (std::size_t i = 1; i + 1 < mesh.nodes.size(); ++i)
    EXPECT_FALSE(f.model.casing_attached()[mesh.nodes[i]]) << i;
}

// An end on an existing node uses that node (no t.0 is made); a node elsewhere is refused as the
// inlet's or outlet's fault.
TEST(TubeBuilder, EndOnAnExistingNode) {
  Fixture f({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  const std::size_t flange = f.model.add_node("flange", Vector3(0, 0, 0));
  f.run.inlet = {TubeEnd::Kind::node, flange};
  const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(f.model, f.run);
  EXPECT_EQ(mesh.nodes.front(), flange);
  EXPECT_EQ(f.model.nodes().size(), 1u + 10u);  // flange and t.1 ... t.10
  EXPECT_EQ(f.model.tubes()[mesh.tubes.front()].beam.nodes[0], flange);

  Fixture g({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  g.run.outlet = {TubeEnd::Kind::node, g.model.add_node("far", Vector3(1, 0, 1e-3))};
  try {
    cmfm::add_tube_path(g.model, g.run);
    FAIL() << "an outlet node 1 mm from the path's end was accepted";
  } catch (const TubeRunError& error) {
    EXPECT_EQ(error.part(), TubeRunError::Part::outlet);
    EXPECT_EQ(error.where(), "tube 't'");
    EXPECT_EQ(error.problem(), "outlet node 'far' is not at the path's last point");
  }
}

// The normal of a planar path orients every element: for a window in the x-z plane (the corners
// turn from +z to +x) it is (0, 0, 1) x (1, 0, 0) = +y.
TEST(TubeBuilder, AutomaticOrientationIsThePlaneNormal) {
  Fixture f({Vector3(0, 0, 0), Vector3(0, 0, 0.3), Vector3(0.2, 0, 0.3), Vector3(0.2, 0, 0)}, 0.05, 0.02);
  const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(f.model, f.run);
  for (std::size_t tube : mesh.tubes)
    EXPECT_LT((f.model.tubes()[tube].beam.orientation - Vector3::UnitY()).norm(), 1e-12) << tube;
}

// A straight path has no plane: global z, or global y along z (the rule of explicit elements).
TEST(TubeBuilder, AutomaticOrientationOfAStraightPath) {
  Fixture along_x({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  cmfm::add_tube_path(along_x.model, along_x.run);
  EXPECT_EQ(along_x.model.tubes().front().beam.orientation, Vector3::UnitZ());
  Fixture along_z({Vector3(0, 0, 0), Vector3(0, 0, 1)});
  cmfm::add_tube_path(along_z.model, along_z.run);
  EXPECT_EQ(along_z.model.tubes().front().beam.orientation, Vector3::UnitY());
}

TEST(TubeBuilder, GivenOrientationAndItsRefusal) {
  Fixture f({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  f.run.orientation = Vector3(0, 1, 1);
  cmfm::add_tube_path(f.model, f.run);
  for (const cmfm::Tube& tube : f.model.tubes())
    EXPECT_EQ(tube.beam.orientation, Vector3(0, 1, 1));
  Fixture g({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  g.run.orientation = Vector3(2, 0, 0);
  try {
    cmfm::add_tube_path(g.model, g.run);
    FAIL() << "an orientation along the tube was accepted";
  } catch (const TubeRunError& error) {
    EXPECT_EQ(error.part(), TubeRunError::Part::element);
    EXPECT_EQ(error.where(), "tube 't[0]'");
    EXPECT_NE(error.problem().find("parallel to the element axis"), std::string::npos) << error.problem();
  }
}

TEST(TubeBuilder, TakenNodeNameIsTheNodesFault) {
  Fixture f({Vector3(0, 0, 0), Vector3(1, 0, 0)});
  f.model.add_node("t.3", Vector3(0, 1, 0));
  try {
    cmfm::add_tube_path(f.model, f.run);
    FAIL() << "a second node 't.3' was accepted";
  } catch (const TubeRunError& error) {
    EXPECT_EQ(error.part(), TubeRunError::Part::node);
    EXPECT_EQ(error.where(), "node 't.3'");
  }
}

// Corner and station nodes: an L of legs 0.5 m with a 0.1 m bend; a station 0.2 m from the inlet.
TEST(TubeBuilder, CornerAndStationNodes) {
  Fixture f({Vector3(0, 0, 0), Vector3(0.5, 0, 0), Vector3(0.5, 0.5, 0)}, 0.1, 0.05);
  f.run.path.stations = {0.2};
  const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(f.model, f.run);
  EXPECT_LT((f.model.nodes()[mesh.station_node(0)].position - Vector3(0.2, 0, 0)).norm(), 1e-12);
  // The middle of the bend about (0.4, 0.1, 0), 45 degrees round.
  const Vector3 apex = Vector3(0.4, 0.1, 0) + 0.1 * Vector3(1, -1, 0) / std::sqrt(2.0);
  EXPECT_LT((f.model.nodes()[mesh.corner_node(0)].position - apex).norm(), 1e-12);
  EXPECT_THROW(mesh.corner_node(1), std::out_of_range);
}

// A generic section has no diameter: only crossing centre lines are refused, so a sharp 179.9
// degree fold that a 10 mm tube could not make is accepted (cf. TubePathFold in test_model_input).
TEST(TubeBuilder, ClearanceComesFromTheSection) {
  const double turn = 179.9 * cmfm::pi / 180;
  const std::vector<Vector3> folded{Vector3(-1, 0, 0), Vector3::Zero(),
                                    Vector3(std::cos(turn), std::sin(turn), 0)};
  Fixture tube(folded);
  EXPECT_THROW(cmfm::add_tube_path(tube.model, tube.run), cmfm::TubePathError);
  Fixture generic(folded);
  // The 10 mm tube's own properties, as a generic section (which has no diameter).
  const cmfm::Section tube_section = cmfm::Section::circular_tube("tube", 10e-3, 1e-3);
  const cmfm::Section bar = cmfm::Section::generic(
      "bar", tube_section.area(), tube_section.second_moment_y(), tube_section.second_moment_z(),
      tube_section.torsion_constant(), 0, 0, tube_section.bore_area());
  generic.run.section = generic.model.add_section(bar);
  EXPECT_NO_THROW(cmfm::add_tube_path(generic.model, generic.run));
}

}  // namespace
