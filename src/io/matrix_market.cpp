#include "cmfm/io/matrix_market.hpp"

#include "cmfm/io/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <system_error>

#include "../json_rows.hpp"
#include "atomic_write.hpp"
#include "cmfm/assembly/transducer_matrices.hpp"
#include "cmfm/error.hpp"
#include "cmfm/model/element_lines.hpp"

namespace cmfm {

namespace {

// A CSV field, quoted as RFC 4180 asks when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos)
    return text;
  std::string quoted = "\"";
  for (char c : text)
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

void write_matrix_market(const Eigen::MatrixXd& matrix, const std::string& path) {
  // Array format, column by column, as the MatrixMarket standard orders dense matrices.
  detail::write_atomically(path, [&](const std::string&, std::FILE* out) {
    bool ok = std::fprintf(out, "%%%%MatrixMarket matrix array real general\n%ld %ld\n",
                           static_cast<long>(matrix.rows()), static_cast<long>(matrix.cols())) > 0;
    for (long j = 0; ok && j < matrix.cols(); ++j)
      for (long i = 0; ok && i < matrix.rows(); ++i)
        ok = std::fprintf(out, "%.17g\n", matrix(i, j)) > 0;
    return ok;
  });
}

void write_reduced_model_files(const ReducedModel& reduced, const std::string& directory) {
  const std::filesystem::path dir(directory);
  const std::pair<const char*, const Eigen::MatrixXd*> matrices[] = {{"K_red", &reduced.stiffness},
                                                                     {"D_red", &reduced.damping},
                                                                     {"C_red", &reduced.coriolis},
                                                                     {"N2_red", &reduced.flow_stiffness},
                                                                     {"Np_red", &reduced.pressure_stiffness},
                                                                     {"V", &reduced.basis}};
  for (const auto& [name, matrix] : matrices)
    write_matrix_market(*matrix, (dir / (std::string(name) + ".mtx")).string());
  write_matrix_market(Eigen::MatrixXd(reduced.casing_inertia), (dir / "F_dis.mtx").string());
  write_matrix_market(Eigen::MatrixXd(reduced.casing_coriolis), (dir / "F_dis_C1.mtx").string());
}

void export_reduced_model(const ReducedBasis& reduced, const Vector3& casing_reference,
                          const std::string& directory) {
  nlohmann::json frequencies = nlohmann::json::array();
  for (int i = 0; i < reduced.modes.count(); ++i)
    frequencies.push_back(reduced.modes.frequency_hz(i));
  const ReducedModel& model = reduced.model;
  const nlohmann::json document{
      {"description",
       "reduced model q = V z, V^T M V = I (cmfm coriolis --reduced); C_red per kg/s, N2_red per (kg/s)^2, "
       "Np_red per Pa, F_dis = V^T (M11 R + M12) for the casing accelerations (ax, ay, az, aRx, aRy, aRz)"},
      {"basis",
       {{"undamped_modes", reduced.modes.count()},
        {"corrected_modes", reduced.corrected_modes},
        {"correction_terms", reduced.modes.coriolis_correction_terms},
        {"correction_vectors", reduced.correction_vectors},
        {"size", model.size()}}},
      {"basis_modes", reduced.modes.count()},
      {"correction_vectors", reduced.correction_vectors},
      {"undamped_frequencies_hz", frequencies},
      {"casing_reference_point_m", {casing_reference.x(), casing_reference.y(), casing_reference.z()}},
      {"K_red", detail::json_rows(model.stiffness)},
      {"D_red", detail::json_rows(model.damping)},
      {"C_red", detail::json_rows(model.coriolis)},
      {"N2_red", detail::json_rows(model.flow_stiffness)},
      {"Np_red", detail::json_rows(model.pressure_stiffness)},
      {"F_dis", detail::json_rows(model.casing_inertia)},
      {"F_dis_C1", detail::json_rows(model.casing_coriolis)}};
  // The matrices and reduced.json are one set: swapped in together or not at all. Text that is
  // not valid UTF-8 cannot occur here (no user strings), but replace keeps dump() from throwing.
  write_directory_atomically(directory, [&](const std::string& temporary) {
    write_reduced_model_files(model, temporary);
    write_file_atomically(temporary + "/reduced.json",
                          document.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  });
}

void export_reduced_model(const ReducedModel& reduced, const std::string& directory) {
  write_directory_atomically(
      directory, [&](const std::string& temporary) { write_reduced_model_files(reduced, temporary); });
}

void write_matrix_market(const SparseMatrix& matrix, const std::string& path) {
  // Written here rather than with Eigen::saveMarket, which does not report a failed write (a
  // full disk would leave a truncated file behind the rename). 17 significant digits make every
  // double round-trip.
  detail::write_atomically(path, [&](const std::string&, std::FILE* out) {
    bool ok = std::fprintf(out, "%%%%MatrixMarket matrix coordinate real general\n%ld %ld %ld\n",
                           static_cast<long>(matrix.rows()), static_cast<long>(matrix.cols()),
                           static_cast<long>(matrix.nonZeros())) > 0;
    for (long j = 0; ok && j < matrix.outerSize(); ++j) {
      for (SparseMatrix::InnerIterator it(matrix, j); it; ++it) {
        if (std::fprintf(out, "%ld %ld %.17g\n", static_cast<long>(it.row()) + 1, j + 1, it.value()) < 0) {
          ok = false;
          break;
        }
      }
    }
    return ok;
  });
}

namespace {

/// The matrices and dofs.csv of export_matrix_market into the (temporary) directory `dir`.
void write_system_files(const System& system, const std::filesystem::path& dir) {
  const std::pair<const char*, const PartitionedMatrix*> matrices[] = {
      {"M", &system.mass},      {"D", &system.damping},         {"K", &system.stiffness},
      {"C1", &system.coriolis}, {"N2", &system.flow_stiffness}, {"Np", &system.pressure_stiffness}};
  for (const auto& [name, matrix] : matrices) {
    write_matrix_market(matrix->free, (dir / (std::string(name) + ".mtx")).string());
    write_matrix_market(matrix->casing,
                        (dir / (std::string(name) + (name[1] ? "_12" : "12") + ".mtx")).string());
  }
  write_matrix_market(SparseMatrix(system.rigid_influence.sparseView(0.0, 0.0)), (dir / "R.mtx").string());
  std::ostringstream dofs;
  dofs << "index,node,direction\n";
  for (std::size_t dof = 0; dof < system.dofs.size(); ++dof) {
    const std::string& label = system.dofs.label(dof);
    dofs << dof << ',' << csv_field(label.substr(0, label.rfind('.'))) << ','
         << direction_name(system.dofs.direction_of(dof)) << '\n';
  }
  write_file_atomically((dir / "dofs.csv").string(), dofs.str());
}

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

}  // namespace

void export_matrix_market(const System& system, const std::string& directory) {
  write_directory_atomically(directory,
                             [&](const std::string& temporary) { write_system_files(system, temporary); });
}

void export_model(const Model& model, const System& system, const ExportDescription& description,
                  const std::string& directory) {
  static const char* kinds[] = {"independent", "slave", "casing", "unused"};
  const TransducerMatrices transducers = transducer_matrices(model, system);
  write_directory_atomically(directory, [&](const std::string& temporary) {
    write_system_files(system, temporary);
    std::ostringstream nodes;
    nodes << "index,name,x,y,z,kind\n";
    for (std::size_t i = 0; i < model.nodes().size(); ++i) {
      const Node& node = model.nodes()[i];
      nodes << i << ',' << csv_field(node.name) << ',' << number_text(node.position.x()) << ','
            << number_text(node.position.y()) << ',' << number_text(node.position.z()) << ','
            << kinds[static_cast<int>(system.dofs.kind(i))] << '\n';
    }
    write_file_atomically(temporary + "/nodes.csv", nodes.str());
    std::ostringstream points;
    points << "name,node_index,node\n";
    for (const auto& [name, node] : description.named_points)
      points << csv_field(name) << ',' << node << ',' << csv_field(model.nodes()[node].name) << '\n';
    write_file_atomically(temporary + "/named_points.csv", points.str());
    std::ostringstream elements;
    elements << "index,name,type,node_a,node_b\n";
    const std::vector<ElementLine> lines = element_lines(model);
    for (std::size_t i = 0; i < lines.size(); ++i)
      elements << i << ',' << csv_field(lines[i].name) << ',' << element_type_name(lines[i].type) << ','
               << lines[i].first << ',' << lines[i].second << '\n';
    write_file_atomically(temporary + "/elements.csv", elements.str());
    write_matrix_market(transducers.input_free, temporary + "/B.mtx");
    write_matrix_market(transducers.input_casing, temporary + "/B12.mtx");
    write_matrix_market(transducers.output_free, temporary + "/C.mtx");
    write_matrix_market(transducers.output_casing, temporary + "/C12.mtx");
    nlohmann::json inputs = nlohmann::json::array(), outputs = nlohmann::json::array();
    for (std::size_t k = 0; k < transducers.input_names.size(); ++k)
      inputs.push_back({{"column", k},
                        {"name", transducers.input_names[k]},
                        {"kind", k < model.actuators().size() ? "actuator" : "input"},
                        {"unit", "N"}});
    for (std::size_t k = 0; k < transducers.output_names.size(); ++k) {
      const bool acceleration = transducers.output_is_acceleration[k];
      outputs.push_back({{"row", k},
                         {"name", transducers.output_names[k]},
                         {"kind", k < model.sensors().size() ? "sensor" : "output"},
                         {"reads", acceleration ? "accelerations q'', a0" : "displacements q, x0"},
                         {"unit", acceleration ? "m/s^2" : "m"}});
    }
    nlohmann::json modal = nullptr;
    if (description.modal_damping_ratio)
      modal = {{"zeta", *description.modal_damping_ratio},
               {"applies_to",
                "every mode of a reduced model (cmfm statespace, coriolis --modal-damping); "
                "not in D.mtx"}};
    const nlohmann::json document{
        {"format", "cmfm export"},
        {"format_version", 1},
        {"source", description.source},
        {"dofs", system.size()},
        {"nodes", model.nodes().size()},
        {"operating_point",
         {{"mass_flow_kg_s", description.mass_flow}, {"pressure_pa", description.pressure}}},
        {"operating_matrices",
         "C = Phi C1, N = Phi^2 N2 + p Np; the quadratic problem (s^2 M + s (D + C) + K + N) q = f"},
        {"units",
         {{"dofs", "translations m, rotations rad (dofs.csv: ux uy uz rx ry rz)"},
          {"M", "kg, kg m, kg m^2"},
          {"K", "N/m, N/rad, N m/m, N m/rad"},
          {"D", "N s/m, ... (as K, times s)"},
          {"C1", "D per kg/s"},
          {"N2", "K per (kg/s)^2"},
          {"Np", "K per Pa"},
          {"R", "m/m, m/rad (free DOFs per unit casing motion about the casing reference point)"},
          {"casing_reference_m",
           {model.casing_reference().x(), model.casing_reference().y(), model.casing_reference().z()}}}},
        {"damping",
         {{"D",
           {{"rayleigh_alpha_per_s", model.rayleigh_alpha()},
            {"rayleigh_beta_s", model.rayleigh_beta()},
            {"bushing_dampers", !model.bushings().empty()}}},
          {"modal", modal}}},
        {"inputs", inputs},
        {"outputs", outputs}};
    write_file_atomically(temporary + "/model.json",
                          document.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  });
}

}  // namespace cmfm
