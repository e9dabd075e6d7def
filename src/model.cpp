#include "cmfm/model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "cmfm/constants.hpp"
#include "cmfm/error.hpp"
#include "format.hpp"

namespace cmfm {

namespace {

// Throws unless value is finite and > 0 (or >= 0 when zero_allowed).
void require_positive(double value, const std::string& where, const std::string& what,
                      const std::string& unit, bool zero_allowed = false, const Entity& entity = {}) {
  const bool ok = std::isfinite(value) && (zero_allowed ? value >= 0 : value > 0);
  if (!ok) {
    throw InputError(
        where,
        what + " is " + detail::format_number(value) + " " + unit + " but must be " +
            (zero_allowed ? "zero or positive" : "positive") + " and finite",
        "give a " + std::string(zero_allowed ? "non-negative" : "positive") + " value in SI units", entity);
  }
}

void require_finite(const Vector3& v, const std::string& where, const std::string& what,
                    const Entity& entity = {}) {
  if (!v.allFinite())
    throw InputError(where, what + " has a non-finite component", "give finite coordinates in metres",
                     entity);
}

}  // namespace

const char* direction_name(int direction) {
  static const char* names[] = {"ux", "uy", "uz", "rx", "ry", "rz"};
  return (direction >= 0 && direction < 6) ? names[direction] : "?";
}

Material Material::from_poisson(std::string name, double youngs_modulus, double poisson_ratio,
                                double density) {
  if (!(std::isfinite(poisson_ratio) && poisson_ratio > -1.0 && poisson_ratio < 0.5)) {
    throw InputError(
        "material '" + name + "'",
        "Poisson's ratio is " + detail::format_number(poisson_ratio) + " but must lie in (-1, 0.5)",
        "give nu of the material (0.3 for steel)");
  }
  Material material{std::move(name), youngs_modulus, youngs_modulus / (2.0 * (1.0 + poisson_ratio)), density};
  material.validate();
  return material;
}

void Material::validate() const {
  const std::string where = "material '" + name + "'";
  require_positive(youngs_modulus, where, "Young's modulus E", "Pa");
  require_positive(shear_modulus, where, "shear modulus G", "Pa");
  require_positive(density, where, "density", "kg/m^3", true);
  const double nu = poisson_ratio();
  if (!(nu > -1.0 && nu < 0.5)) {
    throw InputError(where,
                     "E and G give Poisson's ratio nu = E / (2 G) - 1 = " + detail::format_number(nu) +
                         ", outside (-1, 0.5)",
                     "check E and G (for steel G is about E / 2.6)");
  }
}

void Fluid::validate() const {
  const std::string where = "fluid '" + name + "'";
  require_positive(density, where, "density", "kg/m^3");
  if (!std::isfinite(pressure))
    throw InputError(where, "pressure is not finite", "give the gauge pressure in Pa");
}

Section Section::circular_tube(std::string name, double outer_diameter, double wall) {
  const std::string where = "section '" + name + "'";
  require_positive(outer_diameter, where, "outer diameter", "m");
  require_positive(wall, where, "wall thickness", "m");
  if (!(wall < 0.5 * outer_diameter)) {
    throw InputError(where,
                     "wall " + detail::format_number(wall) + " m is not less than half the outer diameter " +
                         detail::format_number(outer_diameter) + " m, so the bore would be " +
                         detail::format_number(outer_diameter - 2 * wall) + " m",
                     "make the wall thinner than D/2, or use circular_rod for a solid section");
  }
  const double bore = outer_diameter - 2.0 * wall;
  Section section;
  section.name_ = std::move(name);
  section.kind_ = Kind::circular_tube;
  section.outer_diameter_ = outer_diameter;
  section.wall_ = wall;
  section.area_ = pi / 4.0 * (outer_diameter * outer_diameter - bore * bore);
  section.second_moment_y_ = pi / 64.0 * (std::pow(outer_diameter, 4) - std::pow(bore, 4));
  section.second_moment_z_ = section.second_moment_y_;
  section.torsion_constant_ = 2.0 * section.second_moment_y_;
  section.bore_area_ = pi / 4.0 * bore * bore;
  return section;
}

Section Section::circular_rod(std::string name, double diameter) {
  require_positive(diameter, "section '" + name + "'", "diameter", "m");
  Section section;
  section.name_ = std::move(name);
  section.kind_ = Kind::circular_tube;
  section.outer_diameter_ = diameter;
  section.wall_ = diameter / 2.0;
  section.area_ = pi / 4.0 * diameter * diameter;
  section.second_moment_y_ = pi / 64.0 * std::pow(diameter, 4);
  section.second_moment_z_ = section.second_moment_y_;
  section.torsion_constant_ = 2.0 * section.second_moment_y_;
  return section;
}

Section Section::generic(std::string name, double area, double second_moment_y, double second_moment_z,
                         double torsion_constant, double shear_area_y, double shear_area_z,
                         double bore_area) {
  Section section;
  section.name_ = std::move(name);
  section.kind_ = Kind::generic;
  section.area_ = area;
  section.second_moment_y_ = second_moment_y;
  section.second_moment_z_ = second_moment_z;
  section.torsion_constant_ = torsion_constant;
  section.shear_area_y_ = shear_area_y;
  section.shear_area_z_ = shear_area_z;
  section.bore_area_ = bore_area;
  section.validate();
  return section;
}

double Section::shear_area(int axis, double poisson_ratio) const {
  if (kind_ == Kind::generic)
    return axis == 1 ? shear_area_y_ : shear_area_z_;
  // Cowper (1966), J. Appl. Mech. 33:335-340, hollow circular section.
  const double m = (outer_diameter_ - 2.0 * wall_) / outer_diameter_;
  const double m2 = m * m, s = (1.0 + m2) * (1.0 + m2), nu = poisson_ratio;
  const double kappa = 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m2);
  return kappa * area_;
}

void Section::validate() const {
  const std::string where = "section '" + name_ + "'";
  require_positive(area_, where, "area A", "m^2");
  require_positive(second_moment_y_, where, "second moment Iy", "m^4");
  require_positive(second_moment_z_, where, "second moment Iz", "m^4");
  require_positive(torsion_constant_, where, "torsion constant J", "m^4");
  require_positive(shear_area_y_, where, "shear area A_sy", "m^2", true);
  require_positive(shear_area_z_, where, "shear area A_sz", "m^2", true);
  require_positive(bore_area_, where, "bore area", "m^2", true);
  // D and the wall of a circular section need no check here: only its factories set them.
}

// ---- Model -------------------------------------------------------------------------------

std::size_t Model::add_node(const std::string& name, const Vector3& position) {
  if (name.empty())
    throw InputError("node " + std::to_string(nodes_.size()), "has no name", "give every node a unique name");
  const Entity entity{Entity::Kind::node, name};
  require_finite(position, "node '" + name + "'", "position", entity);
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
  require_positive(flow_fraction, who, "flow fraction", "", true, entity);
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
  require_positive(body.mass, who, "mass", "kg", true, entity);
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
  require_finite(point, "casing", "reference point");
  casing_reference_ = point;
}

void Model::set_rayleigh_damping(double alpha, double beta) {
  require_positive(alpha, "Rayleigh damping", "alpha", "1/s", true);
  require_positive(beta, "Rayleigh damping", "beta", "s", true);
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
