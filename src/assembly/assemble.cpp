// Sparse assembly: element matrices are computed in local coordinates, rotated, transformed to
// the master DOFs of rigid links and the casing, and added straight into one precomputed
// compressed-column pattern shared by M, D, K, C1, N2 and Np (no triplet sort per matrix).
#include <Eigen/CholmodSupport>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "../format.hpp"
#include "cmfm/assembly.hpp"
#include "cmfm/elements.hpp"
#include "cmfm/error.hpp"
#include "mechanism.hpp"

namespace cmfm {

namespace {

constexpr std::size_t kCasing = std::numeric_limits<std::size_t>::max();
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
std::size_t master_of(const DofMap& dofs, std::size_t node) {
  return dofs.kind(node) == DofMap::NodeKind::casing ? kCasing : dofs.master(node);
}

template <class Visit>
void for_each_element_nodes(const Model& model, Visit&& visit) {
  for (const Beam& b : model.beams())
    visit(b.nodes[0], b.nodes[1]);
  for (const Tube& t : model.tubes())
    visit(t.beam.nodes[0], t.beam.nodes[1]);
  for (const Truss& t : model.trusses())
    visit(t.nodes[0], t.nodes[1]);
  for (const Bushing& b : model.bushings())
    visit(b.nodes[0], b.nodes[1]);
  for (const RigidBody& r : model.rigid_bodies())
    visit(r.node, r.node);
}

Pattern build_pattern(const Model& model, const DofMap& dofs) {
  const std::size_t n_nodes = model.nodes().size();
  Pattern p;
  p.first_dof.assign(n_nodes, -1);
  std::vector<int> block_size(n_nodes, 0);
  for (std::size_t node = 0; node < n_nodes; ++node) {
    for (int d = 0; d < 6; ++d) {
      const long dof = dofs.free_dof(node, d);
      if (dof < 0)
        continue;
      if (p.first_dof[node] < 0)
        p.first_dof[node] = dof;
      ++block_size[node];
    }
  }
  // (column block, row block) pairs of every element, both orders.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  pairs.reserve(
      4 * (model.beams().size() + model.tubes().size() + model.trusses().size() + model.bushings().size()) +
      n_nodes);
  for_each_element_nodes(model, [&](std::size_t a, std::size_t b) {
    const std::size_t ma = master_of(dofs, a), mb = master_of(dofs, b);
    if (ma != kCasing)
      pairs.emplace_back(ma, ma);
    if (mb != kCasing)
      pairs.emplace_back(mb, mb);
    if (ma != kCasing && mb != kCasing && ma != mb) {
      pairs.emplace_back(ma, mb);
      pairs.emplace_back(mb, ma);
    }
  });
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());

  p.neighbor_begin.assign(n_nodes + 1, 0);
  p.neighbors.resize(pairs.size());
  p.neighbor_offset.resize(pairs.size());
  std::vector<int> column_size(n_nodes, 0);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [column, row] = pairs[k];
    p.neighbor_begin[column + 1] = k + 1;
    p.neighbors[k] = row;
    p.neighbor_offset[k] = column_size[column];
    column_size[column] += block_size[row];
  }
  for (std::size_t node = 0; node < n_nodes; ++node) {
    p.neighbor_begin[node + 1] = std::max(p.neighbor_begin[node + 1], p.neighbor_begin[node]);
  }

  const std::size_t n = dofs.size();
  p.outer.assign(n + 1, 0);
  for (std::size_t dof = 0; dof < n; ++dof) {
    p.outer[dof + 1] = p.outer[dof] + column_size[dofs.node_of(dof)];
  }
  p.inner.resize(static_cast<std::size_t>(p.outer[n]));
  for (std::size_t dof = 0; dof < n; ++dof) {
    const std::size_t node = dofs.node_of(dof);
    int position = p.outer[dof];
    for (std::size_t k = p.neighbor_begin[node]; k < p.neighbor_begin[node + 1]; ++k) {
      const std::size_t row = p.neighbors[k];
      for (int i = 0; i < block_size[row]; ++i)
        p.inner[position++] = static_cast<int>(p.first_dof[row] + i);
    }
  }
  return p;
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
BeamKey key_of(const BeamProperties& p) {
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

Matrix12 rotate(const Matrix12& local, const Matrix3& lambda) {
  return rotate_to_global(local, lambda);
}

// Parts of the model that nothing ties to the ground or the casing. Nodes are joined by their
// elements and rigid links; a part is held if any of its nodes is fixed in some direction or
// attached to the casing. A supported model must have no free part; a free-floating model must be
// one part (more would be more than six rigid-body modes).
void check_connectivity(const Model& model, const DofMap& dofs) {
  const std::size_t n = model.nodes().size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t i) {
    while (parent[i] != i)
      i = parent[i] = parent[parent[i]];
    return i;
  };
  auto unite = [&](std::size_t a, std::size_t b) { parent[find(a)] = find(b); };
  for_each_element_nodes(model, unite);
  for (const RigidLink& link : model.rigid_links())
    unite(link.master, link.slave);
  std::vector<bool> held(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    bool fixed = model.casing_attached()[i];
    for (bool f : model.fixed_dofs()[i])
      fixed = fixed || f;
    if (fixed)
      held[find(i)] = true;
  }
  std::map<std::size_t, std::vector<std::size_t>> parts;  // root -> free DOFs of the part
  for (std::size_t dof = 0; dof < dofs.size(); ++dof)
    parts[find(dofs.node_of(dof))].push_back(dof);
  std::vector<std::size_t> loose;
  std::size_t loose_parts = 0;
  for (const auto& [root, part_dofs] : parts) {
    if (held[root])
      continue;
    ++loose_parts;
    loose.insert(loose.end(), part_dofs.begin(), part_dofs.end());
  }
  if (dofs.grounded() ? loose_parts == 0 : loose_parts <= 1)
    return;
  std::vector<std::string> labels;
  for (std::size_t dof : loose)
    labels.push_back(dofs.label(dof));
  throw MechanismError(
      "model",
      std::to_string(loose_parts) +
          " part(s) of the model are connected to no support and not to the casing: " + dofs.describe(loose),
      "connect these nodes to the rest of the structure with elements, or support them", labels);
}

}  // namespace

SparseMatrix System::operating_stiffness(double mass_flow, double pressure) const {
  SparseMatrix k = stiffness.free;
  if (flow_stiffness.free.nonZeros() > 0)
    k += (mass_flow * mass_flow) * flow_stiffness.free;
  if (pressure_stiffness.free.nonZeros() > 0)
    k += pressure * pressure_stiffness.free;
  k.makeCompressed();  // valuePtr() below: the stored values only
  // Phi^2 N2 overflows a double past |Phi| ~ 1e154 (and its products long before): a non-finite
  // stiffness would come back as NaN results or a failed eigensolver.
  if (!Eigen::Map<const Eigen::VectorXd>(k.valuePtr(), k.nonZeros()).allFinite()) {
    throw NumericalError("operating stiffness K + Phi^2 N2 + p Np at mass flow " +
                             detail::format_number(mass_flow) + " kg/s, pressure " +
                             detail::format_number(pressure) + " Pa",
                         "overflows (is not finite)", "give a mass flow and pressure of a physical size");
  }
  return k;
}

System assemble(const Model& model, const AssemblyOptions& options, const ProgressCallback& progress) {
  System system{DofMap(model), {}, {}, {}, {}, {}, {}, {}};
  const DofMap& dofs = system.dofs;
  if (options.check_mechanisms)
    check_connectivity(model, dofs);
  Assembler assembler{model, dofs, build_pattern(model, dofs)};
  const auto& nodes = model.nodes();

  Accumulator mass, damping, stiffness, coriolis, flow, pressure;
  for (Accumulator* acc : {&mass, &damping, &stiffness, &coriolis, &flow, &pressure})
    assembler.start(*acc);

  BeamCache cache;
  // Adds a beam's stiffness and mass; returns its cached local matrices and frame for tubes.
  auto add_beam = [&](const Beam& beam) {
    const BeamProperties p = BeamProperties::of(model, beam);
    const Matrix3 lambda =
        beam_frame(nodes[beam.nodes[0]].position, nodes[beam.nodes[1]].position, beam.orientation, beam.name);
    const LocalBeam& local = cache.get(p);
    const auto map = map_element<2>(dofs, beam.nodes);
    assembler.add<2>(map, rotate(local.stiffness, lambda), stiffness, true);
    assembler.add<2>(map, rotate(local.mass, lambda), mass, true);
    return std::make_pair(&local, lambda);
  };
  // Progress in elements (beams and tubes: nearly all the work), reported about 100 times.
  const double element_count = static_cast<double>(model.beams().size() + model.tubes().size());
  const std::size_t report_every =
      std::max<std::size_t>(1, model.beams().size() + model.tubes().size()) / 100 + 1;
  std::size_t elements_done = 0;
  auto element_done = [&] {
    if (progress && ++elements_done % report_every == 0)
      progress("elements", static_cast<double>(elements_done), element_count);
  };
  for (const Beam& beam : model.beams()) {
    add_beam(beam);
    element_done();
  }

  // Path ends of the tube network: a node where flow enters (leaves) but no tube leaves (enters).
  std::vector<int> inflow(nodes.size(), 0), outflow(nodes.size(), 0);
  for (const Tube& tube : model.tubes()) {
    ++outflow[tube.beam.nodes[0]];  // flow leaves node a into the tube
    ++inflow[tube.beam.nodes[1]];
  }
  Eigen::VectorXd steady_flow_load = Eigen::VectorXd::Zero(static_cast<long>(dofs.size()));
  Eigen::VectorXd steady_pressure_load = steady_flow_load;
  double steady_load_scale = 0;  // sum of the element loads' norms: the round-off reference
  for (const Tube& tube : model.tubes()) {
    const auto [local, lambda] = add_beam(tube.beam);
    const Beam& beam = tube.beam;
    const Fluid& fluid = model.fluids()[tube.fluid];
    const double bore = model.sections()[beam.section].bore_area;
    const TubeFluidMatrices& f = local->fluid;
    // N per unit P: -int N'^T N' plus the boundary terms where the path starts or ends.
    Matrix12 centrifugal = f.centrifugal;
    if (inflow[beam.nodes[0]] == 0)
      centrifugal += f.inlet_end;
    if (outflow[beam.nodes[1]] == 0)
      centrifugal += f.outlet_end;
    // P = Phi_e^2 / (rho_f A_f) + p A_f with Phi_e = flow_fraction Phi.
    const double per_flow_squared = tube.flow_fraction * tube.flow_fraction / (fluid.density * bore);
    const double per_pressure = bore;
    const auto map = map_element<2>(dofs, beam.nodes);
    assembler.add<2>(map, rotate(fluid.density * bore * f.mass, lambda), mass, true);
    assembler.add<2>(map, rotate(tube.flow_fraction * f.coriolis, lambda), coriolis, false);
    const Matrix12 centrifugal_global = rotate(centrifugal, lambda);
    assembler.add<2>(map, per_flow_squared * centrifugal_global, flow, false);
    assembler.add<2>(map, per_pressure * centrifugal_global, pressure, false);
    // Steady load of the same operator on the undeformed centreline: F = -N X, X = node
    // positions with zero rotations (interpolated as the straight chord).
    Vector12 centreline = Vector12::Zero();
    centreline.segment<3>(0) = nodes[beam.nodes[0]].position;
    centreline.segment<3>(6) = nodes[beam.nodes[1]].position;
    const Vector12 unit_load = -centrifugal_global * centreline;
    assembler.add_load<2>(map, per_flow_squared * unit_load, steady_flow_load);
    assembler.add_load<2>(map, per_pressure * unit_load, steady_pressure_load);
    steady_load_scale += (per_flow_squared + per_pressure) * unit_load.norm();
    element_done();
  }

  for (const Truss& truss : model.trusses()) {
    const Material& material = model.materials()[truss.material];
    const Section& section = model.sections()[truss.section];
    const Vector3& a = nodes[truss.nodes[0]].position;
    const Vector3& b = nodes[truss.nodes[1]].position;
    const auto map = map_element<2>(dofs, truss.nodes);
    assembler.add<2>(map, truss_stiffness(a, b, material.youngs_modulus * section.area), stiffness, true);
    assembler.add<2>(map, truss_mass((b - a).norm(), material.density * section.area), mass, true);
  }
  for (const RigidBody& body : model.rigid_bodies()) {
    assembler.add<1>(map_element<1>(dofs, {body.node}), rigid_body_mass(body), mass, true);
  }
  for (const Bushing& bushing : model.bushings()) {
    const Vector3& a = nodes[bushing.nodes[0]].position;
    const Vector3& b = nodes[bushing.nodes[1]].position;
    const Vector3 location = bushing.location.value_or(a);
    const auto map = map_element<2>(dofs, bushing.nodes);
    assembler.add<2>(map, bushing_matrix(bushing.stiffness, bushing.frame, location, a, b), stiffness, true);
    if (!bushing.damping.isZero(0.0)) {
      assembler.add<2>(map, bushing_matrix(bushing.damping, bushing.frame, location, a, b), damping, true);
    }
  }

  system.stiffness = assembler.finish(stiffness);
  system.mass = assembler.finish(mass);

  // A free DOF without any stiffness is a mechanism: name it before anything factorises K.
  // (A single rigid body floating freely is the one legal exception: its six modes are rigid.)
  {
    std::vector<std::size_t> unstiff;
    const SparseMatrix& k = system.stiffness.free;
    for (long j = 0; j < k.outerSize(); ++j) {
      double diagonal = 0.0;
      for (SparseMatrix::InnerIterator it(k, j); it; ++it)
        if (it.row() == j)
          diagonal = it.value();
      if (diagonal == 0.0)
        unstiff.push_back(static_cast<std::size_t>(j));
    }
    std::set<std::size_t> independent_nodes;
    for (std::size_t dof = 0; dof < dofs.size(); ++dof)
      independent_nodes.insert(dofs.node_of(dof));
    const bool lone_free_body = !dofs.grounded() && independent_nodes.size() == 1;
    if (options.check_mechanisms && !unstiff.empty() && !lone_free_body) {
      std::vector<std::string> labels;
      for (std::size_t dof : unstiff)
        labels.push_back(dofs.label(dof));
      throw MechanismError("model", "mechanism: no element gives stiffness to " + dofs.describe(unstiff),
                           "connect these DOFs with an element, fix them with a support, or make the node a "
                           "rigid-link slave (a node carried only by trusses needs its rotations fixed)",
                           labels);
    }
  }

  // R: rigid-body motion of every free DOF for a unit casing motion about the reference point.
  system.rigid_influence.setZero(static_cast<long>(dofs.size()), 6);
  for (std::size_t dof = 0; dof < dofs.size(); ++dof) {
    const Matrix6 g = rigid_transfer(model.casing_reference(), nodes[dofs.node_of(dof)].position);
    system.rigid_influence.row(static_cast<long>(dof)) = g.row(dofs.direction_of(dof));
  }
  // The steady combined force: solve K u = F for both unit loads, then add the geometric
  // stiffness of the resulting axial forces (docs/formulation.md, "steady combined force").
  // A straight pipe's element loads cancel to round-off: no steady force, no static solve.
  const bool has_steady_load =
      (steady_flow_load.norm() + steady_pressure_load.norm()) > 1e-12 * steady_load_scale;
  if (options.fluid_forces == FluidForceModel::combined && has_steady_load) {
    if (progress)
      progress("steady fluid load", 0, 0);
    Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> solver;
    solver.cholmod().print = 0;  // failure is reported below, with the DOFs that move
    solver.compute(system.stiffness.free);
    if (solver.info() != Eigen::Success) {
      if (!dofs.grounded()) {
        throw NumericalError("model", "the steady fluid load cannot be carried by a model that floats freely",
                             "support the tubes (fix or attach them to the casing), or assemble with "
                             "FluidForceModel::conventional");
      }
      detail::report_singular_stiffness(system.stiffness.free, system.mass.free, dofs, system.rigid_influence,
                                        "the static solve of the steady fluid load failed");
    }
    Eigen::MatrixXd loads(static_cast<long>(dofs.size()), 2);
    loads.col(0) = steady_flow_load;
    loads.col(1) = steady_pressure_load;
    const Eigen::MatrixXd displacement = solver.solve(loads);
    const Eigen::VectorXd displacements[2] = {displacement.col(0), displacement.col(1)};
    auto add_geometric = [&](const std::array<std::size_t, 2>& element_nodes, auto&& geometric_for_force) {
      const auto map = map_element<2>(dofs, element_nodes);
      for (int load = 0; load < 2; ++load) {
        const Eigen::VectorXd& u = displacements[load];
        const Vector3& a = nodes[element_nodes[0]].position;
        const Vector3& b = nodes[element_nodes[1]].position;
        const Vector3 t = (b - a).normalized();
        const double elongation = t.dot(assembler.node_displacement(u, element_nodes[1]).head<3>() -
                                        assembler.node_displacement(u, element_nodes[0]).head<3>());
        assembler.add<2>(map, geometric_for_force(elongation), load == 0 ? flow : pressure, true);
      }
    };
    std::vector<const Beam*> beams;
    for (const Beam& b : model.beams())
      beams.push_back(&b);
    for (const Tube& t : model.tubes())
      beams.push_back(&t.beam);
    for (const Beam* beam : beams) {
      const BeamProperties p = BeamProperties::of(model, *beam);
      const Matrix3 lambda = beam_frame(nodes[beam->nodes[0]].position, nodes[beam->nodes[1]].position,
                                        beam->orientation, beam->name);
      const LocalBeam& local = cache.get(p);
      add_geometric(beam->nodes, [&](double elongation) {
        const double axial_force = p.youngs_modulus * p.area / p.length * elongation;
        return Matrix12(rotate(axial_force * local.geometric_unit, lambda));
      });
    }
    for (const Truss& truss : model.trusses()) {
      const double ea =
          model.materials()[truss.material].youngs_modulus * model.sections()[truss.section].area;
      const Vector3& a = nodes[truss.nodes[0]].position;
      const Vector3& b = nodes[truss.nodes[1]].position;
      add_geometric(truss.nodes, [&](double elongation) {
        return truss_geometric_stiffness(a, b, ea / (b - a).norm() * elongation);
      });
    }
  }

  // Rayleigh damping on the shared pattern: D = alpha M + beta K + dampers.
  const double alpha = model.rayleigh_alpha(), beta = model.rayleigh_beta();
  if (alpha != 0.0 || beta != 0.0) {
    for (std::size_t k = 0; k < damping.values.size(); ++k) {
      damping.values[k] += alpha * mass.values[k] + beta * stiffness.values[k];
    }
    for (const auto& t : mass.casing)
      damping.casing.emplace_back(t.row(), t.col(), alpha * t.value());
    for (const auto& t : stiffness.casing)
      damping.casing.emplace_back(t.row(), t.col(), beta * t.value());
    damping.casing_casing += alpha * mass.casing_casing + beta * stiffness.casing_casing;
    damping.touched = true;
  }
  system.damping = assembler.finish(damping);
  system.coriolis = assembler.finish(coriolis);
  system.flow_stiffness = assembler.finish(flow);
  system.pressure_stiffness = assembler.finish(pressure);

  return system;
}

}  // namespace cmfm
