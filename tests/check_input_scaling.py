#!/usr/bin/env python3
"""Runs bench/input_scaling.py on two small offices and on building floors of one and two rooms,
and checks what it writes.

Usage: tests/check_input_scaling.py BUILD_DIR OUT_DIR

Each series: two rows, the second with more polygons, leaves and initial links; every field a
number where the report gives one; the fitted exponents finite and positive. No timing is judged.
"""
import json
import math
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(os.path.dirname(HERE), "bench", "input_scaling.py")


def fail(message):
    sys.exit(f"check_input_scaling: {message}")


def check_series(build, out, scene, sizes_flag):
    result_path = os.path.join(out, f"{scene}-scaling.json")
    subprocess.run([sys.executable, SCRIPT, build, out, *sizes_flag, "--json", result_path, "--",
                    "--eps", "0.1", "--visibility-rays", "1", "--threads", "2"], check=True)
    with open(result_path) as f:
        result = json.load(f)
    rows = result["rows"]
    if len(rows) != 2:
        fail(f"{scene}: {len(rows)} rows, not 2")
    # Thousands of roots: clustered (--clustering auto), with links to clusters.
    for key in ("polygons", "leaves", "initial_links", "clusters", "cluster_links",
                "cluster_pair_links"):
        if not rows[1][key] > rows[0][key] > 0:
            fail(f"{key} does not grow with the {scene}: {rows[0][key]}, {rows[1][key]}")
    for row in rows:
        if row["scene"] != scene:
            fail(f"a row of the {scene} series names {row['scene']!r}")
        for key in ("initial_linking_s", "solve_s", "wall_s", "peak_memory_mb"):
            if not (isinstance(row[key], (int, float)) and row[key] > 0):
                fail(f"{key} of the {scene} of size {row['size']} is {row[key]!r}")
    for key, exponent in result["exponents"].items():
        if not (isinstance(exponent, float) and math.isfinite(exponent) and exponent > 0):
            fail(f"{scene}: the fitted exponent of {key} is {exponent!r}")


def main():
    build, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    check_series(build, out, "office", ["--scales", "0.1,0.2"])
    check_series(build, out, "building-floor", ["--rooms", "1,2"])


if __name__ == "__main__":
    main()
