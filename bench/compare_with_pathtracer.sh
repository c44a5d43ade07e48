#!/usr/bin/env bash
# Renders the Cornell box by radiosity at several mesh sizes and by the reference path tracer,
# then compares them block by block where lit. Usage: bench/compare_with_pathtracer.sh BUILD_DIR
set -euo pipefail
build=${1:-build}
out=${OUT:-out/pathtrace-comparison}
mkdir -p "$out"
[ -f "$out/pathtraced.exr" ] || "$build/bench/pathtrace" scenes/cornell-box.json --width 256 \
  --height 256 --spp 4096 --image "$out/pathtraced.exr"
for edge in 48 24 16; do
  "$build/radiosity" scenes/cornell-box.json --max-edge "$edge" --width 256 --height 256 \
    --image "$out/radiosity-$edge.exr" --report "$out/radiosity-$edge.json"
  "$build/bench/compare_images" "$out/radiosity-$edge.exr" "$out/pathtraced.exr" \
    --json "$out/comparison-$edge.json"
done
