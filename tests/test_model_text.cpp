// parse_model_text (cmfm/io/model_file.hpp) from C++: a small model read into the expected nodes and
// elements, its tube path the same as add_tube_path builds, and refusals at file:line:column.
#include <gtest/gtest.h>

#include <string>

#include "cmfm/io/model_file.hpp"
#include "cmfm/model/tube_builder.hpp"

namespace {

using cmfm::Vector3;

// Line 1 is "cmfm_model: 1"; the line numbers in the tests below count from there.
const char* const kModel = R"(cmfm_model: 1
parameters:
  L: 0.4
materials:
  steel: {E: 200e9, nu: 0.3, density: 7800}
sections:
  pipe: {outer_diameter: 10e-3, wall: 1e-3}
fluids:
  water: {density: 1000}
nodes:
  a: [0, 0, 0]
  b: [0, 0, L]
elements:
  post: {type: beam, nodes: [a, b], section: pipe, material: steel}
tubes:
  loop:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, L], [L, 0, L], [L, 0, 0]]
    bend_radius: 0.05
    max_element_length: 0.02
    ends: {inlet: b, outlet: fixed}
    points:
      mid: {arc_length: 0.3}
      apex: {corner: 1}
supports:
  a: all
)";

// The text with the first `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = kModel;
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// "file:line:column problem fix" of the refusal, or "accepted".
std::string refusal(const std::string& text) {
  try {
    cmfm::parse_model_text(text, "m.yaml");
  } catch (const cmfm::InputFileError& error) {
    return error.where() + " " + error.problem() + " " + error.fix();
  }
  return "accepted";
}

testing::AssertionResult refused_at(const std::string& text, const std::string& place,
                                    const std::string& problem) {
  const std::string got = refusal(text);
  if (got.rfind("m.yaml:" + place + " ", 0) == 0 && got.find(problem) != std::string::npos)
    return testing::AssertionSuccess();
  return testing::AssertionFailure() << "expected m.yaml:" << place << " ... " << problem << ", got: " << got;
}

TEST(ModelText, SmallModelHasTheExpectedNodesAndElements) {
  const cmfm::ModelFile file = cmfm::parse_model_text(kModel, "m.yaml");
  const cmfm::Model& model = file.model;
  EXPECT_EQ(file.parameters.at("L"), 0.4);
  ASSERT_EQ(model.beams().size(), 1u);
  const cmfm::Beam& post = model.beams().front();
  EXPECT_EQ(post.name, "post");
  EXPECT_EQ(model.nodes()[post.nodes[0]].name, "a");
  EXPECT_EQ(model.nodes()[post.nodes[1]].name, "b");
  EXPECT_EQ(model.nodes()[post.nodes[1]].position, Vector3(0, 0, 0.4));
  // An element along z is oriented by global y; an explicit element's default.
  EXPECT_EQ(post.orientation, Vector3::UnitY());
  EXPECT_EQ(model.sections()[post.section].outer_diameter(), 10e-3);
  EXPECT_EQ(model.materials()[post.material].youngs_modulus, 200e9);

  // The tube path, built once more by the library from the same description.
  cmfm::Model direct;
  cmfm::TubeRun run;
  run.name = "loop";
  run.material = direct.add_material(cmfm::Material::from_poisson("steel", 200e9, 0.3, 7800));
  run.section = direct.add_section(cmfm::Section::circular_tube("pipe", 10e-3, 1e-3));
  run.fluid = direct.add_fluid({"water", 1000, 0});
  run.path.corners = {Vector3(0, 0, 0.4), Vector3(0.4, 0, 0.4), Vector3(0.4, 0, 0)};
  run.path.bend_radii = {0.05};
  run.path.max_element_length = 0.02;
  run.path.stations = {0.3};
  run.inlet = {cmfm::TubeEnd::Kind::node, direct.add_node("b", Vector3(0, 0, 0.4))};
  run.outlet.kind = cmfm::TubeEnd::Kind::fixed;
  const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(direct, run);
  ASSERT_EQ(model.tubes().size(), mesh.tubes.size());
  for (std::size_t i = 0; i < mesh.tubes.size(); ++i) {
    const cmfm::Tube& read = model.tubes()[i];
    const cmfm::Tube& built = direct.tubes()[mesh.tubes[i]];
    EXPECT_EQ(read.beam.name, built.beam.name);
    for (int end = 0; end < 2; ++end) {
      EXPECT_EQ(model.nodes()[read.beam.nodes[end]].name, direct.nodes()[built.beam.nodes[end]].name);
      EXPECT_EQ(model.nodes()[read.beam.nodes[end]].position, direct.nodes()[built.beam.nodes[end]].position);
    }
    EXPECT_EQ(read.beam.orientation, built.beam.orientation);
  }
  EXPECT_EQ(model.tubes().front().beam.nodes[0], model.node_index("b"));  // the inlet joins node b
  EXPECT_EQ(model.nodes()[file.named_points.at("loop.mid")].name, direct.nodes()[mesh.station_node(0)].name);
  EXPECT_EQ(model.nodes()[file.named_points.at("loop.apex")].name, direct.nodes()[mesh.corner_node(0)].name);
  const std::size_t outlet = model.tubes().back().beam.nodes[1];
  for (bool dof : model.fixed_dofs()[outlet])
    EXPECT_TRUE(dof);
  for (bool dof : model.fixed_dofs()[model.node_index("a")])
    EXPECT_TRUE(dof);
  // Generated nodes are located at the tube's name (line 16, column 3).
  EXPECT_EQ(file.location_of_node("loop.1").str(), "m.yaml:16:3");
}

TEST(ModelText, UnknownKeyWithASuggestion) {
  EXPECT_TRUE(refused_at(edited("    bend_radius:", "    bend_raduis:"), "21:5", "bend_raduis"));
  EXPECT_TRUE(
      refused_at(edited("    bend_radius:", "    bend_raduis:"), "21:5", "did you mean 'bend_radius'"));
}

TEST(ModelText, UndefinedReference) {
  EXPECT_TRUE(refused_at(edited("    material: steel", "    material: steal"), "18:15", "steal"));
}

// Errors of the path are reported at the point they are about: here the third point (line 20,
// column 34), a repetition of the second (segment 2 has zero length).
TEST(ModelText, PathErrorAtItsPoint) {
  EXPECT_TRUE(
      refused_at(edited("[[0, 0, L], [L, 0, L], [L, 0, 0]]", "[[0, 0, L], [L, 0, L], [L, 0, L], [L, 0, 0]]"),
                 "20:34", "has zero length"));
  // A bend radius that does not fit the 0.4 m legs: at the corner, the second point.
  EXPECT_TRUE(refused_at(edited("bend_radius: 0.05", "bend_radius: 0.5"), "20:23", "need 0.5 m of it"));
}

TEST(ModelText, StationAndEndErrorsWhereTheyAreWritten) {
  // The path is 0.8 - 0.1 + pi 0.05 / 2 = 0.7785 m long.
  EXPECT_TRUE(refused_at(edited("arc_length: 0.3", "arc_length: 0.9"), "25:25", "lies outside the path"));
  EXPECT_TRUE(
      refused_at(edited("  b: [0, 0, L]", "  b: [0, 0, 0.5]"), "23:19", "is not at the path's first point"));
  EXPECT_TRUE(refused_at(edited("inlet: b", "inlet: c"), "23:19", "'c'"));
  EXPECT_TRUE(
      refused_at(edited("apex: {corner: 1}", "apex: {corner: 2}"), "26:22", "corner 2 does not exist"));
}

}  // namespace
