// libFuzzer target for the .mat reader and the .mat state-space plant on it: any input must
// either be read or be rejected with a cmfm::Error; anything else (a crash, a read past a buffer,
// an allocation of what a header only claims, a hang) is a bug. Run with -rss_limit_mb so that an
// allocation of a claimed size shows.
//   ./build-fuzz/tests/fuzz/fuzz_mat_reader -max_total_time=30 -rss_limit_mb=2048 CORPUS/
#include <cstddef>
#include <cstdint>

#include "cmfm/control/state_space_file.hpp"
#include "cmfm/error.hpp"
#include "fuzz_state_space_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cmfm::control::read_state_space(cmfm_fuzz::write_input(data, size, ".mat"));
  } catch (const cmfm::Error&) {
    // A clear rejection is the expected outcome for malformed input.
  }
  return 0;
}
