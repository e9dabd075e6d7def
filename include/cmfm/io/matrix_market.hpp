// cmfm/io/matrix_market.hpp: MatrixMarket export of the assembled matrices and the DOF map.
//
// Files are written at full precision (17 significant digits, so that a double round-trips), each
// atomically, and a directory of them as one set (cmfm/io/atomic_file.hpp): a failed export never
// leaves a half-written file or a directory that mixes two exports.
#pragma once

#include <map>
#include <string>

#include <Eigen/Core>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/modal/reduced_model.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm {

/// Writes one sparse matrix as "%%MatrixMarket matrix coordinate real general". Throws
/// InputError when the path is in the way (a directory, a FIFO, a device) and IoError when the
/// write fails (a full disk, no permission), naming the path.
void write_matrix_market(const SparseMatrix& matrix, const std::string& path);

/// Writes one dense matrix as "%%MatrixMarket matrix array real general" (column-major).
void write_matrix_market(const Eigen::MatrixXd& matrix, const std::string& path);

/// Writes into `directory` (created if missing, replaced as a set by write_directory_atomically;
/// refused if it holds files that are not an earlier cmfm export): M.mtx, D.mtx, K.mtx, C1.mtx, N2.mtx,
/// Np.mtx (free-free), M12.mtx, D12.mtx, K12.mtx, C1_12.mtx, N2_12.mtx, Np_12.mtx (free x casing), R.mtx
/// (rigid-body influence) and dofs.csv ("index,node,direction", 0-based index = row in the matrices), and the
/// manifest kManifestName.
void export_matrix_market(const System& system, const std::string& directory);

/// The same set and the geometry a script needs to use it: nodes.csv ("index,name,x,y,z,kind", a
/// row per node of `model`, positions in m with 17 digits, kind independent, slave, casing or
/// unused as DofMap numbers it) and named_points.csv ("name,node_index,node": every named point,
/// ModelFile::named_points, with the node it snapped to).
void export_matrix_market(const Model& model, const System& system,
                          const std::map<std::string, std::size_t>& named_points,
                          const std::string& directory);

/// Writes a reduced model into `directory` (created if missing, replaced as a set as
/// export_matrix_market's), dense: K_red.mtx, D_red.mtx,
/// C_red.mtx (per kg/s), N2_red.mtx (per (kg/s)^2), Np_red.mtx (per Pa), F_dis.mtx (m x 6,
/// V^T (M11 R + M12)), F_dis_C1.mtx (m x 6, V^T (C1 R + C1_12) per kg/s) and V.mtx (the basis).
void export_reduced_model(const ReducedModel& reduced, const std::string& directory);

/// The same set and `reduced.json`: a description, the basis (undamped modes, corrected modes,
/// correction terms and vectors, size), the undamped frequencies [Hz], the casing reference point
/// [m] of F_dis and every reduced matrix as rows, so that a script needs one file (what
/// `cmfm coriolis --reduced DIR` writes).
void export_reduced_model(const ReducedBasis& reduced, const Vector3& casing_reference,
                          const std::string& directory);

/// The files of export_reduced_model, written one by one into an existing `directory` (for a set
/// with more files in it, inside write_directory_atomically).
void write_reduced_model_files(const ReducedModel& reduced, const std::string& directory);

}  // namespace cmfm
