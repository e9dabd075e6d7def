// window_tube_modes: the undamped modes of a window-shaped Coriolis tube.
//
// Sample runs:
//   ./build/examples/window_tube_modes
//   ./build/examples/window_tube_modes 20        (the first 20 modes)
//
// Description:
//   A stainless tube bent into a rectangular window (thesis Fig. 2.2 axes: the window lies in the
//   x-z plane, z up) is clamped to the casing at both feet and filled with water. The program
//   builds the model through the C++ API, assembles M, K, C1, N2 and Np, computes the undamped
//   modes and prints, for each mode, its frequency and its effective modal mass for the six
//   casing motions (which tells a swing mode from an in-plane or a twist mode), then the lowest
//   frequencies again at a mass flow, to show how little the flow changes them.
//
// The steps:
//   1. materials, the tube section and the fluid;
//   2. the tube centre line: a polyline with a rounded corner at the top two corners, split
//      into straight tube elements;
//   3. the feet attached to the casing (prescribed motion, reference point at the origin);
//   4. assembly and modes; 5. the participation of each mode in the casing motions.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

#include "cmfm/cmfm.hpp"

namespace {

// Points along a polyline whose inner corners are rounded with the given radius, at most
// max_length apart on straight parts and arc_elements per rounded corner.
std::vector<cmfm::Vector3> rounded_polyline(const std::vector<cmfm::Vector3>& corners, double radius,
                                            double max_length, int arc_elements) {
  std::vector<cmfm::Vector3> points{corners.front()};
  auto straight_to = [&](const cmfm::Vector3& end) {
    const cmfm::Vector3 start = points.back();
    const int pieces = std::max(1, static_cast<int>(std::ceil((end - start).norm() / max_length)));
    for (int i = 1; i <= pieces; ++i)
      points.push_back(start + (end - start) * (double(i) / pieces));
  };
  for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
    const cmfm::Vector3 in = (corners[k] - corners[k - 1]).normalized();
    const cmfm::Vector3 out = (corners[k + 1] - corners[k]).normalized();
    const double turn = std::acos(std::clamp(in.dot(out), -1.0, 1.0));
    const double setback = radius * std::tan(turn / 2);
    straight_to(corners[k] - setback * in);
    // Arc from the tangent point on the incoming leg to the one on the outgoing leg.
    const cmfm::Vector3 centre = points.back() + radius * (out - in.dot(out) * in).normalized();
    const cmfm::Vector3 from = points.back() - centre;
    const cmfm::Vector3 axis = in.cross(out).normalized();
    for (int i = 1; i <= arc_elements; ++i) {
      const double angle = turn * i / arc_elements;
      points.push_back(centre + std::cos(angle) * from + std::sin(angle) * axis.cross(from));
    }
  }
  straight_to(corners.back());
  return points;
}

}  // namespace

int main(int argc, char** argv) try {
  const int mode_count = argc > 1 ? std::atoi(argv[1]) : 8;

  // 1. Stainless steel 316, a 6 mm x 0.5 mm tube, water at 1 bar gauge.
  cmfm::Model model;
  const auto steel = model.add_material(cmfm::Material::from_poisson("stainless", 193e9, 0.3, 8000));
  const auto section = model.add_section(cmfm::Section::circular_tube("tube", 6e-3, 0.5e-3));
  const auto water = model.add_fluid({"water", 998.0, 1e5});

  // 2. The window: legs 0.20 m high, 0.25 m wide, corner radius 30 mm, elements <= 5 mm.
  const double width = 0.25, height = 0.20;
  const auto points = rounded_polyline(
      {{-width / 2, 0, 0}, {-width / 2, 0, height}, {width / 2, 0, height}, {width / 2, 0, 0}}, 0.03, 5e-3,
      8);
  std::vector<std::size_t> nodes;
  for (std::size_t i = 0; i < points.size(); ++i)
    nodes.push_back(model.add_node("p" + std::to_string(i), points[i]));
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    // The orientation vector y is normal to the window plane, never parallel to an element.
    model.add_tube(
        {"t" + std::to_string(i), {nodes[i], nodes[i + 1]}, section, steel, cmfm::Vector3::UnitY()}, water);
  }

  // 3. Both feet clamped to the casing; casing rotations are taken about the origin.
  model.attach_to_casing(nodes.front());
  model.attach_to_casing(nodes.back());
  model.set_casing_reference({0, 0, 0});

  // 4. Assemble and solve.
  const cmfm::System system = cmfm::assemble(model);
  cmfm::ModalOptions options;
  options.count = mode_count;
  const cmfm::ModalBasis modes = cmfm::undamped_modes(system, options);

  // 5. Effective modal mass per casing direction: Gamma = V^T (M11 R + M12).
  const Eigen::MatrixXd participation =
      modes.shapes.transpose() *
      (system.mass.free * system.rigid_influence + Eigen::MatrixXd(system.mass.casing));
  std::printf("window tube: %zu nodes, %zu free DOFs, %zu tube elements\n", model.nodes().size(),
              system.size(), model.tubes().size());
  std::printf("%5s %12s   effective modal mass [g] or inertia [g m^2] for casing motion\n", "mode", "f [Hz]");
  std::printf("%5s %12s   %9s %9s %9s %9s %9s %9s\n", "", "", "x", "y", "z", "Rx", "Ry", "Rz");
  for (int i = 0; i < modes.count(); ++i) {
    std::printf("%5d %12.4f  ", i + 1, modes.frequency_hz(i));
    for (int d = 0; d < 6; ++d)
      std::printf(" %9.4f", 1e3 * participation(i, d) * participation(i, d));
    std::printf("\n");
  }

  // Flow changes the undamped frequencies only through N2 (centrifugal + steady force): tiny.
  options.mass_flow = 0.1;  // kg/s
  options.pressure = 1e5;   // Pa
  const cmfm::ModalBasis flowing = cmfm::undamped_modes(system, options);
  std::printf("at 0.1 kg/s and 1 bar: f1 = %.6f Hz (%.2e relative change)\n", flowing.frequency_hz(0),
              flowing.frequency_hz(0) / modes.frequency_hz(0) - 1.0);
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "window_tube_modes: %s\n", error.what());
  return 1;
}
