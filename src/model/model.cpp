#include "cmfm/model/model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "../format.hpp"
#include "cmfm/error.hpp"
#include "require.hpp"

namespace cmfm {

const char* direction_name(int direction) {
  static const char* names[] = {"ux", "uy", "uz", "rx", "ry", "rz"};
  return (direction >= 0 && direction < 6) ? names[direction] : "?";
}

// ---- Model -------------------------------------------------------------------------------

std::size_t Model::add_node(const std::string& name, const Vector3& position) {
  if (name.empty())
    throw InputError("node " + std::to_string(nodes_.size()), "has no name", "give every node a unique name");
  const Entity entity{Entity::Kind::node, name};
  detail::require_finite(position, "node '" + name + "'", "position", entity);
  if (!node_names_.emplace(name, nodes_.size()).second) {
    throw InputError("node '" + name + "'", "the name is used twice", "give every node a unique name",
                     entity);
  }
  nodes_.push_back({name, position});
  fixed_.push_back({false, false, false, false, false, false});
  casing_attached_.push_back(false);
  return nodes_.size() - 1;
}

namespace {
template <class Part>
std::size_t add_named(std::vector<Part>& list, std::unordered_map<std::string, std::size_t>& names,
                      const Part& part, const std::string& name, const std::string& kind,
                      Entity::Kind entity_kind) {
  if (name.empty())
    throw InputError(kind + " " + std::to_string(list.size()), "has no name",
                     "give every " + kind + " a unique name");
  part.validate();
  if (!names.emplace(name, list.size()).second) {
    throw InputError(kind + " '" + name + "'", "the name is used twice",
                     "give every " + kind + " a unique name", {entity_kind, name});
  }
  list.push_back(part);
  return list.size() - 1;
}
}  // namespace

std::size_t Model::add_material(const Material& material) {
  return add_named(materials_, material_names_, material, material.name, "material", Entity::Kind::material);
}
std::size_t Model::add_section(const Section& section) {
  return add_named(sections_, section_names_, section, section.name(), "section", Entity::Kind::section);
}
std::size_t Model::add_fluid(const Fluid& fluid) {
  return add_named(fluids_, fluid_names_, fluid, fluid.name, "fluid", Entity::Kind::fluid);
}

void Model::set_fluid_density(std::size_t fluid, double density) {
  if (fluid >= fluids_.size()) {
    throw InputError("fluid " + std::to_string(fluid), "does not exist",
                     "give the index of a fluid of the model");
  }
  Fluid changed = fluids_[fluid];
  changed.density = density;
  changed.validate();
  fluids_[fluid] = changed;
}

void Model::claim_element_name(const std::string& name) {
  if (name.empty())
    throw InputError("element", "has no name", "give every element a unique name");
  if (!element_names_.insert(name).second) {
    throw InputError("element '" + name + "'", "the name is used twice", "give every element a unique name",
                     {Entity::Kind::element, name});
  }
}

void Model::check_node(std::size_t node, const std::string& who, const Entity& entity) const {
  if (node >= nodes_.size()) {
    throw InputError(who,
                     "refers to node index " + std::to_string(node) + ", which is not defined (" +
                         std::to_string(nodes_.size()) + " nodes)",
                     "add the node before the element", entity);
  }
}

void Model::check_beam(const Beam& beam, const std::string& kind) const {
  const std::string who = kind + " '" + beam.name + "'";
  const Entity entity{Entity::Kind::element, beam.name};
  check_node(beam.nodes[0], who, entity);
  check_node(beam.nodes[1], who, entity);
  if (beam.section >= sections_.size())
    throw InputError(who, "refers to an undefined section", "add the section first", entity);
  if (beam.material >= materials_.size())
    throw InputError(who, "refers to an undefined material", "add the material first", entity);
  if (!beam.orientation.allFinite())
    throw InputError(who, "orientation vector is not finite", "give a finite vector", entity);
  // beam_frame() rejects coincident nodes and an orientation parallel to the axis.
  const Vector3& a = nodes_[beam.nodes[0]].position;
  const Vector3& b = nodes_[beam.nodes[1]].position;
  // Zero length, or a length lost in the round-off of the coordinates.
  if ((b - a).norm() <= 1e-9 * std::max(a.norm(), b.norm())) {
    throw InputError(who,
                     "has zero length: nodes '" + nodes_[beam.nodes[0]].name + "' and '" +
                         nodes_[beam.nodes[1]].name + "' are at the same position",
                     "connect two distinct points, or use a rigid link or bushing for coincident nodes",
                     entity);
  }
  const Vector3 axis = (b - a).normalized();
  const double orientation_norm = beam.orientation.norm();
  if (orientation_norm == 0.0 || axis.cross(beam.orientation / orientation_norm).norm() < 1e-6) {
    throw InputError(who, "orientation vector is parallel to the element axis",
                     "give an orientation vector (the local y direction) that is not parallel to the element",
                     entity);
  }
}

std::size_t Model::add_beam(const Beam& beam) {
  check_beam(beam, "beam");
  claim_element_name(beam.name);
  beams_.push_back(beam);
  return beams_.size() - 1;
}

std::size_t Model::add_tube(const Beam& beam, std::size_t fluid, double flow_fraction) {
  check_beam(beam, "tube");
  const std::string who = "tube '" + beam.name + "'";
  const Entity entity{Entity::Kind::element, beam.name};
  if (fluid >= fluids_.size())
    throw InputError(who, "refers to an undefined fluid", "add the fluid first", entity);
  if (!(sections_[beam.section].bore_area() > 0)) {
    throw InputError(who, "section '" + sections_[beam.section].name() + "' has no bore",
                     "use a circular tube section or give the generic section a bore area", entity);
  }
  detail::require_positive(flow_fraction, who, "flow fraction", "", true, entity);
  claim_element_name(beam.name);
  tubes_.push_back({beam, fluid, flow_fraction});
  return tubes_.size() - 1;
}

std::size_t Model::add_truss(const Truss& truss) {
  const std::string who = "truss '" + truss.name + "'";
  const Entity entity{Entity::Kind::element, truss.name};
  check_node(truss.nodes[0], who, entity);
  check_node(truss.nodes[1], who, entity);
  if (truss.section >= sections_.size())
    throw InputError(who, "refers to an undefined section", "add the section first", entity);
  if (truss.material >= materials_.size())
    throw InputError(who, "refers to an undefined material", "add the material first", entity);
  const Vector3& ta = nodes_[truss.nodes[0]].position;
  const Vector3& tb = nodes_[truss.nodes[1]].position;
  if ((tb - ta).norm() <= 1e-9 * std::max(ta.norm(), tb.norm())) {
    throw InputError(who, "has zero length", "connect two distinct points", entity);
  }
  claim_element_name(truss.name);
  trusses_.push_back(truss);
  return trusses_.size() - 1;
}

std::size_t Model::add_rigid_body(const RigidBody& body) {
  const std::string who = "rigid body '" + body.name + "'";
  const Entity entity{Entity::Kind::element, body.name};
  check_node(body.node, who, entity);
  detail::require_positive(body.mass, who, "mass", "kg", true, entity);
  if (!body.inertia.allFinite() || !body.center_of_mass.allFinite()) {
    throw InputError(who, "inertia or centre of mass is not finite", "give finite values in SI units",
                     entity);
  }
  if ((body.inertia - body.inertia.transpose()).norm() > 1e-12 * body.inertia.norm()) {
    throw InputError(who, "inertia tensor is not symmetric", "give a symmetric 3x3 inertia tensor", entity);
  }
  const Eigen::SelfAdjointEigenSolver<Matrix3> principal(body.inertia);
  if (principal.eigenvalues().minCoeff() < -1e-12 * body.inertia.norm()) {
    throw InputError(who,
                     "inertia tensor has a negative principal moment " +
                         detail::format_number(principal.eigenvalues().minCoeff()) + " kg m^2",
                     "give a positive semi-definite inertia tensor about the centre of mass", entity);
  }
  claim_element_name(body.name);
  rigid_bodies_.push_back(body);
  return rigid_bodies_.size() - 1;
}

std::size_t Model::add_bushing(const Bushing& bushing) {
  const std::string who = "bushing '" + bushing.name + "'";
  const Entity entity{Entity::Kind::element, bushing.name};
  check_node(bushing.nodes[0], who, entity);
  check_node(bushing.nodes[1], who, entity);
  if (bushing.nodes[0] == bushing.nodes[1])
    throw InputError(who, "connects a node to itself", "connect two different nodes", entity);
  if (!bushing.stiffness.allFinite() || !bushing.damping.allFinite() || !bushing.frame.allFinite()) {
    throw InputError(who, "has a non-finite stiffness, damping or frame", "give finite values in SI units",
                     entity);
  }
  if ((bushing.frame.transpose() * bushing.frame - Matrix3::Identity()).norm() > 1e-9 ||
      bushing.frame.determinant() < 0) {
    throw InputError(who, "frame is not a rotation matrix",
                     "give orthonormal, right-handed local axes as columns", entity);
  }
  for (const auto* matrix : {&bushing.stiffness, &bushing.damping}) {
    const char* what = matrix == &bushing.stiffness ? "stiffness" : "damping";
    const double scale = std::max(matrix->norm(), 1e-300);
    if ((*matrix - matrix->transpose()).norm() > 1e-12 * scale) {
      throw InputError(who, std::string(what) + " matrix is not symmetric", "give a symmetric 6x6 matrix",
                       entity);
    }
    const Eigen::SelfAdjointEigenSolver<Matrix6> spectrum(*matrix);
    if (spectrum.eigenvalues().minCoeff() < -1e-12 * scale) {
      throw InputError(who,
                       std::string(what) + " matrix is not positive semi-definite (eigenvalue " +
                           detail::format_number(spectrum.eigenvalues().minCoeff()) + ")",
                       "give non-negative stiffness and damping values", entity);
    }
  }
  if (bushing.location && !bushing.location->allFinite())
    throw InputError(who, "location is not finite", "give finite coordinates", entity);
  claim_element_name(bushing.name);
  bushings_.push_back(bushing);
  return bushings_.size() - 1;
}

std::size_t Model::add_rigid_link(const RigidLink& link) {
  const std::string who = "rigid link '" + link.name + "'";
  const Entity entity{Entity::Kind::element, link.name};
  check_node(link.master, who, entity);
  check_node(link.slave, who, entity);
  if (link.master == link.slave)
    throw InputError(who, "links a node to itself", "link two different nodes", entity);
  for (const RigidLink& other : rigid_links_) {
    if (other.slave == link.slave) {
      throw InputError(
          who,
          "node '" + nodes_[link.slave].name + "' is already the slave of rigid link '" + other.name + "'",
          "a node can follow one master only; link it to the same master chain instead", entity);
    }
  }
  claim_element_name(link.name);
  rigid_links_.push_back(link);
  return rigid_links_.size() - 1;
}

void Model::check_attachment(const Attachment& attachment, const std::string& who,
                             const Entity& entity) const {
  if (attachment.node)
    check_node(*attachment.node, who, entity);
  if (!attachment.offset.allFinite())
    throw InputError(who, "point offset is not finite", "give finite coordinates in metres", entity);
}

void Model::claim_signal_name(const std::string& name, const std::string& kind, Entity::Kind entity_kind) {
  if (name.empty())
    throw InputError(kind, "has no name", "give every " + kind + " a unique name");
  if (!signal_names_.insert(name).second) {
    throw InputError(kind + " '" + name + "'", "the name is used twice",
                     "give actuators, sensors, inputs and outputs distinct names", {entity_kind, name});
  }
}

namespace {
Vector3 unit_direction(const Vector3& direction, const std::string& who, const Entity& entity) {
  const double norm = direction.norm();
  if (!std::isfinite(norm) || norm == 0.0)
    throw InputError(who, "direction is zero or not finite", "give a non-zero direction vector", entity);
  return direction / norm;
}
}  // namespace

std::size_t Model::add_actuator(const Actuator& actuator) {
  const std::string who = "actuator '" + actuator.name + "'";
  const Entity entity{Entity::Kind::actuator, actuator.name};
  check_attachment(actuator.on, who, entity);
  check_attachment(actuator.reaction, who, entity);
  Actuator stored = actuator;
  stored.direction = unit_direction(actuator.direction, who, entity);
  claim_signal_name(actuator.name, "actuator", Entity::Kind::actuator);
  actuators_.push_back(stored);
  return actuators_.size() - 1;
}

std::size_t Model::add_sensor(const Sensor& sensor) {
  const std::string who = "sensor '" + sensor.name + "'";
  const Entity entity{Entity::Kind::sensor, sensor.name};
  check_attachment(sensor.point, who, entity);
  check_attachment(sensor.reference, who, entity);
  Sensor stored = sensor;
  stored.direction = unit_direction(sensor.direction, who, entity);
  claim_signal_name(sensor.name, "sensor", Entity::Kind::sensor);
  sensors_.push_back(stored);
  return sensors_.size() - 1;
}

namespace {
template <class Signals>
void check_terms(const Combination& combination, const Signals& signals, const std::string& kind,
                 const std::string& term_kind, Entity::Kind entity_kind) {
  const std::string who = kind + " '" + combination.name + "'";
  const Entity entity{entity_kind, combination.name};
  if (combination.terms.empty())
    throw InputError(who, "has no terms", "give at least one " + term_kind + " and its weight", entity);
  for (const auto& [name, weight] : combination.terms) {
    bool found = false;
    for (const auto& signal : signals)
      found = found || signal.name == name;
    if (!found)
      throw InputError(who, "refers to " + term_kind + " '" + name + "', which is not defined",
                       "define the " + term_kind + " first", entity);
    if (!std::isfinite(weight))
      throw InputError(who, "weight of '" + name + "' is not finite", "give a finite weight", entity);
  }
}
}  // namespace

std::size_t Model::add_input(const Combination& input) {
  check_terms(input, actuators_, "input", "actuator", Entity::Kind::input);
  claim_signal_name(input.name, "input", Entity::Kind::input);
  inputs_.push_back(input);
  return inputs_.size() - 1;
}

std::size_t Model::add_output(const Combination& output) {
  check_terms(output, sensors_, "output", "sensor", Entity::Kind::output);
  claim_signal_name(output.name, "output", Entity::Kind::output);
  outputs_.push_back(output);
  return outputs_.size() - 1;
}

void Model::fix(std::size_t node, const std::vector<Direction>& directions) {
  check_node(node, "support");
  if (directions.empty()) {
    fixed_[node].fill(true);
  } else {
    for (Direction d : directions) {
      const int index = static_cast<int>(d);
      if (index < 0 || index > 5) {
        throw InputError("support of node '" + nodes_[node].name + "'",
                         "direction " + std::to_string(index) + " does not exist",
                         "use Direction::ux ... Direction::rz", {Entity::Kind::node, nodes_[node].name});
      }
      fixed_[node][index] = true;
    }
  }
}

void Model::fix(const std::string& node, const std::vector<Direction>& directions) {
  fix(node_index(node), directions);
}

void Model::attach_to_casing(std::size_t node) {
  check_node(node, "casing attachment");
  casing_attached_[node] = true;
}

void Model::set_casing_reference(const Vector3& point) {
  detail::require_finite(point, "casing", "reference point");
  casing_reference_ = point;
}

void Model::set_rayleigh_damping(double alpha, double beta) {
  detail::require_positive(alpha, "Rayleigh damping", "alpha", "1/s", true);
  detail::require_positive(beta, "Rayleigh damping", "beta", "s", true);
  rayleigh_alpha_ = alpha;
  rayleigh_beta_ = beta;
}

double Model::structural_mass() const {
  auto length = [&](const std::array<std::size_t, 2>& n) {
    return (nodes_[n[1]].position - nodes_[n[0]].position).norm();
  };
  double total = 0;
  for (const Beam& b : beams_)
    total += materials_[b.material].density * sections_[b.section].area() * length(b.nodes);
  for (const Tube& t : tubes_)
    total += materials_[t.beam.material].density * sections_[t.beam.section].area() * length(t.beam.nodes);
  for (const Truss& t : trusses_)
    total += materials_[t.material].density * sections_[t.section].area() * length(t.nodes);
  for (const RigidBody& r : rigid_bodies_)
    total += r.mass;
  return total;
}

double Model::fluid_mass() const {
  double total = 0;
  for (const Tube& t : tubes_) {
    total += fluids_[t.fluid].density * sections_[t.beam.section].bore_area() *
             (nodes_[t.beam.nodes[1]].position - nodes_[t.beam.nodes[0]].position).norm();
  }
  return total;
}

std::size_t Model::node_index(const std::string& name) const {
  const auto it = node_names_.find(name);
  if (it == node_names_.end())
    throw InputError("node '" + name + "'", "is not defined", "define the node before referring to it",
                     {Entity::Kind::node, name});
  return it->second;
}

}  // namespace cmfm
