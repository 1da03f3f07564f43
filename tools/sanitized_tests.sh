#!/usr/bin/env bash
# The test suite built with AddressSanitizer and UBSan (CUDA and MPI off: the MPI library's own
# allocations would read as leaks) in ./build-sanitize, and run.
# Needs what tools/setup.sh installs.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Release -DROTORSWEEP_ENABLE_CUDA=OFF \
  -DROTORSWEEP_ENABLE_SANITIZERS=ON -DROTORSWEEP_ENABLE_BENCH=OFF -DROTORSWEEP_ENABLE_MPI=OFF >/dev/null
cmake --build build-sanitize -j"$(nproc)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-sanitize --output-on-failure -j2
