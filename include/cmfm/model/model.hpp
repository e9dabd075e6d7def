// cmfm/model/model.hpp: the description of a structure: nodes, elements, supports and the casing.
//
// A Model holds named entities and validates each one as it is added, so that a bad value is
// reported with the name of the entity that holds it. It stores no matrices: assemble()
// (cmfm/assembly/assembly.hpp) turns it into a System.
//
// Example: a cantilever tube of 10 elements
//
//   cmfm::Model model;
//   auto steel = model.add_material(cmfm::Material::from_poisson("steel", 193e9, 0.3, 8000));
//   auto tube = model.add_section(cmfm::Section::circular_tube("tube", 6e-3, 0.5e-3));
//   auto water = model.add_fluid({"water", 998.0, 0.0});
//   std::size_t previous = model.add_node("n0", {0, 0, 0});
//   model.fix("n0");
//   for (int i = 1; i <= 10; ++i) {
//     std::size_t next = model.add_node("n" + std::to_string(i), {0.02 * i, 0, 0});
//     model.add_tube({"t" + std::to_string(i), {previous, next}, tube, steel, {0, 0, 1}}, water);
//     previous = next;
//   }
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "cmfm/error.hpp"
#include "cmfm/model/material.hpp"
#include "cmfm/model/section.hpp"
#include "cmfm/model/transducers.hpp"

namespace cmfm {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// The six DOFs of a node, in the global frame, in this order.
enum class Direction : int { ux = 0, uy = 1, uz = 2, rx = 3, ry = 4, rz = 5 };
/// "ux", "uy", ... "rz".
const char* direction_name(int direction);

struct Node {
  std::string name;
  Vector3 position = Vector3::Zero();  ///< [m]
};

enum class BeamTheory { euler_bernoulli, timoshenko };

/// A two-node 3D beam. The local x axis runs from nodes[0] to nodes[1]; local y is the
/// orientation vector made orthogonal to x; local z = x cross y.
struct Beam {
  std::string name;
  std::array<std::size_t, 2> nodes{};
  std::size_t section = 0;
  std::size_t material = 0;
  Vector3 orientation = Vector3::UnitZ();  ///< any vector not parallel to the axis
  BeamTheory theory = BeamTheory::euler_bernoulli;
  /// Include the bending rotary inertia of the cross-section (rho Iy, rho Iz) in the mass. Off
  /// gives the classic Euler-Bernoulli closed forms; on is Rayleigh (Euler-Bernoulli) or full
  /// Timoshenko theory. The torsional inertia rho (Iy + Iz) is always included.
  bool rotary_inertia = true;
};

/// A fluid-conveying tube: a beam whose bore carries a fluid from nodes[0] (inlet side) to
/// nodes[1] (outlet side). flow_fraction is the share of the model's mass flow that passes
/// through this element (1 for a single tube; 0.5 for each of two parallel tubes).
struct Tube {
  Beam beam;
  std::size_t fluid = 0;
  double flow_fraction = 1.0;
};

/// An axial bar (no bending, no torsion): its nodes' rotations need other elements or supports.
struct Truss {
  std::string name;
  std::array<std::size_t, 2> nodes{};
  std::size_t section = 0;
  std::size_t material = 0;
};

/// A rigid body or lumped mass at a node: mass, inertia tensor about the centre of mass (global
/// axes) and the offset of the centre of mass from the node.
struct RigidBody {
  std::string name;
  std::size_t node = 0;
  double mass = 0;                           ///< [kg] >= 0
  Matrix3 inertia = Matrix3::Zero();         ///< [kg m^2], symmetric positive semi-definite
  Vector3 center_of_mass = Vector3::Zero();  ///< offset from the node [m]
};

/// A linear spring-damper between two nodes, acting at a point, in a local frame: a suspension
/// or a flexure. The relative motion of nodes[1] with respect to nodes[0] at `location`,
/// expressed in `frame` (its columns are the local axes), is resisted by `stiffness` and
/// `damping` (6x6, translations then rotations).
struct Bushing {
  std::string name;
  std::array<std::size_t, 2> nodes{};
  Matrix6 stiffness = Matrix6::Zero();  ///< [N/m, N/rad, N m/m, N m/rad] blocks
  Matrix6 damping = Matrix6::Zero();    ///< [N s/m, ...]
  Matrix3 frame = Matrix3::Identity();
  std::optional<Vector3> location;  ///< default: the position of nodes[0]
};

/// The slave node moves rigidly with the master node; its DOFs are eliminated.
struct RigidLink {
  std::string name;
  std::size_t master = 0;
  std::size_t slave = 0;
};

/// A model: nodes, materials, sections, fluids, elements, supports and the casing.
class Model {
 public:
  // Each add_* validates its argument (positive sizes, known indices, unique names) and throws
  // InputError naming the entity and the fix. Each returns the index of the new entity.
  std::size_t add_node(const std::string& name, const Vector3& position);
  std::size_t add_material(const Material& material);
  std::size_t add_section(const Section& section);
  std::size_t add_fluid(const Fluid& fluid);
  /// Changes the density of fluid `fluid` (a fluid-density sweep re-assembles the model with it).
  /// Throws InputError for an unknown index or a density that is not positive and finite.
  void set_fluid_density(std::size_t fluid, double density);
  std::size_t add_beam(const Beam& beam);
  std::size_t add_tube(const Beam& beam, std::size_t fluid, double flow_fraction = 1.0);
  std::size_t add_truss(const Truss& truss);
  std::size_t add_rigid_body(const RigidBody& body);
  std::size_t add_bushing(const Bushing& bushing);
  std::size_t add_rigid_link(const RigidLink& link);

  /// Fixes the given directions of a node to the ground (default: all six).
  void fix(std::size_t node, const std::vector<Direction>& directions = {});
  void fix(const std::string& node, const std::vector<Direction>& directions = {});
  /// Attaches a node rigidly to the casing, whose motion x0 is prescribed (cmfm/assembly/assembly.hpp).
  void attach_to_casing(std::size_t node);
  /// The point about which the casing's rotations are taken (thesis sec. 2.5.1). Default: origin.
  void set_casing_reference(const Vector3& point);
  /// Rayleigh damping D = alpha M + beta K (alpha [1/s], beta [s], both >= 0).
  void set_rayleigh_damping(double alpha, double beta);

  /// Actuators and sensors: their nodes must exist, the direction must be non-zero (it is
  /// normalised), names unique among actuators, sensors and combinations.
  std::size_t add_actuator(const Actuator& actuator);
  std::size_t add_sensor(const Sensor& sensor);
  /// Named inputs (combinations of actuators) and outputs (combinations of sensors); every term
  /// must name an existing actuator (input) or sensor (output).
  std::size_t add_input(const Combination& input);
  std::size_t add_output(const Combination& output);

  /// Mass of the structure [kg]: beams, tubes' walls, trusses and rigid bodies.
  double structural_mass() const;
  /// Mass of the fluid in the tubes [kg]: sum of rho_f A_f L.
  double fluid_mass() const;

  /// Index of a node by name; throws InputError naming the unknown node.
  std::size_t node_index(const std::string& name) const;

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<Section>& sections() const { return sections_; }
  const std::vector<Fluid>& fluids() const { return fluids_; }
  const std::vector<Beam>& beams() const { return beams_; }
  const std::vector<Tube>& tubes() const { return tubes_; }
  const std::vector<Truss>& trusses() const { return trusses_; }
  const std::vector<RigidBody>& rigid_bodies() const { return rigid_bodies_; }
  const std::vector<Bushing>& bushings() const { return bushings_; }
  const std::vector<RigidLink>& rigid_links() const { return rigid_links_; }
  const std::vector<Actuator>& actuators() const { return actuators_; }
  const std::vector<Sensor>& sensors() const { return sensors_; }
  const std::vector<Combination>& inputs() const { return inputs_; }
  const std::vector<Combination>& outputs() const { return outputs_; }
  /// fixed_dofs()[node][direction] is true where the node is fixed to the ground.
  const std::vector<std::array<bool, 6>>& fixed_dofs() const { return fixed_; }
  const std::vector<bool>& casing_attached() const { return casing_attached_; }
  const Vector3& casing_reference() const { return casing_reference_; }
  double rayleigh_alpha() const { return rayleigh_alpha_; }
  double rayleigh_beta() const { return rayleigh_beta_; }

 private:
  void claim_element_name(const std::string& name);
  // `who` and `entity` name the part that refers to the node, for the error.
  void check_node(std::size_t node, const std::string& who, const Entity& entity = {}) const;
  void check_beam(const Beam& beam, const std::string& kind) const;
  void check_attachment(const Attachment& attachment, const std::string& who, const Entity& entity) const;
  void claim_signal_name(const std::string& name, const std::string& kind, Entity::Kind entity_kind);

  std::vector<Node> nodes_;
  std::vector<Material> materials_;
  std::vector<Section> sections_;
  std::vector<Fluid> fluids_;
  std::vector<Beam> beams_;
  std::vector<Tube> tubes_;
  std::vector<Truss> trusses_;
  std::vector<RigidBody> rigid_bodies_;
  std::vector<Bushing> bushings_;
  std::vector<RigidLink> rigid_links_;
  std::vector<Actuator> actuators_;
  std::vector<Sensor> sensors_;
  std::vector<Combination> inputs_, outputs_;
  std::unordered_set<std::string> signal_names_;
  std::vector<std::array<bool, 6>> fixed_;
  std::vector<bool> casing_attached_;
  Vector3 casing_reference_ = Vector3::Zero();
  double rayleigh_alpha_ = 0, rayleigh_beta_ = 0;

  std::unordered_map<std::string, std::size_t> node_names_;
  std::unordered_set<std::string> element_names_;
  std::unordered_map<std::string, std::size_t> material_names_, section_names_, fluid_names_;
};

}  // namespace cmfm
