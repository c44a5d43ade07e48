#!/usr/bin/env python3
"""Closed rooms whose total power is known exactly, solved by every method and backend.

In a closed room whose surfaces all have reflectance rho, every unit of light is reflected
until absorbed: sum(A B) = sum(A E) / (1 - rho), whatever the geometry. The rooms: the unit cube
with its floor emitting (rho 0.8, 0.99, 0.999); the same split into about 10,000 small
polygons; a floor with an emitter of area 1e-4 at its centre; and faces split so that their
vertices meet other faces' edges (T-junctions). Writes the scenes to OUT_DIR, runs
`radiosity` on each, and prints a Markdown table of the relative error of sum(A B), iterations
and wall time; --json writes the rows.

Usage: bench/closed_rooms.py BUILD_DIR OUT_DIR [--backends cpu,opencl] [--methods ...]
"""
import sys

from known_totals import main, write_scene

# The cube's faces as (origin, edge u, edge v), counter-clockwise about the inward normal.
FACES = {
    "floor": ((0, 0, 1), (1, 0, 0), (0, 0, -1)),
    "ceiling": ((0, 1, 0), (1, 0, 0), (0, 0, 1)),
    "back": ((0, 0, 0), (1, 0, 0), (0, 1, 0)),
    "front": ((0, 1, 1), (1, 0, 0), (0, -1, 0)),
    "left": ((0, 1, 0), (0, 0, 1), (0, -1, 0)),
    "right": ((1, 0, 0), (0, 0, 1), (0, 1, 0)),
}


def point(face, s, t):
    o, u, v = FACES[face]
    return tuple(o[k] + s * u[k] + t * v[k] for k in range(3))


def cells(cuts_s, cuts_t):
    """The rectangles of a grid over [0, 1]^2 by the given cut positions."""
    s = [0.0] + sorted(cuts_s) + [1.0]
    t = [0.0] + sorted(cuts_t) + [1.0]
    return [(s[i], s[i + 1], t[j], t[j + 1]) for i in range(len(s) - 1) for j in range(len(t) - 1)]


def write_room(path, rho, faces):
    """faces: face name -> list of (s0, s1, t0, t1, emits)."""
    quads = [([point(face, s, t) for s, t in ((s0, t0), (s1, t0), (s1, t1), (s0, t1))], emits)
             for face, rects in faces.items() for s0, s1, t0, t1, emits in rects]
    return write_scene(path, rho, quads)


def rooms(out):
    made = []
    whole = {f: [(0, 1, 0, 1, f == "floor")] for f in FACES}
    for rho in (0.8, 0.99, 0.999):
        name = f"cube-rho{rho}"
        made.append((name, rho, write_room(f"{out}/{name}.obj", rho, whole)))
    # About 10,000 polygons: 41 x 41 per face.
    grid = [k / 41 for k in range(1, 41)]
    many = {f: [(*c, f == "floor") for c in cells(grid, grid)] for f in FACES}
    made.append(("10086-polygons", 0.8, write_room(f"{out}/10086-polygons.obj", 0.8, many)))
    # A lamp of area 1e-4 at the floor's centre, the rest of the floor around it.
    lamp = [(*c, c == (0.495, 0.505, 0.495, 0.505)) for c in cells([0.495, 0.505], [0.495, 0.505])]
    tiny = dict(whole, floor=lamp)
    made.append(("lamp-1e-4", 0.8, write_room(f"{out}/lamp-1e-4.obj", 0.8, tiny)))
    # Vertices in the middle of other faces' edges: the floor in halves and the back wall in
    # thirds meet the whole front, left and right walls and the whole ceiling.
    tee = dict(whole, floor=[(0, 0.5, 0, 1, True), (0.5, 1, 0, 1, True)],
               back=[(0, 1, 0, 1 / 3, False), (0, 1, 1 / 3, 2 / 3, False), (0, 1, 2 / 3, 1, False)])
    made.append(("t-junctions", 0.8, write_room(f"{out}/t-junctions.obj", 0.8, tee)))
    return made


if __name__ == "__main__":
    sys.exit(main(__doc__, rooms, "room"))
