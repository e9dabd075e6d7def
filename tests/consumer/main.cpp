// Links against an installed cmfm: a clamped-free steel rod of 20 beams; its first bending
// frequency must match the closed form 1.8751^2 sqrt(EI / (rho A L^4)) / (2 pi) within 0.1 %.
#include <cmath>
#include <cstdio>

#include <cmfm/cmfm.hpp>

int main() {
  cmfm::Model model;
  const auto steel = model.add_material(cmfm::Material::from_poisson("steel", 200e9, 0.3, 7800));
  const cmfm::Section rod = cmfm::Section::circular_rod("rod", 0.01);
  const auto section = model.add_section(rod);
  std::size_t previous = model.add_node("n0", {0, 0, 0});
  model.fix(previous);
  for (int i = 1; i <= 20; ++i) {
    const std::size_t next = model.add_node("n" + std::to_string(i), {0.05 * i, 0, 0});
    cmfm::Beam beam{"b" + std::to_string(i), {previous, next}, section, steel};
    beam.rotary_inertia = false;
    model.add_beam(beam);
    previous = next;
  }
  const cmfm::ModalBasis modes = cmfm::undamped_modes(cmfm::assemble(model));
  const double expected =
      1.875104069 * 1.875104069 * std::sqrt(200e9 * rod.second_moment_z() / (7800 * rod.area())) / (2 * M_PI);
  std::printf("f1 = %.6f Hz, closed form %.6f Hz\n", modes.frequency_hz(0), expected);
  return std::abs(modes.frequency_hz(0) / expected - 1) < 1e-3 ? 0 : 1;
}
