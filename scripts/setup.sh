#!/usr/bin/env bash
# Installs everything cmfm needs to build, test and benchmark on Debian 12 (bookworm).
# Safe to run twice: apt-get and pip skip what is already installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  clang clang-format libclang-rt-14-dev   # fuzzing and sanitizer runtimes; formatting
  libeigen3-dev libspectra-dev            # dense/sparse linear algebra, sparse eigensolvers
  libsuitesparse-dev                      # CHOLMOD (sparse Cholesky) and KLU; UMFPACK is not linked
  libyaml-cpp-dev libmuparser-dev         # model files and expressions
  libcli11-dev nlohmann-json3-dev         # command line, JSON output
  libmatio-dev zlib1g-dev                 # MATLAB .mat export; compressed .mat variables read
  libgtest-dev libgmock-dev               # tests
  python3 python3-venv                    # the project's virtual environment .venv/ (below)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# numpy/scipy/python-control are independent oracles in tests and the comparison in benchmarks;
# pytest and PyYAML run the command-line tests; matplotlib draws `cmfm-control --plot`; meshio
# reads the mode shapes back in the tests (an independent VTU reader). Debian's
# python3 is externally managed (PEP 668), so they go into the project's own virtual environment
# .venv/ (git-ignored), made from Debian's interpreter. The build finds it there (CMakeLists.txt), so
# the tests, the plots and the benchmarks use it without anyone activating it.
root="$(cd "$(dirname "$0")/.." && pwd)"
system_python=/usr/bin/python3
[ -x "$system_python" ] || system_python=$(command -v python3)
venv="$root/.venv"
if ! "$venv/bin/python" -c "import sys" 2>/dev/null; then
  rm -rf "$venv"
  "$system_python" -m venv "$venv"
fi
"$venv/bin/python" -c "import numpy, scipy, pytest, yaml, control, matplotlib, meshio" 2>/dev/null ||
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check numpy scipy pytest pyyaml control matplotlib meshio
