// cmfm/io/mat_file.hpp: MATLAB v5 .mat files (matio), for state-space models and other exports.
#pragma once

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

namespace cmfm {

/// One variable of a .mat file: a real dense matrix (a scalar is 1x1), a character string, or a
/// cell array (column) of strings (MATLAB: {'a'; 'b'}).
struct MatVariable {
  std::string name;  ///< a valid MATLAB name: a letter, then letters, digits, '_' (at most 63)
  std::variant<Eigen::MatrixXd, std::string, std::vector<std::string>> value;
};

/// Writes the variables to `path` as a MATLAB v5 .mat file (uncompressed), through a temporary
/// file in the same directory that is renamed into place: a failure leaves no partial file and an
/// old file intact. Throws InputError for an invalid or duplicate variable name (naming it) and
/// for something in the way of the path (a directory, a FIFO, a device, a missing directory), and
/// IoError when the write itself fails (no permission, a full disk, a failed matio write or
/// rename; naming the path).
void write_mat_file(const std::string& path, const std::vector<MatVariable>& variables);

/// Reads the variables of a MATLAB v5 .mat file (also v7's compressed variables; not v4 or the HDF5
/// of v7.3) that have a MatVariable form: real numeric matrices (as doubles), character strings
/// (1 x n) and cells of strings; other variables are skipped. The file is read only when it is a
/// regular file of at most 64 MiB, and its compressed variables inflate to at most 64 MiB in all;
/// every size in it is checked against the bytes there before anything is allocated. Throws
/// InputError naming the path (and the byte) when the file cannot be read or is not intact.
/// `skipped`, when given, receives the names of the variables skipped.
std::vector<MatVariable> read_mat_file(const std::string& path, std::vector<std::string>* skipped = nullptr);

}  // namespace cmfm
