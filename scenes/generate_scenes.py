#!/usr/bin/env python3
"""Writes generated test scenes (OBJ + MTL + JSON) into a folder.

Usage:
  scenes/generate_scenes.py OUT office [--scale S]
  scenes/generate_scenes.py OUT building-floor [--rooms N]
  scenes/generate_scenes.py OUT wuson-room [--model PATH]

office          a furnished office (about 20,000 triangles at --scale 1: desks, chairs,
                keyboards, bookcases full of books, boxes, windows and a door, ceiling lights);
                --scale multiplies the workstations and the room around them
building-floor  --rooms offices (simpler furniture) on corridors with door openings, one
                closed floor of about 1,000,000 triangles at the default 128 rooms
wuson-room      a room with a ceiling light sized around an OBJ model (assimp's WusonOBJ by
                default), for scenes/wuson-lit.json, which lights the model in it

Units are metres, y is up. Every face is a triangle (a rectangle is two), wound counter-clockwise
about its lit side; faces that touch another surface (a leg's foot, a book's bottom) are left
out, since no light reaches them. The output depends only on the arguments: the random choices
(book sizes and colours, box places) come from a fixed seed.
"""
import argparse
import json
import math
import os
import random
import sys

SEED = 20261224
CEILING = 2.8          # room height
WALL = 0.12            # wall thickness
LIGHT_DROP = 0.01      # a light hangs this far below the ceiling, so the two do not share a plane

# name: (Kd, Ke, comment). Kd is the reflectance, Ke the emitted radiosity (as in scenes/*.mtl).
MATERIALS = {
    "wall": ((0.7, 0.7, 0.68), None, "painted plaster"),
    "ceiling": ((0.8, 0.8, 0.8), None, "ceiling tiles"),
    "floor": ((0.3, 0.28, 0.26), None, "carpet"),
    "wood": ((0.5, 0.38, 0.27), None, "desk tops, bookcases, doors"),
    "metal": ((0.55, 0.55, 0.56), None, "legs"),
    "fabric": ((0.12, 0.18, 0.35), None, "chair upholstery"),
    "plastic": ((0.08, 0.08, 0.08), None, "keyboards, monitors"),
    "keycap": ((0.2, 0.2, 0.21), None, "keys"),
    "screen": ((0.03, 0.03, 0.04), None, "a monitor's screen, switched off"),
    "glass": ((0.08, 0.1, 0.12), None, "a window at night: little comes back"),
    "cardboard": ((0.55, 0.42, 0.28), None, "archive boxes"),
    "book_red": ((0.45, 0.08, 0.07), None, "book covers"),
    "book_blue": ((0.08, 0.14, 0.4), None, ""),
    "book_green": ((0.1, 0.3, 0.12), None, ""),
    "book_cream": ((0.75, 0.7, 0.58), None, ""),
    "book_black": ((0.05, 0.05, 0.05), None, ""),
    "terracotta": ((0.6, 0.3, 0.2), None, "one coloured wall (wuson-room)"),
    # A 0.6 m x 0.6 m office panel gives about 3,600 lm: 10,000 lm/m^2 of exitance, warm white.
    "light": ((0.8, 0.8, 0.8), (10000.0, 9400.0, 8200.0), "ceiling light panels"),
}
BOOKS = ["book_red", "book_blue", "book_green", "book_cream", "book_black"]


class Mesh:
    """Triangles grouped by material, written as one OBJ."""

    def __init__(self):
        self.vertices = []
        self.faces = {}  # material -> [(i, j, k)], 1-based vertex indices

    def triangles(self):
        return sum(len(f) for f in self.faces.values())

    def polygon(self, material, corners, normal):
        """A planar convex polygon (corners in cyclic order), lit on the side of `normal`."""
        a, b, c = corners[0], corners[1], corners[2]
        winding = cross(sub(b, a), sub(c, a))
        if dot(winding, normal) < 0:
            corners = corners[::-1]
        base = len(self.vertices) + 1
        self.vertices.extend(corners)
        faces = self.faces.setdefault(material, [])
        for k in range(1, len(corners) - 1):
            faces.append((base, base + k, base + k + 1))

    def rect(self, material, axis, at, lo, hi, facing):
        """An axis-aligned rectangle in the plane coordinate[axis] = at, spanning lo to hi in the
        other two coordinates, lit towards +axis (facing = +1) or -axis (facing = -1)."""
        u, v = [k for k in range(3) if k != axis]
        corners = []
        for cu, cv in ((lo[u], lo[v]), (hi[u], lo[v]), (hi[u], hi[v]), (lo[u], hi[v])):
            p = [0.0, 0.0, 0.0]
            p[axis], p[u], p[v] = at, cu, cv
            corners.append(tuple(p))
        normal = [0.0, 0.0, 0.0]
        normal[axis] = facing
        self.polygon(material, corners, normal)

    def box(self, material, lo, hi, faces="xXyYzZ"):
        """A box seen from outside. `faces` names the sides to write: x is the side at lo[0]
        (facing -x), X the one at hi[0], and likewise y, Y, z, Z."""
        for axis, (low, high) in enumerate(("xX", "yY", "zZ")):
            if low in faces:
                self.rect(material, axis, lo[axis], lo, hi, -1)
            if high in faces:
                self.rect(material, axis, hi[axis], lo, hi, +1)

    def prism(self, material, centre, radius, y0, y1, sides):
        """The sides of a vertical regular prism (a leg): no caps, which touch floor and top."""
        cx, cz = centre
        ring = [(cx + radius * math.cos(2 * math.pi * k / sides),
                 cz + radius * math.sin(2 * math.pi * k / sides)) for k in range(sides)]
        for k in range(sides):
            (x0, z0), (x1, z1) = ring[k], ring[(k + 1) % sides]
            mid = ((x0 + x1) / 2 - cx, 0.0, (z0 + z1) / 2 - cz)
            self.polygon(material, [(x0, y0, z0), (x1, y0, z1), (x1, y1, z1), (x0, y1, z0)], mid)

    def write(self, folder, name):
        """Writes NAME.obj and NAME.mtl (the materials it uses) and returns the OBJ's path."""
        used = [m for m in MATERIALS if m in self.faces]
        with open(os.path.join(folder, name + ".mtl"), "w", newline="\n") as mtl:
            mtl.write(f"# {name}: written by scenes/generate_scenes.py. Kd: reflectance, "
                      "Ke: emitted radiosity.\n")
            for m in used:
                kd, ke, comment = MATERIALS[m]
                if comment:
                    mtl.write(f"\n# {comment}")
                mtl.write(f"\nnewmtl {m}\nKd {fmt(kd)}\nKe {fmt(ke or (0, 0, 0))}\n")
        path = os.path.join(folder, name + ".obj")
        with open(path, "w", newline="\n") as obj:
            obj.write(f"# {name}: written by scenes/generate_scenes.py (metres, y up), "
                      f"{self.triangles()} triangles.\nmtllib {name}.mtl\n")
            obj.writelines(f"v {fmt(p)}\n" for p in self.vertices)
            for m in used:
                obj.write(f"usemtl {m}\n")
                obj.writelines(f"f {i} {j} {k}\n" for i, j, k in self.faces[m])
        return path


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def fmt(values):
    """Numbers to 0.1 mm (finer than any gap the scenes leave), without trailing zeros."""
    words = []
    for v in values:
        word = f"{v:.4f}".rstrip("0").rstrip(".")
        words.append("0" if word == "-0" else word)
    return " ".join(words)


# --- walls and rooms --------------------------------------------------------------------------

class Opening:
    """A hole through a wall from `start` to `end` along it and from `bottom` to `top` in
    height: a doorway (bottom 0) or a window; `fill` (a material) closes it with a pane."""

    def __init__(self, start, end, bottom, top, fill=None):
        self.start, self.end, self.bottom, self.top, self.fill = start, end, bottom, top, fill


def wall(mesh, axis, start, end, side0, side1, sides, openings=(), breaks=()):
    """A full-height wall along x (axis 0) or z (axis 2) from `start` to `end`, its thickness
    from `side0` to `side1` across. `sides` names the faces written: "-" the one at side0
    (facing -across), "+" the one at side1; an outer wall shows only its inner face. Openings
    cut it into pieces whose reveals face into them; `breaks` cut it where nothing opens (one
    piece per room keeps each polygon inside one room)."""
    across = 2 - axis
    names = "xyz"
    along_low, along_high = names[axis], names[axis].upper()
    across_faces = ("-" in sides) * names[across] + ("+" in sides) * names[across].upper()

    def piece(a0, a1, y0, y1, faces):
        lo, hi = [0.0, y0, 0.0], [0.0, y1, 0.0]
        lo[axis], hi[axis], lo[across], hi[across] = a0, a1, side0, side1
        mesh.box("wall", lo, hi, faces)

    openings = sorted(openings, key=lambda o: o.start)
    # Solid stretches between openings; an end at an opening is a reveal, at a break hidden.
    cuts = sorted([(start, "")] + [(o.start, along_high) for o in openings] +
                  [(o.end, along_low) for o in openings] + [(b, "") for b in breaks] +
                  [(end, "")])
    inside_opening = 0
    for (a0, low_face), (a1, high_face) in zip(cuts, cuts[1:]):
        inside_opening += (low_face == along_high) - (low_face == along_low)
        if a1 > a0 and not inside_opening:
            piece(a0, a1, 0.0, CEILING, across_faces +
                  (low_face and along_low) + (high_face and along_high))
    for o in openings:
        if o.bottom > 0:
            piece(o.start, o.end, 0.0, o.bottom, across_faces + "Y")  # the sill
        else:  # the floor through a doorway
            lo, hi = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
            lo[axis], hi[axis], lo[across], hi[across] = o.start, o.end, side0, side1
            mesh.rect("floor", 1, 0.0, lo, hi, +1)
        piece(o.start, o.end, o.top, CEILING, across_faces + "y")  # the lintel
        if o.fill:
            # A one-sided wall has its pane at the outer side, so the whole reveal is inside.
            at = {"+": side0, "-": side1}.get(sides, (side0 + side1) / 2)
            lo, hi = [0.0, o.bottom, 0.0], [0.0, o.top, 0.0]
            lo[axis], hi[axis] = o.start, o.end
            for facing, side in ((-1, "-"), (+1, "+")):
                if side in sides:
                    mesh.rect(o.fill, across, at, lo, hi, facing)


def floor_and_ceiling(mesh, x0, z0, x1, z1):
    mesh.rect("floor", 1, 0.0, (x0, 0, z0), (x1, 0, z1), +1)
    mesh.rect("ceiling", 1, CEILING, (x0, 0, z0), (x1, 0, z1), -1)


def ceiling_light(mesh, cx, cz, width, depth):
    half = (width / 2, 0, depth / 2)
    mesh.rect("light", 1, CEILING - LIGHT_DROP, (cx - half[0], 0, cz - half[2]),
              (cx + half[0], 0, cz + half[2]), -1)


# --- furniture --------------------------------------------------------------------------------

DESK_HEIGHT = 0.75
CELL = (3.0, 2.5)      # a workstation's floor cell, x by z
SHELF_ZONE = 1.0       # the strip along the back wall that holds the bookcases
BOOKCASE = (0.9, 0.35)


def desk(mesh, cx, z0, detail):
    """A desk 1.6 m x 0.8 m, its front edge at z0, with a drawer pedestal on the right."""
    top = DESK_HEIGHT - 0.03
    mesh.box("wood", (cx - 0.8, top, z0), (cx + 0.8, DESK_HEIGHT, z0 + 0.8))
    for lx in (cx - 0.74, cx + 0.74):
        for lz in (z0 + 0.06, z0 + 0.74):
            mesh.prism("metal", (lx, lz), 0.025, 0.0, top, detail)
    px0, px1 = cx + 0.3, cx + 0.7
    mesh.box("wood", (px0, 0.0, z0 + 0.05), (px1, top, z0 + 0.65), "xXYzZ")
    for k in range(3):  # drawer fronts with their handles, on the pedestal's front
        y0 = 0.05 + k * 0.22
        mesh.box("wood", (px0 + 0.01, y0, z0 + 0.04), (px1 - 0.01, y0 + 0.2, z0 + 0.05), "xXyYz")
        mesh.box("metal", (px0 + 0.14, y0 + 0.15, z0 + 0.03), (px1 - 0.14, y0 + 0.17, z0 + 0.04),
                 "xXyYz")


def keyboard(mesh, cx, z0):
    """A keyboard on the desk: a base and a key per box (five rows of 15, a space bar)."""
    y = DESK_HEIGHT
    mesh.box("plastic", (cx - 0.22, y, z0), (cx + 0.22, y + 0.02, z0 + 0.15), "xXYzZ")
    pitch, key = 0.0275, 0.023
    left = cx - 7.5 * pitch
    for row in range(5):
        kz = z0 + 0.012 + row * 0.026
        columns = [(c, c + 1) for c in range(15)]
        if row == 0:  # the space bar takes seven keys' room
            columns = [(c, c + 1) for c in range(4)] + [(4, 11)] + [(c, c + 1) for c in range(11, 15)]
        for c0, c1 in columns:
            x0 = left + c0 * pitch + (pitch - key) / 2
            x1 = left + c1 * pitch - (pitch - key) / 2
            mesh.box("keycap", (x0, y + 0.02, kz), (x1, y + 0.03, kz + key), "xXYzZ")


def monitor(mesh, cx, z0):
    """A monitor at the back of the desk, its screen towards -z."""
    y = DESK_HEIGHT
    mesh.box("plastic", (cx - 0.12, y, z0), (cx + 0.12, y + 0.015, z0 + 0.18), "xXYzZ")
    mesh.box("plastic", (cx - 0.03, y + 0.015, z0 + 0.12), (cx + 0.03, y + 0.12, z0 + 0.15),
             "xXzZ")
    mesh.box("plastic", (cx - 0.3, y + 0.12, z0 + 0.09), (cx + 0.3, y + 0.47, z0 + 0.12))
    mesh.rect("screen", 2, z0 + 0.089, (cx - 0.28, y + 0.14, 0), (cx + 0.28, y + 0.45, 0), -1)


def chair(mesh, cx, cz, detail):
    """A chair facing +z: seat, back and four legs."""
    mesh.box("fabric", (cx - 0.23, 0.43, cz - 0.23), (cx + 0.23, 0.48, cz + 0.23))
    mesh.box("fabric", (cx - 0.23, 0.43, cz - 0.26), (cx + 0.23, 0.9, cz - 0.23))
    for lx in (cx - 0.2, cx + 0.2):
        for lz in (cz - 0.2, cz + 0.2):
            mesh.prism("metal", (lx, lz), 0.012, 0.0, 0.43, max(3, detail - 2))


def workstation(mesh, rng, x0, z0, detail):
    """Desk, pedestal, keyboard, monitor and chair in the cell whose corner is (x0, z0); the
    desk faces +z, its user sits on the -z side."""
    cx = x0 + CELL[0] / 2
    desk_front = z0 + 1.2
    desk(mesh, cx, desk_front, detail)
    keyboard(mesh, cx - 0.15 + rng.uniform(-0.05, 0.05), desk_front + 0.08)
    monitor(mesh, cx - 0.15, desk_front + 0.55)
    chair(mesh, cx - 0.15 + rng.uniform(-0.1, 0.1), desk_front - 0.3 + rng.uniform(-0.1, 0.05),
          detail)


def bookcase(mesh, rng, x0, z1, levels):
    """A bookcase against a wall at z = z1, open towards -z, `levels` boards of books and now
    and then an archive box."""
    width, depth = BOOKCASE
    side, board, spacing = 0.02, 0.02, 0.38
    height = levels * spacing + board
    z0 = z1 - depth
    for sx in (x0, x0 + width - side):
        mesh.box("wood", (sx, 0.0, z0), (sx + side, height, z1), "xXYz")
    mesh.rect("wood", 2, z1 - 0.01, (x0 + side, 0, 0), (x0 + width - side, height, 0), -1)
    inner0, inner1 = x0 + side, x0 + width - side
    for level in range(levels + 1):
        y0 = level * spacing
        mesh.box("wood", (inner0, y0, z0), (inner1, y0 + board, z1 - 0.01),
                 "yYz" if level else "Yz")
        if level == levels:
            break
        shelf_y, room = y0 + board, spacing - board - 0.02
        x = inner0 + 0.003
        while True:
            if rng.random() < 0.06:  # an archive box instead of books
                w, h, d, material = rng.uniform(0.25, 0.33), min(room, 0.26), 0.3, "cardboard"
            else:
                w, h, d = rng.uniform(0.02, 0.05), rng.uniform(0.17, room), rng.uniform(0.15, 0.25)
                material = rng.choice(BOOKS)
            if x + w > inner1 - 0.003:
                break
            back = z1 - 0.015
            mesh.box(material, (x, shelf_y, back - d), (x + w, shelf_y + h, back), "xXYzZ")
            x += w + 0.002


def furnish(mesh, rng, x0, z0, columns, rows, workstations, levels, detail):
    """Workstations in a columns x rows grid of cells from (x0, z0), bookcases along the back
    (the far z side) and a ceiling light over every cell."""
    for k in range(workstations):
        workstation(mesh, rng, x0 + (k % columns) * CELL[0], z0 + (k // columns) * CELL[1], detail)
    width = columns * CELL[0]
    back = z0 + rows * CELL[1] + SHELF_ZONE
    count = int((width - 0.4) / BOOKCASE[0])
    first = x0 + (width - count * BOOKCASE[0]) / 2
    for k in range(count):
        bookcase(mesh, rng, first + k * BOOKCASE[0], back, levels)
    for k in range(columns * rows):
        ceiling_light(mesh, x0 + (k % columns + 0.5) * CELL[0], z0 + (k // columns + 0.6) * CELL[1],
                      1.2, 0.3)


def room_size(columns, rows):
    return columns * CELL[0], rows * CELL[1] + SHELF_ZONE


# --- scenes -----------------------------------------------------------------------------------

def office(scale):
    """One closed office: windows on the -x wall, a closed door in the -z wall."""
    workstations = max(1, round(10 * scale))
    columns = math.ceil(math.sqrt(workstations))
    rows = math.ceil(workstations / columns)
    width, depth = room_size(columns, rows)
    mesh = Mesh()
    floor_and_ceiling(mesh, 0.0, 0.0, width, depth)
    windows = [Opening(z - 0.6, z + 0.6, 0.9, 2.2, "glass")
               for z in (CELL[1] * (r + 0.5) for r in range(rows))]
    wall(mesh, 2, 0.0, depth, -WALL, 0.0, "+", windows)
    wall(mesh, 2, 0.0, depth, width, width + WALL, "-")
    wall(mesh, 0, 0.0, width, -WALL, 0.0, "+", [Opening(width - 1.4, width - 0.5, 0.0, 2.1, "wood")])
    wall(mesh, 0, 0.0, width, depth, depth + WALL, "-")
    furnish(mesh, random.Random(SEED), 0.0, 0.0, columns, rows, workstations, 5, 8)
    camera = {"eye": [width - 0.4, 1.7, 0.3], "target": [width * 0.3, 1.0, depth * 0.75],
              "up": [0, 1, 0], "fov_deg": 70}
    return mesh, camera


def building_floor(rooms):
    """`rooms` offices in bands of two rows with a corridor between them; each room has a
    doorway onto its corridor and high windows where it meets the outside. Slots of the last band
    beyond `rooms` are empty lit rooms."""
    bands = max(1, round(math.sqrt(rooms) / 2))
    columns = math.ceil(rooms / (2 * bands))
    cols, rows = 2, 2               # each room: 2 x 2 workstation cells
    room_w, room_d = room_size(cols, rows)
    corridor = 2.0
    pitch = room_w + WALL
    length = columns * pitch        # the inner face of the far outer wall
    # Strips along z: (kind, z0, z1) of the inner space, walls of WALL between them.
    strips, z = [], WALL
    for band in range(bands):
        for kind, size in (("room", room_d), ("corridor", corridor), ("room", room_d)):
            strips.append((kind, z, z + size))
            z += size + WALL
    depth = z - WALL
    mesh = Mesh()
    rng = random.Random(SEED)
    breaks = [WALL + c * pitch - WALL / 2 for c in range(1, columns)]
    column_x = [WALL + c * pitch for c in range(columns)]
    slot = 0
    for index, (kind, z0, z1) in enumerate(strips):
        flipped = index % 3 == 0
        for x in column_x:
            if kind == "corridor":  # no walls across it: its floor reaches the next column
                floor_and_ceiling(mesh, x, z0, min(x + pitch, length), z1)
                ceiling_light(mesh, x + room_w / 2, (z0 + z1) / 2, 0.6, 0.6)
                continue
            floor_and_ceiling(mesh, x, z0, x + room_w, z1)
            if slot < rooms:
                # Rooms before the corridor face it with their back: mirror their furniture.
                room = Mesh()
                furnish(room, rng, 0.0, 0.0, cols, rows, cols * rows, 4, 6)
                place(mesh, room, x, z0, room_d, flipped)
            else:
                ceiling_light(mesh, x + room_w / 2, (z0 + z1) / 2, 1.2, 0.3)
            slot += 1
        if kind == "room":  # the walls between the rooms of this strip
            for x in column_x[1:]:
                wall(mesh, 2, z0, z1, x - WALL, x, "-+")
    wall(mesh, 2, WALL, depth, 0.0, WALL, "+")
    wall(mesh, 2, WALL, depth, length, length + WALL, "-")
    # The walls along x: outer ones with windows (high, over the bookcases), those beside a
    # corridor with doorways.
    def windows():
        return [Opening(x + 0.8, x + room_w - 0.8, 1.7, 2.4, "glass") for x in column_x]

    def doorways():
        return [Opening(x + 0.4, x + 1.3, 0.0, 2.1) for x in column_x]

    wall(mesh, 0, WALL, length, 0.0, WALL, "+", windows(), breaks)
    wall(mesh, 0, WALL, length, depth, depth + WALL, "-", windows(), breaks)
    for (kind0, _, end0), (kind1, _, _) in zip(strips, strips[1:]):
        doors = doorways() if "corridor" in (kind0, kind1) else []
        wall(mesh, 0, WALL, length, end0, end0 + WALL, "-+", doors, [] if doors else breaks)
    corridor_z = (strips[1][1] + strips[1][2]) / 2
    camera = {"eye": [WALL + 0.3, 1.6, corridor_z], "target": [length, 1.2, corridor_z],
              "up": [0, 1, 0], "fov_deg": 60}
    return mesh, camera


def place(mesh, part, x, z0, depth, flipped):
    """Copies `part` (furnished from the origin) into `mesh` at (x, z0), mirrored in z across
    the room's depth where `flipped`, so its bookcases stand at the z0 wall."""
    for material, faces in part.faces.items():
        for face in faces:
            corners = [part.vertices[i - 1] for i in face]
            corners = [(px + x, py, (depth - pz if flipped else pz) + z0) for px, py, pz in corners]
            normal = cross(sub(part.vertices[face[1] - 1], part.vertices[face[0] - 1]),
                           sub(part.vertices[face[2] - 1], part.vertices[face[0] - 1]))
            if flipped:
                normal = (normal[0], normal[1], -normal[2])
            mesh.polygon(material, corners, normal)


def wuson_room(model):
    """A closed room around the OBJ `model` (standing on its lowest point), a light panel in the
    ceiling and one terracotta wall, so the model is lit by light that interreflects."""
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    with open(model) as f:
        for line in f:
            words = line.split()
            if words[:1] == ["v"]:
                p = [float(w) for w in words[1:4]]
                lo, hi = [min(a, b) for a, b in zip(lo, p)], [max(a, b) for a, b in zip(hi, p)]
    size = max(h - l for l, h in zip(lo, hi))
    x0, x1 = lo[0] - size, hi[0] + size
    z0, z1 = lo[2] - size, hi[2] + size
    y0, y1 = lo[1], lo[1] + 2 * (hi[1] - lo[1])
    mesh = Mesh()
    mesh.rect("floor", 1, y0, (x0, 0, z0), (x1, 0, z1), +1)
    mesh.rect("ceiling", 1, y1, (x0, 0, z0), (x1, 0, z1), -1)
    mesh.rect("terracotta", 0, x0, (0, y0, z0), (0, y1, z1), +1)
    mesh.rect("wall", 0, x1, (0, y0, z0), (0, y1, z1), -1)
    mesh.rect("wall", 2, z0, (x0, y0, 0), (x1, y1, 0), +1)
    mesh.rect("wall", 2, z1, (x0, y0, 0), (x1, y1, 0), -1)
    cx, cz, light = (x0 + x1) / 2, (z0 + z1) / 2, size / 4
    mesh.rect("light", 1, y1 - LIGHT_DROP * size, (cx - light, 0, cz - light),
              (cx + light, 0, cz + light), -1)
    centre = [(l + h) / 2 for l, h in zip(lo, hi)]
    camera = {"eye": [x1 - 0.1 * size, y1 - 0.3 * size, z0 + 0.1 * size], "target": centre,
              "up": [0, 1, 0], "fov_deg": 60}
    return mesh, camera


def write_json(path, geometry, camera):
    camera = {key: [round(v, 4) for v in value] if isinstance(value, list) else value
              for key, value in camera.items()}
    with open(path, "w", newline="\n") as f:
        f.write("{\n")
        f.write(f'  "geometry": {json.dumps(geometry)},\n')
        f.write(f'  "camera": {json.dumps(camera, separators=(", ", ": "))},\n')
        f.write('  "image": {"width": 512, "height": 512}\n')
        f.write("}\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__[__doc__.index("office "):])
    parser.add_argument("out", help="folder to write into (made if missing)")
    parser.add_argument("scene", nargs="+", choices=["office", "building-floor", "wuson-room"])
    parser.add_argument("--scale", type=float, default=1.0,
                        help="office: workstations = 10 x this (default 1)")
    parser.add_argument("--rooms", type=int, default=128,
                        help="building-floor: furnished rooms (default 128)")
    parser.add_argument("--model", default="/usr/share/assimp/models/OBJ/WusonOBJ.obj",
                        help="wuson-room: the model the room is sized to and its JSON lights")
    args = parser.parse_args()
    if not args.scale > 0 or args.rooms < 1:
        parser.error("--scale must be positive and --rooms at least 1")
    os.makedirs(args.out, exist_ok=True)
    for scene in args.scene:
        if scene == "office":
            mesh, camera = office(args.scale)
            geometry = "office.obj"
        elif scene == "building-floor":
            mesh, camera = building_floor(args.rooms)
            geometry = "building-floor.obj"
        else:
            mesh, camera = wuson_room(args.model)
            geometry = [os.path.abspath(args.model), "wuson-room.obj"]
        name = geometry if isinstance(geometry, str) else geometry[-1]
        mesh.write(args.out, name[:-4])
        json_name = {"wuson-room": "wuson-lit"}.get(scene, scene) + ".json"
        write_json(os.path.join(args.out, json_name), geometry, camera)
        print(f"{os.path.join(args.out, json_name)}: {mesh.triangles()} triangles")


if __name__ == "__main__":
    sys.exit(main())
