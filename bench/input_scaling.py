#!/usr/bin/env python3
"""How the hierarchical solve grows with the number of input polygons: the generated office
(scenes/generate_scenes.py) at a series of sizes, or the building floor at a series of room
counts, each solved by `radiosity --method hierarchical`, with the exponent of a least-squares
power law fitted to the times.

Usage: bench/input_scaling.py BUILD_DIR OUT_DIR [--scales 0.1,0.2,0.4,0.8 | --rooms 4,8,16]
                              [--timeout SECONDS] [--json FILE] [-- RADIOSITY_FLAGS...]

Each row: input polygons, clusters (0 where the roots link in pairs), leaves, links and those of
them to clusters, the initial links, the initial linking's and the whole solve's seconds (as --report gives them), the process's wall seconds and peak memory. A size
whose run fails or passes --timeout ends the series (the sizes after it would take longer).
Prints a Markdown table and the fitted exponents; --json writes the rows and the fits.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
GENERATOR = os.path.join(os.path.dirname(HERE), "scenes", "generate_scenes.py")


def run_size(build, out, scene, size, flags, timeout):
    """One size of the scene ("office": --scale `size`; "building-floor": --rooms `size`)
    solved; None where the run failed or ran out of time."""
    folder = os.path.join(out, f"{scene}-{size:g}")
    size_flag = ["--scale", str(size)] if scene == "office" else ["--rooms", str(int(size))]
    subprocess.run([sys.executable, GENERATOR, folder, scene, *size_flag],
                   check=True, stdout=subprocess.DEVNULL)
    report = os.path.join(folder, "report.json")
    command = [os.path.join(build, "radiosity"), os.path.join(folder, f"{scene}.json"),
               "--method", "hierarchical", "--quiet", "--report", report, *flags]
    errors_path = os.path.join(folder, "stderr.txt")
    start = time.monotonic()
    with open(errors_path, "wb") as errors:
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=errors)
        timer = threading.Timer(timeout, process.kill)
        timer.start()
        # wait4, not wait: the child's own peak resident memory comes with it.
        _, status, usage = os.wait4(process.pid, 0)
        timer.cancel()
    wall = time.monotonic() - start
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        with open(errors_path, errors="replace") as f:
            message = f.read().strip()
        ran_out = process.returncode < 0 and wall >= timeout
        print(f"{scene} at {' '.join(size_flag)}: " +
              (f"not finished in {timeout:g} s" if ran_out
               else f"exit code {process.returncode}: {message}"), file=sys.stderr)
        return None
    with open(report) as f:
        r = json.load(f)
    timings = r["timings_s"]
    return {"scene": scene, "size": size, "polygons": r["surfaces"], "leaves": r["leaves"], "links": r["links"],
            "initial_links": r["initial_links"], "clusters": r["clusters"],
            "cluster_links": r["cluster_links"], "cluster_pair_links": r["cluster_pair_links"],
            "backend": r["backend"],
            "initial_linking_s": timings.get("initial_linking", 0.0),
            "solve_s": timings["solve"], "wall_s": wall,
            "peak_memory_mb": usage.ru_maxrss / 1024.0}


def fitted_exponent(rows, key):
    """The exponent b of key = a polygons^b, least squares in log-log; None without two sizes."""
    points = [(math.log(r["polygons"]), math.log(r[key])) for r in rows if r[key] > 0]
    if len(points) < 2:
        return None
    mean_x = sum(x for x, _ in points) / len(points)
    mean_y = sum(y for _, y in points) / len(points)
    spread = sum((x - mean_x) ** 2 for x, _ in points)
    if spread == 0.0:
        return None
    return sum((x - mean_x) * (y - mean_y) for x, y in points) / spread


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("build")
    parser.add_argument("out")
    sizes = parser.add_mutually_exclusive_group()
    sizes.add_argument("--scales", default="0.1,0.2,0.4,0.8",
                       help="office sizes (workstations = 10 x scale, at least 1), comma-separated")
    sizes.add_argument("--rooms", help="building floors of these room counts instead, comma-separated")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per size")
    parser.add_argument("--json", help="write the rows and the fitted exponents here")
    args, flags = parser.parse_known_args()
    if flags[:1] == ["--"]:
        flags = flags[1:]
    scene = "building-floor" if args.rooms else "office"
    rows = []
    for size in (float(s) for s in (args.rooms or args.scales).split(",")):
        row = run_size(args.build, args.out, scene, size, flags, args.timeout)
        if row is None:
            break
        rows.append(row)
    print("| polygons | clusters | leaves | links | of them to clusters | of those from clusters | "
          "initial links | initial linking s | solve s | wall s | peak MB |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['polygons']:,} | {r['clusters']:,} | {r['leaves']:,} | {r['links']:,} | "
              f"{r['cluster_links']:,} | {r['cluster_pair_links']:,} | {r['initial_links']:,} | "
              f"{r['initial_linking_s']:.3f} | "
              f"{r['solve_s']:.3f} | {r['wall_s']:.2f} | {r['peak_memory_mb']:.0f} |")
    fits = {key: fitted_exponent(rows, key) for key in ("initial_links", "initial_linking_s",
                                                        "solve_s", "wall_s")}
    for key, exponent in fits.items():
        if exponent is not None:
            print(f"{key} ~ polygons^{exponent:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"flags": flags, "rows": rows, "exponents": fits}, f, indent=1)
    if not rows:
        sys.exit("input_scaling: no size was solved")


if __name__ == "__main__":
    main()
