#!/usr/bin/env python3
"""Runs bench/accuracy_suite.py --quick and checks that what it writes is well formed.

Usage: tests/check_accuracy_suite.py BUILD_DIR OUT_DIR

Every configuration of the quick sweep must have run on each backend it applies to (CPU, and
OpenCL where a device is present), with finite times and errors in range, the CSV must hold the
same rows as the JSON, every plot must be SVG with a mark per run, and the summary must hold the
reach table. Timings are not judged: this checks the suite, not the machine.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

SVG = "{http://www.w3.org/2000/svg}"


def fail(message):
    sys.exit(f"check_accuracy_suite: {message}")


def main():
    build, out = sys.argv[1], sys.argv[2]
    here = os.path.dirname(os.path.abspath(__file__))
    suite = os.path.join(os.path.dirname(here), "bench", "accuracy_suite.py")
    shutil.rmtree(out, ignore_errors=True)  # nothing kept from an earlier build
    devices = subprocess.run([os.path.join(build, "radiosity"), "--list-devices"],
                             capture_output=True, text=True)
    backends = ["cpu"] + (["opencl"] if devices.returncode == 0 and devices.stdout.strip() else [])
    subprocess.run([sys.executable, suite, build, out, "--quick", "--backends", ",".join(backends)],
                   check=True)

    with open(os.path.join(out, "results.json")) as f:
        results = json.load(f)
    rows = results["rows"]
    for backend in backends:
        for method in ("jacobi", "progressive", "hierarchical"):
            if not any(r["backend"] == backend and r["method"] == method for r in rows):
                fail(f"no {method} run on {backend}")
    for r in rows:
        for field in ("time_s", "wall_s", "peak_mib", "tile_median", "tile_p90", "l1"):
            if not (isinstance(r[field], (int, float)) and math.isfinite(r[field]) and r[field] >= 0):
                fail(f"{r['name']}: {field} = {r[field]!r}")
        device = r["device_s"]
        if (r["backend"] == "opencl") != (device is not None) or (
                device is not None and not (math.isfinite(device) and 0 < device <= r["time_s"])):
            fail(f"{r['name']}: device_s = {device!r} against time_s = {r['time_s']!r}")
        if not r["tile_median"] <= r["tile_p90"] < 1.0 or not r["l1"] < 1.0:
            fail(f"{r['name']}: errors out of range: {r}")
        if not abs(r["power_error"]) < 0.02 or not r["elements"] > 0 or not r["converged"]:
            fail(f"{r['name']}: {r}")

    with open(os.path.join(out, "results.csv"), newline="") as f:
        names = [row["name"] for row in csv.DictReader(f)]
    if names != [r["name"] for r in rows]:
        fail("results.csv does not hold the rows of results.json")

    for plot in ("error_vs_time_tiles.svg", "error_vs_time_l1.svg", "time_vs_elements.svg"):
        root = ElementTree.parse(os.path.join(out, plot)).getroot()
        if root.tag != SVG + "svg":
            fail(f"{plot} is not SVG")
        if len(root.findall(SVG + "circle")) < len(rows):
            fail(f"{plot}: fewer marks than runs")
    bars = ElementTree.parse(os.path.join(out, "time_by_phase.svg")).getroot()
    if len(bars.findall(SVG + "rect")) < 2:
        fail("time_by_phase.svg has no bars")

    with open(os.path.join(out, "summary.md")) as f:
        summary = f.read()
    if "| method | backend | 5% tile median" not in summary:
        fail("summary.md has no reach table")
    print(f"check_accuracy_suite: {len(rows)} runs on {', '.join(backends)}: well formed")


if __name__ == "__main__":
    main()
