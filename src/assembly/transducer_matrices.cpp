#include "cmfm/assembly/transducer_matrices.hpp"

#include "../suggestion.hpp"
#include "cmfm/elements/element_matrices.hpp"
#include "cmfm/error.hpp"

namespace cmfm {

namespace {

// The reading d . u_P of a material point as a row on q (free) and on x0 (casing).
struct PointRow {
  Eigen::RowVectorXd free;
  Eigen::Matrix<double, 1, 6> casing = Eigen::Matrix<double, 1, 6>::Zero();
};

PointRow point_row(const Model& model, const System& system, const Attachment& point,
                   const Vector3& direction, const std::string& who, const Entity& entity) {
  const DofMap& dofs = system.dofs;
  PointRow row{Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(dofs.size()))};
  if (point.on_casing()) {
    // A casing point at the global position `offset`: u = G x0 about the casing reference point.
    row.casing = direction.transpose() * rigid_transfer(model.casing_reference(), point.offset).topRows<3>();
    return row;
  }
  const std::size_t node = *point.node;
  const Vector3& position = model.nodes()[node].position;
  // d . u_P = d^T [I, -[offset]x] u_node: a 1 x 6 row on the node's own six DOFs.
  const Eigen::Matrix<double, 1, 6> on_node =
      direction.transpose() * rigid_transfer(position, position + point.offset).topRows<3>();
  switch (dofs.kind(node)) {
    case DofMap::NodeKind::unused:
      // A casing point named by a node that no element uses: it moves with the casing.
      if (model.casing_attached()[node]) {
        row.casing = on_node * rigid_transfer(model.casing_reference(), position);
        return row;
      }
      throw InputError(who, "is attached to node '" + model.nodes()[node].name + "', which no element uses",
                       "attach it to a node of the structure", entity);
    case DofMap::NodeKind::casing:
      row.casing = on_node * dofs.transfer(node);
      return row;
    case DofMap::NodeKind::slave:
    case DofMap::NodeKind::independent: {
      // u_node = G u_master (G = I for an independent node); fixed master DOFs drop out.
      const std::size_t master = dofs.master(node);
      const Eigen::Matrix<double, 1, 6> on_master = on_node * dofs.transfer(node);
      for (int d = 0; d < 6; ++d) {
        const long dof = dofs.free_dof(master, d);
        if (dof >= 0)
          row.free[dof] += on_master[d];
      }
      return row;
    }
  }
  return row;
}

// Relative reading d . (u_P - u_Q), or the absolute one d . u_P without a reference.
PointRow pair_row(const Model& model, const System& system, const Attachment& point,
                  const Attachment* reference, const Vector3& direction, const std::string& who,
                  const Entity& entity) {
  PointRow row = point_row(model, system, point, direction, who, entity);
  if (reference) {
    const PointRow other = point_row(model, system, *reference, direction, who, entity);
    row.free -= other.free;
    row.casing -= other.casing;
  }
  return row;
}

Eigen::Index index_of(const std::vector<std::string>& names, const std::string& name,
                      const std::string& kind) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name)
      return static_cast<Eigen::Index>(i);
  const std::string guess = detail::suggestion(name, names);
  throw InputError(kind + " '" + name + "'", "is not defined (defined: " + detail::join(names) + ")",
                   guess.empty() ? "give one of the defined names" : "did you mean '" + guess + "'?");
}

}  // namespace

Eigen::Index TransducerMatrices::input(const std::string& name) const {
  return index_of(input_names, name, "input");
}

Eigen::Index TransducerMatrices::output(const std::string& name) const {
  return index_of(output_names, name, "output");
}

TransducerMatrices transducer_matrices(const Model& model, const System& system) {
  const Eigen::Index n = static_cast<Eigen::Index>(system.size());
  const auto& actuators = model.actuators();
  const auto& sensors = model.sensors();
  const Eigen::Index inputs = static_cast<Eigen::Index>(actuators.size() + model.inputs().size());
  const Eigen::Index outputs = static_cast<Eigen::Index>(sensors.size() + model.outputs().size());
  TransducerMatrices out;
  out.input_free = Eigen::MatrixXd::Zero(n, inputs);
  out.input_casing = Eigen::MatrixXd::Zero(6, inputs);
  out.output_free = Eigen::MatrixXd::Zero(outputs, n);
  out.output_casing = Eigen::MatrixXd::Zero(outputs, 6);

  for (std::size_t a = 0; a < actuators.size(); ++a) {
    const Actuator& actuator = actuators[a];
    // +F d on `on`, -F d on `reaction`: the generalised force is the transpose of the relative
    // reading's row (virtual work F d . (u_on - u_reaction)).
    const PointRow row =
        pair_row(model, system, actuator.on, &actuator.reaction, actuator.direction,
                 "actuator '" + actuator.name + "'", {Entity::Kind::actuator, actuator.name});
    out.input_names.push_back(actuator.name);
    out.input_free.col(static_cast<Eigen::Index>(a)) = row.free.transpose();
    out.input_casing.col(static_cast<Eigen::Index>(a)) = row.casing.transpose();
  }
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const Sensor& sensor = sensors[s];
    const bool acceleration = sensor.kind == Sensor::Kind::absolute_acceleration;
    const PointRow row =
        pair_row(model, system, sensor.point, acceleration ? nullptr : &sensor.reference, sensor.direction,
                 "sensor '" + sensor.name + "'", {Entity::Kind::sensor, sensor.name});
    out.output_names.push_back(sensor.name);
    out.output_is_acceleration.push_back(acceleration);
    out.output_free.row(static_cast<Eigen::Index>(s)) = row.free;
    out.output_casing.row(static_cast<Eigen::Index>(s)) = row.casing;
  }
  for (const Combination& input : model.inputs()) {
    const Eigen::Index column = static_cast<Eigen::Index>(out.input_names.size());
    for (const auto& [name, weight] : input.terms) {
      const Eigen::Index term = index_of(out.input_names, name, "actuator");
      out.input_free.col(column) += weight * out.input_free.col(term);
      out.input_casing.col(column) += weight * out.input_casing.col(term);
    }
    out.input_names.push_back(input.name);
  }
  for (const Combination& output : model.outputs()) {
    const Eigen::Index row = static_cast<Eigen::Index>(out.output_names.size());
    int accelerometers = 0;
    for (const auto& [name, weight] : output.terms) {
      const Eigen::Index term = index_of(out.output_names, name, "sensor");
      accelerometers += out.output_is_acceleration[static_cast<std::size_t>(term)] ? 1 : 0;
      out.output_free.row(row) += weight * out.output_free.row(term);
      out.output_casing.row(row) += weight * out.output_casing.row(term);
    }
    if (accelerometers != 0 && accelerometers != static_cast<int>(output.terms.size())) {
      throw InputError("output '" + output.name + "'", "mixes displacement sensors and accelerometers",
                       "combine sensors of one kind (m or m/s^2) in an output",
                       {Entity::Kind::output, output.name});
    }
    out.output_names.push_back(output.name);
    out.output_is_acceleration.push_back(accelerometers != 0);
  }
  return out;
}

}  // namespace cmfm
