// Sparse assembly: element matrices are computed in local coordinates, rotated, transformed to
// the master DOFs of rigid links and the casing, and added straight into one precomputed
// compressed-column pattern shared by M, D, K, C1, N2 and Np (no triplet sort per matrix). The
// machinery is in assembler.hpp, each element's matrices in src/elements/, the steady fluid load
// and its geometric stiffness in steady_load.cpp; assemble() orchestrates.
#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <vector>

#include "../format.hpp"
#include "assembler.hpp"
#include "cmfm/assembly/assembly.hpp"
#include "cmfm/elements/element_matrices.hpp"
#include "cmfm/error.hpp"
#include "steady_load.hpp"

namespace cmfm {

namespace {

using detail::Accumulator;
using detail::Assembler;
using detail::BeamCache;
using detail::kCasing;
using detail::LocalBeam;
using detail::map_element;
using detail::master_of;
using detail::Pattern;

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
    assembler.add<2>(map, rotate_to_global(local.stiffness, lambda), stiffness, true);
    assembler.add<2>(map, rotate_to_global(local.mass, lambda), mass, true);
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

  const std::vector<TubeFluidProperties> tube_fluids = TubeFluidProperties::of(model);
  detail::SteadyFluidLoad steady_load(dofs.size());
  for (std::size_t i = 0; i < model.tubes().size(); ++i) {
    const Beam& beam = model.tubes()[i].beam;
    const auto [local, lambda] = add_beam(beam);
    const TubeFluidElement fluid = tube_fluid_element(
        tube_fluids[i], local->fluid, lambda, nodes[beam.nodes[0]].position, nodes[beam.nodes[1]].position);
    const auto map = map_element<2>(dofs, beam.nodes);
    assembler.add<2>(map, fluid.mass, mass, true);
    assembler.add<2>(map, fluid.coriolis, coriolis, false);
    assembler.add<2>(map, fluid.flow_stiffness, flow, false);
    assembler.add<2>(map, fluid.pressure_stiffness, pressure, false);
    steady_load.add(assembler, map, fluid);
    element_done();
  }

  for (const Truss& truss : model.trusses()) {
    const Material& material = model.materials()[truss.material];
    const Section& section = model.sections()[truss.section];
    const Vector3& a = nodes[truss.nodes[0]].position;
    const Vector3& b = nodes[truss.nodes[1]].position;
    const auto map = map_element<2>(dofs, truss.nodes);
    assembler.add<2>(map, truss_stiffness(a, b, material.youngs_modulus * section.area()), stiffness, true);
    assembler.add<2>(map, truss_mass((b - a).norm(), material.density * section.area()), mass, true);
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
  // The steady combined force of the flow and pressure and the geometric stiffness of the axial
  // force that carries it (docs/formulation.md §8.5). A straight pipe has none: no static solve.
  if (options.fluid_forces == FluidForceModel::combined && steady_load.present()) {
    if (progress)
      progress("steady fluid load", 0, 0);
    detail::add_steady_geometric_stiffness(model, system, assembler, cache, steady_load, flow, pressure);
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
