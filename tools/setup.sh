#!/usr/bin/env bash
# Installs rotorsweep's build dependencies from Debian (12, bookworm) and builds ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build libxsimd-dev libeigen3-dev libgtest-dev libbenchmark-dev \
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libpng-dev libboost-dev python3 python3-numpy >/dev/null
# The NPY check runs numpy through the python3 on PATH; give it numpy if it lacks it.
if ! python3 -c 'import numpy' 2>/dev/null; then
  python3 -m pip install -q numpy || echo "setup: numpy unavailable for $(command -v python3); the NPY check will skip"
fi
# ROTORSWEEP_CMAKE_ARGS: further configure options (CI compiles every SIMD instruction set).
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${ROTORSWEEP_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
