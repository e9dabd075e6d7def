// fxlms_bench: FxLMS adaptive feed-forward at 10 kHz (issue 6: 2 references, 3 actuators, 1 error,
// 15 weights at least 2000x faster than real time).
//
//   ./build/bench/fxlms_bench [samples] [repeats]   (default 1e6 samples = 100 s at 10 kHz, 5 repeats)
//
// The thesis' yz case: the y-reference with the basis of Eq. 4.17 (3 weights per actuator), the
// z-reference with Eq. 4.30 (2 per actuator), N a 6th-order Butterworth band-pass 150-200 Hz (as in
// tests/control/test_fxlms.cpp), a real 3 x 1 Shat, mu = 0.01, eps = 1. Timed (best of `repeats`):
//   step:       FxlmsController::step alone on precomputed references and errors (also with a
//               2nd-order N, the cheapest band-pass);
//   simulation: simulate_fxlms with a small plant (8 states: the 1D stage's primary path for y, a flat
//               one for z, three actuators on one secondary path; ZOH), including the plant update and
//               recording the outputs and commands.
// Also the step with the portable kernel (FxlmsOptions::kernel) and with N as three second-order
// sections (butterworth_band_pass_sections, what cmfm-control runs). Prints the kernel, the samples per
// second and the real-time factor (simulated time / wall time), then one JSON
// line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "bench_support.hpp"
#include "cmfm/control/blocks.hpp"
#include "cmfm/control/fxlms.hpp"
#include "cmfm/control/lti.hpp"

namespace {

using cmfm::control::TransferFunction;
using Complex = std::complex<double>;

constexpr double kT = 1e-4;
constexpr double kM1 = 0.2, kD1 = 0.75, kK1 = 7100.0;

Complex polynomial(const std::vector<double>& coefficients, Complex x) {
  Complex value = 0.0;
  for (double c : coefficients)
    value = value * x + c;
  return value;
}

cmfm::control::StateSpaceModel on_input(const TransferFunction& tf, const Eigen::RowVectorXd& gains) {
  cmfm::control::StateSpaceModel out = cmfm::control::to_state_space(tf);
  out.D = out.D(0, 0) * gains;
  out.B = out.B * gains;
  return out;
}

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cmfm::control;
  const auto samples = static_cast<Eigen::Index>(argc > 1 ? std::atof(argv[1]) : 1e6);
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;

  const std::vector<std::vector<TransferFunction>> bases = {tame_integrator_basis(kT, 10.0, 175.0),
                                                            z_disturbance_basis(kT, 500.0, 175.0)};
  const TransferFunction n_filter = butterworth_band_pass(3, 150.0, 200.0, kT);
  const FxlmsOptions options;  // mu = 0.01, eps = 1 (the thesis)

  // Plant: a1 = P_y a0y + P_z a0z + sum_j g_j S0 f_j (see tests/control/test_fxlms.cpp, MIMO case);
  // Shat_j = g_j Re S0 at 175 Hz.
  const double wa = 2 * M_PI * 2000.0, wp = 2 * M_PI * 1000.0;
  const Eigen::Vector3d gains(1.0, -0.6, 0.4);
  const TransferFunction s0({wa, 0.0, 0.0}, {kM1, kD1 + kM1 * wa, kK1 + kD1 * wa, kK1 * wa});
  const Complex s_centre(0.0, 2 * M_PI * 175.0);
  const Eigen::MatrixXd shat =
      gains * (polynomial(s0.numerator(), s_centre) / polynomial(s0.denominator(), s_centre)).real();
  Eigen::RowVectorXd on_y(5), on_z(5), on_actuators(5);
  on_y << 1, 0, 0, 0, 0;
  on_z << 0, 1, 0, 0, 0;
  on_actuators << 0, 0, gains.transpose();
  const StateSpaceModel plant =
      c2d(parallel(parallel(on_input(TransferFunction({kD1, kK1}, {kM1, kD1, kK1}), on_y),
                            on_input(TransferFunction({0.5 * kM1 * wp, 0.0, 0.0},
                                                      {kM1, kD1 + kM1 * wp, kK1 + kD1 * wp, kK1 * wp}),
                                     on_z)),
                   on_input(s0, on_actuators)),
          kT, DiscretisationMethod::zero_order_hold);

  const double psd = 4e-6 * 9.81 * 9.81;  // 4e-6 g^2/Hz, 5-500 Hz
  const Eigen::Index period = 1 << 16;
  Eigen::MatrixXd disturbances(samples, 2);
  {
    const Eigen::VectorXd y = flat_psd_multisine(period, kT, 5.0, 500.0, psd, 1);
    const Eigen::VectorXd z = flat_psd_multisine(period, kT, 5.0, 500.0, 0.5 * psd, 2);
    for (Eigen::Index k = 0; k < samples; ++k) {
      disturbances(k, 0) = y[k % period];
      disturbances(k, 1) = z[k % period];
    }
  }
  // Errors for the step-only timing: an independent multisine at a tenth of the level (uncorrelated
  // with the references, so the weights wander but stay small).
  const Eigen::VectorXd errors_period = flat_psd_multisine(period, kT, 5.0, 500.0, 0.01 * psd, 3);
  const Eigen::MatrixXd references = disturbances.transpose();  // one contiguous column per sample

  // The step alone, with N of order 6 (the tests' N) and, for comparison, 2 (prototype order 1), and
  // with the portable kernel (variant 2).
  double step_wall = 1e300, step_cpu = 1e300, step2_wall = 1e300, portable_wall = 1e300,
         sections_wall = 1e300;
  double simulation_wall = 1e300, simulation_cpu = 1e300;
  double checksum = 0.0;
  const TransferFunction n_filter2 = butterworth_band_pass(1, 150.0, 200.0, kT);
  const std::vector<TransferFunction> n_sections = butterworth_band_pass_sections(3, 150.0, 200.0, kT);
  for (int r = 0; r < repeats; ++r) {
    for (int variant = 0; variant < 4; ++variant) {
      FxlmsOptions variant_options = options;
      if (variant == 2)
        variant_options.kernel = FxlmsKernel::portable;
      FxlmsController controller =
          variant == 3 ? FxlmsController(bases, shat, n_sections, variant_options)
                       : FxlmsController(bases, shat, variant == 1 ? n_filter2 : n_filter, variant_options);
      double commands[3];
      const double cpu = cpu_seconds();
      const auto start = std::chrono::steady_clock::now();
      for (Eigen::Index k = 0; k < samples; ++k) {
        controller.step(references.col(k).data(), errors_period.data() + k % period, commands);
        checksum += commands[0];
      }
      const double wall = bench::seconds_since(start);
      if (variant == 0) {
        step_wall = std::min(step_wall, wall);
        step_cpu = std::min(step_cpu, cpu_seconds() - cpu);
      } else if (variant == 1) {
        step2_wall = std::min(step2_wall, wall);
      } else if (variant == 2) {
        portable_wall = std::min(portable_wall, wall);
      } else {
        sections_wall = std::min(sections_wall, wall);
      }
    }
  }
  Eigen::VectorXd final_weights;
  for (int r = 0; r < repeats; ++r) {
    FxlmsController controller(bases, shat, n_filter, options);
    FxlmsSimulationOptions wiring;
    wiring.reference_inputs = {0, 1};
    wiring.error_outputs = {0};
    const double cpu = cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    const FxlmsSimulationResult result = simulate_fxlms(plant, disturbances, controller, wiring);
    simulation_wall = std::min(simulation_wall, bench::seconds_since(start));
    simulation_cpu = std::min(simulation_cpu, cpu_seconds() - cpu);
    checksum += result.outputs(samples - 1, 0);
    final_weights = controller.weights();
  }

  const double simulated = static_cast<double>(samples) * kT;
  const auto rate = [&](double seconds) { return static_cast<double>(samples) / seconds; };
  std::printf(
      "FxLMS 2 references x 3 actuators x 1 error, 15 weights, 10 kHz, %lld samples (%.0f s), best of %d\n",
      static_cast<long long>(samples), simulated, repeats);
  {
    const FxlmsController automatic(bases, shat, n_filter, options);
    std::printf("  kernel: %s\n", automatic.kernel() == FxlmsKernel::avx2_fma ? "avx2_fma" : "portable");
  }
  std::printf(
      "  step alone:  %8.1f ns/sample  %10.3e samples/s  %9.0fx real time  (CPU %.3f s, wall %.3f s)\n",
      1e9 * step_wall / static_cast<double>(samples), rate(step_wall), simulated / step_wall, step_cpu,
      step_wall);
  std::printf("  step, N of order 2 instead of 6:  %8.1f ns/sample  %9.0fx real time\n",
              1e9 * step2_wall / static_cast<double>(samples), simulated / step2_wall);
  std::printf("  step, portable kernel:  %8.1f ns/sample  %9.0fx real time\n",
              1e9 * portable_wall / static_cast<double>(samples), simulated / portable_wall);
  std::printf("  step, N as 3 second-order sections:  %8.1f ns/sample  %9.0fx real time\n",
              1e9 * sections_wall / static_cast<double>(samples), simulated / sections_wall);
  std::printf(
      "  simulation:  %8.1f ns/sample  %10.3e samples/s  %9.0fx real time  (CPU %.3f s, wall %.3f s; "
      "plant %lld states)\n",
      1e9 * simulation_wall / static_cast<double>(samples), rate(simulation_wall),
      simulated / simulation_wall, simulation_cpu, simulation_wall, static_cast<long long>(plant.states()));
  std::printf("  final |w| = %.4g (checksum %.6g)\n", final_weights.norm(), checksum);
  std::printf(
      "{\"samples\": %lld, \"sample_time_s\": %g, \"weights\": 15, \"step_ns\": %.2f, "
      "\"step_realtime_factor\": %.0f, "
      "\"step_n2_ns\": %.2f, \"step_portable_ns\": %.2f, \"step_sections_ns\": %.2f, \"simulation_ns\": "
      "%.2f, "
      "\"simulation_realtime_factor\": %.0f, \"step_cpu_s\": "
      "%.4f, "
      "\"simulation_cpu_s\": %.4f}\n",
      static_cast<long long>(samples), kT, 1e9 * step_wall / static_cast<double>(samples),
      simulated / step_wall, 1e9 * step2_wall / static_cast<double>(samples),
      1e9 * portable_wall / static_cast<double>(samples), 1e9 * sections_wall / static_cast<double>(samples),
      1e9 * simulation_wall / static_cast<double>(samples), simulated / simulation_wall, step_cpu,
      simulation_cpu);
  return 0;
}
