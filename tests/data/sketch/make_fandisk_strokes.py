#!/usr/bin/env python3
"""Writes fandisk_step_loop.json: three strokes on CGAL's fandisk read in metres (1,450 mm across), seen from above
(the default plane), each drawn 40 mm inside one crease of its upper right face -- the step's top edge (y = 256 mm),
the foot of the 66-69 mm wall at x = 3 mm, and the arc -- with the hand's drift and wobble of make_strokes.py (its hand()), each
running 12 mm past where it crosses the next. Made from the creases `tapeline features` extracts; run from the
repository root (the folder build/cgal-data is the test tree's copy of CGAL's meshes):
    ./build/app/tapeline features --mesh build/cgal-data/data/meshes/fandisk.off --units m --out /tmp/fandisk.json
    python3 tests/data/sketch/make_fandisk_strokes.py /tmp/fandisk.json
Also fandisk_connection_loop.json, as Fig. 9: the top's and the arc's offsets at 30 mm, the top's from 2 mm short
of their crossing to x = 90 mm, the arc's from y = 0 on past the top's offset by 12 mm (a T: the loop extends the
top's offset onto it), then a stroke
from the one end to the other, leaving and meeting them along their directions: a tangent connection.
The files are committed; this script says how they were made."""
import json, math, os, random, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_strokes import hand, write  # the same hand, the same file layout

OFFSET_MM, OVERSHOOT_MM = 40.0, 12.0
INSIDE = (150.0, 150.0)  # a point of the face, mm on the plane


def crease(curves, pick):
    """The sharp curve whose projected points satisfy pick(points), as (x, y) every 1 mm."""
    for c in curves:
        pts = [(p[0], p[1]) for p in c["points"]]
        if c["type"] == "sharp" and pick(c["points"]):
            return resample(pts)
    raise SystemExit("crease not found")


def resample(pts, step=1.0):
    out, s = [pts[0]], 0.0
    for a, b in zip(pts, pts[1:]):
        seg = math.dist(a, b)
        while s + step <= seg:
            s += step
            out.append((a[0] + (b[0] - a[0]) * s / seg, a[1] + (b[1] - a[1]) * s / seg))
        s -= seg
    return out


def offset(pts, d):
    """The polyline moved d across itself, towards INSIDE."""
    m = len(pts) // 2
    tx, ty = pts[m + 1][0] - pts[m - 1][0], pts[m + 1][1] - pts[m - 1][1]
    sign = 1.0 if (-ty) * (INSIDE[0] - pts[m][0]) + tx * (INSIDE[1] - pts[m][1]) > 0 else -1.0
    out = []
    for i, (x, y) in enumerate(pts):
        a, b = pts[max(i - 1, 0)], pts[min(i + 1, len(pts) - 1)]
        tx, ty = b[0] - a[0], b[1] - a[1]
        n = math.hypot(tx, ty)
        out.append((x - sign * d * ty / n, y + sign * d * tx / n))
    return out


def nearest(a, b, stride=4):
    """Indices (i, j) of the closest pair of points of a and every stride-th point of b."""
    best = min(((math.dist(p, q), i, j) for i, p in enumerate(a) for j, q in enumerate(b[::stride])))
    return best[1], stride * best[2]


def between(pts, i0, i1, over):
    lo, hi = min(i0, i1), max(i0, i1)
    part = pts[max(0, lo - over):hi + over + 1]
    return part if i0 <= i1 else part[::-1]


def bezier(p0, t0, p3, t3, step=1.0):
    """A cubic from p0 leaving along t0 to p3 arriving along t3 (unit vectors), every ~step mm."""
    L = math.dist(p0, p3)
    p1 = (p0[0] + 0.4 * L * t0[0], p0[1] + 0.4 * L * t0[1])
    p2 = (p3[0] - 0.4 * L * t3[0], p3[1] - 0.4 * L * t3[1])
    n = max(2, int(1.3 * L / step))
    out = []
    for k in range(n + 1):
        u = k / n
        out.append(tuple((1 - u) ** 3 * a + 3 * (1 - u) ** 2 * u * b + 3 * (1 - u) * u ** 2 * c + u ** 3 * d
                         for a, b, c, d in zip(p0, p1, p2, p3)))
    return out


def unit(a, b):
    d = math.dist(a, b)
    return ((b[0] - a[0]) / d, (b[1] - a[1]) / d)


def connection_loop(curves):
    d = 30.0
    top = offset(crease(curves, lambda p: all(abs(q[1] - 256) < 1 and q[2] > 300 for q in p) and
                        min(q[0] for q in p) > 0), d)
    arc = offset(crease(curves, lambda p: p[0][0] > 450 and p[-1][0] < 60 and min(q[2] for q in p) > 300), d)
    a_t, t_a = nearest(arc, top, 1)  # (they cross at a shallow angle: every point)
    left = min(range(len(top)), key=lambda i: abs(top[i][0] - 90.0))
    low = min(range(len(arc)), key=lambda i: abs(arc[i][1]))
    start = t_a + (2 if left > t_a else -2)  # 2 mm short of the crossing: the arc's offset runs on past it
    first = between(top, start, left, 0)  # to x = 90
    if first[0][0] < first[-1][0]:
        first = first[::-1]
    second = between(arc, low, a_t, int(OVERSHOOT_MM))  # from y = 0 up past the top's offset
    if math.dist(second[0], first[-1]) > math.dist(second[-1], first[-1]):
        second = second[::-1]
    p0, p3 = first[-1], second[0]
    t0, t3 = unit(first[-5], first[-1]), unit(second[0], second[5])
    link = bezier((p0[0] + 1.5 * t0[0], p0[1] + 1.5 * t0[1]), t0, (p3[0] - 1.5 * t3[0], p3[1] - 1.5 * t3[1]), t3)
    rng = random.Random(9)
    write("fandisk_connection_loop.json", [hand(s, rng) for s in (first, second, link)])


def main():
    curves = json.load(open(sys.argv[1]))["curves"]
    connection_loop(curves)
    top = offset(crease(curves, lambda p: all(abs(q[1] - 256) < 1 and q[2] > 300 for q in p) and
                        min(q[0] for q in p) > 0), OFFSET_MM)
    wall = offset(crease(curves, lambda p: all(abs(q[0] - 3) < 1 for q in p) and p[0][1] < 0 < p[-1][1]), OFFSET_MM)
    arc = offset(crease(curves, lambda p: p[0][0] > 450 and p[-1][0] < 60 and min(q[2] for q in p) > 300),
                 OFFSET_MM)
    t_w, w_t = nearest(top, wall)
    w_a, a_w = nearest(wall, arc)
    a_t, t_a = nearest(arc, top)
    over = int(OVERSHOOT_MM)
    strokes = [between(top, t_a, t_w, over), between(wall, w_t, w_a, over), between(arc, a_w, a_t, over)]
    rng = random.Random(5)
    write("fandisk_step_loop.json", [hand(s, rng) for s in strokes])


main()
