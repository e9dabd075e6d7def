// libFuzzer target for the control-evaluation loader (cmfm-control files): any input must either
// parse or be rejected with a cmfm::Error; anything else (a crash, another exception, a hang) is a
// bug. The evaluation itself is not run: the target tests parsing and the checks of the file.
//   ./build-fuzz/tests/fuzz/fuzz_evaluation_loader -max_total_time=30 examples/control/
#include <cstddef>
#include <cstdint>
#include <string>

#include "cmfm/error.hpp"
#include "cmfm/io/evaluation_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const cmfm::EvaluationFile file =
        cmfm::parse_evaluation_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    (void)file;
  } catch (const cmfm::Error&) {
    // A clear rejection is the expected outcome for malformed input.
  }
  return 0;
}
