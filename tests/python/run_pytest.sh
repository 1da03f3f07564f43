#!/bin/sh
# The Python package's tests (pytest) with the CLI binary $1 and the repository $2. Exit 77
# (skip) without a python3 that has pytest, numpy, xarray and matplotlib.
bin=$1; root=$2
for cand in "${PYTHON:-}" python3 /usr/bin/python3; do
  if [ -n "$cand" ] && "$cand" -c "import pytest, numpy, xarray, matplotlib" 2>/dev/null; then py=$cand; break; fi
done
if [ -z "${py:-}" ]; then
  echo "SKIP: no python3 with pytest, numpy, xarray and matplotlib (tried \$PYTHON, python3, /usr/bin/python3);"
  echo "      tools/setup.sh installs them into build/python-env"; exit 77
fi
ROTORSWEEP_BIN=$bin MPLBACKEND=Agg exec "$py" -m pytest -q -p no:cacheprovider "$root/tests/python"
