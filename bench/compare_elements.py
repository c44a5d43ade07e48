#!/usr/bin/env python3
"""Compares two solutions of one scene by their elements files (radiosity --elements).

  bench/compare_elements.py A.csv REFERENCE.csv [--json OUT]

Prints, for A against the reference, with B summed over the channels:
  - the total power (sum A B) as a relative difference;
  - the relative L1 distance of the input polygons' powers (sum A B over each polygon's
    elements), which holds where the two meshes differ;
  - over the elements both have (the same polygon and centroid, as hierarchical runs that make
    the same leaves do): the area-weighted relative L1 distance of B, and the median, 90th and
    99th percentiles (per element, not weighted) and the largest of |B_A - B_ref| over the
    reference's area-weighted mean B.
"""
import argparse
import csv
import json
import sys


def read_elements(path):
    with open(path, newline="") as f:
        rows = []
        for row in csv.DictReader(f):
            rows.append({
                "key": (row["surface"], row["x"], row["y"], row["z"]),
                "surface": int(row["surface"]),
                "area": float(row["area"]),
                "b": float(row["r"]) + float(row["g"]) + float(row["b"]),
            })
    if not rows:
        sys.exit(f"{path}: no elements")
    if len({e["key"] for e in rows}) != len(rows):
        sys.exit(f"{path}: two elements of one polygon share a centroid")
    return rows


def percentile(sorted_values, fraction):
    return sorted_values[min(len(sorted_values) - 1, int(fraction * len(sorted_values)))]


def compare(a, ref):
    power_a = {}
    power_ref = {}
    for rows, power in ((a, power_a), (ref, power_ref)):
        for e in rows:
            power[e["surface"]] = power.get(e["surface"], 0.0) + e["area"] * e["b"]
    total_a = sum(power_a.values())
    total_ref = sum(power_ref.values())
    surfaces = set(power_a) | set(power_ref)
    polygon_l1 = sum(abs(power_a.get(s, 0.0) - power_ref.get(s, 0.0)) for s in surfaces) / total_ref

    by_key = {e["key"]: e for e in ref}
    mean_b = total_ref / sum(e["area"] for e in ref)
    difference = weight = 0.0
    moved = []
    for e in a:
        other = by_key.get(e["key"])
        if other is None:
            continue
        difference += e["area"] * abs(e["b"] - other["b"])
        weight += e["area"] * other["b"]
        moved.append(abs(e["b"] - other["b"]) / mean_b)
    moved.sort()
    result = {
        "elements": len(a),
        "reference_elements": len(ref),
        "power": total_a / total_ref - 1.0,
        "polygon_power_l1": polygon_l1,
        "matched_elements": len(moved),
    }
    if moved:
        result.update({
            "b_l1": difference / weight,
            "moved_over_mean_b": {
                "median": percentile(moved, 0.5),
                "p90": percentile(moved, 0.9),
                "p99": percentile(moved, 0.99),
                "max": moved[-1],
            },
        })
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a")
    parser.add_argument("reference")
    parser.add_argument("--json", help="also write the numbers to this file")
    args = parser.parse_args()
    result = compare(read_elements(args.a), read_elements(args.reference))
    line = (f"power {100 * result['power']:+.3f}%, polygons L1 {100 * result['polygon_power_l1']:.3f}%"
            f" ({result['elements']} and {result['reference_elements']} elements)")
    if "b_l1" in result:
        m = result["moved_over_mean_b"]
        line += (f"; {result['matched_elements']} shared: B L1 {100 * result['b_l1']:.3f}%, |dB| / mean B"
                 f" median {100 * m['median']:.3f}%, p90 {100 * m['p90']:.3f}%, p99 {100 * m['p99']:.3f}%,"
                 f" max {100 * m['max']:.2f}%")
    print(line)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
