#!/usr/bin/env bash
# Builds cmfm (Release, GCC, warnings as errors) and runs the whole test suite; then builds it once
# more with clang, AddressSanitizer + UndefinedBehaviorSanitizer and the libFuzzer instrumentation,
# runs the suite again under the sanitizers and the model and evaluation loaders and the JSON and
# .mat state-space readers under libFuzzer (45 s, 30 s, 15 s, 15 s). Each phase prints its start
# time in seconds.
# Usage: bash scripts/test.sh [--no-sanitize]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
phase() { echo "== [$SECONDS s] $*"; }

phase "style: every C++ file as clang-format (.clang-format) writes it"
find include src apps tests examples bench -name '*.cpp' -o -name '*.hpp' | xargs clang-format --dry-run -Werror
# The installed headers compile in strict C++17, where M_PI (POSIX) need not exist: cmfm::pi.
if grep -rn 'M_PI' include --include='*.hpp' | grep -v '^include/cmfm/constants.hpp:1:'; then
  echo "error: M_PI in a public header; use cmfm::pi (cmfm/constants.hpp)" >&2
  exit 1
fi

python="$PWD/.venv/bin/python"  # the project's virtual environment (scripts/setup.sh)
phase "Release build"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMFM_BUILD_BENCH=ON -DPython3_EXECUTABLE="$python" >/dev/null
cmake --build build -j "$jobs"
phase "Release tests"
ctest --test-dir build --output-on-failure -j "$jobs"

if [ "${1:-}" != "--no-sanitize" ]; then
  # One build serves the sanitizer run and the fuzzers (a separate GCC sanitizer build cost more
  # than the Release build and the clang fuzz build together). -O1 without NDEBUG: Eigen's index
  # assertions stay on, and Eigen-heavy code still compiles and runs in reasonable time.
  phase "clang build with ASan + UBSan + libFuzzer instrumentation"
  cmake -S . -B build-sanitize -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Sanitize \
    -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1" -DCMFM_SANITIZE=ON -DCMFM_FUZZ=ON -DCMFM_BUILD_BENCH=OFF \
    -DPython3_EXECUTABLE="$python" >/dev/null
  cmake --build build-sanitize -j "$jobs"
  # Without the work_bounds suites (tests/cli_tests.cmake): they check time and memory limits that
  # hold for the Release build only, and took 250 CPU seconds of the sanitizer run.
  phase "tests under the sanitizers"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-sanitize --output-on-failure -j "$jobs" -LE work_bounds

  phase "the model loader under libFuzzer for 45 s, seeded with the example models"
  corpus=$(mktemp -d)
  cp examples/*.yaml "$corpus"/
  ./build-sanitize/tests/fuzz/fuzz_model_loader -max_total_time=45 -timeout=10 -rss_limit_mb=4096 \
    -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
  rm -rf "$corpus"
  phase "the control-evaluation loader for 30 s, seeded with the control examples and the bad ones"
  corpus=$(mktemp -d)
  cp examples/control/*.yaml tests/bad_evaluations/*.yaml "$corpus"/
  ./build-sanitize/tests/fuzz/fuzz_evaluation_loader -max_total_time=30 -timeout=10 -rss_limit_mb=4096 \
    -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
  rm -rf "$corpus"
  phase "the JSON state-space reader for 15 s, seeded with the window plant"
  corpus=$(mktemp -d)
  cp examples/control/*.json "$corpus"/
  ./build-sanitize/tests/fuzz/fuzz_state_space_json -max_total_time=15 -timeout=10 -rss_limit_mb=4096 \
    -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
  rm -rf "$corpus"
  # -rss_limit_mb 2048: the reader must not allocate what a header only claims.
  phase "the .mat reader for 15 s, seeded with the window plant as SciPy writes it (plain and compressed)"
  corpus=$(mktemp -d)
  "$python" - "$corpus" <<'PYTHON'
import json, sys
import numpy as np, scipy.io
plant = json.load(open("examples/control/window_state_space.json"))
variables = {key: np.array(plant[key], dtype=float) for key in "ABCD"}
variables.update({key: np.array(plant[key], dtype=object) for key in ("input_names", "output_names")})
for compressed in (False, True):
    scipy.io.savemat(f"{sys.argv[1]}/window_{int(compressed)}.mat", variables, do_compression=compressed)
PYTHON
  ./build-sanitize/tests/fuzz/fuzz_mat_reader -max_total_time=15 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
  rm -rf "$corpus"
fi
phase "done"
