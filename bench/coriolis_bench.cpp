// coriolis_bench: time of the Coriolis modes against the undamped modes (issue 4).
//
//   ./build/bench/coriolis_bench [target_dofs] [modes] [correction]   (default 1e5 20 10)
//
// The model is the serpentine tube of load_bench (a 6 mm x 0.5 mm steel tube meandering in legs
// of 0.1 m with 10 mm bends, elements of at most 3 mm, both ends and every fourth bend clamped to
// the casing, water at 1 bar), with two displacement sensors on the middle leg. Timed, each from the
// assembled System:
//   undamped:   undamped_modes, `modes` modes (the reference);
//   projection: undamped_modes (same count) + static correction + reduce + dense quadratic solve
//               (what `cmfm coriolis` does), and the same without correction;
//   sparse:     coriolis_modes_sparse, `modes` modes around the middle undamped frequency;
//   sweep:      sweep_flow on the reduced model, 100 steps from 0 to 1 kg/s.
// Prints one JSON line.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench_support.hpp"
#include "cmfm/cmfm.hpp"

using Clock = std::chrono::steady_clock;
using bench::seconds_since;

int main(int argc, char** argv) {
  const double target_dofs = argc > 1 ? std::atof(argv[1]) : 1e5;
  const int count = argc > 2 ? std::atoi(argv[2]) : 20;
  const int correction = argc > 3 ? std::atoi(argv[3]) : 10;
  const int legs = std::max(2, static_cast<int>(target_dofs / 6 / 50));
  const std::string path = (std::filesystem::temp_directory_path() / "cmfm_coriolis_bench.yaml").string();
  {
    std::ofstream out(path);
    bench::write_supported_serpentine(out, legs);
  }
  const cmfm::ModelFile file = cmfm::load_model_file(path);
  std::filesystem::remove(path);
  const cmfm::System system = cmfm::assemble(file.model);
  const double pressure = 1e5;

  cmfm::ModalOptions modal;
  modal.count = count;
  modal.pressure = pressure;
  auto start = Clock::now();
  const cmfm::ModalBasis undamped = cmfm::undamped_modes(system, modal);
  const double undamped_s = seconds_since(start);

  cmfm::CoriolisModeOptions options;
  options.count = count;
  start = Clock::now();
  const cmfm::ModalBasis basis_modes = cmfm::undamped_modes(system, modal);
  const cmfm::ReducedModel plain = cmfm::reduce(system, basis_modes.shapes);
  const auto plain_modes = cmfm::coriolis_modes(plain, {0.1, pressure}, options);
  const double projection_plain_s = seconds_since(start);

  start = Clock::now();
  cmfm::ModalOptions with_correction = modal;
  with_correction.coriolis_correction = correction;
  const cmfm::ModalBasis corrected_modes = cmfm::undamped_modes(system, with_correction);
  const double step_modes_s = seconds_since(start);
  auto step = Clock::now();
  const Eigen::MatrixXd corrected_basis = cmfm::coriolis_corrected_basis(system, corrected_modes, correction);
  const double step_basis_s = seconds_since(step);
  step = Clock::now();
  const cmfm::ReducedModel reduced = cmfm::reduce(system, corrected_basis);
  const double step_reduce_s = seconds_since(step);
  step = Clock::now();
  const auto projected = cmfm::coriolis_modes(reduced, {0.1, pressure}, options);
  const double step_solve_s = seconds_since(step);
  const double projection_s = seconds_since(start);

  options.target_hz = undamped.frequency_hz(count / 2);
  start = Clock::now();
  const auto sparse = cmfm::coriolis_modes_sparse(system, {0.1, pressure}, options);
  const double sparse_s = seconds_since(start);
  // The same mode from both: the one nearest the target.
  auto nearest = [&](const std::vector<cmfm::CoriolisMode>& modes) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < modes.size(); ++i)
      if (std::abs(modes[i].frequency_hz() - options.target_hz) <
          std::abs(modes[best].frequency_hz() - options.target_hz))
        best = i;
    return modes[best].frequency_hz();
  };
  const double frequency_difference = std::abs(nearest(sparse) / nearest(projected) - 1.0);

  std::vector<double> flows(100);
  for (std::size_t i = 0; i < flows.size(); ++i)
    flows[i] = static_cast<double>(i) / 99.0;
  cmfm::SweepOptions sweep_options;
  sweep_options.modes.count = count;
  start = Clock::now();
  const cmfm::FlowSweep sweep = cmfm::sweep_flow(reduced, flows, pressure, sweep_options);
  const double sweep_s = seconds_since(start);

  std::printf(
      "{\"dofs\": %zu, \"modes\": %d, \"correction\": %d, \"undamped_s\": %.3f, \"projection_s\": %.3f, "
      "\"projection_without_correction_s\": %.3f, \"ratio_projection_to_undamped\": %.3f, \"sparse_s\": "
      "%.3f, "
      "\"sweep_100_steps_s\": %.4f, \"sweep_critical\": %s, \"sparse_vs_projection_frequency\": %.2e, "
      "\"projection_steps_s\": {\"modes_and_correction_solves\": %.3f, \"orthonormalise\": %.3f, \"reduce\": "
      "%.3f, "
      "\"dense_solve_and_shapes\": %.3f}}\n",
      system.size(), count, correction, undamped_s, projection_s, projection_plain_s,
      projection_s / undamped_s, sparse_s, sweep_s, sweep.critical ? "true" : "false", frequency_difference,
      step_modes_s, step_basis_s, step_reduce_s, step_solve_s);
  return 0;
}
