#!/usr/bin/env python3
"""What accuracy costs in time: every method and backend swept over its accuracy knobs.

Solves the Cornell box (scenes/cornell-box.json) by every configuration of the sweep and measures
each result three ways against references the configuration did not make:
- the image error in the scene's view: tile means (16x16 pixels) over the lit tiles against a
  path-traced reference image (bench/references/, made by Blender's Cycles with
  bench/cycles_reference.py), median and 90th percentile (bench/compare_images);
- the area-weighted relative L1 error of B against a fine converged solution (uniform mesh,
  analytic form factors, many rays, a tight tolerance; made in the suite's first step): at each
  fine element's centre, the B of the nearest element centre of the same surface in the tested
  solution (its piecewise-constant B there);
- the relative error of the total power sum(A B) against the fine solution's.
It records the time to solution, the same for every method and backend: --report's total (the
whole run, from the command line to the solution) less load, output, image_module, open_device
and programs, so that reading the scene, writing the outputs, loading the image module, opening
the OpenCL device and loading its programs are left out (a served session pays the last three
once; a warm-up solve of each OpenCL method first fills the program cache); on OpenCL also the
device's kernel time alone (profiling events); the time of each phase, the whole process's wall
time and peak memory, elements and links, and writes OUT/results.json, OUT/results.csv, the plots OUT/*.svg (error
against time with each method's curve and the Pareto front, time against elements with fitted
exponents, time by phase) and OUT/summary.md (the time each method and backend needs to reach
5%, 2% and 1% median tile error and 2% and 1% L1 error). Plots are SVG written here: no plotting
package is needed.

Usage: bench/accuracy_suite.py BUILD_DIR OUT_DIR [--quick] [--backends cpu,opencl]
                               [--device NAME] [--reference-image EXR] [--threads N] [--no-images]
                               [--replot]
--quick (a few configurations, a coarser fine solution) finishes in minutes on two cores.
--no-images leaves out the image error, for a build without OpenImageIO (the GPU machine's).
--replot writes the CSV, plots and summary again from OUT_DIR/results.json, solving nothing.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SCENE = os.path.join(ROOT, "scenes", "cornell-box.json")
DEFAULT_REFERENCE = os.path.join(HERE, "references", "cornell-box-cycles-256.exr")
IMAGE_SIZE = 256
TILE = 16

FULL_MATRIX_EDGES = [96, 64, 48, 32, 24]
# Jacobi, the fastest full matrix, also at the meshes that reach 1% L1 (the finest take minutes
# on two CPU cores).
JACOBI_EDGES = FULL_MATRIX_EDGES + [16, 12]
HIERARCHICAL_EPS = ["1e-4", "5e-5", "3e-5", "2e-5", "1e-5", "5e-6"]


def sweep(quick):
    """(method, flags, primary) per configuration: the primary ones are each method's main knob
    (mesh size, eps), which the plots join into a curve; the others vary one more knob."""
    configs = []
    for method in ("jacobi", "gauss-seidel", "progressive"):
        edges = [96, 48] if quick else (JACOBI_EDGES if method == "jacobi" else FULL_MATRIX_EDGES)
        for edge in edges:
            configs.append((method, ["--max-edge", str(edge)], True))
    for eps in (["1e-4", "3e-5"] if quick else HIERARCHICAL_EPS):
        configs.append(("hierarchical", ["--eps", eps], True))
    more = []
    if quick:
        more.append(("hierarchical", ["--eps", "3e-5", "--visibility-rays", "4"]))
        return configs + [(m, f, False) for m, f in more]
    for rays in ("1", "4", "64"):
        more.append(("jacobi", ["--max-edge", "32", "--visibility-rays", rays]))
        more.append(("hierarchical", ["--eps", "3e-5", "--visibility-rays", rays]))
    # Near 1% L1: the full matrix with one ray per pair (the mesh is its error), the hierarchy
    # at a finer eps.
    for edge in ("16", "14", "12"):
        more.append(("jacobi", ["--max-edge", edge, "--visibility-rays", "1"]))
    for eps in ("2.5e-6", "1e-6"):
        more.append(("hierarchical", ["--eps", eps]))
    for kind in ("disk", "point"):
        more.append(("jacobi", ["--max-edge", "32", "--form-factor", kind]))
    more.append(("jacobi", ["--max-edge", "32", "--receiver-samples", "2"]))
    more.append(("hierarchical", ["--eps", "3e-5", "--receiver-samples", "2"]))
    more.append(("hierarchical", ["--eps", "1e-5", "--min-area", "1e-6"]))
    for shadow in ("0.25", "0.015625"):
        more.append(("hierarchical", ["--eps", "3e-5", "--shadow-eps", shadow]))
    for tolerance in ("1e-3", "1e-5"):
        more.append(("jacobi", ["--max-edge", "32", "--tolerance", tolerance]))
        more.append(("hierarchical", ["--eps", "3e-5", "--tolerance", tolerance]))
    return configs + [(m, f, False) for m, f in more]


def run_measured(command):
    """Runs `command`; returns (exit code, wall seconds, peak resident MiB, stderr)."""
    start = time.monotonic()
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    stderr = process.stderr.read().decode(errors="replace")
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.monotonic() - start
    process.returncode = os.waitstatus_to_exitcode(status)
    return process.returncode, wall, usage.ru_maxrss / 1024.0, stderr


def read_elements(path):
    """surface -> list of (x, y, z, area, b) with b the channel sum of B."""
    surfaces = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            b = float(row["r"]) + float(row["g"]) + float(row["b"])
            surfaces.setdefault(int(row["surface"]), []).append(
                (float(row["x"]), float(row["y"]), float(row["z"]), float(row["area"]), b))
    return surfaces


class NearestCentre:
    """The nearest element centre of one surface, through a uniform grid of buckets."""

    def __init__(self, elements):
        self.elements = elements
        lows = [min(e[k] for e in elements) for k in range(3)]
        highs = [max(e[k] for e in elements) for k in range(3)]
        extent = max(h - l for l, h in zip(lows, highs)) or 1.0
        self.cell = extent / max(1, int(math.sqrt(len(elements))))
        self.low = lows
        self.buckets = {}
        for i, e in enumerate(elements):
            self.buckets.setdefault(self.key(e), []).append(i)

    def key(self, p):
        return tuple(int((p[k] - self.low[k]) // self.cell) for k in range(3))

    def value_at(self, p):
        centre = self.key(p)
        best, best_d = None, math.inf
        ring = 0
        while best is None or ring <= 1 + int(math.sqrt(best_d) / self.cell):
            for dx in range(-ring, ring + 1):
                for dy in range(-ring, ring + 1):
                    for dz in range(-ring, ring + 1):
                        if max(abs(dx), abs(dy), abs(dz)) != ring:
                            continue
                        for i in self.buckets.get((centre[0] + dx, centre[1] + dy, centre[2] + dz), ()):
                            e = self.elements[i]
                            d = (e[0] - p[0]) ** 2 + (e[1] - p[1]) ** 2 + (e[2] - p[2]) ** 2
                            if d < best_d:
                                best, best_d = e, d
            ring += 1
            if ring > 4096:
                break
        return best[4]


def l1_error(tested, reference):
    """Area-weighted relative L1 error of B at the reference's element centres."""
    lookups = {s: NearestCentre(elements) for s, elements in tested.items()}
    error = total = 0.0
    for surface, elements in reference.items():
        lookup = lookups.get(surface)
        for e in elements:
            value = lookup.value_at(e) if lookup else 0.0
            error += e[3] * abs(value - e[4])
            total += e[3] * abs(e[4])
    return error / total if total > 0 else 0.0


def total_power(surfaces):
    return sum(e[3] * e[4] for elements in surfaces.values() for e in elements)


def image_error(build, image, reference, out_json):
    subprocess.run([os.path.join(build, "bench", "compare_images"), image, reference, "--block",
                    str(TILE), "--json", out_json], check=True, stdout=subprocess.DEVNULL)
    with open(out_json) as f:
        return json.load(f)


def config_name(method, backend, flags):
    return "-".join([method, backend] + [f.lstrip("-") for f in flags])


# --- SVG plots -----------------------------------------------------------------------------

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"]


class LogLogPlot:
    """A log-log plot in SVG: series of points, optionally joined, with decade ticks."""

    def __init__(self, title, x_label, y_label, width=720, height=480, note=""):
        self.title, self.x_label, self.y_label, self.note = title, x_label, y_label, note
        self.width, self.height = width, height
        self.margin = (70, 20, 40, 55)  # left, right, top, bottom
        self.series = []

    def add(self, label, points, joined=True, dashed=False, colour=None):
        points = [(x, y) for x, y in points if x > 0 and y > 0]
        if points:
            self.series.append((label, sorted(points), joined, dashed, colour))

    def svg(self):
        xs = [p[0] for s in self.series for p in s[1]] or [1.0]
        ys = [p[1] for s in self.series for p in s[1]] or [1.0]
        x0, x1 = math.floor(math.log10(min(xs))), math.ceil(math.log10(max(xs)))
        y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
        x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
        left, right, top, bottom = self.margin
        w, h = self.width - left - right - 170, self.height - top - bottom

        def px(x):
            return left + (math.log10(x) - x0) / (x1 - x0) * w

        def py(y):
            return top + h - (math.log10(y) - y0) / (y1 - y0) * h

        out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.width}" height="{self.height}" '
               f'font-family="sans-serif" font-size="12">',
               f'<rect width="{self.width}" height="{self.height}" fill="white"/>',
               f'<text x="{left}" y="20" font-size="14">{escape(self.title)}</text>',
               f'<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="black"/>']
        for e in range(x0, x1 + 1):
            x = px(10.0 ** e)
            out.append(f'<line x1="{x:.1f}" y1="{top}" x2="{x:.1f}" y2="{top + h}" stroke="#ddd"/>')
            out.append(f'<text x="{x:.1f}" y="{top + h + 16}" text-anchor="middle">1e{e}</text>')
        for e in range(y0, y1 + 1):
            y = py(10.0 ** e)
            out.append(f'<line x1="{left}" y1="{y:.1f}" x2="{left + w}" y2="{y:.1f}" stroke="#ddd"/>')
            out.append(f'<text x="{left - 6}" y="{y + 4:.1f}" text-anchor="end">1e{e}</text>')
            for minor in (2, 5):  # readable values within a decade
                if e < y1 and y1 - y0 <= 3:
                    y = py(minor * 10.0 ** e)
                    out.append(f'<line x1="{left}" y1="{y:.1f}" x2="{left + w}" y2="{y:.1f}" '
                               f'stroke="#eee"/>')
                    out.append(f'<text x="{left - 6}" y="{y + 4:.1f}" text-anchor="end" '
                               f'fill="#666">{minor}e{e}</text>')
        out.append(f'<text x="{left + w / 2}" y="{self.height - 12}" text-anchor="middle">'
                   f'{escape(self.x_label)}</text>')
        out.append(f'<text transform="translate(16 {top + h / 2}) rotate(-90)" text-anchor="middle">'
                   f'{escape(self.y_label)}</text>')
        legend_rows = 0
        for i, (label, points, joined, dashed, colour) in enumerate(self.series):
            colour = colour or COLOURS[i % len(COLOURS)]
            coords = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in points)
            if joined and len(points) > 1:
                dash = ' stroke-dasharray="5,4"' if dashed else ""
                out.append(f'<polyline points="{coords}" fill="none" stroke="{colour}" '
                           f'stroke-width="1.5"{dash}/>')
            if not dashed:
                for x, y in points:
                    out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}"/>')
            if not label:
                continue
            ly = top + 14 + 16 * legend_rows
            legend_rows += 1
            dash = ' stroke-dasharray="5,4"' if dashed else ""
            out.append(f'<line x1="{left + w + 12}" y1="{ly - 4}" x2="{left + w + 30}" y2="{ly - 4}" '
                       f'stroke="{colour}" stroke-width="2"{dash}/>')
            out.append(f'<text x="{left + w + 36}" y="{ly}">{escape(label)}</text>')
        for k, line in enumerate(self.note.split("\n") if self.note else []):
            out.append(f'<text x="{left + w + 12}" y="{top + 30 + 16 * (legend_rows + k)}" '
                       f'fill="#444">{escape(line)}</text>')
        out.append("</svg>")
        return "\n".join(out) + "\n"


def escape(text):
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def pareto_front(points):
    """The points no other point beats in both time and error, by time."""
    front, best = [], math.inf
    for x, y in sorted(points):
        if y < best:
            front.append((x, y))
            best = y
    return front


def fitted_exponent(points):
    """Least-squares slope of log y against log x."""
    if len(points) < 2:
        return None
    lx = [math.log(x) for x, _ in points]
    ly = [math.log(y) for _, y in points]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    if sxx == 0:
        return None
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx


def phase_segments(row):
    """(label, seconds) parts of the row's time_s, in the order drawn: on OpenCL the device's
    kernels and the host's time around them; on the CPU the phases the report times apart."""
    phases = row["phases"]
    if row.get("device_s") is not None:
        parts = [("device kernels", row["device_s"])]
        last = "host around them"
    elif row["method"] == "hierarchical":
        parts = [("initial linking", phases.get("initial_linking", 0.0))]
        last = "solve and the rest"
    else:
        parts = [(k.replace("_", " "), phases.get(k, 0.0)) for k in ("mesh", "setup", "form_factors")]
        last = "solve and the rest"
    return parts + [(last, max(0.0, row["time_s"] - sum(t for _, t in parts)))]


def phase_bars(rows, error_field):
    """Stacked bars of the time to solution by phase, one bar per method and backend (its fastest
    run that reaches its best error, `error_field`, within 2x)."""
    picks = []
    for key in sorted({(r["method"], r["backend"]) for r in rows}):
        runs = [r for r in rows if (r["method"], r["backend"]) == key]
        best = min(r[error_field] for r in runs)
        runs = [r for r in runs if r[error_field] <= 2 * best]
        picks.append(min(runs, key=lambda r: r["time_s"]))
    labels = []
    for p in picks:
        for label, _ in phase_segments(p):
            if label not in labels:
                labels.append(label)
    colours = dict(zip(labels, COLOURS))
    width, height, left, top, bar_h = 760, 60 + 28 * len(picks), 300, 30, 18
    longest = max(p["time_s"] for p in picks) or 1.0
    scale = (width - left - 60) / longest
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height + 20 * ((len(labels) + 3) // 4)}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height + 20 * ((len(labels) + 3) // 4)}" fill="white"/>',
           '<text x="10" y="18" font-size="14">Time to solution by phase (s), each method and '
           f'backend\'s fastest run within 2x of its best {error_field}</text>']
    for i, p in enumerate(picks):
        y = top + 28 * i
        out.append(f'<text x="{left - 8}" y="{y + 13}" text-anchor="end">{escape(p["name"])}</text>')
        x = left
        for label, seconds in phase_segments(p):
            w = seconds * scale
            if w > 0:
                out.append(f'<rect x="{x:.1f}" y="{y}" width="{w:.1f}" height="{bar_h}" '
                           f'fill="{colours[label]}"/>')
            x += w
        out.append(f'<text x="{x + 4:.1f}" y="{y + 13}">{p["time_s"]:.3g}</text>')
    ly = top + 28 * len(picks) + 6
    for j, label in enumerate(labels):
        lx = 10 + 185 * (j % 4)
        y = ly + 20 * (j // 4)
        out.append(f'<rect x="{lx}" y="{y}" width="12" height="12" fill="{colours[label]}"/>')
        out.append(f'<text x="{lx + 16}" y="{y + 11}">{escape(label)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def reach_table(rows, time_field="time_s"):
    """Markdown: per method and backend, the least time (`time_field`) among its runs that reach
    each error."""
    lines = ["| method | backend | 5% tile median | 2% tile median | 1% tile median | 2% L1 | 1% L1 |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for key in sorted({(r["method"], r["backend"]) for r in rows}):
        runs = [r for r in rows if (r["method"], r["backend"]) == key]
        cells = []
        for field, limit in (("tile_median", 0.05), ("tile_median", 0.02), ("tile_median", 0.01),
                             ("l1", 0.02), ("l1", 0.01)):
            if any(r[field] is None for r in runs):
                cells.append("not measured")
                continue
            reached = [r[time_field] for r in runs if r[field] <= limit]
            cells.append(f"{min(reached):.3g} s" if reached else "not reached")
        lines.append(f"| {key[0]} | {key[1]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build")
    parser.add_argument("out")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--backends", default="cpu,opencl")
    parser.add_argument("--device", help="OpenCL device (index or part of its name)")
    parser.add_argument("--threads", type=int, help="CPU worker threads (default: all)")
    parser.add_argument("--reference-image", default=DEFAULT_REFERENCE)
    parser.add_argument("--no-images", action="store_true",
                        help="no image error (a build without OpenImageIO)")
    parser.add_argument("--replot", action="store_true",
                        help="write the CSV, plots and summary again from OUT_DIR/results.json")
    args = parser.parse_args()
    if args.replot:
        with open(os.path.join(args.out, "results.json")) as f:
            results = json.load(f)
        args.no_images = results.get("no_images", False)
        args.reference_image = os.path.join(ROOT, results["reference_image"])
        write_outputs(args, results["rows"])
        return
    radiosity = os.path.join(args.build, "radiosity")
    os.makedirs(args.out, exist_ok=True)
    common = ["--width", str(IMAGE_SIZE), "--height", str(IMAGE_SIZE), "--quiet"]
    if args.threads:
        common += ["--threads", str(args.threads)]

    fine_flags = (["--max-edge", "32", "--visibility-rays", "32", "--tolerance", "1e-6"] if args.quick
                  else ["--max-edge", "11", "--visibility-rays", "64", "--tolerance", "1e-7"])
    # Kept between runs into one OUT_DIR (the full sweep's takes minutes), one per mesh.
    fine_stem = os.path.join(args.out, "fine-reference-max-edge-" + fine_flags[1])
    fine_csv, fine_report = fine_stem + ".csv", fine_stem + ".json"
    fine_command = [radiosity, SCENE, "--method", "jacobi", *fine_flags, "--elements", fine_csv,
                    "--report", fine_report, *common]
    if not os.path.exists(fine_csv):
        print("fine reference:", " ".join(fine_command[1:]), file=sys.stderr, flush=True)
        code, _, _, err = run_measured(fine_command)
        if code != 0:
            sys.exit(f"accuracy_suite: the fine reference failed ({code}): {err.strip()}")
    fine = read_elements(fine_csv)
    fine_power = total_power(fine)

    rows = []
    backends = [b for b in args.backends.split(",") if b]
    if "opencl" in backends:
        # Every OpenCL method once, coarse, so that no timed run builds programs.
        for method, knob in (("hierarchical", ["--eps", "1e-2"]), ("jacobi", ["--max-edge", "96"]),
                             ("progressive", ["--max-edge", "96"])):
            warm_up = [radiosity, SCENE, "--method", method, "--backend", "opencl", *knob,
                       *common] + (["--device", args.device] if args.device else [])
            if run_measured(warm_up)[0] != 0:
                sys.exit(f"accuracy_suite: the OpenCL warm-up solve ({method}) failed")
    for method, flags, primary in sweep(args.quick):
        for backend in backends:
            if backend == "opencl" and method == "gauss-seidel":
                continue  # a CPU method
            name = config_name(method, backend, flags)
            stem = os.path.join(args.out, name)
            command = [radiosity, SCENE, "--method", method, "--backend", backend, *flags,
                       "--report", stem + ".json", "--elements", stem + ".csv", *common]
            if not args.no_images:
                command += ["--image", stem + ".exr", stem + ".png"]
            if backend == "opencl" and args.device:
                command += ["--device", args.device]
            code, wall, peak_mib, err = run_measured(command)
            if code != 0:
                print(f"{name}: exit {code}: {err.strip()}", file=sys.stderr)
                continue
            with open(stem + ".json") as f:
                report = json.load(f)
            solution = read_elements(stem + ".csv")
            tiles = None if args.no_images else image_error(
                args.build, stem + ".exr", args.reference_image, stem + "-tiles.json")
            timings = report["timings_s"]
            left_out = ("load", "output", "open_device", "programs", "image_module")
            kernels = ("device",) if method == "hierarchical" else ("form_factors", "solve")
            row = {
                "name": name, "method": method, "backend": backend, "flags": " ".join(flags),
                "primary": primary,
                "device": report.get("device", ""),
                "elements": report.get("leaves", report.get("elements")),
                "links": report.get("links"), "iterations": report.get("iterations"),
                "converged": report.get("converged"),
                "time_s": timings["total"] - sum(timings.get(k, 0.0) for k in left_out),
                "device_s": (sum(timings.get(k, 0.0) for k in kernels)
                             if backend == "opencl" else None),
                "wall_s": wall, "peak_mib": peak_mib,
                "phases": {k: v for k, v in timings.items() if k not in ("total", "output", "load")},
                "tile_median": tiles["relative_error"]["median"] if tiles else None,
                "tile_p90": tiles["relative_error"]["p90"] if tiles else None,
                "l1": l1_error(solution, fine),
                "power_error": total_power(solution) / fine_power - 1.0,
            }
            rows.append(row)
            tile_text = ("" if tiles is None else f"tiles {100 * row['tile_median']:.2f}% / "
                         f"{100 * row['tile_p90']:.2f}%, ")
            print(f"{name}: {row['time_s']:.3f} s, {tile_text}L1 {100 * row['l1']:.2f}%",
                  file=sys.stderr, flush=True)
    if not rows:
        sys.exit("accuracy_suite: no configuration ran")
    with open(os.path.join(args.out, "results.json"), "w") as f:
        out = os.path.abspath(args.out)

        def shown_path(a):
            if not os.path.isabs(a):
                return a
            if a.startswith(out + os.sep):
                return os.path.join("OUT", os.path.relpath(a, out))
            return os.path.relpath(a, ROOT)

        shown = [shown_path(a) for a in fine_command[1:]]
        json.dump({"scene": "scenes/cornell-box.json",
                   "reference_image": os.path.relpath(os.path.abspath(args.reference_image), ROOT),
                   "fine_reference": "radiosity " + " ".join(shown), "no_images": args.no_images,
                   "rows": rows}, f, indent=1)
    write_outputs(args, rows)


def write_outputs(args, rows):
    """results.csv, the plots, the error maps and summary.md from the rows."""
    fields = ["name", "method", "backend", "flags", "device", "elements", "links", "iterations",
              "converged", "time_s", "device_s", "wall_s", "peak_mib", "tile_median", "tile_p90", "l1",
              "power_error"]
    with open(os.path.join(args.out, "results.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)

    groups = sorted({(r["method"], r["backend"]) for r in rows})
    plots = [("l1", "L1 error of B against the fine solution", "error_vs_time_l1.svg")]
    if not args.no_images:
        plots.insert(0, ("tile_median", "median tile error against the reference image",
                         "error_vs_time_tiles.svg"))
    for field, label, file in plots:
        plot = LogLogPlot(f"Cornell box: {label}", "time to solution (s)", label,
                          note="lines: mesh size or eps\ndots: one more knob")
        for i, (method, backend) in enumerate(groups):
            colour = COLOURS[i % len(COLOURS)]
            runs = [r for r in rows if (r["method"], r["backend"]) == (method, backend)]
            plot.add(f"{method} ({backend})",
                     [(r["time_s"], r[field]) for r in runs if r["primary"]], colour=colour)
            plot.add("", [(r["time_s"], r[field]) for r in runs if not r["primary"]],
                     joined=False, colour=colour)
        plot.add("Pareto front", pareto_front([(r["time_s"], r[field]) for r in rows]),
                 dashed=True, colour="black")
        with open(os.path.join(args.out, file), "w") as f:
            f.write(plot.svg())
    plot = LogLogPlot("Cornell box: time against elements (leaves)", "elements", "time (s)")
    exponents = {}
    for method, backend in groups:
        points = [(r["elements"], r["time_s"]) for r in rows
                  if (r["method"], r["backend"]) == (method, backend) and r["elements"]]
        exponents[f"{method} ({backend})"] = fitted_exponent(points)
        slope = exponents[f"{method} ({backend})"]
        plot.add(f"{method} ({backend})" + (f": n^{slope:.2f}" if slope is not None else ""), points)
    with open(os.path.join(args.out, "time_vs_elements.svg"), "w") as f:
        f.write(plot.svg())
    with open(os.path.join(args.out, "time_by_phase.svg"), "w") as f:
        f.write(phase_bars(rows, "l1" if args.no_images else "tile_median"))
    best_images = []
    for method, backend in ([] if args.no_images else groups):
        best = min((r for r in rows if (r["method"], r["backend"]) == (method, backend)),
                   key=lambda r: r["tile_median"])
        stem = os.path.join(args.out, best["name"])
        subprocess.run([os.path.join(args.build, "bench", "compare_images"), stem + ".exr",
                        args.reference_image, "--block", str(TILE), "--error-map",
                        stem + "-error.png"], check=True, stdout=subprocess.DEVNULL)
        best_images.append(f"- {method} ({backend}), {best['flags']}: {best['name']}.png, "
                           f"tile errors {best['name']}-error.png")

    summary = ["Time to reach each error (the least time among the sweep's runs that reach it):", "",
               reach_table(rows)]
    device_rows = [r for r in rows if r.get("device_s") is not None]
    if device_rows:
        summary += ["The same in the device's kernel time alone (OpenCL):", "",
                    reach_table(device_rows, "device_s")]
    summary += ["Fitted exponents of time against elements:", ""]
    summary += [f"- {k}: " + (f"{v:.2f}" if v is not None else "too few points")
                for k, v in exponents.items()]
    summary += ["", "Each method's most accurate image and its tile errors (red: brighter than the "
                "reference, blue: darker, full at 10%):", ""] + best_images
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("\n".join(summary) + "\n")
    print("\n".join(summary))


if __name__ == "__main__":
    main()
