// cmfm/io/vtu_file.hpp: mode shapes as ParaView files (VTK XML unstructured grids, .vtu, and a
// .pvd collection that opens them as one animation, a mode per time step).
//
// Each .vtu holds the whole model at rest:
//   points  the model's nodes first (point i is node i), then, for every tube and every beam of
//           circular section, a ring of VtuOptions::ring_points points on the outer surface at
//           each of its two ends;
//   cells   a line per beam, tube, truss, bushing and rigid link, a vertex per rigid body, and
//           the tube surfaces as quadrilaterals between the rings of an element;
//   point data
//           displacement [scaled, see mode_shape.hpp] and rotation: the mode at the chosen phase;
//           for a Coriolis (complex) mode also displacement_real, displacement_imaginary,
//           rotation_real and rotation_imaginary; node: the node a point belongs to;
//   cell data
//           element_kind: 0 beam, 1 tube, 2 truss, 3 bushing, 4 rigid link, 5 tube surface,
//           6 rigid body;
//   field data
//           frequency_hz, growth_rate_per_s, scale (ModeShape).
// A surface point P of a node moves with the node as a rigid cross-section (small rotations):
// u_P = u + theta x (P - x_node). ParaView's "Warp By Vector" on displacement draws the mode.
//
// The format is VTK's (https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html),
// written as ASCII with 17 significant digits, so the files read back exactly.
#pragma once

#include <string>
#include <vector>

#include "cmfm/modal/mode_shape.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm {

struct VtuOptions {
  int ring_points = 16;  ///< points around each tube surface ring (3 to 256)
  bool surfaces = true;  ///< write the tube surfaces (off: the centre lines only)
  double phase = 0.0;    ///< [rad] the phase of a complex mode written as displacement
};

/// The .vtu document of one mode shape. Throws InputError for bad options or a shape with a
/// node count other than the model's.
std::string mode_shape_vtu(const Model& model, const ModeShape& shape, const VtuOptions& options = {});

/// The file stem of a mode shape ("mode 1" -> "mode_1"): letters, digits and '_' only.
std::string vtu_file_stem(const ModeShape& shape);

/// Writes STEM.vtu for every shape, modes.pvd (the collection, a shape per time step 1, 2, ...) and
/// modes.json (per shape: the file, name, label, frequency, growth rate) to `directory`, as one set
/// (io/atomic_file.hpp: the old set or the new one, never a mixture). Throws InputError for two
/// shapes of the same stem, for bad options and for a directory that is in the way, IoError when
/// a write fails.
void write_mode_shapes_vtu(const Model& model, const std::vector<ModeShape>& shapes,
                           const std::string& directory, const VtuOptions& options = {});

}  // namespace cmfm
