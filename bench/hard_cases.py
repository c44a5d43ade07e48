#!/usr/bin/env python3
"""Hard closed scenes whose total power is known exactly, solved by every method and backend.

Every scene is a closed box whose surfaces (the box and what stands in it, both sides of a
plate) all have one reflectance rho, so all light is reflected until absorbed:
sum(A B) = sum(A E) / (1 - rho) whatever the geometry. The scenes are the hard ones of the
numerics: a flat slab room (1 x 3 x 0.2, rho 0.95) and a long corridor (1000 x 1 x 1, one end
emitting), and in the unit cube a two-sided lamp, a two-sided shelf, a fin standing on the floor
and a plate 1e-6 above the floor (near contact). Writes the scenes to OUT_DIR, runs `radiosity`
on each and prints a Markdown table of the relative error of sum(A B); --json writes the rows.

Usage: bench/hard_cases.py BUILD_DIR OUT_DIR [--backends cpu,opencl] [--methods ...] [--scenes ...]
"""
import argparse
import json
import os
import subprocess
import sys
import time


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def quad(corners, normal):
    """The four corners ordered counter-clockwise about `normal`."""
    n = cross(sub(corners[1], corners[0]), sub(corners[2], corners[0]))
    return list(corners) if dot(n, normal) > 0 else list(reversed(corners))


def box(lx, ly, lz, emitting):
    """The six faces of [0, lx] x [0, ly] x [0, lz] facing inwards, as (corners, emits)."""
    faces = {
        "floor": ([(0, 0, 0), (lx, 0, 0), (lx, 0, lz), (0, 0, lz)], (0, 1, 0)),
        "ceiling": ([(0, ly, 0), (lx, ly, 0), (lx, ly, lz), (0, ly, lz)], (0, -1, 0)),
        "back": ([(0, 0, 0), (lx, 0, 0), (lx, ly, 0), (0, ly, 0)], (0, 0, 1)),
        "front": ([(0, 0, lz), (lx, 0, lz), (lx, ly, lz), (0, ly, lz)], (0, 0, -1)),
        "left": ([(0, 0, 0), (0, ly, 0), (0, ly, lz), (0, 0, lz)], (1, 0, 0)),
        "right": ([(lx, 0, 0), (lx, ly, 0), (lx, ly, lz), (lx, 0, lz)], (-1, 0, 0)),
    }
    return [(quad(c, n), name == emitting) for name, (c, n) in faces.items()]


def two_sided(corners, normal, emits=False):
    """A plate: the same corners facing both ways."""
    back = tuple(-x for x in normal)
    return [(quad(corners, normal), emits), (quad(corners, back), emits)]


def area(corners):
    n = cross(sub(corners[1], corners[0]), sub(corners[2], corners[0]))
    return dot(n, n) ** 0.5


def write_scene(path, rho, faces):
    """Writes OBJ + MTL; returns the exact sum(A B) per channel (E = 1 where emitting)."""
    base = os.path.splitext(path)[0]
    with open(base + ".mtl", "w") as mtl:
        mtl.write(f"newmtl wall\nKd {rho} {rho} {rho}\n")
        mtl.write(f"newmtl lamp\nKd {rho} {rho} {rho}\nKe 1 1 1\n")
    lines = [f"mtllib {os.path.basename(base)}.mtl"]
    emitted = 0.0
    for k, (corners, emits) in enumerate(faces):
        lines.append("usemtl " + ("lamp" if emits else "wall"))
        lines += ["v %.17g %.17g %.17g" % c for c in corners]
        lines.append("f " + " ".join(str(4 * k + i) for i in range(1, 5)))
        emitted += area(corners) if emits else 0.0
    with open(path, "w") as obj:
        obj.write("\n".join(lines) + "\n")
    return emitted / (1.0 - rho)


def square(y, low, high):
    return [(low, y, low), (high, y, low), (high, y, high), (low, y, high)]


def scenes(out):
    cube = box(1, 1, 1, "floor")
    dark_cube = box(1, 1, 1, None)
    fin = [(0.5, 0, 0.25), (0.5, 0, 0.75), (0.5, 0.5, 0.75), (0.5, 0.5, 0.25)]
    made = [
        ("slab-1x3x0.2", 0.95, box(1, 0.2, 3, "floor")),
        ("corridor-1000", 0.8, box(1000, 1, 1, "left")),
        ("two-sided-lamp", 0.8, dark_cube + two_sided(square(0.5, 0.4, 0.6), (0, 1, 0), True)),
        ("shelf", 0.8, cube + two_sided(square(0.5, 0.25, 0.75), (0, 1, 0))),
        ("fin", 0.8, cube + two_sided(fin, (1, 0, 0))),
        ("plate-1e-6-above-floor", 0.8, cube + two_sided(square(1e-6, 0.25, 0.75), (0, 1, 0))),
    ]
    return [(name, rho, write_scene(f"{out}/{name}.obj", rho, faces)) for name, rho, faces in made]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build")
    parser.add_argument("out")
    parser.add_argument("--backends", default="cpu,opencl")
    parser.add_argument("--methods", default="jacobi,gauss-seidel,progressive,hierarchical")
    parser.add_argument("--scenes", default="", help="comma-separated names (default: all)")
    parser.add_argument("--json")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    wanted = set(filter(None, args.scenes.split(",")))
    rows = []
    print("| scene | rho | method | backend | elements | iterations | converged | sum(A B) | exact | error | wall s |")
    print("|---|---:|---|---|---:|---:|---|---:|---:|---:|---:|")
    for name, rho, exact in scenes(args.out):
        if wanted and name not in wanted:
            continue
        for method in args.methods.split(","):
            for backend in args.backends.split(","):
                if backend == "opencl" and method == "gauss-seidel":
                    continue
                report = f"{args.out}/{name}-{method}-{backend}.json"
                start = time.monotonic()
                run = subprocess.run([f"{args.build}/radiosity", f"{args.out}/{name}.obj", "--method",
                                      method, "--backend", backend, "--quiet", "--report", report],
                                     capture_output=True, text=True)
                wall = time.monotonic() - start
                if run.returncode not in (0, 3):
                    print(f"| {name} | {rho} | {method} | {backend} | exit {run.returncode}: "
                          f"{run.stderr.strip()[:120]} |", flush=True)
                    continue
                r = json.load(open(report))
                power = r["radiated_power"] / 3
                row = {"scene": name, "rho": rho, "method": method, "backend": backend,
                       "elements": r["elements"], "iterations": r["iterations"],
                       "converged": r["converged"], "power": power, "exact": exact,
                       "error": power / exact - 1, "wall_s": wall, "exit_code": run.returncode}
                rows.append(row)
                print(f"| {name} | {rho} | {method} | {backend} | {r['elements']:,} | "
                      f"{r['iterations']:,} | {'yes' if r['converged'] else '**no**'} | "
                      f"{power:.6g} | {exact:.6g} | {100 * row['error']:+.2f}% | {wall:.2f} |",
                      flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows}, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
