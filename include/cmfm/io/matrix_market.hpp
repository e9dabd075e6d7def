// cmfm/io/matrix_market.hpp: MatrixMarket export of the assembled matrices and the DOF map.
//
// Files are written at full precision (17 significant digits, so that a double round-trips), each
// atomically, and a directory of them as one set (cmfm/io/atomic_file.hpp): a failed export never
// leaves a half-written file or a directory that mixes two exports.
#pragma once

#include <map>
#include <optional>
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

/// What export_model writes beside the matrices (from the model file).
struct ExportDescription {
  std::map<std::string, std::size_t> named_points;  ///< "tube.point" -> node (ModelFile::named_points)
  double mass_flow = 0.0;                           ///< the operating point [kg/s]
  double pressure = 0.0;                            ///< [Pa]
  /// zeta of every mode when the model has modal damping (applied in reduced models, not in D).
  std::optional<double> modal_damping_ratio;
  std::string source;  ///< the model file, for the record
};

/// export_matrix_market's set and everything a script needs to use the matrices without reverse
/// engineering (docs/export-format.md):
///   nodes.csv          index,name,x,y,z,kind: every node (positions [m], 17 digits; kind
///                      independent, slave, casing or unused as DofMap numbers it)
///   named_points.csv   name,node_index,node: every named point and the node it snapped to
///   elements.csv       index,name,type,node_a,node_b: beams, tubes, trusses, bushings, rigid
///                      links (node indices; a rigid link is master, slave) and rigid bodies (node_b -1)
///   B.mtx, B12.mtx     the inputs (actuators, then named inputs) on the free DOFs (n x inputs) and
///                      their reactions on the casing DOFs (6 x inputs) [N per unit input]
///   C.mtx, C12.mtx     the outputs (sensors, then named outputs) on the free DOFs (outputs x n) and
///                      on the casing DOFs (outputs x 6)
///   model.json         the operating point, the units of every matrix, the damping actually used
///                      (D.mtx: Rayleigh alpha, beta and the bushing dampers; the modal damping
///                      ratio, which D does not hold), the input and output names, kinds and units
/// Throws as export_matrix_market.
void export_model(const Model& model, const System& system, const ExportDescription& description,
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
