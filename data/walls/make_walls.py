#!/usr/bin/env python3
"""Writes the wall meshes of data/walls as OBJ files (metres), each triangle facing the
particles' side: python3 make_walls.py [folder]; or one cylinder, open at the top:
python3 make_walls.py cylinder RADIUS HEIGHT FACETS FILE. The files are committed; this
script says how they were made and makes others like them."""
import math
import os
import sys


def ring(radius, z, n):
    return [(radius * math.cos(2 * math.pi * k / n), radius * math.sin(2 * math.pi * k / n), z) for k in range(n)]


class Mesh:
    def __init__(self):
        self.vertices, self.triangles = [], []

    def add(self, points):
        first = len(self.vertices)
        self.vertices += points
        return list(range(first, first + len(points)))

    def triangle(self, a, b, c, inward):
        """Triangle a, b, c, wound so that its normal n has n . inward(centroid) > 0."""
        p = [self.vertices[i] for i in (a, b, c)]
        u = [p[1][k] - p[0][k] for k in range(3)]
        v = [p[2][k] - p[0][k] for k in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        centre = [sum(q[k] for q in p) / 3 for k in range(3)]
        side = sum(n[k] * inward(centre)[k] for k in range(3))
        self.triangles.append((a, b, c) if side > 0 else (a, c, b))

    def band(self, lower, upper, inward):
        """The strip between two rings of equal length."""
        n = len(lower)
        for k in range(n):
            j = (k + 1) % n
            self.triangle(lower[k], lower[j], upper[j], inward)
            self.triangle(lower[k], upper[j], upper[k], inward)

    def write(self, path, comment):
        with open(path, "w") as f:
            f.write(f"# {comment}\n# {len(self.vertices)} vertices, {len(self.triangles)} triangles, metres\n")
            for x, y, z in self.vertices:
                f.write(f"v {x:.9g} {y:.9g} {z:.9g}\n")
            for a, b, c in self.triangles:
                f.write(f"f {a + 1} {b + 1} {c + 1}\n")


def towards_axis(p):
    return (-p[0], -p[1], 0.0)


def up_and_in(p):
    return (-p[0], -p[1], math.hypot(p[0], p[1]) + 1e-30)


def cylinder(radius, height, n):
    """A flat-bottomed cylinder, open at the top: the analytic [vessel] cut into facets."""
    m = Mesh()
    centre = m.add([(0.0, 0.0, 0.0)])[0]
    bottom = m.add(ring(radius, 0.0, n))
    top = m.add(ring(radius, height, n))
    for k in range(n):
        m.triangle(centre, bottom[k], bottom[(k + 1) % n], lambda p: (0.0, 0.0, 1.0))
    m.band(bottom, top, towards_axis)
    return m


def cone_vessel(radius, height, slope_deg, outlet, n):
    """A cylinder on a conical bottom falling at slope_deg toward the axis; with an outlet
    radius above zero, the cone ends in a round hole there (a hopper), else in its apex."""
    m = Mesh()
    rise = (radius - outlet) * math.tan(math.radians(slope_deg))
    if outlet > 0:
        low = m.add(ring(outlet, 0.0, n))
    brim = m.add(ring(radius, rise, n))
    top = m.add(ring(radius, height, n))
    if outlet > 0:
        m.band(low, brim, up_and_in)
    else:
        apex = m.add([(0.0, 0.0, 0.0)])[0]
        for k in range(n):
            m.triangle(apex, brim[k], brim[(k + 1) % n], up_and_in)
    m.band(brim, top, towards_axis)
    return m


def disc(radius, z, n):
    """A flat disc facing up: a lid, or a floor."""
    m = Mesh()
    centre = m.add([(0.0, 0.0, z)])[0]
    rim = m.add(ring(radius, z, n))
    for k in range(n):
        m.triangle(centre, rim[k], rim[(k + 1) % n], lambda p: (0.0, 0.0, 1.0))
    return m


def main():
    if len(sys.argv) == 6 and sys.argv[1] == "cylinder":  # cylinder RADIUS HEIGHT FACETS FILE
        radius, height, n = float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
        cylinder(radius, height, n).write(sys.argv[5], f"cylinder of radius {radius} m and height {height} m, "
                                                       f"{n} facets round, open top")
        return
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    for n in (64, 256):
        cylinder(0.02, 0.08, n).write(os.path.join(folder, f"cylinder_{n}.obj"),
                                      f"cylinder of radius 0.02 m and height 0.08 m, {n} facets round, open top")
    cone_vessel(0.03, 0.2, 30.0, 0.0, 64).write(
        os.path.join(folder, "cone_bottom.obj"), "vessel of radius 0.03 m on a cone falling at 30 degrees, open top")
    cone_vessel(0.03, 0.12, 50.0, 0.01, 64).write(
        os.path.join(folder, "hopper.obj"),
        "hopper of radius 0.03 m, its cone falling at 50 degrees to an outlet of radius 0.01 m at z = 0")
    disc(0.015, 0.0, 32).write(os.path.join(folder, "outlet_lid.obj"),
                               "disc of radius 0.015 m in z = 0 facing up: the hopper's outlet closed")


if __name__ == "__main__":
    main()
