#include "cmfm/control/loops.hpp"

#include <algorithm>
#include <set>

#include "../suggestion.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {

namespace {

Eigen::Index index_of(const std::vector<std::string>& names, const std::string& name, const char* kind) {
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) {
    throw InputError("signal '" + name + "'", std::string("the system has no ") + kind + " of that name",
                     "name one of its " + std::string(kind) + "s: " + detail::choose_from(name, names));
  }
  return static_cast<Eigen::Index>(found - names.begin());
}

// A static gain (no states) rows x cols.
StateSpaceModel static_gain(const Eigen::MatrixXd& gain) {
  StateSpaceModel model;
  model.A.resize(0, 0);
  model.B.resize(0, gain.cols());
  model.C.resize(gain.rows(), 0);
  model.D = gain;
  return model;
}

void check_siso_continuous(const StateSpaceModel& controller, const std::string& where) {
  validate(controller, where);
  if (controller.inputs() != 1 || controller.outputs() != 1) {
    throw InputError(where,
                     "the controller has " + std::to_string(controller.inputs()) + " inputs and " +
                         std::to_string(controller.outputs()) + " outputs",
                     "give a SISO controller (one measured signal, one actuated input)");
  }
  if (controller.is_discrete()) {
    throw InputError(where, "the controller is discrete", "close loops with continuous controllers");
  }
}

}  // namespace

Eigen::Index NamedSystem::input(const std::string& name) const {
  return index_of(input_names, name, "input");
}

Eigen::Index NamedSystem::output(const std::string& name) const {
  return index_of(output_names, name, "output");
}

void validate(const NamedSystem& system, const std::string& where) {
  validate(system.model, where);
  if (static_cast<Eigen::Index>(system.input_names.size()) != system.model.inputs() ||
      static_cast<Eigen::Index>(system.output_names.size()) != system.model.outputs()) {
    throw InputError(where, "the system has a different number of input or output names than of signals",
                     "give one name per input and per output");
  }
  for (const auto* names : {&system.input_names, &system.output_names}) {
    std::set<std::string> seen;
    for (const auto& name : *names) {
      // A NUL byte would cut the name in every message and file that prints it.
      if (name.find('\0') != std::string::npos) {
        throw InputError(
            where, "the signal name '" + name.substr(0, name.find('\0')) + "\\0...' contains a NUL byte",
            "give names of printable characters");
      }
      if (name.empty() || !seen.insert(name).second) {
        throw InputError(where, "the signal name '" + name + "' is empty or repeated",
                         "give every input and output its own name");
      }
    }
  }
}

StateSpaceModel channel(const NamedSystem& system, const std::string& input, const std::string& output) {
  const Eigen::Index in = system.input(input), out = system.output(output);
  StateSpaceModel sub;
  sub.A = system.model.A;
  sub.B = system.model.B.col(in);
  sub.C = system.model.C.row(out);
  sub.D = system.model.D.block(out, in, 1, 1);
  sub.sample_time = system.model.sample_time;
  return sub;
}

NamedSystem close_loop(const NamedSystem& plant, const StateSpaceModel& controller,
                       const std::string& measured, const std::string& actuated) {
  const std::string where = "loop " + measured + " -> " + actuated;
  check_siso_continuous(controller, where);
  validate(plant, where);
  const Eigen::Index out = plant.output(measured), in = plant.input(actuated);
  // The controller seen by the whole plant: all outputs -> all inputs, C only from `out` to `in`.
  Eigen::MatrixXd pick = Eigen::MatrixXd::Zero(1, plant.model.outputs());
  pick(0, out) = 1.0;
  Eigen::MatrixXd place = Eigen::MatrixXd::Zero(plant.model.inputs(), 1);
  place(in, 0) = 1.0;
  const StateSpaceModel full_controller = series(series(static_gain(pick), controller), static_gain(place));
  NamedSystem closed = plant;
  closed.model = feedback(plant.model, full_controller, FeedbackSign::positive);
  return closed;
}

StateSpaceModel loop_transfer(const NamedSystem& plant, const StateSpaceModel& controller,
                              const std::string& measured, const std::string& actuated) {
  check_siso_continuous(controller, "loop " + measured + " -> " + actuated);
  StateSpaceModel loop = series(channel(plant, actuated, measured), controller);
  loop.C = -loop.C;
  loop.D = -loop.D;
  return loop;
}

std::string add_measurement_noise(NamedSystem& system, const std::string& output, const std::string& noise) {
  const Eigen::Index out = system.output(output);
  if (std::find(system.input_names.begin(), system.input_names.end(), noise) != system.input_names.end()) {
    throw InputError("noise '" + noise + "'", "the system already has an input of that name",
                     "give the sensor noise its own name");
  }
  StateSpaceModel& model = system.model;
  const Eigen::Index n = model.states(), m = model.inputs(), p = model.outputs();
  model.B.conservativeResize(n, m + 1);
  model.B.col(m).setZero();
  model.C.conservativeResize(p + 1, n);
  model.C.row(p) = model.C.row(out);
  model.D.conservativeResize(p + 1, m + 1);
  model.D.col(m).setZero();
  model.D.row(p).head(m) = model.D.row(out).head(m);
  model.D(p, m) = 1.0;
  system.input_names.push_back(noise);
  system.output_names.push_back(output + "+" + noise);
  return system.output_names.back();
}

NamedSystem add_feedforward(const NamedSystem& plant, const StateSpaceModel& controller,
                            const std::string& reference, const std::string& actuated,
                            const std::string& noise) {
  const std::string where = "feed-forward " + reference + " -> " + actuated;
  check_siso_continuous(controller, where);
  validate(plant, where);
  const Eigen::Index ref = plant.input(reference), act = plant.input(actuated);
  const Eigen::Index m = plant.model.inputs(), extra = noise.empty() ? 0 : 1;
  if (extra &&
      std::find(plant.input_names.begin(), plant.input_names.end(), noise) != plant.input_names.end()) {
    throw InputError(where, "the plant already has an input named '" + noise + "'",
                     "give the reference-sensor noise its own name");
  }
  // The pre-filter: new inputs [plant inputs, noise] -> plant inputs, u_act += C (u_ref + noise).
  const Eigen::Index nk = controller.states();
  Eigen::RowVectorXd measured = Eigen::RowVectorXd::Zero(m + extra);
  measured(ref) = 1.0;
  if (extra)
    measured(m) = 1.0;
  StateSpaceModel pre;
  pre.A = controller.A;
  pre.B = controller.B * measured;
  pre.C = Eigen::MatrixXd::Zero(m, nk);
  pre.C.row(act) = controller.C;
  pre.D = Eigen::MatrixXd::Identity(m, m + extra);
  pre.D.row(act) += controller.D(0, 0) * measured;
  NamedSystem result;
  result.model = series(pre, plant.model);
  result.input_names = plant.input_names;
  if (extra)
    result.input_names.push_back(noise);
  result.output_names = plant.output_names;
  return result;
}

NamedSystem carry(const NamedSystem& carrier, const std::string& carrier_output, const NamedSystem& plant,
                  const std::string& carried_input) {
  validate(carrier, "carrier");
  validate(plant, "carried plant");
  const Eigen::Index out = carrier.output(carrier_output), in = plant.input(carried_input);
  const StateSpaceModel& c = carrier.model;
  const StateSpaceModel& p = plant.model;
  if (c.is_discrete() || p.is_discrete())
    throw InputError("carry", "a system is discrete", "carry continuous systems");
  // The plant's other inputs, in order.
  std::vector<Eigen::Index> others;
  for (Eigen::Index i = 0; i < p.inputs(); ++i) {
    if (i != in)
      others.push_back(i);
  }
  const Eigen::Index nc = c.states(), np = p.states(), mc = c.inputs(),
                     mo = static_cast<Eigen::Index>(others.size());
  const Eigen::Index qc = c.outputs(), qp = p.outputs();
  Eigen::MatrixXd p_b_others(np, mo), p_d_others(qp, mo);
  for (Eigen::Index k = 0; k < mo; ++k) {
    p_b_others.col(k) = p.B.col(others[static_cast<std::size_t>(k)]);
    p_d_others.col(k) = p.D.col(others[static_cast<std::size_t>(k)]);
  }
  const Eigen::RowVectorXd drive_state = c.C.row(out), drive_input = c.D.row(out);
  StateSpaceModel joined;
  joined.A = Eigen::MatrixXd::Zero(nc + np, nc + np);
  joined.A.topLeftCorner(nc, nc) = c.A;
  joined.A.bottomLeftCorner(np, nc) = p.B.col(in) * drive_state;
  joined.A.bottomRightCorner(np, np) = p.A;
  joined.B = Eigen::MatrixXd::Zero(nc + np, mc + mo);
  joined.B.topLeftCorner(nc, mc) = c.B;
  joined.B.bottomLeftCorner(np, mc) = p.B.col(in) * drive_input;
  joined.B.bottomRightCorner(np, mo) = p_b_others;
  joined.C = Eigen::MatrixXd::Zero(qc + qp, nc + np);
  joined.C.topLeftCorner(qc, nc) = c.C;
  joined.C.bottomLeftCorner(qp, nc) = p.D.col(in) * drive_state;
  joined.C.bottomRightCorner(qp, np) = p.C;
  joined.D = Eigen::MatrixXd::Zero(qc + qp, mc + mo);
  joined.D.topLeftCorner(qc, mc) = c.D;
  joined.D.bottomLeftCorner(qp, mc) = p.D.col(in) * drive_input;
  joined.D.bottomRightCorner(qp, mo) = p_d_others;
  NamedSystem result{joined, carrier.input_names, carrier.output_names};
  for (const Eigen::Index k : others)
    result.input_names.push_back(plant.input_names[static_cast<std::size_t>(k)]);
  result.output_names.insert(result.output_names.end(), plant.output_names.begin(), plant.output_names.end());
  validate(result,
           "the plant '" + carried_input + "' on its carrier (an input or output name is used by both)");
  return result;
}

}  // namespace cmfm::control
