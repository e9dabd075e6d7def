// libFuzzer target for the model-file loader: any input must either load or be rejected with a
// cmfm::Error; anything else (a crash, another exception, a hang) is a bug.
//   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMFM_FUZZ=ON && cmake --build build-fuzz
//   ./build-fuzz/tests/fuzz/fuzz_model_loader -max_total_time=60 examples/
#include <cstddef>
#include <cstdint>
#include <string>

#include "cmfm/error.hpp"
#include "cmfm/io/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cmfm::LoadOptions options;
  options.max_file_size = 1u << 20;
  // Mutated numbers easily ask for a legal but large mesh (a 300 m window of 2 mm elements) that
  // takes seconds to build under the sanitizers and reads as a hang: the target tests parsing.
  options.max_elements = 1e4;
  try {
    const cmfm::ModelFile file =
        cmfm::parse_model_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml", options);
    (void)file;
  } catch (const cmfm::Error&) {
    // A clear rejection is the expected outcome for malformed input.
  }
  return 0;
}
