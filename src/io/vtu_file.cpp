#include "cmfm/io/vtu_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <set>
#include <sstream>

#include "cmfm/constants.hpp"
#include "cmfm/error.hpp"
#include "cmfm/io/atomic_file.hpp"
#include "cmfm/model/element_lines.hpp"

namespace cmfm {

namespace {

/// The cell kind of the tube surfaces, after the ElementType numbers (element_lines.hpp).
constexpr int kTubeSurface = 5;

/// VTK cell types (vtkCellType.h).
constexpr int kVtkVertex = 1, kVtkLine = 3, kVtkQuad = 9;

/// The grid: points with their node and offset from it, cells as point lists.
struct Grid {
  std::vector<Vector3> positions;
  std::vector<std::size_t> point_node;  // the node whose motion a point follows
  std::vector<std::vector<std::size_t>> cells;
  std::vector<int> cell_types;
  std::vector<int> cell_kinds;

  void add_cell(std::vector<std::size_t> points, int type, int kind) {
    cells.push_back(std::move(points));
    cell_types.push_back(type);
    cell_kinds.push_back(kind);
  }
};

/// Two unit vectors perpendicular to `axis` and to each other (any pair: the ring is circular).
std::pair<Vector3, Vector3> perpendicular_pair(const Vector3& axis) {
  const Vector3 helper = std::abs(axis.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY();
  const Vector3 first = axis.cross(helper).normalized();
  return {first, axis.cross(first)};
}

Grid build_grid(const Model& model, const VtuOptions& options) {
  Grid grid;
  const auto& nodes = model.nodes();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    grid.positions.push_back(nodes[i].position);
    grid.point_node.push_back(i);
  }
  for (const ElementLine& line : element_lines(model)) {
    if (line.second < 0)
      grid.add_cell({line.first}, kVtkVertex, static_cast<int>(line.type));
    else
      grid.add_cell({line.first, static_cast<std::size_t>(line.second)}, kVtkLine,
                    static_cast<int>(line.type));
  }
  if (!options.surfaces)
    return grid;
  // The outer surface of every circular tube or beam: a ring at each end, quadrilaterals between.
  auto surface = [&](const Beam& element) {
    const double radius = model.sections()[element.section].outer_diameter() / 2;
    if (!(radius > 0))
      return;
    const Vector3 start = nodes[element.nodes[0]].position, end = nodes[element.nodes[1]].position;
    const auto [first, second] = perpendicular_pair((end - start).normalized());
    const std::size_t ring = static_cast<std::size_t>(options.ring_points);
    const std::size_t base = grid.positions.size();
    for (std::size_t side = 0; side < 2; ++side) {
      const Vector3& centre = side == 0 ? start : end;
      for (std::size_t k = 0; k < ring; ++k) {
        const double angle = 2 * pi * static_cast<double>(k) / static_cast<double>(ring);
        grid.positions.push_back(centre + radius * (std::cos(angle) * first + std::sin(angle) * second));
        grid.point_node.push_back(element.nodes[side]);
      }
    }
    for (std::size_t k = 0; k < ring; ++k) {
      const std::size_t next = (k + 1) % ring;
      grid.add_cell({base + k, base + next, base + ring + next, base + ring + k}, kVtkQuad, kTubeSurface);
    }
  };
  for (const Tube& element : model.tubes())
    surface(element.beam);
  for (const Beam& element : model.beams())
    surface(element);
  return grid;
}

/// %.17g: every double reads back exactly.
void write_number(std::ostringstream& out, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value == 0 ? 0.0 : value);  // no "-0"
  out << text;
}

void write_vectors(std::ostringstream& out, const std::string& name, const std::vector<Vector3>& values) {
  out << "        <DataArray type=\"Float64\" Name=\"" << name
      << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vector3& value : values) {
    out << "          ";
    for (int c = 0; c < 3; ++c) {
      write_number(out, value(c));
      out << (c < 2 ? " " : "\n");
    }
  }
  out << "        </DataArray>\n";
}

template <class Values>
void write_integers(std::ostringstream& out, const char* type, const std::string& name,
                    const Values& values) {
  out << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\" format=\"ascii\">\n          ";
  std::size_t column = 0;
  for (const auto value : values) {
    out << value << (++column % 20 == 0 ? "\n          " : " ");
  }
  out << "\n        </DataArray>\n";
}

/// Characters that may not stand in an XML comment or attribute as they are.
std::string xml_comment_text(const std::string& text) {
  std::string out;
  for (char c : text)
    out += (c == '-' || c == '<' || c == '>' || c == '&' || c == '"' || static_cast<unsigned char>(c) < 32)
               ? ' '
               : c;
  return out;
}

void check_options(const VtuOptions& options) {
  if (options.ring_points < 3 || options.ring_points > 256)
    throw InputError("ring points " + std::to_string(options.ring_points), "is not between 3 and 256",
                     "give 16 (the default) or another count from 3 to 256");
  if (!std::isfinite(options.phase))
    throw InputError("phase", "is not finite", "give the phase in radians");
}

}  // namespace

std::string vtu_file_stem(const ModeShape& shape) {
  std::string stem;
  for (char c : shape.name)
    stem += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return stem.empty() ? "shape" : stem;
}

std::string mode_shape_vtu(const Model& model, const ModeShape& shape, const VtuOptions& options) {
  check_options(options);
  if (static_cast<std::size_t>(shape.node_motion.rows()) != model.nodes().size() ||
      shape.node_motion.cols() != 6)
    throw InputError(shape.name,
                     "has the motion of " + std::to_string(shape.node_motion.rows()) + " nodes, the model " +
                         std::to_string(model.nodes().size()),
                     "make the shape from the same model (mode_shape)");
  const Grid grid = build_grid(model, options);
  // The motion of a point: its node's, with the rotation's share at the offset (u + theta x r).
  const std::size_t points = grid.positions.size();
  auto field = [&](const Eigen::MatrixXcd& motion, bool rotation) {
    std::vector<Vector3> values(points);
    for (std::size_t p = 0; p < points; ++p) {
      const std::size_t node = grid.point_node[p];
      const Eigen::Vector3cd u = motion.row(static_cast<Eigen::Index>(node)).leftCols<3>().transpose();
      const Eigen::Vector3cd theta = motion.row(static_cast<Eigen::Index>(node)).rightCols<3>().transpose();
      if (rotation) {
        values[p] = theta.real();
        continue;
      }
      const Eigen::Vector3cd offset =
          (grid.positions[p] - model.nodes()[node].position).cast<std::complex<double>>();
      values[p] = (u + theta.cross(offset)).real();
    }
    return values;
  };
  const Eigen::MatrixXcd at_phase = shape.node_motion * std::polar(1.0, options.phase);

  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n";
  out << "<!-- cmfm mode shape: " << xml_comment_text(shape.name) << ", ";
  write_number(out, shape.frequency_hz);
  out << " Hz" << (shape.label.empty() ? "" : ", " + xml_comment_text(shape.label)) << " -->\n";
  out << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <FieldData>\n";
  for (const auto& [name, value] : {std::pair<const char*, double>{"frequency_hz", shape.frequency_hz},
                                    {"growth_rate_per_s", shape.growth_rate},
                                    {"scale", shape.scale}}) {
    out << "      <DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfTuples=\"1\" format=\"ascii\">";
    write_number(out, value);
    out << "</DataArray>\n";
  }
  out << "    </FieldData>\n";
  out << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfCells=\"" << grid.cells.size() << "\">\n";
  out << "      <PointData Vectors=\"displacement\">\n";
  write_vectors(out, "displacement", field(at_phase, false));
  write_vectors(out, "rotation", field(at_phase, true));
  if (shape.complex) {
    const Eigen::MatrixXcd imaginary = shape.node_motion * std::complex<double>(0, -1);  // Im u = Re(-i u)
    write_vectors(out, "displacement_real", field(shape.node_motion, false));
    write_vectors(out, "displacement_imaginary", field(imaginary, false));
    write_vectors(out, "rotation_real", field(shape.node_motion, true));
    write_vectors(out, "rotation_imaginary", field(imaginary, true));
  }
  write_integers(out, "Int64", "node", grid.point_node);
  out << "      </PointData>\n      <CellData>\n";
  write_integers(out, "Int32", "element_kind", grid.cell_kinds);
  out << "      </CellData>\n      <Points>\n";
  write_vectors(out, "position", grid.positions);
  out << "      </Points>\n      <Cells>\n";
  std::vector<std::size_t> connectivity, offsets;
  for (const auto& cell : grid.cells) {
    connectivity.insert(connectivity.end(), cell.begin(), cell.end());
    offsets.push_back(connectivity.size());
  }
  write_integers(out, "Int64", "connectivity", connectivity);
  write_integers(out, "Int64", "offsets", offsets);
  write_integers(out, "UInt8", "types", grid.cell_types);
  out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return out.str();
}

void write_mode_shapes_vtu(const Model& model, const std::vector<ModeShape>& shapes,
                           const std::string& directory, const VtuOptions& options) {
  check_options(options);
  std::set<std::string> stems;
  for (const ModeShape& shape : shapes) {
    if (!stems.insert(vtu_file_stem(shape)).second)
      throw InputError(shape.name, "has the file name " + vtu_file_stem(shape) + ".vtu of another shape",
                       "give the shapes distinct names");
  }
  // Every document is formed before anything is written: a bad shape leaves no directory.
  std::vector<std::string> documents;
  for (const ModeShape& shape : shapes)
    documents.push_back(mode_shape_vtu(model, shape, options));
  std::ostringstream collection;
  collection << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                "byte_order=\"LittleEndian\">\n  <Collection>\n";
  nlohmann::json listing = nlohmann::json::array();
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const std::string file = vtu_file_stem(shapes[i]) + ".vtu";
    collection << "    <DataSet timestep=\"" << i + 1 << "\" group=\"\" part=\"0\" file=\"" << file
               << "\"/>\n";
    listing.push_back({{"file", file},
                       {"timestep", i + 1},
                       {"name", shapes[i].name},
                       {"label", shapes[i].label},
                       {"frequency_hz", shapes[i].frequency_hz},
                       {"growth_rate_per_s", shapes[i].growth_rate},
                       {"complex", shapes[i].complex},
                       {"scale", shapes[i].scale}});
  }
  collection << "  </Collection>\n</VTKFile>\n";
  const std::string listing_text =
      nlohmann::json{{"format", "cmfm mode shapes"}, {"format_version", 1}, {"shapes", listing}}.dump(
          2, ' ', false, nlohmann::json::error_handler_t::replace) +
      "\n";
  write_directory_atomically(directory, [&](const std::string& temporary) {
    for (std::size_t i = 0; i < shapes.size(); ++i)
      write_file_atomically(temporary + "/" + vtu_file_stem(shapes[i]) + ".vtu", documents[i]);
    write_file_atomically(temporary + "/modes.pvd", collection.str());
    write_file_atomically(temporary + "/modes.json", listing_text);
  });
}

}  // namespace cmfm
