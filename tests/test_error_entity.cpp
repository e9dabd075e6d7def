// Errors about a part of a model carry it as a structured Entity (kind and name), beside the text
// of where(), so that an application can find the part's definition without parsing messages.
#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

// Runs `statement` and returns the entity of the Error it throws (fails when it throws none).
template <class Statement>
Entity entity_of(const Statement& statement) {
  try {
    statement();
  } catch (const Error& error) {
    return error.entity();
  }
  ADD_FAILURE() << "did not throw";
  return {};
}

void expect_entity(const Entity& entity, Entity::Kind kind, const std::string& name) {
  EXPECT_EQ(entity.kind, kind) << "entity '" << entity.name << "'";
  EXPECT_EQ(entity.name, name);
}

TEST(ErrorEntity, UnknownNode) {
  Model model;
  model.add_node("a", {0, 0, 0});
  expect_entity(entity_of([&] { model.node_index("zz"); }), Entity::Kind::node, "zz");
}

TEST(ErrorEntity, BadElement) {
  Model model;
  const std::size_t a = model.add_node("a", {0, 0, 0});
  const std::size_t b = model.add_node("b", {0, 0, 0});
  const std::size_t material = model.add_material(steel());
  const std::size_t section = model.add_section(Section::circular_rod("rod", 0.01));
  try {
    model.add_beam({"coincident", {a, b}, section, material, Vector3::UnitZ()});
    FAIL() << "a beam of zero length was accepted";
  } catch (const InputError& error) {
    // where() is the text of the message, unchanged; the entity says which element it is.
    EXPECT_EQ(error.where(), "beam 'coincident'");
    expect_entity(error.entity(), Entity::Kind::element, "coincident");
  }
}

TEST(ErrorEntity, DuplicateSectionAndSignal) {
  Model model;
  model.add_section(Section::circular_rod("rod", 0.01));
  expect_entity(entity_of([&] { model.add_section(Section::circular_rod("rod", 0.02)); }),
                Entity::Kind::section, "rod");
  expect_entity(entity_of([&] {
                  model.add_output({"out", {{"nowhere", 1.0}}});
                }),
                Entity::Kind::output, "out");
}

TEST(ErrorEntity, SupportNamesItsNode) {
  Model model;
  model.add_node("a", {0, 0, 0});
  expect_entity(entity_of([&] { model.fix("a", {static_cast<Direction>(7)}); }), Entity::Kind::node, "a");
}

// A mechanism's entity is the node of its first free DOF.
TEST(ErrorEntity, MechanismNamesTheFirstMovingNode) {
  StraightMember member =
      straight_member(1.0, 4, Section::circular_rod("rod", 0.01), steel(), End::clamped, End::free);
  const std::size_t hanger = member.model.add_node("hanger.1", {1.3, 0.4, -0.5});
  member.model.add_truss({"hang", {member.nodes.back(), hanger}, 0, 0});
  try {
    assemble(member.model);
    FAIL() << "assemble accepted a node whose rotations have no stiffness";
  } catch (const MechanismError& error) {
    ASSERT_FALSE(error.free_dofs().empty());
    EXPECT_EQ(error.free_dofs().front().rfind("hanger.1.", 0), 0u) << error.free_dofs().front();
    expect_entity(error.entity(), Entity::Kind::node, "hanger.1");
  }
}

// Errors that name no part of a model have no entity.
TEST(ErrorEntity, NoneForOtherErrors) {
  const InputError error("--set x", "expected NAME=VALUE", "write --set L=0.05");
  EXPECT_EQ(error.entity().kind, Entity::Kind::none);
  EXPECT_TRUE(error.entity().name.empty());
}

}  // namespace
}  // namespace cmfm::test
