#!/usr/bin/env bash
# The maps' job (lambda_max by the twin and the period over Omega x y0, 100 transient + 1000
# averaged revolutions, N = 1024, double) with --adaptive off and on, alternating, on any
# backend; then how the two maps differ:
#   bash bench/map_job.sh [BUILD [N [BACKEND [ROUNDS]]]]
# BUILD: a build folder with rotorsweep (default build); N: pixels a side (default 64);
# BACKEND: auto | simd | cuda | scalar. Maps go to $OUT (default /tmp/rotorsweep_map_job);
# the table is printed last.
set -eu
build=${1:-build}
n=${2:-64}
backend=${3:-auto}
rounds=${4:-1}
out=${OUT:-/tmp/rotorsweep_map_job}
bin="$build/rotorsweep"
[ -x "$bin" ] || { echo "map_job.sh: no rotorsweep in $build" >&2; exit 2; }
mkdir -p "$out"
job=(map --x "omega=0.3:0.9:$n" --y "y0=0.0100000048:0.0100002:$n" --observables mle,period,amplitude,max_force
     --steps-per-rev 1024 --transient 100 --sections 1000 --backend "$backend")
rows=""
for r in $(seq "$rounds"); do
  for mode in off on; do
    dir="$out/${n}_$mode"
    rm -rf "$dir"
    start=$(date +%s.%N)
    "$bin" "${job[@]}" --adaptive "$mode" --out "$dir" > "$out/${n}_$mode.log" 2>&1
    end=$(date +%s.%N)
    rows+="$mode $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }')"$'\n'
  done
done
echo "$rows" | awk -v n="$n" 'NF { t[$1] = (t[$1] == "" || $2 < t[$1]) ? $2 : t[$1] }
  END { printf "maps job %s x %s: --adaptive off %.2f s, on %.2f s, %.2fx\n", n, n, t["off"], t["on"], t["off"] / t["on"] }'
python3 -c "import numpy" 2>/dev/null || { echo "(no numpy here: the maps are compared elsewhere)"; exit 0; }
python3 - "$out" "$n" "$rows" <<'PY'
import json, sys
import numpy as np
out, n, rows = sys.argv[1], sys.argv[2], sys.argv[3]
load = lambda m, k: np.load(f"{out}/{n}_{m}/{k}.npy")
meta = json.load(open(f"{out}/{n}_on/meta.json"))
lane_steps = json.load(open(f"{out}/{n}_off/meta.json"))["timing"]["lane_steps"]
print(f"maps' job {n} x {n}, {meta['backend'].get('name', '')} {meta['backend'].get('instruction_set', '')}, "
      f"{lane_steps:.3g} lane-steps at full length")
times = {}
for line in rows.strip().splitlines():
    mode, t = line.split()
    times.setdefault(mode, []).append(float(t))
for mode in ("off", "on"):
    t = times[mode]
    print(f"  --adaptive {mode:3}: {min(t):8.2f} s (of {len(t)}), {lane_steps / min(t):.3g} lane-steps/s equivalent")
print(f"  speed-up {min(times['off']) / min(times['on']):.2f}x; lanes settled "
      f"{meta['adaptive']['lanes_settled_this_process']} of {int(n) ** 2}")
per = load("off", "period") > 0
d = np.abs(load("off", "mle") - load("on", "mle"))
print(f"  periodic pixels (off) {per.mean():.1%}: |lambda_on - lambda_off| median {np.median(d[per]):.2e}, "
      f"90 % {np.percentile(d[per], 90):.2e}, max {d[per].max():.2e}")
same = (load("off", "mle")[~per] == load("on", "mle")[~per]).mean()
print(f"  non-periodic pixels: lambda identical to the bit in {same:.1%}")
PY
