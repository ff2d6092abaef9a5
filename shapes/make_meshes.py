#!/usr/bin/env python3
"""Writes the example meshes of this folder (coordinates in metres).

    grain.obj  a random-looking convex grain about 1 mm across (OBJ)
    chip.stl   a flat, elongated convex chip about 18 x 8.5 x 2 mm (binary STL)
    ell.obj    a non-convex L-shaped block, 4 x 4 x 2 mm (OBJ), for showing how a
               non-convex mesh is replaced by its convex hull

Run it from anywhere with python3 (standard library only); it writes next to itself.
The random shapes use fixed seeds, so the files come out the same every time.
"""

import math
import os
import random
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

# Coordinates are rounded to this many metres before the hull is taken, so that the
# hull is exact for the numbers that are written (10 nm is far below any grain feature,
# and above the precision of the single-precision floats in STL).
GRID = 1e-8


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a):
    return math.sqrt(dot(a, a))


def hull_triangles(points, margin):
    """Convex hull faces of points in general position, by testing every triple: a
    triple is a face when all other points lie strictly on one side of its plane. Each
    face is returned counter-clockwise seen from outside. Fails if some point lies within
    `margin` (m) of a face plane it is not on, since then the hull would depend on
    rounding (and the shape would have a nearly flat edge)."""
    n = len(points)
    faces = []
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(j + 1, n):
                normal = cross(sub(points[j], points[i]), sub(points[k], points[i]))
                length = norm(normal)
                if length == 0.0:
                    continue
                unit = (normal[0] / length, normal[1] / length, normal[2] / length)
                dists = [dot(sub(points[m], points[i]), unit)
                         for m in range(n) if m not in (i, j, k)]
                if all(d < 0.0 for d in dists):
                    face = (i, j, k)
                elif all(d > 0.0 for d in dists):
                    face = (i, k, j)
                else:
                    continue
                closest = min(abs(d) for d in dists)
                if closest < margin:
                    raise ValueError("a point lies %.3g m from a face plane" % closest)
                faces.append(face)
    return faces


def used_only(points, faces):
    """Drops the points that are inside the hull and renumbers the faces."""
    order = sorted({v for f in faces for v in f})
    index = {old: new for new, old in enumerate(order)}
    return [points[v] for v in order], [tuple(index[v] for v in f) for f in faces]


def random_convex(seed, count, semi_axes, roughness):
    """Points in random directions on an ellipsoid with the given semi-axes (m), each
    pulled inward by up to `roughness` of its radius, and their convex hull."""
    rng = random.Random(seed)
    points = []
    for _ in range(count):
        d = [rng.gauss(0.0, 1.0) for _ in range(3)]
        length = norm(d)
        r = 1.0 - roughness * rng.random()
        points.append(tuple(round(r * semi_axes[c] * d[c] / length / GRID) * GRID
                            for c in range(3)))
    # 1e-4 of the size is hundreds of rounding steps, yet rarely hit by chance.
    margin = 1e-4 * min(semi_axes)
    return used_only(points, hull_triangles(points, margin))


def write_obj(path, comment, points, faces):
    with open(path, "w", encoding="ascii", newline="\n") as out:
        for line in comment:
            out.write("# %s\n" % line)
        for p in points:
            out.write("v %.8f %.8f %.8f\n" % p)
        for f in faces:
            out.write("f %s\n" % " ".join(str(v + 1) for v in f))


def write_binary_stl(path, header, points, faces):
    # The header must not start with "solid", which would mark an ASCII STL.
    assert not header.startswith("solid")
    with open(path, "wb") as out:
        out.write(header.encode("ascii")[:80].ljust(80, b" "))
        out.write(struct.pack("<I", len(faces)))
        for f in faces:
            a, b, c = (points[v] for v in f)
            normal = cross(sub(b, a), sub(c, a))
            length = norm(normal)
            normal = tuple(x / length for x in normal)
            out.write(struct.pack("<12fH", *normal, *a, *b, *c, 0))


def volume(points, faces):
    return sum(dot(points[a], cross(points[b], points[c])) for a, b, c in faces) / 6.0


def l_shape(cell, thickness):
    """Three squares of side `cell` in an L, extruded by `thickness`; faces as quads,
    counter-clockwise from outside, sharing the mid-edge points so the mesh is closed."""
    outline = [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2), (0, 1)]
    points = [(x * cell, y * cell, z * thickness) for z in (0, 1) for x, y in outline]
    top = len(outline)
    faces = []
    for a, b, c, d in ((0, 1, 4, 7), (1, 2, 3, 4), (7, 4, 5, 6)):
        faces.append((top + a, top + b, top + c, top + d))
        faces.append((d, c, b, a))
    for k in range(len(outline)):
        n = (k + 1) % len(outline)
        faces.append((k, n, top + n, top + k))
    return points, faces


def main():
    grain_points, grain_faces = random_convex(7, 20, (0.0005, 0.00042, 0.00036), 0.15)
    write_obj(os.path.join(HERE, "grain.obj"),
              ["A random-looking convex grain, about 1 mm across; coordinates in metres.",
               "Made by make_meshes.py (seed 7); %d vertices, volume %.4g m^3."
               % (len(grain_points), volume(grain_points, grain_faces))],
              grain_points, grain_faces)

    chip_points, chip_faces = random_convex(3, 28, (0.010, 0.0045, 0.0012), 0.1)
    write_binary_stl(os.path.join(HERE, "chip.stl"),
                     "chip: flat elongated convex polyhedron, metres, from make_meshes.py",
                     chip_points, chip_faces)

    ell_points, ell_faces = l_shape(0.002, 0.002)
    write_obj(os.path.join(HERE, "ell.obj"),
              ["An L-shaped block of three 2 mm squares, 2 mm thick; coordinates in metres.",
               "Not convex: its convex hull has 7/6 of its volume.",
               "Made by make_meshes.py."],
              ell_points, ell_faces)


if __name__ == "__main__":
    main()
