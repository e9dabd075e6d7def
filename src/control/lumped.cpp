#include "cmfm/control/lumped.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <set>

#include "../format.hpp"
#include "../suggestion.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {

namespace {

using detail::format_number;

constexpr const char* floor_name = "floor";

void check_finite_non_negative(double value, const std::string& where, const std::string& what) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw InputError(where, "the " + what + " " + format_number(value) + " is not >= 0 and finite",
                     "give a non-negative finite " + what);
  }
}

// The body index of a name, or -1 for the floor.
class BodyIndex {
 public:
  explicit BodyIndex(const std::vector<LumpedBody>& bodies) {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const std::string where = "body '" + bodies[i].name + "'";
      if (bodies[i].name.empty() || bodies[i].name == floor_name ||
          !index_.emplace(bodies[i].name, i).second) {
        throw InputError(where, "the body name is empty, 'floor' or repeated",
                         "give every body its own name");
      }
      if (!(std::isfinite(bodies[i].mass) && bodies[i].mass > 0.0)) {
        throw InputError(where, "the mass " + format_number(bodies[i].mass) + " kg is not > 0 and finite",
                         "give the body a positive mass");
      }
      names_.push_back(bodies[i].name);
    }
  }
  Eigen::Index operator()(const std::string& name, const std::string& where, bool floor_allowed) const {
    if (floor_allowed && name == floor_name)
      return -1;
    const auto found = index_.find(name);
    if (found == index_.end()) {
      throw InputError(where, "there is no body '" + name + "'",
                       detail::choose_from(name, names_) + (floor_allowed ? ", or 'floor'" : ""));
    }
    return static_cast<Eigen::Index>(found->second);
  }

 private:
  std::map<std::string, std::size_t> index_;
  std::vector<std::string> names_;
};

void check_unique(const std::vector<std::string>& names, const std::string& what) {
  std::set<std::string> seen;
  for (const auto& name : names) {
    if (name.empty() || !seen.insert(name).second) {
      throw InputError(what + " '" + name + "'", "the name is empty or repeated",
                       "give every input and output its own name");
    }
  }
}

// A spanning tree of the springs with stiffness, grown from the floor (breadth first, in the order
// the springs are listed): each body's parent (-1: the floor) and the paths x = path q, path(i, j) = 1
// when body j's spring lies on the way from the floor to body i. A body the tree does not reach
// (path(i, i) = 0) floats.
struct SpringTree {
  std::vector<Eigen::Index> parent;
  Eigen::MatrixXd path;
};

SpringTree spring_tree(const LumpedModel& model, const BodyIndex& body_index) {
  const Eigen::Index n = static_cast<Eigen::Index>(model.bodies.size());
  SpringTree tree{std::vector<Eigen::Index>(static_cast<std::size_t>(n), -1), Eigen::MatrixXd::Zero(n, n)};
  std::vector<bool> reached(static_cast<std::size_t>(n), false);
  std::vector<Eigen::Index> frontier{-1};  // the floor
  while (!frontier.empty()) {
    std::vector<Eigen::Index> next;
    for (const Eigen::Index from : frontier) {
      for (const auto& spring : model.springs) {
        if (!(spring.stiffness > 0.0))
          continue;
        const Eigen::Index i = body_index(spring.first, "", true), j = body_index(spring.second, "", true);
        for (const auto& [near, far] : {std::pair{i, j}, std::pair{j, i}}) {
          if (near != from || far < 0 || reached[static_cast<std::size_t>(far)])
            continue;
          reached[static_cast<std::size_t>(far)] = true;
          tree.parent[static_cast<std::size_t>(far)] = from;
          if (from >= 0)
            tree.path.row(far) = tree.path.row(from);
          tree.path(far, far) = 1.0;
          next.push_back(far);
        }
      }
    }
    frontier = std::move(next);
  }
  return tree;
}

}  // namespace

NamedSystem build_lumped_plant(const LumpedModel& model) {
  const BodyIndex body_index(model.bodies);
  const Eigen::Index n = static_cast<Eigen::Index>(model.bodies.size());
  if (n == 0)
    throw InputError("lumped plant", "there are no bodies", "give at least one body with its mass");
  Eigen::VectorXd mass(n);
  for (Eigen::Index i = 0; i < n; ++i)
    mass(i) = model.bodies[static_cast<std::size_t>(i)].mass;

  for (const auto& spring : model.springs) {
    const std::string where = "spring " + spring.first + " - " + spring.second;
    const Eigen::Index i = body_index(spring.first, where, true), j = body_index(spring.second, where, true);
    if (i == j)
      throw InputError(where, "the spring connects a body to itself", "connect two different bodies");
    check_finite_non_negative(spring.stiffness, where, "stiffness [N/m]");
    check_finite_non_negative(spring.damping, where, "damping [N s/m]");
  }
  // Every body must be held by springs with stiffness (else K is singular: a rigid-body mode at 0 Hz):
  // the spring tree then reaches it from the floor.
  const SpringTree tree = spring_tree(model, body_index);
  std::vector<std::string> floating;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (tree.path(i, i) == 0.0)
      floating.push_back(model.bodies[static_cast<std::size_t>(i)].name);
  }
  if (!floating.empty()) {
    throw InputError("lumped plant",
                     "the bodies " + detail::join(floating) + " can move without deforming a spring",
                     "connect them to the floor through a spring with a stiffness > 0");
  }

  std::vector<std::string> input_names{model.floor_input};
  for (const auto& force : model.forces)
    input_names.push_back(force.name);
  check_unique(input_names, "input");
  std::vector<std::string> output_names;
  for (const auto& output : model.outputs)
    output_names.push_back(output.name);
  check_unique(output_names, "output");

  Eigen::Index poles = 0;
  for (const auto& force : model.forces) {
    const std::string where = "force '" + force.name + "'";
    if (force.actuator_pole_hz &&
        !(std::isfinite(*force.actuator_pole_hz) && *force.actuator_pole_hz > 0.0)) {
      throw InputError(where,
                       "the actuator pole " + format_number(*force.actuator_pole_hz) + " Hz is not > 0",
                       "give w_ind / 2 pi > 0 [Hz], or no pole for a current-driven actuator");
    }
    poles += force.actuator_pole_hz ? 1 : 0;
  }

  // Coordinates along a spanning tree of the springs: q_i = x_i - x_parent(i), the elongation of the spring
  // that holds body i to its parent (the floor or a body). In floor-relative coordinates x every body moves
  // with -y0 above its suspension frequency, and a relative displacement x_tube - x_casing is a difference of
  // two nearly equal states: with m1 = 1e9 kg (Table 3.1 otherwise) the passive attenuation came out -136.5
  // dB against the exact -187.5 dB. In q that displacement is a state, a0 drives only the bodies held by the
  // floor, and no entry of A is a difference of large numbers (the path sums below are exact integers).
  const Eigen::MatrixXd& path = tree.path;  // x = path q
  Eigen::MatrixXd stiffness_on_q = Eigen::MatrixXd::Zero(n, n), damping_on_q = Eigen::MatrixXd::Zero(n, n);
  for (const auto& spring : model.springs) {
    const Eigen::Index i = body_index(spring.first, "", true), j = body_index(spring.second, "", true);
    // The elongation x_i - x_j in q; the spring pulls i by -k (x_i - x_j) and j by +k (x_i - x_j).
    Eigen::RowVectorXd elongation = Eigen::RowVectorXd::Zero(n);
    Eigen::VectorXd pulled = Eigen::VectorXd::Zero(n);
    if (i >= 0) {
      elongation += path.row(i);
      pulled(i) = 1.0;
    }
    if (j >= 0) {
      elongation -= path.row(j);
      pulled(j) = -1.0;
    }
    stiffness_on_q += spring.stiffness * pulled * elongation;
    damping_on_q += spring.damping * pulled * elongation;
  }

  // Absolute accelerations y'' = M^-1 (-K x - D x' + b F) (M y'' needs no a0: it is M x'' + M 1 a0),
  // as rows on the states [q; q'; actuator force states] and on the inputs [a0, forces...].
  const Eigen::Index states = 2 * n + poles, inputs = 1 + static_cast<Eigen::Index>(model.forces.size());
  const Eigen::MatrixXd inverse_mass = mass.cwiseInverse().asDiagonal();
  Eigen::MatrixXd acceleration_on_states = Eigen::MatrixXd::Zero(n, states);
  Eigen::MatrixXd acceleration_on_inputs = Eigen::MatrixXd::Zero(n, inputs);
  acceleration_on_states.leftCols(n) = -inverse_mass * stiffness_on_q;
  acceleration_on_states.middleCols(n, n) = -inverse_mass * damping_on_q;
  StateSpaceModel plant;
  plant.A = Eigen::MatrixXd::Zero(states, states);
  plant.B = Eigen::MatrixXd::Zero(states, inputs);
  Eigen::Index pole_state = 2 * n;
  for (std::size_t f = 0; f < model.forces.size(); ++f) {
    const auto& force = model.forces[f];
    const std::string where = "force '" + force.name + "'";
    Eigen::VectorXd direction = Eigen::VectorXd::Zero(n);
    direction(body_index(force.body, where, false)) += 1.0;
    if (!force.reaction.empty()) {
      const Eigen::Index reaction = body_index(force.reaction, where, true);
      if (reaction >= 0)
        direction(reaction) -= 1.0;
    }
    const Eigen::VectorXd acceleration = inverse_mass * direction;
    const Eigen::Index column = 1 + static_cast<Eigen::Index>(f);
    if (force.actuator_pole_hz) {
      // F' = w_ind (U - F): the force is a state, driving the accelerations through A.
      const double pole = 2 * M_PI * *force.actuator_pole_hz;
      plant.A(pole_state, pole_state) = -pole;
      plant.B(pole_state, column) = pole;
      acceleration_on_states.col(pole_state) = acceleration;
      ++pole_state;
    } else {
      acceleration_on_inputs.col(column) = acceleration;
    }
  }
  // q' = q'; q_i'' = y_i'' - y_parent'' (the floor's y0'' is the input a0).
  plant.A.block(0, n, n, n).setIdentity();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index up = tree.parent[static_cast<std::size_t>(i)];
    plant.A.row(n + i) = acceleration_on_states.row(i);
    plant.B.row(n + i) = acceleration_on_inputs.row(i);
    if (up >= 0) {
      plant.A.row(n + i) -= acceleration_on_states.row(up);
      plant.B.row(n + i) -= acceleration_on_inputs.row(up);
    } else {
      plant.B(n + i, 0) = -1.0;
    }
  }

  const Eigen::Index outputs = static_cast<Eigen::Index>(model.outputs.size());
  plant.C = Eigen::MatrixXd::Zero(outputs, states);
  plant.D = Eigen::MatrixXd::Zero(outputs, inputs);
  for (Eigen::Index o = 0; o < outputs; ++o) {
    const auto& output = model.outputs[static_cast<std::size_t>(o)];
    const std::string where = "output '" + output.name + "'";
    const Eigen::Index body = body_index(output.body, where, false);
    if (output.kind == LumpedOutput::Kind::acceleration) {
      plant.C.row(o) = acceleration_on_states.row(body);
      plant.D.row(o) = acceleration_on_inputs.row(body);
    } else {
      const Eigen::Index reference = body_index(output.reference, where, true);
      if (reference == body)
        throw InputError(where, "the displacement is measured relative to the body itself",
                         "name another body");
      // y_body - y_reference = x_body - x_reference: the q on the tree path between the two.
      plant.C.row(o).head(n) = path.row(body);
      if (reference >= 0)
        plant.C.row(o).head(n) -= path.row(reference);
    }
  }
  return NamedSystem{plant, input_names, output_names};
}

NamedSystem build_modal_plant(const std::vector<ModalMode>& modes, const std::string& input,
                              const std::string& output) {
  if (modes.empty())
    throw InputError("modal plant", "there are no modes", "give at least one mode (frequency, gain, Q)");
  const Eigen::Index n = static_cast<Eigen::Index>(modes.size());
  StateSpaceModel plant;
  plant.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  plant.B = Eigen::MatrixXd::Zero(2 * n, 1);
  plant.C = Eigen::MatrixXd::Zero(1, 2 * n);
  plant.D = Eigen::MatrixXd::Zero(1, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& mode = modes[static_cast<std::size_t>(i)];
    const std::string where = "mode " + std::to_string(i + 1);
    if (!(std::isfinite(mode.frequency_hz) && mode.frequency_hz > 0.0 && std::isfinite(mode.gain) &&
          std::isfinite(mode.quality_factor) && mode.quality_factor > 0.0)) {
      throw InputError(where, "the frequency, gain or Q is not finite, or the frequency or Q is not > 0",
                       "give a frequency [Hz] > 0, a finite gain and a Q > 0");
    }
    const double omega = 2 * M_PI * mode.frequency_hz;
    plant.A(2 * i, 2 * i + 1) = 1.0;
    plant.A(2 * i + 1, 2 * i) = -omega * omega;
    plant.A(2 * i + 1, 2 * i + 1) = -omega / mode.quality_factor;
    plant.B(2 * i + 1, 0) = mode.gain;
    plant.C(0, 2 * i) = 1.0;
  }
  return NamedSystem{plant, {input}, {output}};
}

NamedSystem add_compliant_sensor_mount(const NamedSystem& plant, const CompliantSensorMount& mount,
                                       const std::string& casing_input, const std::string& sensor_output) {
  const std::string where = "compliant sensor mount";
  validate(plant, where);
  if (!(std::isfinite(mount.mass) && mount.mass > 0.0 && std::isfinite(mount.frequency_hz) &&
        mount.frequency_hz > 0.0 && std::isfinite(mount.damping_ratio) && mount.damping_ratio >= 0.0)) {
    throw InputError(where,
                     "the mass, frequency or damping ratio is not finite, positive (mass, frequency) or >= 0",
                     "give the mount's mass [kg] > 0, frequency [Hz] > 0 and damping ratio >= 0");
  }
  const Eigen::Index casing = plant.input(casing_input), sensor = plant.output(sensor_output);
  for (const auto& name : {mount.force}) {
    if (std::find(plant.input_names.begin(), plant.input_names.end(), name) != plant.input_names.end())
      throw InputError(where, "the plant already has an input '" + name + "'",
                       "give the mount's force another name");
  }
  if (std::find(plant.output_names.begin(), plant.output_names.end(), mount.acceleration) !=
      plant.output_names.end())
    throw InputError(where, "the plant already has an output '" + mount.acceleration + "'",
                     "give the mount's accelerometer another name");

  const StateSpaceModel& p = plant.model;
  const Eigen::Index n = p.states(), m = p.inputs(), q = p.outputs();
  const double omega = 2 * M_PI * mount.frequency_hz;
  // q1'' = -2 zeta w q1' - w^2 q1 - a_casing + F / m;  a1 = q1'' + a_casing.
  StateSpaceModel result;
  result.A = Eigen::MatrixXd::Zero(n + 2, n + 2);
  result.A.topLeftCorner(n, n) = p.A;
  result.A(n, n + 1) = 1.0;
  result.A(n + 1, n) = -omega * omega;
  result.A(n + 1, n + 1) = -2 * mount.damping_ratio * omega;
  result.B = Eigen::MatrixXd::Zero(n + 2, m + 1);
  result.B.topLeftCorner(n, m) = p.B;
  result.B(n + 1, casing) = -1.0;
  result.B(n + 1, m) = 1.0 / mount.mass;
  result.C = Eigen::MatrixXd::Zero(q + 1, n + 2);
  result.C.topLeftCorner(q, n) = p.C;
  result.C(sensor, n) = -1.0;  // y'cor = ycor - q1
  result.C(q, n) = -omega * omega;
  result.C(q, n + 1) = -2 * mount.damping_ratio * omega;
  result.D = Eigen::MatrixXd::Zero(q + 1, m + 1);
  result.D.topLeftCorner(q, m) = p.D;
  result.D(q, m) = 1.0 / mount.mass;

  NamedSystem mounted{result, plant.input_names, plant.output_names};
  mounted.input_names.push_back(mount.force);
  mounted.output_names.push_back(mount.acceleration);
  return mounted;
}

std::optional<double> optimal_cms_frequency_hz(const ModalMode& first, const ModalMode& second,
                                               double actuation_hz) {
  // With D_i = w_i^2 - w^2 at s = i w_act (Q = inf, zeta = 0), Eq. 5.8 vanishes when
  // g1 / D1 + g2 / D2 + 1 / (w_CMS^2 - w^2) = 0, so w_CMS^2 = w^2 - D1 D2 / (g1 D2 + g2 D1).
  const double w2 = std::pow(2 * M_PI * actuation_hz, 2);
  const double d1 = std::pow(2 * M_PI * first.frequency_hz, 2) - w2;
  const double d2 = std::pow(2 * M_PI * second.frequency_hz, 2) - w2;
  const double weighted = first.gain * d2 + second.gain * d1;
  if (weighted == 0.0)
    return std::nullopt;
  const double squared = w2 - d1 * d2 / weighted;
  if (!(squared > 0.0) || !std::isfinite(squared))
    return std::nullopt;
  return std::sqrt(squared) / (2 * M_PI);
}

std::optional<double> optimal_cms_frequency_hz(const NamedSystem& plant, const std::string& casing_input,
                                               const std::string& sensor_output, double actuation_hz) {
  const double transmissibility =
      frequency_response(channel(plant, casing_input, sensor_output), {actuation_hz})[0](0, 0).real();
  const double squared = std::pow(2 * M_PI * actuation_hz, 2) - 1.0 / transmissibility;
  if (!(squared > 0.0) || !std::isfinite(squared))
    return std::nullopt;
  return std::sqrt(squared) / (2 * M_PI);
}

}  // namespace cmfm::control
