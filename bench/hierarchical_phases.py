#!/usr/bin/env python3
"""Per-phase times of hierarchical radiosity on the Cornell box (docs/HIERARCHICAL.md).

Runs each configuration several times and prints, per configuration, the median of every
phase of the first iteration, of the last iteration and of the whole converged solve, as a
Markdown table. Usage: bench/hierarchical_phases.py BUILD/radiosity [RUNS]
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

SCENE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "cornell-box.json")
# Settings that give about 1,700 and 75,000 leaves, with visibility (16 rays) and without.
CONFIGS = [
    ("1,700, visibility", ["--eps", "3.5e-3"]),
    ("1,700, no visibility", ["--eps", "1.25e-3", "--visibility-rays", "0"]),
    ("75,000, visibility", ["--eps", "4.2e-5", "--min-area", "1e-6"]),
    ("75,000, no visibility", ["--eps", "2.4e-5", "--min-area", "1e-6", "--visibility-rays", "0"]),
]
PHASES = ["refine", "form_factors", "visibility", "gather", "push_pull"]


def run(binary, args):
    with tempfile.NamedTemporaryFile(suffix=".json") as report:
        subprocess.run([binary, SCENE, "--method", "hierarchical", "--quiet", "--report",
                        report.name] + args, check=True)
        return json.load(open(report.name))


def main():
    binary = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    rows = []
    for name, args in CONFIGS:
        reports = [run(binary, args) for _ in range(runs)]
        rows.append((name, args, reports))
    for label, index in (("first", 0), ("last", -1)):
        print(f"\nPhases of the {label} iteration (s, median of {runs} runs):\n")
        print("| configuration | leaves | links | iterations | " + " | ".join(PHASES) +
              " | iteration | converged solve | whole run |")
        print("|---" * (7 + len(PHASES)) + "|")
        for name, args, reports in rows:
            times = [statistics.median(r["per_iteration"][index]["seconds"][p] for r in reports)
                     for p in PHASES]
            solve = statistics.median(r["timings_s"]["solve"] for r in reports)
            total = statistics.median(r["timings_s"]["total"] for r in reports)
            r = reports[0]
            print(f"| {name} (`{' '.join(args)}`) | {r['leaves']:,} | {r['links']:,} | "
                  f"{r['iterations']} | " + " | ".join(f"{t:.4f}" for t in times) +
                  f" | {sum(times):.4f} | {solve:.3f} | {total:.3f} |")


if __name__ == "__main__":
    main()
