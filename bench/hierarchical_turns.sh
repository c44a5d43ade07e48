#!/usr/bin/env bash
# Runs hierarchical_benchmark binaries in turns on one machine, so that their timings share its
# noise, and gathers every run into one JSON file ({"runs": [...]}, each run's own JSON with its
# variant's name and turn), its output into one log and bench/hierarchical_summary.py's table.
# Usage: bench/hierarchical_turns.sh OUT_DIR TURNS 'NAME=BINARY [FLAGS]'... -- BENCHMARK_ARGS
#   bench/hierarchical_turns.sh $OUT 3 'base=build-gpu/bench/hb_base' \
#     'head=build-gpu/bench/hb_head' 'head-rq=build-gpu/bench/hb_head --read-queue' \
#     -- --cases 75k:4.2e-5:1e-6 --repeats 15 --cpu-repeats 5
# writes OUT_DIR/turns.json, turns.log and summary.md. On a bare GPU machine run it through
# bench/gpu_machine.sh, which sets up the OpenCL driver first.
set -euo pipefail
usage() { sed -n 5,10p "$0" | sed 's/^# //' >&2; exit 2; }
[ $# -ge 3 ] || usage
out=$1 turns=$2
shift 2
[[ $turns =~ ^[1-9][0-9]*$ ]] || usage
variants=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do
  [[ $1 == ?*=?* ]] || usage
  variants+=("$1")
  shift
done
[ ${#variants[@]} -gt 0 ] || usage
[ "${1:-}" = -- ] && shift

here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
runs=$(mktemp -d)
trap 'rm -rf "$runs"' EXIT
: > "$out/turns.log"
for turn in $(seq "$turns"); do
  for variant in "${variants[@]}"; do
    name=${variant%%=*}
    read -ra command <<< "${variant#*=}"
    echo "== $name, turn $turn, $(date -u +%T) UTC: ${command[*]} $*" | tee -a "$out/turns.log"
    if "${command[@]}" "$@" --json "$runs/$turn-$name.json" >> "$out/turns.log" 2>&1; then
      echo "$turn $name" >> "$runs/done"
    else
      echo "   failed (exit $?): see turns.log" | tee -a "$out/turns.log"
    fi
  done
done
[ -s "$runs/done" ] || { echo "no run succeeded" >&2; exit 1; }
python3 - "$runs" "$out/turns.json" <<'PY'
import json, sys
runs_dir, target = sys.argv[1:]
runs = []
for line in open(f"{runs_dir}/done"):
    turn, name = line.split()
    with open(f"{runs_dir}/{turn}-{name}.json") as f:
        run = json.load(f)
    runs.append({"variant": name, "turn": int(turn), **run})
with open(target, "w") as f:
    json.dump({"runs": runs}, f, indent=1)
PY
python3 "$here/hierarchical_summary.py" "$out/turns.json" | tee "$out/summary.md"
