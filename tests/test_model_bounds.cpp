// LoadOptions::max_elements holds for the whole model, at its exact value: a model at the limit
// loads, one element more is refused at the entry that brings it (docs/model-format.md §17).
#include <gtest/gtest.h>

#include <string>

#include "cmfm/io/model_file.hpp"

namespace cmfm {
namespace {

const std::string kHead =
    "cmfm_model: 1\n"
    "materials:\n"
    "  steel: {E: 200e9, nu: 0.3, density: 7800}\n"
    "sections:\n"
    "  pipe: {outer_diameter: 10e-3, wall: 1e-3}\n"
    "fluids:\n"
    "  water: {density: 1000}\n"
    "tubes:\n";

// A straight clamped tube 1 m long at height y, split into ceil(1 m / max_element_length)
// elements (1 / 0.1 counts as 10: the discretisation allows for round-off).
std::string straight_tube(const std::string& name, double y, const std::string& max_element_length) {
  return "  " + name + ":\n    section: pipe\n    material: steel\n    fluid: water\n    path: [[0, " +
         std::to_string(y) + ", 0], [1, " + std::to_string(y) +
         ", 0]]\n    max_element_length: " + max_element_length +
         "\n    ends: {inlet: fixed, outlet: fixed}\n";
}

LoadOptions with_element_limit(double limit) {
  LoadOptions options;
  options.max_elements = limit;
  return options;
}

TEST(ModelBounds, TwoTubesAtTheElementLimitLoad) {
  const ModelFile file = parse_model_text(kHead + straight_tube("a", 0, "0.1") + straight_tube("b", 1, "0.1"),
                                          "limit.yaml", with_element_limit(20));
  EXPECT_EQ(file.model.tubes().size(), 20u);
}

TEST(ModelBounds, TheTubeThatGoesPastTheLimitIsRefusedAtItsName) {
  // 10 + 11 elements (1 m over 1/11 m) for a limit of 20: tube 'b' (line 16, column 3) is refused.
  try {
    parse_model_text(kHead + straight_tube("a", 0, "0.1") + straight_tube("b", 1, "1/11"), "limit.yaml",
                     with_element_limit(20));
    FAIL() << "a model past the element limit was accepted";
  } catch (const InputFileError& error) {
    EXPECT_EQ(error.location().line, 16);
    EXPECT_EQ(error.location().column, 3);
    EXPECT_NE(std::string(error.what()).find("tube 'b' brings the model to 21 elements"), std::string::npos)
        << error.what();
  }
}

TEST(ModelBounds, ExplicitElementsCountWithTubeElements) {
  const std::string text = kHead + straight_tube("a", 0, "0.1") +
                           "nodes:\n  p: [0, 5, 0]\n  q: [1, 5, 0]\n"
                           "elements:\n  e: {type: beam, nodes: [p, q], section: pipe, material: steel}\n";
  EXPECT_EQ(parse_model_text(text, "mixed.yaml", with_element_limit(11)).model.beams().size(), 1u);
  EXPECT_THROW(parse_model_text(text, "mixed.yaml", with_element_limit(10)), InputFileError);
}

}  // namespace
}  // namespace cmfm
