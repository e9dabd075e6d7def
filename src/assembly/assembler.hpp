// Private to the library: the machinery of sparse assembly (the shared compressed-column
// pattern, one accumulator per matrix, the transfer of element matrices to the master DOFs of
// rigid links and the casing) and the cache of local beam matrices, shared by assemble.cpp and
// steady_load.cpp.
#pragma once

#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <vector>

#include "cmfm/assembly/assembly.hpp"
#include "cmfm/assembly/dof_map.hpp"
#include "cmfm/elements/element_matrices.hpp"

namespace cmfm::detail {

inline constexpr std::size_t kCasing = std::numeric_limits<std::size_t>::max();
using Vector6 = Eigen::Matrix<double, 6, 1>;

// The compressed-column pattern of the free-free partition. Each independent node is a block of
// its free DOFs; the DOFs of a block are consecutive, so in every column the rows of one
// neighbouring block are consecutive too and are found by one offset per (column, row) block.
struct Pattern {
  std::vector<long> first_dof;              // per node: first free DOF (independent nodes)
  std::vector<std::size_t> neighbor_begin;  // per node + 1: range in neighbors
  std::vector<std::size_t> neighbors;       // sorted row blocks of each column block
  std::vector<int> neighbor_offset;         // row offset of that block inside the column
  std::vector<int> outer, inner;            // CSC arrays

  int offset(std::size_t column_node, std::size_t row_node) const {
    const auto begin = neighbors.begin() + static_cast<long>(neighbor_begin[column_node]);
    const auto end = neighbors.begin() + static_cast<long>(neighbor_begin[column_node + 1]);
    const auto it = std::lower_bound(begin, end, row_node);
    return neighbor_offset[static_cast<std::size_t>(it - neighbors.begin())];
  }
};

// The master block of each element node: the node itself, its rigid-link root, or the casing.
inline std::size_t master_of(const DofMap& dofs, std::size_t node) {
  return dofs.kind(node) == DofMap::NodeKind::casing ? kCasing : dofs.master(node);
}

// One matrix being assembled: the free-free values on the shared pattern, the free-casing
// coupling as triplets and the casing-casing block.
struct Accumulator {
  std::vector<double> values;
  std::vector<Eigen::Triplet<double>> casing;
  Matrix6 casing_casing = Matrix6::Zero();
  bool touched = false;
};

// How the 6K local DOFs of a K-node element map onto master blocks.
template <int K>
struct ElementMap {
  std::array<std::size_t, K> node{}, master{};
  bool identity = true;
};

template <int K>
ElementMap<K> map_element(const DofMap& dofs, const std::array<std::size_t, K>& nodes) {
  ElementMap<K> map;
  for (int i = 0; i < K; ++i) {
    map.node[i] = nodes[i];
    map.master[i] = master_of(dofs, nodes[i]);
    if (dofs.kind(nodes[i]) != DofMap::NodeKind::independent)
      map.identity = false;
  }
  return map;
}

template <int K>
using ElementMatrix = Eigen::Matrix<double, 6 * K, 6 * K>;

// ke' = T^T ke T with T = blockdiag(G_i), G_i the node-to-master transfer (DofMap::transfer).
template <int K>
ElementMatrix<K> to_masters(const DofMap& dofs, const ElementMap<K>& map, const ElementMatrix<K>& ke) {
  if (map.identity)
    return ke;
  ElementMatrix<K> out;
  for (int i = 0; i < K; ++i)
    for (int j = 0; j < K; ++j)
      out.template block<6, 6>(6 * i, 6 * j) = dofs.transfer(map.node[i]).transpose() *
                                               ke.template block<6, 6>(6 * i, 6 * j) *
                                               dofs.transfer(map.node[j]);
  return out;
}

struct Assembler {
  const Model& model;
  const DofMap& dofs;
  Pattern pattern;

  void start(Accumulator& acc) const { acc.values.assign(pattern.inner.size(), 0.0); }

  template <int K>
  void add(const ElementMap<K>& map, const ElementMatrix<K>& ke_local_dofs, Accumulator& acc,
           bool symmetric) const {
    ElementMatrix<K> ke = to_masters<K>(dofs, map, ke_local_dofs);
    if constexpr (K == 2) {
      if (map.master[0] == map.master[1]) {
        // Both nodes follow one master (or both are on the casing): sum the four blocks first, so
        // that entry (r, c) and (c, r) receive the same sums in the same order.
        const Matrix6 sum = ke.template block<6, 6>(0, 0) + ke.template block<6, 6>(0, 6) +
                            ke.template block<6, 6>(6, 0) + ke.template block<6, 6>(6, 6);
        ElementMap<1> single;
        single.node[0] = map.node[0];
        single.master[0] = map.master[0];
        add_to_masters<1>(single, symmetric ? Matrix6(0.5 * (sum + sum.transpose())) : sum, acc);
        return;
      }
    }
    if (symmetric)
      ke = 0.5 * (ke + ke.transpose()).eval();  // keep the assembly exactly symmetric
    add_to_masters<K>(map, ke, acc);
  }

  // Adds a matrix already expressed in the master DOFs of map.master.
  template <int K>
  void add_to_masters(const ElementMap<K>& map, const ElementMatrix<K>& ke, Accumulator& acc) const {
    acc.touched = true;
    for (int bj = 0; bj < K; ++bj) {
      const std::size_t mj = map.master[bj];
      for (int bi = 0; bi < K; ++bi) {
        const std::size_t mi = map.master[bi];
        if (mj == kCasing) {
          for (int c = 0; c < 6; ++c)
            for (int r = 0; r < 6; ++r) {
              const double value = ke(6 * bi + r, 6 * bj + c);
              if (value == 0.0)
                continue;
              if (mi == kCasing) {
                acc.casing_casing(r, c) += value;
              } else if (const long row = dofs.free_dof(mi, r); row >= 0) {
                acc.casing.emplace_back(static_cast<int>(row), c, value);
              }
            }
          continue;
        }
        if (mi == kCasing)
          continue;  // the casing-free partition is the transpose side: not kept
        const int offset = pattern.offset(mj, mi);
        const long row_first = pattern.first_dof[mi];
        for (int c = 0; c < 6; ++c) {
          const long column = dofs.free_dof(mj, c);
          if (column < 0)
            continue;
          const int base = pattern.outer[static_cast<std::size_t>(column)] + offset;
          for (int r = 0; r < 6; ++r) {
            const long row = dofs.free_dof(mi, r);
            if (row < 0)
              continue;
            acc.values[static_cast<std::size_t>(base + (row - row_first))] += ke(6 * bi + r, 6 * bj + c);
          }
        }
      }
    }
  }

  // Adds an element load vector (global, local node DOFs) to a free-DOF load.
  template <int K>
  void add_load(const ElementMap<K>& map, const Eigen::Matrix<double, 6 * K, 1>& fe,
                Eigen::VectorXd& load) const {
    for (int i = 0; i < K; ++i) {
      if (map.master[i] == kCasing)
        continue;
      const Vector6 f = dofs.transfer(map.node[i]).transpose() * fe.template segment<6>(6 * i);
      for (int d = 0; d < 6; ++d) {
        const long dof = dofs.free_dof(map.master[i], d);
        if (dof >= 0)
          load[dof] += f[d];
      }
    }
  }

  // The free-DOF solution u mapped to a node's six displacements (casing at rest, fixed = 0).
  Vector6 node_displacement(const Eigen::VectorXd& u, std::size_t node) const {
    Vector6 out = Vector6::Zero();
    if (dofs.kind(node) == DofMap::NodeKind::casing || dofs.kind(node) == DofMap::NodeKind::unused)
      return out;
    const std::size_t master = dofs.master(node);
    for (int d = 0; d < 6; ++d) {
      const long dof = dofs.free_dof(master, d);
      if (dof >= 0)
        out[d] = u[dof];
    }
    return dofs.transfer(node) * out;
  }

  PartitionedMatrix finish(const Accumulator& acc) const {
    const std::size_t n = dofs.size();
    PartitionedMatrix out;
    out.free.resize(static_cast<long>(n), static_cast<long>(n));
    out.casing.resize(static_cast<long>(n), 6);
    out.casing_casing = acc.casing_casing;
    if (!acc.touched)
      return out;
    out.free.resizeNonZeros(static_cast<long>(acc.values.size()));
    std::copy(pattern.outer.begin(), pattern.outer.end(), out.free.outerIndexPtr());
    std::copy(pattern.inner.begin(), pattern.inner.end(), out.free.innerIndexPtr());
    std::copy(acc.values.begin(), acc.values.end(), out.free.valuePtr());
    out.casing.setFromTriplets(acc.casing.begin(), acc.casing.end());
    return out;
  }
};

// Local beam matrices are cached per distinct element (same section, material, length):
// repeated members of a lattice or a uniformly meshed tube cost one evaluation.
struct LocalBeam {
  Matrix12 stiffness, mass, geometric_unit;
  TubeFluidMatrices fluid;  // used by tubes only
};
using BeamKey = std::array<double, 12>;
inline BeamKey key_of(const BeamProperties& p) {
  return {p.length,
          p.youngs_modulus,
          p.shear_modulus,
          p.density,
          p.area,
          p.second_moment_y,
          p.second_moment_z,
          p.torsion_constant,
          p.shear_area_y,
          p.shear_area_z,
          p.theory == BeamTheory::timoshenko ? 1.0 : 0.0,
          p.rotary_inertia ? 1.0 : 0.0};
}
class BeamCache {
 public:
  const LocalBeam& get(const BeamProperties& p) {
    auto [it, inserted] = cache_.try_emplace(key_of(p));
    if (inserted) {
      it->second = {beam_local_stiffness(p), beam_local_mass(p), beam_local_geometric_stiffness(p, 1.0),
                    tube_local_fluid_matrices(p.shape())};
    }
    return it->second;
  }

 private:
  std::map<BeamKey, LocalBeam> cache_;
};

}  // namespace cmfm::detail
