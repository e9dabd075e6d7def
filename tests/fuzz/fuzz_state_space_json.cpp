// libFuzzer target for the JSON state-space reader (`state_space: FILE.json` plants): any input
// must either give a checked plant or be rejected with a cmfm::Error; anything else (a crash,
// another exception such as nlohmann's out_of_range for 1e400, a hang) is a bug.
//   ./build-fuzz/tests/fuzz/fuzz_state_space_json -max_total_time=30 CORPUS/   (seed:
//   examples/control/*.json)
#include <cstddef>
#include <cstdint>

#include "cmfm/control/state_space_file.hpp"
#include "cmfm/error.hpp"
#include "fuzz_state_space_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cmfm::control::read_state_space(cmfm_fuzz::write_input(data, size, ".json"));
  } catch (const cmfm::Error&) {
    // A clear rejection is the expected outcome for malformed input.
  }
  return 0;
}
