# Sourced by bench/gpu_run.sh, gpu_short.sh and gpu_ab.sh from the repository root on a lent
# GPU machine: the libraries carried in build-cuda/devlib, or, where the carried libstdc++
# wants a newer glibc than the machine has, the machine's own libstdc++ and libgcc_s with the
# rest of the carried ones. Once per process tree (the scripts call each other).
if [ -z "${ROTORSWEEP_GPU_ENV:-}" ]; then
  export ROTORSWEEP_GPU_ENV=1
  export LD_LIBRARY_PATH=$PWD/build-cuda/devlib
  if ! build-cuda/rotorsweep --version > /dev/null 2> /tmp/rotorsweep_loader.txt; then
    cat /tmp/rotorsweep_loader.txt
    mkdir -p /tmp/devlib2 && cp build-cuda/devlib/* /tmp/devlib2/ && rm -f /tmp/devlib2/libstdc++* /tmp/devlib2/libgcc_s*
    export LD_LIBRARY_PATH=/tmp/devlib2
    ldd build-cuda/rotorsweep | grep -E "not found|stdc"
    ldd --version | head -1
  fi
fi
