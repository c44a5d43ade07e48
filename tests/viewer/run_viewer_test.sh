#!/usr/bin/env bash
# The tests that need node (and Chromium): the Khronos glTF validator on exported .glb files,
# the viewer's screenshot of an exported Cornell box, and the viewer under radiosity serve.
# usage: run_viewer_test.sh validate|screenshot|live RADIOSITY_BINARY SOURCE_DIR SCRATCH_DIR
# Exit 77 (skipped) where a tool is missing, but not under CI=true, where that is a failure.
set -euo pipefail
mode=$1 radiosity=$2 source=$3 scratch=$4
viewer="$source/viewer"
here="$source/tests/viewer"

missing() {
  echo "missing: $1"
  if [ "${CI:-}" = true ]; then exit 1; fi
  exit 77
}
command -v node > /dev/null || missing "node (apt-get install nodejs)"
[ -d "$viewer/node_modules/three" ] && [ -d "$viewer/node_modules/gltf-validator" ] ||
  missing "viewer/node_modules (npm ci --prefix viewer)"

rm -rf "$scratch" && mkdir -p "$scratch"
cornell="$source/scenes/cornell-box.json"

if [ "$mode" = validate ]; then
  # The default method, the hierarchy's T-vertices split, and a scene without a camera.
  "$radiosity" "$cornell" --quiet --export "$scratch/jacobi.glb"
  "$radiosity" "$cornell" --quiet --method hierarchical --eps 1e-4 --export "$scratch/hierarchical.glb"
  "$radiosity" "$source/scenes/occluder.obj" --quiet --export "$scratch/no-camera.glb"
  for glb in jacobi hierarchical no-camera; do
    node "$here/validate_gltf.mjs" "$viewer" "$scratch/$glb.glb"
  done
elif [ "$mode" = screenshot ]; then
  command -v chromium > /dev/null || missing "chromium (apt-get install chromium)"
  "$radiosity" "$cornell" --quiet --method hierarchical --eps 1e-4 --export "$scratch/cornell-box.glb"
  node "$viewer/serve.mjs" "$scratch/cornell-box.glb" > "$scratch/port.txt" &
  server=$!
  trap 'kill $server' EXIT
  for _ in $(seq 50); do [ -s "$scratch/port.txt" ] && break; sleep 0.1; done
  port=$(head -n 1 "$scratch/port.txt")
  # SwiftShader: WebGL without a GPU. The virtual time budget lets the page load the model and
  # draw before the screenshot is taken; /dev/shm is small in containers.
  screenshot() {
    timeout 120 chromium --headless --no-sandbox --disable-dev-shm-usage --user-data-dir="$scratch/profile" \
      --use-angle=swiftshader --enable-unsafe-swiftshader --window-size=512,512 --hide-scrollbars \
      --virtual-time-budget=20000 --screenshot="$scratch/$1" \
      "http://127.0.0.1:$port/index.html?model=/model.glb&panel=0$2" 2> "$scratch/chromium.log" ||
      { cat "$scratch/chromium.log"; exit 1; }
  }
  screenshot viewer.png ""
  screenshot darker.png "&exposure=-2"
  node "$here/check_screenshot.mjs" "$scratch/viewer.png" "$scratch/darker.png" 2
elif [ "$mode" = live ]; then
  command -v chromium > /dev/null || missing "chromium (apt-get install chromium)"
  "$radiosity" serve "$cornell" --port 0 --eps 1e-3 --quiet > "$scratch/serve.txt" &
  server=$!
  trap 'kill $server' EXIT
  for _ in $(seq 600); do grep -q '^serving' "$scratch/serve.txt" && break; sleep 0.1; done
  port=$(sed -n 's|.*http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$scratch/serve.txt")
  [ -n "$port" ] || { echo "radiosity serve did not start"; exit 1; }
  # The page as it stands once loaded: the served mesh shown and a row of controls per material.
  timeout 120 chromium --headless --no-sandbox --disable-dev-shm-usage --user-data-dir="$scratch/profile" \
    --use-angle=swiftshader --enable-unsafe-swiftshader --window-size=512,512 \
    --virtual-time-budget=20000 --dump-dom "http://127.0.0.1:$port/" > "$scratch/page.html" \
    2> "$scratch/chromium.log" || { cat "$scratch/chromium.log"; exit 1; }
  grep -q 'data-live="ready"' "$scratch/page.html" && grep -q 'data-loaded="true"' "$scratch/page.html" ||
    { echo "the live page did not load its controls and mesh:"; cat "$scratch/page.html"; exit 1; }
  for material in white red green light; do
    grep -q "data-material=\"$material\"" "$scratch/page.html" ||
      { echo "no controls for material $material"; exit 1; }
  done
  grep -q 'class="live-intensity"' "$scratch/page.html" || { echo "no intensity control"; exit 1; }
else
  echo "unknown mode $mode"
  exit 2
fi
