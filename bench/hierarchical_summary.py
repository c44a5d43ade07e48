#!/usr/bin/env python3
"""One Markdown table of hierarchical_benchmark --json files (or of the runs that
bench/hierarchical_turns.sh gathers in one file): a row per run and case.

The ratio is the CPU reference's phases (refine, form factors, visibility, gather, push/pull)
over the device's solve from the first link to convergence, timed without profiling events
(`iterate`), as docs/RESULTS.md quotes it. With several runs per case, the last lines give
the median ratio per variant (of hierarchical_turns.sh), case and read path.

Usage: bench/hierarchical_summary.py RESULT.json [RESULT.json ...]
"""
import json
import os
import statistics
import sys


def rows_of(path):
    """(label, variant, row) per row: a benchmark's --json file, or hierarchical_turns.sh's
    file of runs (labelled by variant and turn)."""
    with open(path) as f:
        data = json.load(f)
    if "runs" in data:
        for run in data["runs"]:
            for row in run["rows"]:
                yield f"{run['variant']} {run['turn']}", run["variant"], row
    else:
        for row in data["rows"]:
            yield os.path.basename(path), "", row


def summarize(label, row):
    stages = row["device_stages_without_events_s"]
    launches = sum(k["launches"] for k in row["device_kernels"].values())
    cpu = sum(row["cpu_phase_s"].values()) if "cpu_phase_s" in row else None
    ratio = cpu / stages["iterate"] if cpu else None
    cells = [
        label, row["case"], "yes" if row.get("read_queue") else "no", f"{row['leaves']:,}",
        f"{row['links']:,}", f"{1e3 * stages['iterate']:.2f}", f"{1e3 * stages['waiting']:.2f}",
        f"{1e3 * stages['growing']:.2f}", f"{1e3 * row['device_s']:.2f}", f"{launches:.0f}",
        f"{cpu:.3f}" if cpu else "-", f"{ratio:.1f}x" if ratio else "-",
        f"{100 * row['leaves_within_1e-4']:.3f}%" if "leaves_within_1e-4" in row else "-"
    ]
    return cells, ratio


def main(paths):
    if not paths:
        sys.exit(__doc__.strip().splitlines()[-1])
    print("| file | case | read queue | leaves | links | converged ms | waiting ms | growing ms "
          "| kernels ms | launches | CPU phases s | CPU/device | within 1e-4 |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    ratios = {}
    for path in paths:
        for label, variant, row in rows_of(path):
            cells, ratio = summarize(label, row)
            print("| " + " | ".join(cells) + " |")
            if ratio:
                key = (variant, row["case"], bool(row.get("read_queue")))
                ratios.setdefault(key, []).append(ratio)
    for (variant, case, queue), values in sorted(ratios.items()):
        if len(values) > 1:
            print(f"\n{variant + ', ' if variant else ''}{case}, read queue "
                  f"{'on' if queue else 'off'}: median "
                  f"{statistics.median(values):.1f}x of {len(values)} "
                  f"({min(values):.1f}x to {max(values):.1f}x)")


if __name__ == "__main__":
    main(sys.argv[1:])
