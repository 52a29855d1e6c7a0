#!/usr/bin/env python3
"""Writes the box-like meshes of the shipped bodies (plain Python 3, no dependencies):

- arm_link.stl      (ASCII STL) the two-link arm's link: x in [0, 0.2], y and z in [-0.015, 0.015] m;
                    the joint is at the link origin and the link extends along +x.
- paddle_blade.stl  (ASCII STL) the arm's end blade: x in [0, 0.08], y in [-0.04, 0.04],
                    z in [-0.005, 0.005] m (a plate whose faces push along the link's z).
- cube.dae          (COLLADA 1.4) a closed unit cube centred on the origin, 12 triangles, used by
                    the loader tests.

Every triangle is counter-clockwise seen from outside.  python3 generate_boxes.py
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))

# Corner k of a box is (x[k&1], y[k>>1&1], z[k>>2&1]); faces as outward quads of corners.
QUADS = [
    (0, 2, 3, 1),  # -z
    (4, 5, 7, 6),  # +z
    (0, 1, 5, 4),  # -y
    (2, 6, 7, 3),  # +y
    (0, 4, 6, 2),  # -x
    (1, 3, 7, 5),  # +x
]


def box(lo, hi):
    corners = [(hi[0] if k & 1 else lo[0], hi[1] if k & 2 else lo[1], hi[2] if k & 4 else lo[2])
               for k in range(8)]
    triangles = []
    for a, b, c, d in QUADS:
        triangles += [(a, b, c), (a, c, d)]
    return corners, triangles


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def check_outward(corners, triangles):
    centre = [sum(c[i] for c in corners) / 8 for i in range(3)]
    for t in triangles:
        p = [corners[k] for k in t]
        n = cross(sub(p[1], p[0]), sub(p[2], p[0]))
        assert sum(n[i] * (p[0][i] - centre[i]) for i in range(3)) > 0, t


def write_stl(name, corners, triangles):
    check_outward(corners, triangles)
    with open(os.path.join(HERE, name), "w") as f:
        solid = name.rsplit(".", 1)[0]
        f.write("solid %s\n" % solid)
        for t in triangles:
            p = [corners[k] for k in t]
            n = cross(sub(p[1], p[0]), sub(p[2], p[0]))
            length = sum(v * v for v in n) ** 0.5
            f.write("  facet normal %g %g %g\n    outer loop\n" % tuple(v / length for v in n))
            for v in p:
                f.write("      vertex %g %g %g\n" % tuple(v))
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid %s\n" % solid)


def write_dae(name, corners, triangles):
    check_outward(corners, triangles)
    positions = " ".join("%g %g %g" % c for c in corners)
    indices = " ".join("%d %d %d" % t for t in triangles)
    text = f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>
    <unit name="meter" meter="1"/>
    <up_axis>Z_UP</up_axis>
  </asset>
  <library_geometries>
    <geometry id="cube-mesh" name="cube">
      <mesh>
        <source id="cube-positions">
          <float_array id="cube-positions-array" count="{3 * len(corners)}">{positions}</float_array>
          <technique_common>
            <accessor source="#cube-positions-array" count="{len(corners)}" stride="3">
              <param name="X" type="float"/>
              <param name="Y" type="float"/>
              <param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="cube-vertices">
          <input semantic="POSITION" source="#cube-positions"/>
        </vertices>
        <triangles count="{len(triangles)}">
          <input semantic="VERTEX" source="#cube-vertices" offset="0"/>
          <p>{indices}</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene" name="scene">
      <node id="cube" name="cube">
        <instance_geometry url="#cube-mesh"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene>
    <instance_visual_scene url="#scene"/>
  </scene>
</COLLADA>
"""
    with open(os.path.join(HERE, name), "w") as f:
        f.write(text)


def main():
    write_stl("arm_link.stl", *box((0.0, -0.015, -0.015), (0.2, 0.015, 0.015)))
    write_stl("paddle_blade.stl", *box((0.0, -0.04, -0.005), (0.08, 0.04, 0.005)))
    write_dae("cube.dae", *box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5)))
    print("wrote arm_link.stl, paddle_blade.stl, cube.dae in", HERE)


if __name__ == "__main__":
    main()
