#include "cmfm/model/element_lines.hpp"

namespace cmfm {

const char* element_type_name(ElementType type) {
  switch (type) {
    case ElementType::beam:
      return "beam";
    case ElementType::tube:
      return "tube";
    case ElementType::truss:
      return "truss";
    case ElementType::bushing:
      return "bushing";
    case ElementType::rigid_link:
      return "rigid_link";
    case ElementType::rigid_body:
      return "rigid_body";
  }
  return "";
}

std::vector<ElementLine> element_lines(const Model& model) {
  std::vector<ElementLine> lines;
  auto add = [&](const std::string& name, ElementType type, std::size_t first, long second) {
    lines.push_back({name, type, first, second});
  };
  for (const Beam& e : model.beams())
    add(e.name, ElementType::beam, e.nodes[0], static_cast<long>(e.nodes[1]));
  for (const Tube& e : model.tubes())
    add(e.beam.name, ElementType::tube, e.beam.nodes[0], static_cast<long>(e.beam.nodes[1]));
  for (const Truss& e : model.trusses())
    add(e.name, ElementType::truss, e.nodes[0], static_cast<long>(e.nodes[1]));
  for (const Bushing& e : model.bushings())
    add(e.name, ElementType::bushing, e.nodes[0], static_cast<long>(e.nodes[1]));
  for (const RigidLink& e : model.rigid_links())
    add(e.name, ElementType::rigid_link, e.master, static_cast<long>(e.slave));
  for (const RigidBody& e : model.rigid_bodies())
    add(e.name, ElementType::rigid_body, e.node, -1);
  return lines;
}

}  // namespace cmfm
