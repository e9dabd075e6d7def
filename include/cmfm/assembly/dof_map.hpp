// cmfm/assembly/dof_map.hpp: numbering of the free DOFs after supports, rigid links and the casing.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cmfm/model/model.hpp"

namespace cmfm {

/// Maps each node of a Model to the free DOFs that remain after elimination.
///
/// Every node is one of
/// - independent: its non-fixed DOFs are free DOFs, numbered node by node;
/// - slave: it follows an independent node through rigid links (transfer() gives u = G u_master);
/// - casing: it moves with the casing, whose six DOFs x0 are prescribed (u = G x0);
/// - unused: no element, rigid body or link refers to it (it has no DOFs).
class DofMap {
 public:
  enum class NodeKind { independent, slave, casing, unused };

  /// Builds the numbering. Throws InputError for a fixed slave or casing node, a rigid-link
  /// loop, or a slave whose chain ends on another slave chain's casing *and* a support.
  explicit DofMap(const Model& model);

  /// Number of free DOFs.
  std::size_t size() const { return labels_.size(); }
  /// Number of nodes of the model it numbers.
  std::size_t node_count() const { return kind_.size(); }
  NodeKind kind(std::size_t node) const { return kind_[node]; }
  /// The independent node a slave follows (the node itself when independent).
  std::size_t master(std::size_t node) const { return master_[node]; }
  /// G of u_node = G u_master (slave), u_node = G x0 (casing), identity (independent).
  const Matrix6& transfer(std::size_t node) const { return transfer_[node]; }
  /// Free DOF index of direction d (0..5) of an independent node, or -1 if fixed / not free.
  long free_dof(std::size_t node, int direction) const {
    return kind_[node] == NodeKind::independent ? index_[6 * node + direction] : -1;
  }
  /// "node.ux" ... "node.rz" of a free DOF.
  const std::string& label(std::size_t dof) const { return labels_[dof]; }
  std::size_t node_of(std::size_t dof) const { return dof_node_[dof]; }
  int direction_of(std::size_t dof) const { return dof_direction_[dof]; }
  /// Whether any DOF is held by a support or the casing (otherwise the model floats freely and
  /// has six rigid-body modes).
  bool grounded() const { return grounded_; }
  /// "'n1' (ux,uy), 'n2' (rz)": the given free DOFs grouped by node, at most eight nodes shown.
  std::string describe(const std::vector<std::size_t>& free_dofs) const;

 private:
  std::vector<NodeKind> kind_;
  std::vector<std::size_t> master_;
  std::vector<Matrix6> transfer_;
  std::vector<long> index_;  // 6 per node
  std::vector<std::string> node_names_;
  std::vector<std::string> labels_;
  std::vector<std::size_t> dof_node_;
  std::vector<int> dof_direction_;
  bool grounded_ = false;
};

}  // namespace cmfm
