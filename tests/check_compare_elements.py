#!/usr/bin/env python3
"""Checks bench/compare_elements.py on two small elements files whose distances are known.

  tests/check_compare_elements.py OUT_DIR
"""
import json
import os
import subprocess
import sys

HEADER = "surface,x,y,z,area,r,g,b\n"


def write(path, rows):
    with open(path, "w") as f:
        f.write(HEADER)
        for surface, x, area, b in rows:
            f.write(f"{surface},{x},0,0,{area},{b},{b},{b}\n")


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    script = os.path.join(os.path.dirname(__file__), "..", "bench", "compare_elements.py")
    reference = os.path.join(out, "reference.csv")
    solution = os.path.join(out, "solution.csv")
    # Polygon 0 in two elements, polygon 1 in one. The solution moves element (0, x=1) from B 1
    # to 2 (per channel) and has element (1, x=3) at another centroid, so it is not shared.
    write(reference, [(0, 0, 1.0, 1.0), (0, 1, 1.0, 1.0), (1, 2, 2.0, 1.0)])
    write(solution, [(0, 0, 1.0, 1.0), (0, 1, 1.0, 2.0), (1, 3, 2.0, 1.0)])
    numbers = os.path.join(out, "numbers.json")
    subprocess.run([sys.executable, script, solution, reference, "--json", numbers], check=True)
    with open(numbers) as f:
        result = json.load(f)
    # Powers (channels summed): reference 3 + 3 + 6 = 12, solution 3 + 6 + 6 = 15.
    expected = {"power": 15 / 12 - 1, "polygon_power_l1": 3 / 12, "matched_elements": 2,
                "b_l1": 3 / 6}
    failures = [f"{key}: {result[key]} != {value}" for key, value in expected.items()
                if abs(result[key] - value) > 1e-12]
    # |dB| = 3 on one shared element of two, over the reference's mean B of 12 / 4 = 3.
    moved = result["moved_over_mean_b"]
    # The percentiles are per element: of [0, 1], the upper one is the median.
    if abs(moved["max"] - 1.0) > 1e-12 or moved["median"] != 1.0 or moved["p90"] != 1.0:
        failures.append(f"moved_over_mean_b: {moved}")
    if failures:
        sys.exit("compare_elements.py: " + "; ".join(failures))
    print("compare_elements.py: the known distances")


if __name__ == "__main__":
    main()
