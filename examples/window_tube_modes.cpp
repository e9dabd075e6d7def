// window_tube_modes: the undamped modes of the window-shaped Coriolis tube of thesis ch. 2.
//
// Sample runs:
//   ./build/examples/window_tube_modes
//   ./build/examples/window_tube_modes 20        (the first 20 modes)
//
// Description:
//   The model of examples/window_cmfm.yaml built through the C++ API instead of a model file: a
//   stainless tube (0.7 mm x 0.1 mm) bent into an inverted U, W = 89.5 mm wide and H = 93.5 mm
//   high, with 5 mm bends at the two top corners, filled with air and clamped to the casing at both
//   feet (thesis Fig. 2.2 axes: the window in the x-z plane, z up). docs/examples.md says where the
//   dimensions come from. The program prints each mode's frequency and its effective modal mass
//   for the six casing motions, which tells the swing (y, Rx), in-plane (x, Ry) and twist (Rz)
//   modes apart; thesis Table 2.1 has 39.7, 60.3 and 87.0 Hz for the first three.
//
// The steps:
//   1. the material, the tube section and the fluid;
//   2. the tube path: corner points, bend radii, element sizes, and the points where nodes must lie;
//   3. add_tube_path: nodes, oriented tube elements and the clamped feet;
//   4. assembly and modes; 5. the participation of each mode in the casing motions.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "cmfm/cmfm.hpp"

int main(int argc, char** argv) try {
  const int mode_count = argc > 1 ? std::atoi(argv[1]) : 8;

  // 1. AISI 316, the 0.7 mm x 0.1 mm tube of thesis App. C, air (Table 2.1 is for an air-filled tube).
  cmfm::Model model;
  cmfm::TubeRun window;
  window.name = "window";
  window.material = model.add_material(cmfm::Material::from_poisson("aisi316", 193e9, 0.3, 8000));
  window.section = model.add_section(cmfm::Section::circular_tube("tube", 0.7e-3, 0.1e-3));
  window.fluid = model.add_fluid({"air", 1.2, 0.0});

  // 2. The centre line from the left foot over the top to the right foot, elements of at most
  //    2 mm, 16 per bend. Nodes at the actuators (x = +-3W/8) and sensors (x = +-W/4) of the
  //    model file, given as arc lengths from the inlet foot to the middle of the top tube +- x.
  const double width = 0.0895, height = 0.0935, radius = 5e-3;
  window.path.corners = {
      {-width / 2, 0, 0}, {-width / 2, 0, height}, {width / 2, 0, height}, {width / 2, 0, 0}};
  window.path.bend_radii = {radius, radius};
  window.path.max_element_length = 2e-3;
  window.path.elements_per_bend = 16;
  const double top_middle = (height - radius) + cmfm::pi * radius / 2 + (width / 2 - radius);
  for (double x : {3 * width / 8, -3 * width / 8, width / 4, -width / 4})
    window.path.stations.push_back(top_middle + x);

  // 3. Both feet clamped to the casing; its rotations are taken about the origin, between them.
  window.inlet.kind = window.outlet.kind = cmfm::TubeEnd::Kind::casing;
  const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(model, window);
  model.set_casing_reference({0, 0, 0});

  // 4. Assemble and solve.
  const cmfm::System system = cmfm::assemble(model);
  cmfm::ModalOptions options;
  options.count = mode_count;
  const cmfm::ModalBasis modes = cmfm::undamped_modes(system, options);

  // 5. Effective modal mass per casing direction: Gamma^2 with Gamma = V^T (M11 R + M12).
  const Eigen::MatrixXd participation =
      modes.shapes.transpose() *
      (system.mass.free * system.rigid_influence + Eigen::MatrixXd(system.mass.casing));
  std::printf("window tube: %zu nodes, %zu tube elements, %zu free DOFs, length %.6f m\n",
              model.nodes().size(), mesh.tubes.size(), system.size(), mesh.path.length);
  std::printf("%5s %12s   effective modal mass [kg] or inertia [kg m^2] for casing motion\n", "mode",
              "f [Hz]");
  std::printf("%5s %12s   %13s %13s %13s %13s %13s %13s\n", "", "", "x", "y", "z", "Rx", "Ry", "Rz");
  for (int i = 0; i < modes.count(); ++i) {
    std::printf("%5d %12.6f  ", i + 1, modes.frequency_hz(i));
    for (int d = 0; d < 6; ++d)
      std::printf(" %13.6e", participation(i, d) * participation(i, d));
    std::printf("\n");
  }
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "window_tube_modes: %s\n", error.what());
  return 1;
}
