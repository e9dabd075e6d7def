// state_space_bench: a reduced state space from a large model and its frequency response
// (issue 5: a 50-mode state space from a 1e5-DOF model in under 2 s beyond the modal solve; the
// frequency response of a 2x6 reduced model at 1e4 frequencies in under 50 ms).
//
//   ./build/bench/state_space_bench [target_dofs] [modes] [mat_file]   (default 1e5 50, no file)
//
// The serpentine of load_bench with two displacement sensors on the middle leg and every
// fourth bend clamped to the casing. Timed from the assembled System: the undamped modes; then
// reduce + state_space (inputs a0: the six casing accelerations; outputs s1, s2; modal damping
// Q = 1000), with and without static correction; then frequency_response of that 2 x 6 model at
// 1e4 frequencies from 1 Hz to 2 kHz. Writes the state space as .mat when a file is given (for
// bench/compare_frf.py). Prints one JSON line.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench_support.hpp"
#include "cmfm/cmfm.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  const double target_dofs = argc > 1 ? std::atof(argv[1]) : 1e5;
  const int count = argc > 2 ? std::atoi(argv[2]) : 50;
  const std::string mat_file = argc > 3 ? argv[3] : "";
  const int legs = std::max(8, static_cast<int>(target_dofs / 6 / 50));
  const std::string path = (std::filesystem::temp_directory_path() / "cmfm_state_space_bench.yaml").string();
  {
    std::ofstream out(path);
    bench::write_supported_serpentine(out, legs);
  }
  const cmfm::ModelFile file = cmfm::load_model_file(path);
  std::filesystem::remove(path);
  const cmfm::System system = cmfm::assemble(file.model);

  cmfm::ModalOptions modal;
  modal.count = count;
  modal.pressure = 1e5;
  auto start = Clock::now();
  const cmfm::ModalBasis modes = cmfm::undamped_modes(system, modal);
  const double modes_s = seconds_since(start);

  cmfm::StateSpaceOptions options;
  options.inputs = {"a0"};
  options.outputs = {"s1", "s2"};
  options.pressure = 1e5;
  options.modal_damping_ratio = 1.0 / 2000.0;
  start = Clock::now();
  const cmfm::ReducedModel reduced = cmfm::reduce(system, modes.shapes);
  const cmfm::StateSpace plain = cmfm::state_space(file.model, system, reduced, options);
  const double state_space_s = seconds_since(start);
  options.static_correction = true;
  start = Clock::now();
  const cmfm::ReducedModel reduced_again = cmfm::reduce(system, modes.shapes);
  const cmfm::StateSpace corrected = cmfm::state_space(file.model, system, reduced_again, options);
  const double corrected_s = seconds_since(start);

  std::vector<double> frequencies(10000);
  for (std::size_t i = 0; i < frequencies.size(); ++i)
    frequencies[i] = 1.0 + 1999.0 * static_cast<double>(i) / 9999.0;
  start = Clock::now();
  const std::vector<Eigen::MatrixXcd> response = cmfm::frequency_response(corrected, frequencies);
  const double frf_s = seconds_since(start);
  if (!mat_file.empty()) {
    cmfm::control::write_state_space(mat_file, corrected);
    // The first and last response, for the comparison script.
    Eigen::MatrixXd sample(2, 4);
    sample << response.front()(0, 2).real(), response.front()(0, 2).imag(), response.back()(0, 2).real(),
        response.back()(0, 2).imag(), response.front()(1, 3).real(), response.front()(1, 3).imag(),
        response.back()(1, 3).real(), response.back()(1, 3).imag();
    cmfm::write_mat_file(mat_file + ".sample.mat", {{"sample", sample}});
  }
  std::printf(
      "{\"dofs\": %zu, \"modes\": %d, \"undamped_s\": %.3f, \"state_space_s\": %.3f, "
      "\"state_space_with_static_correction_s\": %.3f, \"states\": %ld, \"frf_2x6_1e4_frequencies_s\": %.4f, "
      "\"plain_states\": %ld}\n",
      system.size(), count, modes_s, state_space_s, corrected_s,
      static_cast<long>(corrected.system.model.states()), frf_s,
      static_cast<long>(plain.system.model.states()));
  return 0;
}
