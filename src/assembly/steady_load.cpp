// The steady combined force of the flow and the pressure, carried by the structure as axial force,
// and its geometric stiffness added to N2 and Np (docs/formulation.md §8.5).
#include "steady_load.hpp"

#include <Eigen/CholmodSupport>
#include <array>
#include <vector>

#include "cmfm/error.hpp"
#include "mechanism.hpp"

namespace cmfm::detail {

SteadyFluidLoad::SteadyFluidLoad(std::size_t free_dofs)
    : per_flow_squared_(Eigen::VectorXd::Zero(static_cast<long>(free_dofs))),
      per_pressure_(Eigen::VectorXd::Zero(static_cast<long>(free_dofs))) {}

void SteadyFluidLoad::add(const Assembler& assembler, const ElementMap<2>& map,
                          const TubeFluidElement& element) {
  assembler.add_load<2>(map, element.steady_flow_load, per_flow_squared_);
  assembler.add_load<2>(map, element.steady_pressure_load, per_pressure_);
  scale_ += element.steady_flow_load.norm() + element.steady_pressure_load.norm();
}

bool SteadyFluidLoad::present() const {
  // A straight pipe's element loads cancel at every interior node up to round-off.
  return (per_flow_squared_.norm() + per_pressure_.norm()) > 1e-12 * scale_;
}

void add_steady_geometric_stiffness(const Model& model, const System& system, const Assembler& assembler,
                                    BeamCache& cache, const SteadyFluidLoad& load, Accumulator& flow,
                                    Accumulator& pressure) {
  const DofMap& dofs = system.dofs;
  const auto& nodes = model.nodes();
  // K11 u = F for both unit loads.
  Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> solver;
  solver.cholmod().print = 0;  // failure is reported below, with the DOFs that move
  solver.compute(system.stiffness.free);
  if (solver.info() != Eigen::Success) {
    if (!dofs.grounded()) {
      throw NumericalError("model", "the steady fluid load cannot be carried by a model that floats freely",
                           "support the tubes (fix or attach them to the casing), or assemble with "
                           "FluidForceModel::conventional");
    }
    report_singular_stiffness(system.stiffness.free, system.mass.free, dofs, system.rigid_influence,
                              "the static solve of the steady fluid load failed");
  }
  Eigen::MatrixXd loads(static_cast<long>(dofs.size()), 2);
  loads.col(0) = load.per_flow_squared();
  loads.col(1) = load.per_pressure();
  const Eigen::MatrixXd displacement = solver.solve(loads);
  const Eigen::VectorXd displacements[2] = {displacement.col(0), displacement.col(1)};

  // Each element's elongation (u_b - u_a) . t under either load gives its axial force n_e, whose
  // geometric stiffness goes to N2 (load 0) or Np (load 1).
  auto add_geometric = [&](const std::array<std::size_t, 2>& element_nodes, auto&& geometric_for_force) {
    const auto map = map_element<2>(dofs, element_nodes);
    for (int which = 0; which < 2; ++which) {
      const Eigen::VectorXd& u = displacements[which];
      const Vector3& a = nodes[element_nodes[0]].position;
      const Vector3& b = nodes[element_nodes[1]].position;
      const Vector3 t = (b - a).normalized();
      const double elongation = t.dot(assembler.node_displacement(u, element_nodes[1]).head<3>() -
                                      assembler.node_displacement(u, element_nodes[0]).head<3>());
      assembler.add<2>(map, geometric_for_force(elongation), which == 0 ? flow : pressure, true);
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
      return Matrix12(rotate_to_global(axial_force * local.geometric_unit, lambda));
    });
  }
  for (const Truss& truss : model.trusses()) {
    const double ea =
        model.materials()[truss.material].youngs_modulus * model.sections()[truss.section].area();
    const Vector3& a = nodes[truss.nodes[0]].position;
    const Vector3& b = nodes[truss.nodes[1]].position;
    add_geometric(truss.nodes, [&](double elongation) {
      return truss_geometric_stiffness(a, b, ea / (b - a).norm() * elongation);
    });
  }
}

}  // namespace cmfm::detail
