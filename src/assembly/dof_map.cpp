#include "cmfm/assembly/dof_map.hpp"

#include <map>

#include "cmfm/elements/element_matrices.hpp"
#include "cmfm/error.hpp"

namespace cmfm {

DofMap::DofMap(const Model& model) {
  const std::size_t n = model.nodes().size();
  const auto& nodes = model.nodes();
  kind_.assign(n, NodeKind::unused);
  master_.resize(n);
  transfer_.assign(n, Matrix6::Identity());
  index_.assign(6 * n, -1);
  for (const Node& node : model.nodes())
    node_names_.push_back(node.name);

  // A node is used when something refers to it.
  std::vector<bool> used(n, false);
  for (const Beam& beam : model.beams())
    used[beam.nodes[0]] = used[beam.nodes[1]] = true;
  for (const Tube& tube : model.tubes())
    used[tube.beam.nodes[0]] = used[tube.beam.nodes[1]] = true;
  for (const Truss& truss : model.trusses())
    used[truss.nodes[0]] = used[truss.nodes[1]] = true;
  for (const RigidBody& body : model.rigid_bodies())
    used[body.node] = true;
  for (const Bushing& bushing : model.bushings())
    used[bushing.nodes[0]] = used[bushing.nodes[1]] = true;
  std::vector<long> link_master(n, -1);
  for (const RigidLink& link : model.rigid_links()) {
    used[link.master] = used[link.slave] = true;
    link_master[link.slave] = static_cast<long>(link.master);
  }

  const auto& fixed = model.fixed_dofs();
  const auto& casing = model.casing_attached();
  auto any_fixed = [&](std::size_t node) {
    for (bool f : fixed[node])
      if (f)
        return true;
    return false;
  };

  for (std::size_t i = 0; i < n; ++i) {
    master_[i] = i;
    if (!used[i])
      continue;
    if (link_master[i] < 0) {
      if (casing[i]) {
        if (any_fixed(i)) {
          throw InputError(
              "node '" + nodes[i].name + "'", "is both attached to the casing and fixed to the ground",
              "remove the support or the casing attachment", {Entity::Kind::node, nodes[i].name});
        }
        kind_[i] = NodeKind::casing;
        transfer_[i] = rigid_transfer(model.casing_reference(), nodes[i].position);
      } else {
        kind_[i] = NodeKind::independent;
      }
      continue;
    }
    if (any_fixed(i) || casing[i]) {
      throw InputError("node '" + nodes[i].name + "'",
                       "is the slave of a rigid link and also fixed or attached to the casing",
                       "fix or attach its master node instead", {Entity::Kind::node, nodes[i].name});
    }
    // Walk up the chain of rigid links: u_i = G u_root, composing rigid transfers.
    std::size_t root = i;
    std::size_t steps = 0;
    while (link_master[root] >= 0) {
      root = static_cast<std::size_t>(link_master[root]);
      if (++steps > n) {
        throw InputError("node '" + nodes[i].name + "'", "lies on a loop of rigid links",
                         "make the rigid links a tree: every chain must end at a node that is not a slave",
                         {Entity::Kind::node, nodes[i].name});
      }
    }
    master_[i] = root;
    kind_[i] = NodeKind::slave;
    transfer_[i] = rigid_transfer(nodes[root].position, nodes[i].position);
    if (casing[root]) {
      kind_[i] = NodeKind::casing;
      transfer_[i] = rigid_transfer(model.casing_reference(), nodes[i].position);
    }
  }
  // A slave whose root is unused in its own right is still independent (the root is used by
  // the link); casing roots were handled above.
  for (std::size_t i = 0; i < n; ++i) {
    if (kind_[i] == NodeKind::casing)
      grounded_ = true;
    if (kind_[i] != NodeKind::independent)
      continue;
    for (int d = 0; d < 6; ++d) {
      if (fixed[i][d]) {
        grounded_ = true;
        continue;
      }
      index_[6 * i + d] = static_cast<long>(labels_.size());
      labels_.push_back(nodes[i].name + "." + direction_name(d));
      dof_node_.push_back(i);
      dof_direction_.push_back(d);
    }
  }
}

std::string DofMap::describe(const std::vector<std::size_t>& free_dofs) const {
  std::map<std::size_t, std::string> by_node;
  for (std::size_t dof : free_dofs) {
    std::string& text = by_node[dof_node_[dof]];
    text += (text.empty() ? "" : ",") + std::string(direction_name(dof_direction_[dof]));
  }
  std::string out;
  std::size_t shown = 0;
  for (const auto& [node, directions] : by_node) {
    if (shown == 8) {
      out += ", and " + std::to_string(by_node.size() - shown) + " more nodes";
      break;
    }
    out += (shown++ ? ", '" : "'") + node_names_[node] + "' (" + directions + ")";
  }
  return out;
}

}  // namespace cmfm
