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
import sys

from known_totals import cross, dot, main, sub, write_scene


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


if __name__ == "__main__":
    sys.exit(main(__doc__, scenes, "scene"))
