// Private: a dense matrix as JSON rows [[a11, a12, ...], ...], for the files both libraries write
// (the state-space file, reduced.json). Doubles are written with 17 significant digits by
// nlohmann::json, which round-trips every one.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace cmfm::detail {

inline nlohmann::json json_rows(const Eigen::MatrixXd& matrix) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < matrix.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < matrix.cols(); ++j)
      row.push_back(matrix(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace cmfm::detail
