#!/usr/bin/env python3
"""Writes fish.obj: a closed, outward-oriented triangle mesh of a streamlined fish/dolphin-like
body, 0.3 m long along x (nose at x = +0.15, tail at x = -0.15), centred on the origin, z up.

The body is lofted from elliptical cross-sections along x. The half-height c(x) and half-width
b(x) follow a blunt-nosed, tapering profile (a NACA-00xx-like thickness law), so the body is
taller than wide, as a dolphin's is. The nose and tail are single pole vertices, so the surface
is closed; triangles are counter-clockwise seen from outside (checked: signed volume > 0).

Plain Python 3, no dependencies:  python3 generate_fish.py  (writes next to this script).
"""
import math
import os

LENGTH = 0.30        # m, along x
MAX_HALF_HEIGHT = 0.040  # m, along z
MAX_HALF_WIDTH = 0.028   # m, along y
STATIONS = 40        # cross-sections between the poles
SEGMENTS = 24        # vertices per cross-section


def thickness(s):
    """Half-thickness law, s in [0, 1] from nose to tail, max 1 near s = 0.3 (NACA 00xx)."""
    t = (0.2969 * math.sqrt(s) - 0.1260 * s - 0.3516 * s ** 2 + 0.2843 * s ** 3 - 0.1036 * s ** 4)
    return max(t, 0.0) / 0.1


def build():
    vertices = [(LENGTH / 2, 0.0, 0.0)]  # nose pole
    rings = []
    for i in range(1, STATIONS + 1):
        s = i / (STATIONS + 1)
        # cosine spacing: finer near the round nose and the thin tail
        s = 0.5 * (1 - math.cos(math.pi * s))
        x = LENGTH / 2 - s * LENGTH
        f = thickness(s)
        b, c = MAX_HALF_WIDTH * f, MAX_HALF_HEIGHT * f
        ring = []
        for k in range(SEGMENTS):
            phi = 2 * math.pi * k / SEGMENTS
            ring.append(len(vertices))
            vertices.append((x, b * math.cos(phi), c * math.sin(phi)))
        rings.append(ring)
    tail = len(vertices)
    vertices.append((-LENGTH / 2, 0.0, 0.0))  # tail pole

    triangles = []
    n = SEGMENTS
    # Rings go from +x to -x and phi turns from +y to +z, so (ring i, k) -> (ring i+1, k) ->
    # (ring i, k+1) is counter-clockwise seen from outside (checked in main: volume > 0).
    for k in range(n):
        triangles.append((0, rings[0][k], rings[0][(k + 1) % n]))
    for a, b in zip(rings, rings[1:]):
        for k in range(n):
            k1 = (k + 1) % n
            triangles.append((a[k], b[k], a[k1]))
            triangles.append((a[k1], b[k], b[k1]))
    for k in range(n):
        triangles.append((tail, rings[-1][(k + 1) % n], rings[-1][k]))
    return vertices, triangles


def signed_volume(vertices, triangles):
    v = 0.0
    for i, j, k in triangles:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = vertices[i], vertices[j], vertices[k]
        v += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
    return v / 6.0


def mass_properties(vertices, triangles, density):
    """Mass, centre of mass and inertia about it (3x3 rows) of the solid, by signed tetrahedra."""
    vol = 0.0
    first = [0.0] * 3
    second = [[0.0] * 3 for _ in range(3)]
    for t in triangles:
        a, b, c = (vertices[i] for i in t)
        det = (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
               + a[2] * (b[0] * c[1] - b[1] * c[0]))
        v = det / 6.0
        vol += v
        s = [a[i] + b[i] + c[i] for i in range(3)]
        for i in range(3):
            first[i] += v * s[i] / 4.0
            for j in range(3):
                # covariance of a tetrahedron with one vertex at the origin
                second[i][j] += v / 20.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j])
    m = density * vol
    com = [f / vol for f in first]
    cov = [[density * (second[i][j] - vol * com[i] * com[j]) for j in range(3)] for i in range(3)]
    tr = cov[0][0] + cov[1][1] + cov[2][2]
    inertia = [[(tr if i == j else 0.0) - cov[i][j] for j in range(3)] for i in range(3)]
    return m, com, inertia


def check_closed(triangles):
    edges = {}
    for t in triangles:
        for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            edges[e] = edges.get(e, 0) + 1
    for (a, b), count in edges.items():
        # each directed edge once, and its reverse once: closed and consistently oriented
        assert count == 1 and edges.get((b, a)) == 1, (a, b)


def main():
    vertices, triangles = build()
    check_closed(triangles)
    volume = signed_volume(vertices, triangles)
    assert volume > 0, "triangles wound inward"
    m, com, inertia = mass_properties(vertices, triangles, 1000.0)
    print("at 1000 kg/m^3 (neutrally buoyant): mass %.6f kg, com (%.6f %.6f %.6f)" % (m, *com))
    print("inertia about com: ixx %.6e iyy %.6e izz %.6e ixy %.1e ixz %.1e iyz %.1e" % (
        inertia[0][0], inertia[1][1], inertia[2][2], inertia[0][1], inertia[0][2], inertia[1][2]))
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fish.obj")
    with open(path, "w") as f:
        f.write("# fish.obj: streamlined fish body, 0.3 m along x, written by generate_fish.py\n")
        f.write("# %d vertices, %d triangles, volume %.6e m^3\n" % (len(vertices), len(triangles), volume))
        for x, y, z in vertices:
            f.write("v %.6f %.6f %.6f\n" % (x, y, z))
        for i, j, k in triangles:
            f.write("f %d %d %d\n" % (i + 1, j + 1, k + 1))
    print("wrote %s: %d vertices, %d triangles, volume %.6e m^3" % (path, len(vertices), len(triangles), volume))


if __name__ == "__main__":
    main()
