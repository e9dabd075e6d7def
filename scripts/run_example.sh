#!/usr/bin/env bash
# Builds cmfm and runs the main job on a bundled example: the undamped modes of the window-shaped
# Coriolis tube of examples/window_cmfm.yaml (thesis Fig. 2.2), with what each mode is, and its
# Coriolis mode: phase difference, time lag and sensitivity.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target cmfm_app
./build/apps/cmfm check examples/window_cmfm.yaml
./build/apps/cmfm modes examples/window_cmfm.yaml --count 8
# The twist (actuation) mode's phase difference, time lag and flow sensitivity at 1e-5 kg/s, from
# the projection and checked by the full sparse quadratic eigenproblem.
./build/apps/cmfm coriolis examples/window_cmfm.yaml --mode 3 --sensors s1,s2 --flow 1e-5 --method both --correction 10
