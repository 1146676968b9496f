#!/usr/bin/env python3
"""Writes horse.obj: a closed, consistently oriented, low-poly toy horse of 152 triangles.

The paper's fourth object (Fig. 3 and 8) is a Lego horse meshed with 152 triangles. This script
authors a horse-like stand-in (python3 standard library only; the output is committed and this
script regenerates it byte for byte):

  * a side silhouette (39 vertices, no three consecutive ones collinear) in the x-z plane:
    x forward (towards the head), z up, hooves on the ground;
  * each silhouette vertex has its own half thickness w along y (legs 4 mm, body 10 mm, neck
    7 mm, head 6 mm, ears 3 mm, tail 2.5 mm), so the two sides are relief surfaces y = +-w over an
    ear-clipping triangulation of the silhouette, joined by vertical walls along its outline.
    That gives 2 x (39 - 2) cap triangles + 2 x 39 wall triangles = 152 triangles;
  * coordinates in metres, the origin at the centre of the bounding box (docs/design.md "Object frames":
    a mesh is in its file's frame), counter-clockwise (outward) winding.

The script checks what it writes: every edge is shared by exactly two triangles with opposite
directions (closed and consistently oriented), no triangle is degenerate, and the enclosed volume
is positive (outward normals).
"""
import math
import os
import sys

# Silhouette (x, z) in mm before scaling, going round the outline, with each vertex's half
# thickness (final mm). Starts at the back of the rear hoof.
LEG, BODY, NECK, HEAD, EAR, TAIL = 4.0, 10.0, 7.0, 6.0, 3.0, 2.5
OUTLINE = [
    (-28, 0, LEG), (-20, 0, LEG), (-21, 10, LEG), (-20, 20, LEG),      # hind leg, front edge
    (-10, 21, BODY), (0, 20, BODY), (10, 21, BODY),                   # belly
    (14, 20, LEG), (15, 10, LEG), (14, 0, LEG), (22, 0, LEG),          # foreleg
    (21, 11, LEG), (22, 22, LEG),
    (26, 28, BODY), (28, 36, NECK), (33, 46, NECK),                   # chest, throat
    (40, 43, HEAD), (45, 42, HEAD), (47, 44, HEAD), (47, 49, HEAD),   # jaw, muzzle
    (42, 53, HEAD), (36, 56, HEAD), (35, 62, EAR), (32, 57, EAR),     # forehead, ear
    (26, 50, NECK), (20, 42, NECK), (12, 40, BODY),                   # mane, withers
    (0, 39, BODY), (-12, 37.5, BODY), (-20, 39, BODY), (-27, 38, BODY),  # back, rump
    (-31, 36, TAIL), (-36, 28, TAIL), (-38, 23, TAIL), (-35, 23, TAIL),  # tail
    (-32, 29, TAIL), (-30, 30, BODY), (-29, 26, BODY), (-28, 20, LEG),  # buttock, hind leg
]
SCALE = 0.82e-3   # mm -> m, so the horse is 69.7 mm long and 50.8 mm tall
WIDTH_SCALE = 1e-3


def cross2(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def inside_triangle(p, a, b, c):
    # strictly inside or on an edge of the counter-clockwise triangle abc
    return cross2(a, b, p) >= 0 and cross2(b, c, p) >= 0 and cross2(c, a, p) >= 0


def ear_clip(poly):
    """Counter-clockwise triangles (index triples) of a simple counter-clockwise polygon."""
    idx = list(range(len(poly)))
    tris = []
    while len(idx) > 3:
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if cross2(a, b, c) <= 0:
                continue  # reflex or flat corner
            if any(inside_triangle(poly[j], a, b, c) for j in idx if j not in (i0, i1, i2)):
                continue
            tris.append((i0, i1, i2))
            del idx[k]
            break
        else:
            raise RuntimeError("ear clipping failed: polygon not simple")
    tris.append(tuple(idx))
    return tris


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def build():
    pts = [(x * SCALE, z * SCALE) for x, z, _ in OUTLINE]
    half = [w * WIDTH_SCALE for _, _, w in OUTLINE]
    n = len(pts)
    area2 = sum(pts[i][0] * pts[(i + 1) % n][1] - pts[(i + 1) % n][0] * pts[i][1] for i in range(n))
    if area2 < 0:
        raise RuntimeError("outline must run counter-clockwise in (x, z)")
    for i in range(n):
        if abs(cross2(pts[i - 1], pts[i], pts[(i + 1) % n])) < 1e-12:
            raise RuntimeError("collinear outline vertices at %d" % i)
    cap = ear_clip(pts)
    # Vertices: 0..n-1 on the +y side, n..2n-1 on the -y side; (x, y, z).
    verts = [(pts[i][0], half[i], pts[i][1]) for i in range(n)]
    verts += [(pts[i][0], -half[i], pts[i][1]) for i in range(n)]
    tris = []
    # A triangle counter-clockwise in (x, z) has its normal along -y (see the cross product of
    # (dx1, 0, dz1) x (dx2, 0, dz2)), so the -y cap keeps the ear-clipping order and the +y cap
    # reverses it.
    for a, b, c in cap:
        tris.append((a, c, b))
        tris.append((n + a, n + b, n + c))
    for i in range(n):
        j = (i + 1) % n
        # The outline is counter-clockwise in (x, z): the outward wall normal is (dz, 0, -dx).
        quad = [(i, n + i, n + j), (i, n + j, j)]
        dx, dz = pts[j][0] - pts[i][0], pts[j][1] - pts[i][1]
        for t in quad:
            nrm = cross(sub(verts[t[1]], verts[t[0]]), sub(verts[t[2]], verts[t[0]]))
            if dot(nrm, [dz, 0.0, -dx]) < 0:
                t = (t[0], t[2], t[1])
            tris.append(t)
    # Centre the bounding box on the origin.
    lo = [min(v[k] for v in verts) for k in range(3)]
    hi = [max(v[k] for v in verts) for k in range(3)]
    mid = [(lo[k] + hi[k]) / 2 for k in range(3)]
    verts = [tuple(v[k] - mid[k] for k in range(3)) for v in verts]
    return verts, tris, [hi[k] - lo[k] for k in range(3)]


def check(verts, tris):
    edges = {}
    for t in tris:
        for k in range(3):
            e = (t[k], t[(k + 1) % 3])
            if e in edges:
                raise RuntimeError("edge %s used twice in the same direction" % (e,))
            edges[e] = True
    for a, b in edges:
        if (b, a) not in edges:
            raise RuntimeError("boundary edge %d-%d" % (a, b))
    volume = 0.0
    for a, b, c in tris:
        pa, pb, pc = verts[a], verts[b], verts[c]
        nrm = cross(sub(pb, pa), sub(pc, pa))
        if math.sqrt(dot(nrm, nrm)) < 1e-12:
            raise RuntimeError("degenerate triangle %s" % ((a, b, c),))
        volume += dot(pa, cross(pb, pc)) / 6.0
    if volume <= 0:
        raise RuntimeError("negative volume: inward normals")
    return volume


def main():
    verts, tris, size = build()
    volume = check(verts, tris)
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "horse.obj")
    lines = [
        "# Low-poly toy horse for ugrasp (generated by generate_horse.py; BSD-3-Clause).",
        "# %d vertices, %d triangles, closed, outward counter-clockwise winding, metres." %
        (len(verts), len(tris)),
        "# Bounding box %.4f x %.4f x %.4f m (x forward, y across, z up), centred on the origin;"
        % tuple(size),
        "# enclosed volume %.3f cm^3." % (volume * 1e6),
        "o horse",
    ]
    lines += ["v %.6f %.6f %.6f" % v for v in verts]
    lines += ["f %d %d %d" % (a + 1, b + 1, c + 1) for a, b, c in tris]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote %s: %d vertices, %d triangles, size %.1f x %.1f x %.1f mm, volume %.2f cm^3" %
          (out, len(verts), len(tris), size[0] * 1e3, size[1] * 1e3, size[2] * 1e3,
           volume * 1e6))
    return 0


if __name__ == "__main__":
    sys.exit(main())
