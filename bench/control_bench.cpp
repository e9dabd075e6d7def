// The control library's speed (issue 6): the whole Ch. 3 evaluation (examples/control/ch3_two_mass.yaml:
// read, five strategies, margins, the 1e4-point grid, the RMS through the Bessel band-pass), and one
// frequency response of the Ch. 3 closed loop C2 + Ccor, written to a file for
// bench/compare_control_frf.py to time python-control on the same system.
//
//   control_bench EXAMPLES_DIR OUT.json [repeats]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "cmfm/control/blocks.hpp"
#include "cmfm/control/loops.hpp"
#include "cmfm/control/lumped.hpp"
#include "cmfm/io/evaluation_file.hpp"

namespace {

using namespace cmfm::control;

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

void write_matrix(std::ofstream& out, const char* name, const Eigen::MatrixXd& matrix) {
  out << '"' << name << "\": [";
  for (Eigen::Index i = 0; i < matrix.rows(); ++i) {
    out << (i ? "," : "") << '[';
    for (Eigen::Index j = 0; j < matrix.cols(); ++j)
      out << (j ? "," : "") << matrix(i, j);
    out << ']';
  }
  out << ']';
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: control_bench EXAMPLES_DIR OUT.json [repeats]\n");
    return 2;
  }
  const std::string examples = argv[1];
  const int repeats = argc > 3 ? std::stoi(argv[3]) : 20;

  // 1. The Ch. 3 evaluation, end to end (the issue: under 1 s).
  std::vector<double> evaluation_seconds;
  std::size_t grid = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const cmfm::EvaluationFile file = cmfm::load_evaluation_file(examples + "/ch3_two_mass.yaml");
    const EvaluationResult result = evaluate(file.spec);
    evaluation_seconds.push_back(bench::seconds_since(start));
    grid = result.frequencies_hz.size();
  }
  std::printf("Ch. 3 evaluation (5 strategies, %zu frequencies): median %.4f s, min %.4f s over %d runs\n",
              grid, median(evaluation_seconds),
              *std::min_element(evaluation_seconds.begin(), evaluation_seconds.end()), repeats);

  // 2. One frequency response: a0 -> ycor of the Ch. 3 closed loop C2 + Ccor at 1e4 frequencies.
  LumpedModel model;
  model.bodies = {{"casing", 6.5}, {"tube", 5.2e-5}};
  model.springs = {{"floor", "casing", 1.25e5, 20.0}, {"casing", "tube", 3.6, 9e-6}};
  model.forces = {{"Fa", "casing", "floor", std::nullopt}};
  model.outputs = {{LumpedOutput::Kind::acceleration, "a1", "casing", ""},
                   {LumpedOutput::Kind::displacement, "ycor", "tube", "casing"}};
  const TransferFunction c2 =
      product(product(product(pi_acceleration_feedback(virtual_mass_skyhook(6.5, 22, 14, 0.7)),
                              second_order_high_pass(1, 0.7)),
                      second_order_low_pass(87, 0.07)),
              zero_block(140));
  const TransferFunction ccor = coriolis_mode_damping(200e3, 39, 0.5, notch(87));
  NamedSystem closed = close_loop(build_lumped_plant(model), to_state_space(c2), "a1", "Fa");
  closed = close_loop(closed, to_state_space(ccor), "ycor", "Fa");
  const StateSpaceModel path = channel(closed, "a0", "ycor");
  std::vector<double> frequencies(10000);
  for (std::size_t k = 0; k < frequencies.size(); ++k)
    frequencies[k] = std::pow(10.0, 3.0 * static_cast<double>(k) / (frequencies.size() - 1));
  std::vector<double> frf_seconds;
  std::vector<Eigen::MatrixXcd> response;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    response = frequency_response(path, frequencies);
    frf_seconds.push_back(bench::seconds_since(start));
  }
  std::printf("frequency response, %ld states, 1 x 1 at %zu frequencies: median %.4f s\n",
              static_cast<long>(path.states()), frequencies.size(), median(frf_seconds));

  std::ofstream out(argv[2]);
  out.precision(17);
  out << '{';
  write_matrix(out, "A", path.A);
  out << ',';
  write_matrix(out, "B", path.B);
  out << ',';
  write_matrix(out, "C", path.C);
  out << ',';
  write_matrix(out, "D", path.D);
  out << ",\"seconds\": " << median(frf_seconds) << ",\"response\": [";
  for (std::size_t k = 0; k < response.size(); ++k)
    out << (k ? "," : "") << '[' << response[k](0, 0).real() << ',' << response[k](0, 0).imag() << ']';
  out << "]}\n";
  return out ? 0 : 1;
}
