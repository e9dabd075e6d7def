// load_bench: time to load and discretise a model file of a given size (issue: 1e6 DOFs < 2 s).
//
//   ./build/bench/load_bench [target_dofs]      (default 1e6)
//
// Writes a serpentine tube (a 6 mm x 0.5 mm steel tube meandering in the x-y plane, legs 0.1 m
// long joined by 10 mm bends, elements of at most 3 mm) with enough legs for the target DOF
// count, then times cmfm::load_model_file (YAML parse, expressions, path discretisation, Model
// building) and cmfm::assemble separately. Prints one JSON line.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "bench_support.hpp"
#include "cmfm/cmfm.hpp"

int main(int argc, char** argv) {
  const double target_dofs = argc > 1 ? std::atof(argv[1]) : 1e6;
  // About 6 DOFs per element, 34 straight + 2 x 8 bend elements per leg.
  const int legs = std::max(2, static_cast<int>(target_dofs / 6 / 50));
  const std::string path = (std::filesystem::temp_directory_path() / "cmfm_load_bench.yaml").string();
  {
    std::ofstream out(path);
    bench::write_serpentine(out, legs);
  }
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const cmfm::ModelFile file = cmfm::load_model_file(path);
  const auto t1 = clock::now();
  const cmfm::System system = cmfm::assemble(file.model);
  const auto t2 = clock::now();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf(
      "{\"legs\": %d, \"nodes\": %zu, \"dofs\": %zu, \"load_s\": %.3f, \"assemble_s\": %.3f, "
      "\"peak_rss_mb\": %.0f}\n",
      legs, file.model.nodes().size(), system.size(), std::chrono::duration<double>(t1 - t0).count(),
      std::chrono::duration<double>(t2 - t1).count(), usage.ru_maxrss / 1024.0);
  std::filesystem::remove(path);
  return 0;
}
