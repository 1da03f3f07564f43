#!/usr/bin/env bash
# The golden set: the NPY and PNG bytes of a fixed set of jobs (bifurcation, continuation with
# starts, the three Lyapunov methods, maps with every observable and starts, float and double),
# for checking that a change keeps every byte:
#   bash bench/golden_set.sh BINARY OUTDIR BACKEND [extra options]    -> OUTDIR.sums
set -euo pipefail
B=$1; O=$2; BE=$3; shift 3
rm -rf "$O"; mkdir -p "$O"
C="--backend $BE $*"
$B bifurcation --sweep omega=0.1:1.0:500 --transient 50 --sections 50 --steps-per-rev 1024 $C --out $O/bif 2>/dev/null
$B bifurcation --sweep omega=0.1:1.0:500 --transient 50 --sections 50 --steps-per-rev 1024 --precision float $C --out $O/bif_f 2>/dev/null
$B bifurcation --sweep omega=0.1:1.0:200 --continuation --starts 2 --transient 20 --sections 20 --steps-per-rev 1024 $C --out $O/cont 2>/dev/null
for m in twin tangent variational; do
  $B lyapunov --sweep omega=0.1:1.0:100 --transient 50 --periods 100 --steps-per-rev 1024 --method $m $C --out $O/ly_$m 2>/dev/null
done
$B lyapunov --sweep omega=0.1:1.0:64 --transient 20 --periods 50 --steps-per-rev 512 --method tangent --precision float $C --out $O/ly_tangent_f 2>/dev/null
$B map --x omega=0.3:0.9:48 --y y0=0.0100000048:0.0100002:48 --observables mle,period,amplitude,max_force,contact_fraction,flag --starts 3 --steps-per-rev 512 --transient 50 --sections 100 $C --out $O/map 2>/dev/null
$B map --x omega=0.3:0.9:32 --y k1_over_k=20:200:16 --observables mle,period,amplitude --method variational --steps-per-rev 256 --transient 20 --sections 50 --precision float $C --out $O/map_f 2>/dev/null
$B map --x omega=0.6:0.9:32 --y y0=0.01000001:0.0100001:8 --observables period,amplitude --continuation x --steps-per-rev 256 --transient 20 --sections 40 $C --out $O/map_c 2>/dev/null
(cd $O && find . -name '*.npy' -o -name '*.png' | sort | xargs sha256sum) > $O.sums
echo "$(wc -l < $O.sums) files"
