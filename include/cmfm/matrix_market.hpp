// cmfm/matrix_market.hpp: MatrixMarket export of the assembled matrices and the DOF map.
//
// Files are written at full precision (17 significant digits, so that a double round-trips)
// to a temporary name in the same directory and renamed into place: a failed export never
// leaves a half-written file.
#pragma once

#include <string>

#include <Eigen/Core>

#include "cmfm/assembly.hpp"
#include "cmfm/reduced_model.hpp"

namespace cmfm {

/// Writes one sparse matrix as "%%MatrixMarket matrix coordinate real general". Throws
/// InputError naming the path when it cannot be written.
void write_matrix_market(const SparseMatrix& matrix, const std::string& path);

/// Writes one dense matrix as "%%MatrixMarket matrix array real general" (column-major).
void write_matrix_market(const Eigen::MatrixXd& matrix, const std::string& path);

/// Writes into `directory` (created if missing): M.mtx, D.mtx, K.mtx, C1.mtx, N2.mtx, Np.mtx
/// (free-free), M12.mtx, D12.mtx, K12.mtx, C1_12.mtx, N2_12.mtx, Np_12.mtx (free x casing),
/// R.mtx (rigid-body influence) and dofs.csv ("index,node,direction", 0-based index = row in
/// the matrices).
void export_matrix_market(const System& system, const std::string& directory);

/// Writes a reduced model into `directory` (created if missing), dense: K_red.mtx, D_red.mtx,
/// C_red.mtx (per kg/s), N2_red.mtx (per (kg/s)^2), Np_red.mtx (per Pa), F_dis.mtx (m x 6,
/// V^T (M11 R + M12)), F_dis_C1.mtx (m x 6, V^T (C1 R + C1_12) per kg/s) and V.mtx (the basis).
void export_reduced_model(const ReducedModel& reduced, const std::string& directory);

}  // namespace cmfm
