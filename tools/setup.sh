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
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libpng-dev libboost-dev python3 python3-numpy python3-venv \
  python3-dev libopenmpi-dev openmpi-bin >/dev/null
# The NPY check runs numpy through the python3 on PATH; give it numpy if it lacks it.
if ! python3 -c 'import numpy' 2>/dev/null; then
  python3 -m pip install -q numpy || echo "setup: numpy unavailable for $(command -v python3); the NPY check will skip"
fi
# The Python package (module, figures, its tests) builds against a virtual environment of its
# own, build/python-env, with its dependencies from PyPI; without them the CLI builds alone and
# the Python tests skip. ROTORSWEEP_REQUIRE_PYTHON=1 (CI) makes that an error.
PYENV=build/python-env
python_args=""
if { [ -x "$PYENV/bin/python" ] || python3 -m venv "$PYENV"; } &&
   "$PYENV/bin/python" -m pip install -q --disable-pip-version-check \
     nanobind scikit-build-core numpy xarray matplotlib pytest h5netcdf h5py tqdm; then
  python_args="-DROTORSWEEP_ENABLE_PYTHON=ON -DPython_EXECUTABLE=$PWD/$PYENV/bin/python"
elif [ "${ROTORSWEEP_REQUIRE_PYTHON:-0}" = 1 ]; then
  echo "setup: could not make $PYENV with the Python package's dependencies" >&2; exit 1
else
  echo "setup: no $PYENV (python3 -m venv or pip failed): building without the Python module" >&2
fi
# ROTORSWEEP_CMAKE_ARGS: further configure options (CI compiles every SIMD instruction set).
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release $python_args ${ROTORSWEEP_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
