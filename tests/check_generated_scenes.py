#!/usr/bin/env python3
"""Runs scenes/generate_scenes.py at small sizes and checks what it writes.

Usage: tests/check_generated_scenes.py BUILD_DIR OUT_DIR

The same arguments must give the same bytes; the triangles must grow with --scale and --rooms
as the generator says (a furnished room or workstation adds about the same every time); each
OBJ's header must give its own triangle count; and the smallest office, and the Wuson room where
Debian's assimp-testmodels is installed, must load through `radiosity` without a warning (but
the model's own lack of materials) and converge in a coarse hierarchical solve.
"""
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
GENERATOR = os.path.join(os.path.dirname(HERE), "scenes", "generate_scenes.py")
WUSON = "/usr/share/assimp/models/OBJ/WusonOBJ.obj"


def fail(message):
    sys.exit(f"check_generated_scenes: {message}")


def generate(out, *args):
    subprocess.run([sys.executable, GENERATOR, out, *args], check=True, stdout=subprocess.DEVNULL)


def triangles(obj_path):
    """The faces of an OBJ, checked to be triangles and to match the count in its header."""
    count, header = 0, None
    with open(obj_path) as f:
        for line in f:
            if line.startswith("f "):
                if len(line.split()) != 4:
                    fail(f"{obj_path}: a face that is not a triangle: {line.strip()}")
                count += 1
            elif header is None and line.startswith("#"):
                header = line
    if f"{count} triangles" not in header:
        fail(f"{obj_path}: {count} triangles, but its header says: {header.strip()}")
    return count


def folder_bytes(folder):
    return {name: open(os.path.join(folder, name), "rb").read() for name in os.listdir(folder)}


def check_grows_by_the_unit(what, counts):
    """counts: {units: triangles}; each step must add about the same triangles per unit."""
    units = sorted(counts)
    steps = [(counts[b] - counts[a]) / (b - a) for a, b in zip(units, units[1:])]
    if not all(s > 0 for s in steps) or max(steps) > 1.3 * min(steps):
        fail(f"{what}: triangles {counts} do not grow by about the same per unit ({steps})")


def solve(build, scene, out, flags, allowed_warning=None):
    """A solve through the program; it must converge and warn of nothing but `allowed_warning`."""
    report = os.path.join(out, os.path.basename(scene) + ".report.json")
    run = subprocess.run([os.path.join(build, "radiosity"), scene, "--quiet", "--report", report,
                          *flags], capture_output=True, text=True)
    warnings = [line for line in run.stderr.splitlines() if line.startswith("warning:")]
    if run.returncode != 0 or any(not allowed_warning or allowed_warning not in w for w in warnings):
        fail(f"{scene}: exit code {run.returncode}: {run.stderr.strip()}")
    with open(report) as f:
        result = json.load(f)
    if not result["converged"] or not result["radiated_power"] > 0:
        fail(f"{scene}: not converged or dark: {result}")
    return result


def main():
    build, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)

    generate(os.path.join(out, "a"), "office", "--scale", "0.1")
    generate(os.path.join(out, "b"), "office", "--scale", "0.1")
    if folder_bytes(os.path.join(out, "a")) != folder_bytes(os.path.join(out, "b")):
        fail("two runs with the same arguments wrote different files")

    # 2, 4 and 6 workstations fill a 2 x 1, 2 x 2 and 3 x 2 grid of cells.
    office = {}
    for workstations in (2, 4, 6):
        folder = os.path.join(out, f"office-{workstations}")
        generate(folder, "office", "--scale", str(workstations / 10))
        office[workstations] = triangles(os.path.join(folder, "office.obj"))
    if not office[2] < office[4] < office[6]:
        fail(f"office triangles do not grow with --scale: {office}")

    # 2, 4 and 6 rooms: one band of rooms either side of one corridor, no empty slot.
    rooms = {}
    for count in (2, 4, 6):
        folder = os.path.join(out, f"building-{count}")
        generate(folder, "building-floor", "--rooms", str(count))
        rooms[count] = triangles(os.path.join(folder, "building-floor.obj"))
    check_grows_by_the_unit("building-floor --rooms", rooms)

    quick = ["--method", "hierarchical", "--eps", "1e-2", "--visibility-rays", "4"]
    smallest = solve(build, os.path.join(out, "a", "office.json"), out, quick)
    if smallest["surfaces"] != triangles(os.path.join(out, "a", "office.obj")):
        fail(f"the office has {smallest['surfaces']} surfaces in the report")

    if os.path.exists(WUSON):
        folder = os.path.join(out, "wuson")
        generate(folder, "wuson-room", "--model", WUSON)
        # The model has no materials: its faces are the loader's default grey, with a warning.
        solve(build, os.path.join(folder, "wuson-lit.json"), out, quick, "without a material")
    print(f"check_generated_scenes: office {office}, building-floor {rooms}: ok")


if __name__ == "__main__":
    main()
