#!/usr/bin/env bash
# The GPU measurement a maintainer reruns on any machine with an NVIDIA GPU:
#   bash bench/gpu_run.sh [BUILD [BASELINE_BINARY]]
# BUILD (default build) is a CUDA build folder (its rotorsweep and tests/rotorsweep_tests);
# BASELINE_BINARY, when given, is another build's rotorsweep timed beside this one in the same
# run, and its golden-set bytes compared with this one's. Logs go to $OUT (or /tmp/rotorsweep_gpu);
# a short table is printed last.
set -u
build=${1:-build}
base=${2:-}
here=$(cd "$(dirname "$0")/.." && pwd)
out=${OUT:-/tmp/rotorsweep_gpu}
mkdir -p "$out"
bin="$build/rotorsweep"
[ -x "$bin" ] || { echo "gpu_run.sh: no rotorsweep in $build" >&2; exit 2; }
nvidia-smi --query-gpu=name,memory.total,clocks.max.sm --format=csv,noheader > "$out/gpu.txt" 2>&1
"$bin" info > "$out/info.txt" 2>&1

# The test suite's binary (the CLI tests need the build tree: ctest covers them there).
tests=unknown
if [ -x "$build/tests/rotorsweep_tests" ]; then
  timeout ${TESTS_S:-300} "$build/tests/rotorsweep_tests" > "$out/tests.log" 2>&1
  tests="rc=$? $(grep -E '^\[  PASSED  \]|FAILED TEST' "$out/tests.log" | tr '\n' ' ')"
fi

# The golden set on the GPU: this build against the baseline, byte for byte.
golden="not run (no baseline binary)"
if [ -n "$base" ]; then
  for b in new base; do
    exe=$bin; [ $b = base ] && exe=$base
    bash "$here/bench/golden_set.sh" "$exe" "/tmp/rs_golden_$b" cuda > "$out/golden_$b.txt" 2>&1
  done
  if diff -q /tmp/rs_golden_new.sums /tmp/rs_golden_base.sums > /dev/null; then
    golden="identical ($(wc -l < /tmp/rs_golden_new.sums) files)"
  else
    golden="DIFFERENT: $(diff /tmp/rs_golden_new.sums /tmp/rs_golden_base.sums | grep -c '^<') of $(wc -l < /tmp/rs_golden_new.sums) files"
    diff /tmp/rs_golden_new.sums /tmp/rs_golden_base.sums > "$out/golden_diff.txt"
  fi
fi

# Throughput at 1M lanes, every mode; with a baseline, the two binaries alternate twice.
rows() {  # binary tag
  timeout ${BENCH_S:-120} "$1" bench --backends cuda --lanes ${LANES:-1048576} --revs ${REVS:-10} \
    --modes plain,twin,tangent,variational 2>/dev/null | grep -E "^cuda" | sed "s|^|$2 |"
}
: > "$out/bench.txt"
for round in 1 2; do
  rows "$bin" this >> "$out/bench.txt"
  [ -n "$base" ] && rows "$base" baseline >> "$out/bench.txt"
done

echo "==== $(cat "$out/gpu.txt")"
echo "tests: $tests"
echo "golden set on cuda, this build vs baseline: $golden"
cut -c1-150 "$out/bench.txt"
