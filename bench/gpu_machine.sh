#!/usr/bin/env bash
# Builds the benchmark on a bare NVIDIA GPU machine (docs/DESIGN.md section 7) and runs the command
# given as arguments from the repository root, e.g.
#   bash bench/gpu_machine.sh build-gpu/bench/benchmark --elements 150,1700 --json out.json
set -euo pipefail
for f in .gpu/*.deb; do dpkg -x "$f" /tmp/gpu; done
export LD_LIBRARY_PATH=/tmp/gpu/usr/lib/x86_64-linux-gnu CPATH=/tmp/gpu/usr/include
export LIBRARY_PATH=$LD_LIBRARY_PATH CMAKE_PREFIX_PATH=/tmp/gpu/usr
mkdir -p /etc/OpenCL/vendors && echo libnvidia-opencl.so.1 > /etc/OpenCL/vendors/nvidia.icd
if [ ! -x build-gpu/bench/hierarchical_benchmark ] || [ -n "${REBUILD:-}" ]; then
  cmake -S . -B build-gpu -G Ninja -DRADIOSITY_TESTS=OFF > build-gpu.log 2>&1 || { cat build-gpu.log; exit 1; }
  # live_benchmark where cpp-httplib's packages are among .gpu/'s (docs/RESULTS.md, live mode).
  targets="benchmark hierarchical_benchmark radiosity"
  grep -q 'live_benchmark:' build-gpu/build.ninja && targets="$targets live_benchmark"
  cmake --build build-gpu -j 16 --target $targets >> build-gpu.log 2>&1 || { tail -50 build-gpu.log; exit 1; }
fi
"$@"
