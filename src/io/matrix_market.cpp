#include "cmfm/io/matrix_market.hpp"

#include "cmfm/io/atomic_file.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "atomic_write.hpp"
#include "cmfm/error.hpp"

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

void export_matrix_market(const System& system, const std::string& directory) {
  write_directory_atomically(directory, [&](const std::string& temporary) {
    const std::filesystem::path dir(temporary);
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
  });
}

}  // namespace cmfm
