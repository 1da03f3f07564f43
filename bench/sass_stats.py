#!/usr/bin/env python3
"""Static SASS counts of the CUDA kernels, per kernel, without a GPU: instructions, local-memory
accesses (spills) and global loads, of one cubin or of two side by side (bench/RESULTS.md).

    nvcc <cuda_backend.cu's flags from compile_commands.json> -cubin -arch=sm_90 -o new.cubin
    python3 bench/sass_stats.py old.cubin new.cubin [--kernel advance_kernel]

nvdisasm comes from $NVDISASM or PATH. This VM's CUDA 13 has none; Debian's (non-free
nvidia-cuda-toolkit 11.8, `apt-get download` and `dpkg -x` are enough) reads sm_90 code once
the ELF header says ABI version 7 with the old flag layout, which --old-nvdisasm writes into a
copy (the instructions are the same; only the header changed between the two). PyPI's
nvidia-cuda-nvdisasm (13.x; `pip download --no-deps nvidia-cuda-nvdisasm`, unzip the wheel,
nvidia/cu13/bin/nvdisasm) reads them as they are."""
import argparse
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile


def disassemble(cubin, old):
    tool = os.environ.get("NVDISASM") or shutil.which("nvdisasm")
    if not tool:
        sys.exit("sass_stats: no nvdisasm (set NVDISASM)")
    if old:
        data = bytearray(open(cubin, "rb").read())
        data[8] = 7  # EI_ABIVERSION
        struct.pack_into("<I", data, 0x30, 0x005A055A)  # sm_90, virtual sm_90, 64-bit, unified textures
        with tempfile.NamedTemporaryFile(suffix=".cubin") as tmp:
            tmp.write(data)
            tmp.flush()
            out = subprocess.run([tool, "-c", tmp.name], capture_output=True, text=True)
    else:
        out = subprocess.run([tool, "-c", cubin], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit("sass_stats: nvdisasm failed: " + out.stderr.strip())
    return out.stdout


def stats(sass):
    kernels, name = {}, None
    for line in sass.splitlines():
        if re.match(r"^_Z\S*:$", line):
            name = line[:-1]
            kernels[name] = {"instructions": 0, "local": 0, "global loads": 0}
        elif name and re.match(r"\s*/\*[0-9a-f]{4,}\*/", line):
            k = kernels[name]
            k["instructions"] += 1
            k["local"] += bool(re.search(r"\b(STL|LDL)\b", line))
            k["global loads"] += bool(re.search(r"\bLDG\b", line))
    return kernels


def short(mangled):
    d = subprocess.run(["c++filt", mangled], capture_output=True, text=True).stdout.strip()
    d = d.replace("rotorsweep::(anonymous namespace)::", "").replace("rotorsweep::kernels::", "")
    d = re.sub(r"\((contact_law|lyapunov_mode)\)", "", d)
    return d.split("(device_lanes")[0].replace("void ", "")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("cubins", nargs="+")
    ap.add_argument("--kernel", default="", help="only kernels whose name contains this")
    ap.add_argument("--old-nvdisasm", action="store_true", help="patch the ELF header for an nvdisasm before CUDA 12.8")
    a = ap.parse_args()
    if len(a.cubins) > 2:
        ap.error("one cubin, or two side by side")
    runs = [stats(disassemble(c, a.old_nvdisasm)) for c in a.cubins]
    print("| kernel <law, blades, mode, precision> | " + " | ".join(
        "instructions, local, loads: " + os.path.basename(c) for c in a.cubins) + " |")
    print("|---" * (1 + len(runs)) + "|")
    for n in runs[0]:
        s = short(n)
        if a.kernel not in s:
            continue
        cells = []
        for r in runs:
            k = r.get(n)
            cells.append("%d, %d, %d" % (k["instructions"], k["local"], k["global loads"]) if k else "-")
        print("| %s | %s |" % (s, " | ".join(cells)))


if __name__ == "__main__":
    main()
