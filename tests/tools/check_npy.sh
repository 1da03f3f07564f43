#!/bin/sh
# Runs a small sweep and loads every NPY file with numpy. Exit 77 (skip) without numpy.
set -eu
bin=$1; dir=$2; script=$3
py=""
for cand in "${PYTHON:-}" python3 /usr/bin/python3; do
  if [ -n "$cand" ] && "$cand" -c "import numpy" 2>/dev/null; then py=$cand; break; fi
done
if [ -z "$py" ]; then
  echo "SKIP: no python3 with numpy found (tried \$PYTHON, python3, /usr/bin/python3)"; exit 77
fi
rm -rf "$dir"
"$bin" bifurcation --sweep omega=0.3:0.7:5 --transient 3 --sections 4 --steps-per-rev 256 --out "$dir/d" 2>/dev/null
"$bin" bifurcation --sweep y0=0.0100001:0.0100003:3 --starts 2 --precision float --transient 3 --sections 4 \
  --steps-per-rev 256 --out "$dir/f" 2>/dev/null
"$bin" map --x omega=0.3:0.9:5 --y k1_over_k=100:200:3 --observables mle,period,amplitude,max_force,contact_fraction,flag \
  --transient 3 --sections 8 --steps-per-rev 256 --starts 2 --precision float --method tangent --out "$dir/m" 2>/dev/null
"$py" "$script" "$dir/d" "$dir/f" "$dir/m"
