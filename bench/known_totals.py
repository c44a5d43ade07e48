"""Closed scenes whose total power is known exactly, solved by every method and backend.

In a closed scene whose surfaces all have one reflectance rho, every unit of light is reflected
until absorbed: sum(A B) = sum(A E) / (1 - rho), whatever the geometry. bench/closed_rooms.py
and bench/hard_cases.py make such scenes; this module writes them and runs `radiosity` on each,
printing a Markdown table of the relative error of sum(A B), iterations and wall time.
"""
import argparse
import json
import os
import subprocess
import time


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def area(corners):
    """The area of a planar quad given counter-clockwise (a parallelogram, as all here are)."""
    n = cross(sub(corners[1], corners[0]), sub(corners[2], corners[0]))
    return dot(n, n) ** 0.5


def write_scene(path, rho, faces):
    """Writes OBJ + MTL of quads (corners, emits); returns the exact sum(A B) per channel
    (E = 1 where emitting)."""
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


def main(description, make_scenes, kind):
    """The command line of a script whose make_scenes(out) writes its scenes and returns their
    (name, rho, exact sum(A B)); `kind` names a scene in the table, its --KINDs option and the
    rows of --json."""
    parser = argparse.ArgumentParser(description=description.splitlines()[0])
    parser.add_argument("build")
    parser.add_argument("out")
    parser.add_argument("--backends", default="cpu,opencl")
    parser.add_argument("--methods", default="jacobi,gauss-seidel,progressive,hierarchical")
    parser.add_argument(f"--{kind}s", default="", help="comma-separated names (default: all)")
    parser.add_argument("--json")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    wanted = set(filter(None, getattr(args, kind + "s").split(",")))
    rows = []
    print(f"| {kind} | rho | method | backend | elements | iterations | converged | sum(A B) | "
          "exact | error | wall s |")
    print("|---|---:|---|---|---:|---:|---|---:|---:|---:|---:|")
    for name, rho, exact in make_scenes(args.out):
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
                with open(report) as f:
                    r = json.load(f)
                power = r["radiated_power"] / 3
                row = {kind: name, "rho": rho, "method": method, "backend": backend,
                       "elements": r["elements"], "iterations": r["iterations"],
                       "converged": r["converged"], "power": power, "exact": exact,
                       "error": power / exact - 1, "wall_s": wall, "exit_code": run.returncode}
                rows.append(row)
                print(f"| {name} | {rho} | {method} | {backend} | {r['elements']:,} | "
                      f"{r['iterations']:,} | {'yes' if r['converged'] else '**no**'} | "
                      f"{power:.6g} | {exact:.6g} | {100 * row['error']:+.3f}% | {wall:.2f} |",
                      flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows}, f, indent=1)
