// Helpers shared by the tests: small models built through the public API.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "cmfm/cmfm.hpp"

namespace cmfm::test {

/// The "*.partial" files left anywhere under `directory` (an atomic write must leave none).
inline std::vector<std::string> partial_files(const std::filesystem::path& directory) {
  std::vector<std::string> out;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(directory)) {
    if (entry.path().string().find(".partial") != std::string::npos)
      out.push_back(entry.path().string());
  }
  return out;
}

enum class End { free, pinned, clamped };

// A straight member of `elements` beams (or tubes, when fluid >= 0) from origin along `axis`,
// with the given end conditions. Pinned = translations fixed and the rotation about the axis.
struct StraightMember {
  Model model;
  std::vector<std::size_t> nodes;
};

inline StraightMember straight_member(double length, int elements, const Section& section,
                                      const Material& material, End start, End finish,
                                      BeamTheory theory = BeamTheory::euler_bernoulli,
                                      const Vector3& axis = Vector3::UnitX(),
                                      const Vector3& orientation = Vector3::UnitZ(),
                                      const Fluid* fluid = nullptr, bool rotary_inertia = true) {
  StraightMember m;
  const std::size_t sec = m.model.add_section(section);
  const std::size_t mat = m.model.add_material(material);
  const std::size_t fl = fluid ? m.model.add_fluid(*fluid) : 0;
  const Vector3 direction = axis.normalized();
  for (int i = 0; i <= elements; ++i) {
    m.nodes.push_back(m.model.add_node("n" + std::to_string(i), direction * (length * i / elements)));
  }
  for (int i = 0; i < elements; ++i) {
    Beam beam{"e" + std::to_string(i), {m.nodes[i], m.nodes[i + 1]}, sec, mat, orientation, theory,
              rotary_inertia};
    if (fluid) {
      m.model.add_tube(beam, fl);
    } else {
      m.model.add_beam(beam);
    }
  }
  auto apply = [&](std::size_t node, End end) {
    if (end == End::clamped)
      m.model.fix(node);
    if (end == End::pinned)
      m.model.fix(node, {Direction::ux, Direction::uy, Direction::uz, Direction::rx});
  };
  apply(m.nodes.front(), start);
  apply(m.nodes.back(), finish);
  return m;
}

inline Material steel() {
  return Material::from_poisson("steel", 200e9, 0.3, 7800);
}

/// A real mechanism: two beams of a round rod (diameter 0.01 scale, 0.2 scale long each) along x,
/// the first clamped at 'a', joined at 'b'-'c' by a bushing that is stiff in everything but rz
/// (its rz stiffness 0): the second beam swings about z without strain.
inline Model hinged_beam_pair(double scale = 1.0) {
  Model model;
  const std::size_t mat = model.add_material(steel());
  const std::size_t rod = model.add_section(Section::circular_rod("rod", 0.01 * scale));
  const std::size_t a = model.add_node("a", {0, 0, 0}), b = model.add_node("b", {0.2 * scale, 0, 0});
  const std::size_t c = model.add_node("c", {0.2 * scale, 0, 0}),
                    d = model.add_node("d", {0.4 * scale, 0, 0});
  model.add_beam({"e1", {a, b}, rod, mat, Vector3::UnitZ()});
  model.add_beam({"e2", {c, d}, rod, mat, Vector3::UnitZ()});
  Bushing hinge;
  hinge.name = "hinge";
  hinge.nodes = {b, c};
  hinge.stiffness = (Eigen::Matrix<double, 6, 1>() << 1e7, 1e7, 1e7, 1e3, 1e3, 0).finished().asDiagonal();
  model.add_bushing(hinge);
  model.fix(a);
  return model;
}

}  // namespace cmfm::test
