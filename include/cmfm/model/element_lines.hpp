// cmfm/model/element_lines.hpp: every element of a model as the nodes it joins, in one list (what
// the viewers draw and what an export lists as connectivity).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cmfm/model/model.hpp"

namespace cmfm {

/// The element kinds in the order element_lines lists them; the numbers are the `element_kind`
/// cell data of the .vtu files (vtu_file.hpp, where 5 is a tube surface).
enum class ElementType { beam = 0, tube = 1, truss = 2, bushing = 3, rigid_link = 4, rigid_body = 6 };

/// "beam", "tube", "truss", "bushing", "rigid_link", "rigid_body".
const char* element_type_name(ElementType type);

struct ElementLine {
  std::string name;
  ElementType type = ElementType::beam;
  std::size_t first = 0;  ///< nodes[0] (a tube's flow starts here), a rigid link's master, a body's node
  long second = -1;       ///< nodes[1], a rigid link's slave; -1 for a rigid body (one node)
};

/// The beams, tubes, trusses, bushings, rigid links and rigid bodies of `model`, in that order.
std::vector<ElementLine> element_lines(const Model& model);

}  // namespace cmfm
