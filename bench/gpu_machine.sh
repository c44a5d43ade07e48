#!/usr/bin/env bash
# Builds the benchmark on a bare NVIDIA GPU machine (docs/DESIGN.md section 7) and runs the command
# given as arguments from the repository root, e.g.
#   bash bench/gpu_machine.sh build-gpu/bench/benchmark --elements 150,1700 --json out.json
set -euo pipefail
# .gpu/live/ holds cpp-httplib's packages, what they need and pkg-config (docs/DESIGN.md
# section 7), for live mode; without it live_benchmark is not built.
for f in .gpu/*.deb .gpu/live/*.deb; do [ -e "$f" ] && dpkg -x "$f" /tmp/gpu; done
export LD_LIBRARY_PATH=/tmp/gpu/usr/lib/x86_64-linux-gnu:/tmp/gpu/lib/x86_64-linux-gnu
export CPATH=/tmp/gpu/usr/include LIBRARY_PATH=$LD_LIBRARY_PATH CMAKE_PREFIX_PATH=/tmp/gpu/usr
export PKG_CONFIG_LIBDIR=/tmp/gpu/usr/lib/x86_64-linux-gnu/pkgconfig:/tmp/gpu/usr/share/pkgconfig
export PKG_CONFIG_SYSROOT_DIR=/tmp/gpu
pkg_config=()
[ -x /tmp/gpu/usr/bin/pkgconf ] && pkg_config=(-DPKG_CONFIG_EXECUTABLE=/tmp/gpu/usr/bin/pkgconf)
mkdir -p /etc/OpenCL/vendors && echo libnvidia-opencl.so.1 > /etc/OpenCL/vendors/nvidia.icd
if [ ! -x build-gpu/bench/hierarchical_benchmark ] || [ -n "${REBUILD:-}" ]; then
  cmake -S . -B build-gpu -G Ninja -DRADIOSITY_TESTS=OFF "${pkg_config[@]}" > build-gpu.log 2>&1 ||
    { cat build-gpu.log; exit 1; }
  targets="benchmark hierarchical_benchmark radiosity"
  grep -q 'live_benchmark:' build-gpu/build.ninja && targets="$targets live_benchmark"
  cmake --build build-gpu -j 16 --target $targets >> build-gpu.log 2>&1 || { tail -50 build-gpu.log; exit 1; }
fi
"$@"
