#include "cmfm/modal/state_space.hpp"

#include <Eigen/Dense>
#include <Eigen/KLUSupport>
#include <cmath>
#include <complex>

#include "../format.hpp"
#include "cmfm/constants.hpp"
#include "cmfm/control/frequency_response.hpp"
#include "cmfm/elements/element_matrices.hpp"
#include "cmfm/error.hpp"

namespace cmfm {

const char* const kCasingInputs[6] = {"a0.x", "a0.y", "a0.z", "a0.Rx", "a0.Ry", "a0.Rz"};

namespace {

// The unit of a modal coordinate z_i: the basis is mass-normalised (V^T M V = I, so V is in
// kg^-0.5), and q = V z makes z a displacement times sqrt(kg).
constexpr const char* kModalCoordinateUnit = "kg^0.5 m";

using Complex = std::complex<double>;

// An input as a force pattern on the free DOFs (full) and on the basis (reduced).
struct InputColumns {
  std::vector<std::string> names, units;
  Eigen::MatrixXd full;     // n x inputs (empty columns for "coriolis": reduced only)
  Eigen::MatrixXd reduced;  // m x inputs
  Eigen::MatrixXd casing;   // 6 x inputs: e_k for input a0.k, zero for the others
};

struct OutputRows {
  std::vector<std::string> names, units;
  Eigen::MatrixXd full;    // outputs x n
  Eigen::MatrixXd casing;  // outputs x 6: an accelerometer's direct reading of a0
  std::vector<bool> acceleration;
  std::vector<bool> modal;                // z_i
  std::vector<Eigen::Index> modal_index;  // i of z_i, -1 for a sensor
};

// x0 about the model's reference r = T x0' about r' = r + d: t = t' + [d]x theta', theta = theta'.
Eigen::Matrix<double, 6, 6> reference_transform(const Model& model, const StateSpaceOptions& options) {
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Identity();
  if (options.reference_point)
    t.topRightCorner<3, 3>() = cross_matrix(*options.reference_point - model.casing_reference());
  return t;
}

InputColumns input_columns(const Model& model, const System& system, const ReducedModel& reduced,
                           const TransducerMatrices& transducers, const StateSpaceOptions& options,
                           bool need_full) {
  if (options.inputs.empty())
    throw InputError("state space", "has no inputs", "name actuators, inputs or a0");
  const Eigen::Index n = static_cast<Eigen::Index>(system.size()), m = reduced.size();
  const Eigen::Matrix<double, 6, 6> transform = reference_transform(model, options);
  // -(M11 R + M12) T: the inertia load of a unit casing acceleration about the reference point.
  Eigen::MatrixXd casing_load;
  if (need_full)
    casing_load =
        -(system.mass.free * system.rigid_influence + Eigen::MatrixXd(system.mass.casing)) * transform;
  const Eigen::MatrixXd casing_reduced = -Eigen::MatrixXd(reduced.casing_inertia) * transform;
  InputColumns out;
  std::vector<Eigen::VectorXd> full, small;
  std::vector<int> axes;  // the casing axis of an a0 input, -1 for the others
  auto add = [&](const std::string& name, const std::string& unit, Eigen::VectorXd f, Eigen::VectorXd z,
                 int casing_axis) {
    out.names.push_back(name);
    out.units.push_back(unit);
    full.push_back(std::move(f));
    small.push_back(std::move(z));
    axes.push_back(casing_axis);
  };
  for (const std::string& name : options.inputs) {
    if (name == "a0" || name.rfind("a0.", 0) == 0) {
      bool found = false;
      for (int k = 0; k < 6; ++k) {
        if (name != "a0" && name != kCasingInputs[k])
          continue;
        found = true;
        add(kCasingInputs[k], k < 3 ? "m/s^2" : "rad/s^2",
            need_full ? Eigen::VectorXd(casing_load.col(k)) : Eigen::VectorXd(), casing_reduced.col(k), k);
      }
      if (!found) {
        throw InputError("input '" + name + "'", "is not a casing acceleration",
                         "use a0, or one of a0.x ... a0.Rz");
      }
    } else if (name == "coriolis") {
      if (options.coriolis_mode < 0 || options.coriolis_mode >= m) {
        throw InputError("input 'coriolis'",
                         "the mode " + std::to_string(options.coriolis_mode + 1) + " is not in the basis",
                         "give a basis vector from 1 to " + std::to_string(m));
      }
      add("coriolis", "N/(kg/s)",
          need_full ? Eigen::VectorXd(-(system.coriolis.free * reduced.basis.col(options.coriolis_mode)))
                    : Eigen::VectorXd(),
          -reduced.coriolis.col(options.coriolis_mode), -1);
    } else {
      const Eigen::Index index = transducers.input(name);
      const bool actuator = index < static_cast<Eigen::Index>(model.actuators().size());
      const Eigen::VectorXd f = transducers.input_free.col(index);
      add(name, actuator ? "N" : "weighted N", f, reduced.basis.transpose() * f, -1);
    }
  }
  out.full = Eigen::MatrixXd(need_full ? n : 0, static_cast<Eigen::Index>(full.size()));
  out.casing = Eigen::MatrixXd::Zero(6, static_cast<Eigen::Index>(axes.size()));
  for (std::size_t j = 0; j < axes.size(); ++j)
    if (axes[j] >= 0)
      out.casing(axes[j], static_cast<Eigen::Index>(j)) = 1.0;
  out.reduced = Eigen::MatrixXd(m, static_cast<Eigen::Index>(small.size()));
  for (std::size_t j = 0; j < full.size(); ++j) {
    if (need_full)
      out.full.col(static_cast<Eigen::Index>(j)) = full[j];
    out.reduced.col(static_cast<Eigen::Index>(j)) = small[j];
  }
  return out;
}

OutputRows output_rows(const Model& model, const System& system, const ReducedModel& reduced,
                       const TransducerMatrices& transducers, const StateSpaceOptions& options) {
  if (options.outputs.empty())
    throw InputError("state space", "has no outputs", "name sensors, outputs or modal");
  const Eigen::Matrix<double, 6, 6> transform = reference_transform(model, options);
  OutputRows out;
  std::vector<Eigen::RowVectorXd> rows, casing;
  for (const std::string& name : options.outputs) {
    if (name == "modal") {
      for (Eigen::Index i = 0; i < reduced.size(); ++i) {
        out.names.push_back("z" + std::to_string(i + 1));
        out.units.push_back(kModalCoordinateUnit);
        out.acceleration.push_back(false);
        out.modal.push_back(true);
        out.modal_index.push_back(i);
        rows.emplace_back(Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(system.size())));
        casing.emplace_back(Eigen::RowVectorXd::Zero(6));
      }
      continue;
    }
    const Eigen::Index index = transducers.output(name);
    const bool acceleration = transducers.output_is_acceleration[static_cast<std::size_t>(index)];
    out.names.push_back(name);
    out.units.push_back(acceleration ? "m/s^2" : "m");
    out.acceleration.push_back(acceleration);
    out.modal.push_back(false);
    out.modal_index.push_back(-1);
    rows.emplace_back(transducers.output_free.row(index));
    // An accelerometer reads g q'' + g_0 a0 = g V z'' + (g R + g_0) a0.
    casing.emplace_back(
        (transducers.output_free.row(index) * system.rigid_influence + transducers.output_casing.row(index)) *
        transform);
  }
  out.full =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(system.size()));
  out.casing = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), 6);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out.full.row(static_cast<Eigen::Index>(i)) = rows[i];
    out.casing.row(static_cast<Eigen::Index>(i)) = casing[i];
  }
  return out;
}

}  // namespace

StateSpace state_space(const Model& model, const System& system, const ReducedModel& reduced,
                       const StateSpaceOptions& options) {
  if (!std::isfinite(options.mass_flow) || !std::isfinite(options.pressure)) {
    throw InputError("state space", "the mass flow or pressure is not finite", "give finite values");
  }
  if (options.modal_damping_ratio &&
      !(*options.modal_damping_ratio >= 0 && std::isfinite(*options.modal_damping_ratio))) {
    throw InputError("state space", "the modal damping ratio must be >= 0 and finite",
                     "give zeta >= 0 (or Q = 1/(2 zeta))");
  }
  const TransducerMatrices transducers = transducer_matrices(model, system);
  const InputColumns inputs =
      input_columns(model, system, reduced, transducers, options, options.static_correction);
  const OutputRows outputs = output_rows(model, system, reduced, transducers, options);
  const Eigen::Index m = reduced.size(), p = static_cast<Eigen::Index>(outputs.names.size());
  const Eigen::Index q = static_cast<Eigen::Index>(inputs.names.size());

  const Eigen::MatrixXd stiffness = reduced.operating_stiffness(options.mass_flow, options.pressure);
  Eigen::MatrixXd damping = options.mass_flow * reduced.coriolis;
  StateSpace out;
  control::StateSpaceModel& matrices = out.system.model;
  const Eigen::VectorXd frequencies_hz = reduced.stiffness.diagonal().cwiseMax(0.0).cwiseSqrt() / (2 * pi);
  out.modal_frequencies_hz.assign(frequencies_hz.data(), frequencies_hz.data() + m);
  if (options.modal_damping_ratio) {
    for (Eigen::Index i = 0; i < m; ++i)
      damping(i, i) += 2 * *options.modal_damping_ratio * 2 * pi * frequencies_hz[i];
  } else {
    damping += reduced.damping;
  }
  matrices.A = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  matrices.A.topRightCorner(m, m).setIdentity();
  matrices.A.bottomLeftCorner(m, m) = -stiffness;
  matrices.A.bottomRightCorner(m, m) = -damping;
  matrices.B = Eigen::MatrixXd::Zero(2 * m, q);
  matrices.B.bottomRows(m) = inputs.reduced;

  // Output rows on z (g V), or the unit rows of modal outputs.
  Eigen::MatrixXd on_z(p, m);
  for (Eigen::Index i = 0; i < p; ++i) {
    if (outputs.modal[static_cast<std::size_t>(i)]) {
      on_z.row(i) = Eigen::RowVectorXd::Unit(m, outputs.modal_index[static_cast<std::size_t>(i)]);
    } else {
      on_z.row(i) = outputs.full.row(i) * reduced.basis;
    }
  }
  matrices.C = Eigen::MatrixXd::Zero(p, 2 * m);
  matrices.D = Eigen::MatrixXd::Zero(p, q);
  for (Eigen::Index i = 0; i < p; ++i) {
    if (outputs.acceleration[static_cast<std::size_t>(i)]) {
      // z'' = -K z - C z' + B_z u.
      matrices.C.row(i).head(m) = -on_z.row(i) * stiffness;
      matrices.C.row(i).tail(m) = -on_z.row(i) * damping;
      matrices.D.row(i) = on_z.row(i) * inputs.reduced;
      matrices.D.row(i) += outputs.casing.row(i) * inputs.casing;
    } else {
      matrices.C.row(i).head(m) = on_z.row(i);
    }
  }

  if (options.static_correction) {
    // Residual flexibility of the displacement outputs: g ((K + N)^-1 f - V K_red^-1 V^T f).
    const SparseMatrix operating = system.operating_stiffness(options.mass_flow, options.pressure);
    Eigen::KLU<SparseMatrix> solver;
    solver.compute(operating);
    if (solver.info() != Eigen::Success) {
      throw NumericalError("static correction",
                           "K + N cannot be factorised (a mechanism, or beyond a divergence)",
                           "leave out the static correction, or check the model with cmfm check");
    }
    const Eigen::MatrixXd full_static = solver.solve(inputs.full);
    const Eigen::MatrixXd reduced_static = stiffness.partialPivLu().solve(inputs.reduced);
    for (Eigen::Index i = 0; i < p; ++i) {
      if (outputs.acceleration[static_cast<std::size_t>(i)] || outputs.modal[static_cast<std::size_t>(i)])
        continue;
      for (Eigen::Index j = 0; j < q; ++j) {
        if (inputs.names[static_cast<std::size_t>(j)] == "coriolis")
          continue;
        matrices.D(i, j) +=
            outputs.full.row(i).dot(full_static.col(j)) - on_z.row(i).dot(reduced_static.col(j));
      }
    }
  }

  for (Eigen::Index i = 0; i < m; ++i)
    out.state_names.push_back("z" + std::to_string(i + 1));
  for (Eigen::Index i = 0; i < m; ++i)
    out.state_names.push_back("dz" + std::to_string(i + 1));
  out.state_units.assign(static_cast<std::size_t>(m), kModalCoordinateUnit);
  out.state_units.resize(static_cast<std::size_t>(2 * m), std::string(kModalCoordinateUnit) + "/s");
  out.system.input_names = inputs.names;
  out.input_units = inputs.units;
  out.system.output_names = outputs.names;
  out.output_units = outputs.units;
  out.mass_flow_kg_s = options.mass_flow;
  out.pressure_pa = options.pressure;
  out.fluid_density_kg_m3 = model.fluids().empty() ? 0.0 : model.fluids().front().density;
  out.reference_point_m = options.reference_point ? *options.reference_point : model.casing_reference();
  out.static_correction = options.static_correction;
  out.damping = options.modal_damping_ratio
                    ? "modal, zeta = " + detail::format_number(*options.modal_damping_ratio)
                    : std::string("assembled (Rayleigh and dampers), projected");
  out.description = "x' = A x + B u, y = C x + D u, x = [z; z'] on mass-normalised modes";
  return out;
}

namespace {

// A response that overflowed (omega^2 M past the range of a double, f ~ 1e150 Hz and beyond) is
// NaN or infinite: a numerical failure, never a result.
void require_finite_response(const Eigen::MatrixXcd& response, double frequency_hz) {
  if (!response.allFinite()) {
    throw NumericalError("frequency response at " + detail::format_number(frequency_hz) + " Hz",
                         "overflowed (is not finite)",
                         "give frequencies of a physical size (below 1e100 Hz)");
  }
}

}  // namespace

std::vector<Eigen::MatrixXcd> frequency_response(const StateSpace& model,
                                                 const std::vector<double>& frequencies_hz) {
  std::vector<Eigen::MatrixXcd> out;
  out.reserve(frequencies_hz.size());
  const control::StateSpaceModel& matrices = model.system.model;
  const Eigen::Index states = matrices.A.rows();
  // G is invariant under the similarity D^-1 A D, D^-1 B, C D: decompose the balanced matrix.
  // A second-order model x = [z; z'] (A = [0 I; -K -C]) is first scaled to [Omega z; z'] with
  // Omega_ii = sqrt(K_ii), which makes every block of the size of the frequencies (the balancing
  // alone left 2e-8 errors on the window example); the balancing then handles the rest.
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(states);
  const Eigen::Index half = states / 2;
  if (states % 2 == 0 && half > 0 && matrices.A.topLeftCorner(half, half).isZero(0) &&
      matrices.A.topRightCorner(half, half).isIdentity(0)) {
    for (Eigen::Index i = 0; i < half; ++i) {
      const double k = -matrices.A(half + i, i);
      if (k > 0)
        scale[i] = 1.0 / std::sqrt(k);
    }
  }
  // The control library's FrequencyResponse does the rest (its own balancing, then the refined
  // Hessenberg solve or the modal sum): one frequency-response algorithm for both libraries.
  control::StateSpaceModel scaled;
  scaled.A = scale.cwiseInverse().asDiagonal() * matrices.A * scale.asDiagonal();
  scaled.B = scale.cwiseInverse().asDiagonal() * matrices.B;
  scaled.C = matrices.C * scale.asDiagonal();
  scaled.D = matrices.D;
  const control::FrequencyResponse response(scaled, frequencies_hz.size());
  for (const double f : frequencies_hz) {
    out.push_back(response.at(f));
    require_finite_response(out.back(), f);
  }
  return out;
}

std::vector<Eigen::MatrixXcd> full_frequency_response(const Model& model, const System& system,
                                                      const StateSpaceOptions& options,
                                                      const std::vector<double>& frequencies_hz) {
  for (const std::string& name : options.inputs)
    if (name == "coriolis")
      throw InputError("input 'coriolis'", "exists only in a reduced model", "leave it out of a full FRF");
  for (const std::string& name : options.outputs)
    if (name == "modal")
      throw InputError("output 'modal'", "exists only in a reduced model", "leave it out of a full FRF");
  // The reduced model is only needed for the input list's bookkeeping: a one-vector basis.
  ReducedModel none;
  none.basis = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(system.size()), 0);
  none.casing_inertia.resize(0, 6);
  none.coriolis.resize(0, 0);
  const TransducerMatrices transducers = transducer_matrices(model, system);
  const InputColumns inputs = input_columns(model, system, none, transducers, options, true);
  const OutputRows outputs = output_rows(model, system, none, transducers, options);
  const SparseMatrix stiffness = system.operating_stiffness(options.mass_flow, options.pressure);
  const SparseMatrix damping = options.mass_flow * system.coriolis.free + system.damping.free;
  const Eigen::MatrixXcd loads = inputs.full.cast<Complex>();
  std::vector<Eigen::MatrixXcd> out;
  Eigen::KLU<Eigen::SparseMatrix<Complex>> solver;
  for (const double f : frequencies_hz) {
    const double omega = 2 * M_PI * f;
    const Eigen::SparseMatrix<Complex> dynamic = stiffness.cast<Complex>() +
                                                 Complex(0, omega) * damping.cast<Complex>() -
                                                 (omega * omega) * system.mass.free.cast<Complex>();
    solver.compute(dynamic);
    if (solver.info() != Eigen::Success) {
      throw NumericalError("frequency response",
                           "the dynamic stiffness is singular at " + detail::format_number(f) + " Hz",
                           "move the frequency off an undamped resonance, or add damping");
    }
    const Eigen::MatrixXcd response = solver.solve(loads);
    Eigen::MatrixXcd g = outputs.full.cast<Complex>() * response;
    for (Eigen::Index i = 0; i < g.rows(); ++i) {
      if (!outputs.acceleration[static_cast<std::size_t>(i)])
        continue;
      g.row(i) *= -(omega * omega);  // q'' = -omega^2 q
      g.row(i) += (outputs.casing.row(i) * inputs.casing).cast<Complex>();
    }
    require_finite_response(g, f);
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace cmfm
