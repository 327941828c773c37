#!/usr/bin/env python3
"""Writes the sketch scenarios' strokes (Fig. 9 and 10 of Song & Shimada 2009 on the bundled panel) with a hand's
slow drift and wobble (cf. ../shared/data/strokes: not white noise). Run from the repository root:
    python3 tests/data/sketch/make_strokes.py
The files are committed; this script says how they were made."""
import json, math, random

DRIFT_MM, DRIFT_WAVE_MM, WOBBLE_MM, WOBBLE_WAVE_MM = 0.6, 90.0, 0.15, 9.0


def hand(path, rng, step=1.0):
    """path: list of (x, y) points of the intended curve, about 1 mm apart; returns [x, y, t_ms] with the hand's
    drift and wobble across it and a pen speed of ~150 mm/s."""
    p1, p2 = rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi)
    out, s = [], 0.0
    for i, (x, y) in enumerate(path):
        a = path[max(i - 1, 0)]
        b = path[min(i + 1, len(path) - 1)]
        tx, ty = b[0] - a[0], b[1] - a[1]
        n = math.hypot(tx, ty) or 1.0
        nx, ny = -ty / n, tx / n
        if i:
            s += math.hypot(x - path[i - 1][0], y - path[i - 1][1])
        w = DRIFT_MM * math.sin(2 * math.pi * s / DRIFT_WAVE_MM + p1) + WOBBLE_MM * math.sin(
            2 * math.pi * s / WOBBLE_WAVE_MM + p2)
        out.append([round(x + w * nx, 4), round(y + w * ny, 4), round(s / 0.15, 2)])
    return out


def line(a, b, step=1.0):
    n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / step))
    return [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(n + 1)]


def arc(c, r, a0, a1, step=1.0):
    n = max(2, int(abs(a1 - a0) * r / step))
    return [(c[0] + r * math.cos(a0 + (a1 - a0) * k / n), c[1] + r * math.sin(a0 + (a1 - a0) * k / n))
            for k in range(n + 1)]


def rounded_side(center, half, radius, side, overshoot_deg):
    """One side of a rounded rectangle (side 0 bottom, 1 right, 2 top, 3 left; counter-clockwise) running
    overshoot_deg into the corner arcs at both ends."""
    cx, cy = center
    hx, hy = half
    corners = [(cx + hx - radius, cy - hy + radius), (cx + hx - radius, cy + hy - radius),
               (cx - hx + radius, cy + hy - radius), (cx - hx + radius, cy - hy + radius)]
    start_angle = [-90, 0, 90, 180][side]
    before = corners[(side + 3) % 4]
    after = corners[side]
    o = math.radians(overshoot_deg)
    a = math.radians(start_angle)
    pts = arc(before, radius, a - o, a)
    p0 = (before[0] + radius * math.cos(a), before[1] + radius * math.sin(a))
    p1 = (after[0] + radius * math.cos(a), after[1] + radius * math.sin(a))
    pts += line(p0, p1)[1:]
    pts += arc(after, radius, a, a + o)[1:]
    return pts


def write(name, strokes):
    doc = {"units": "mm",
           "plane": {"origin": [0, 0, 0], "right": [1, 0, 0], "up": [0, 1, 0], "forward": [0, 0, -1]},
           "strokes": [{"points": s} for s in strokes]}
    with open(f"tests/data/sketch/{name}", "w") as f:
        json.dump(doc, f, separators=(",", ":"))
        f.write("\n")


def main():
    rng = random.Random(2009)
    # Fig. 10: an offset rounded rectangle 15 mm round the centre stack (its outer fillet boundary: centre (20, 215),
    # half size 110 x 95, corner radius 45), drawn as four sides overlapping at the corners, in a designer's order.
    stack = [rounded_side((20, 215), (125, 110), 60, side, 50) for side in range(4)]
    write("centre_stack_offset_loop.json",
          [hand(stack[0], rng), hand(stack[2][::-1], rng), hand(stack[1], rng), hand(stack[3], rng)])
    # Fig. 9: a sub-panel below the cluster hood: the hood's lower boundary (y = 135 between x = -510 and -230)
    # offset 12 mm down, the crease (y = 90) offset 10 mm up, drawn back, and two connections that turn round.
    top = line((-480, 123), (-260, 123))
    bottom = line((-260, 100), (-480, 100))
    right = arc((-262, 111.5), 11.5, math.pi / 2 + 0.35, -math.pi / 2 - 0.35)[::-1]
    right = [(x + 0.0, y) for (x, y) in arc((-262, 111.5), 11.5, math.pi / 2 - 0.1, -math.pi / 2 + 0.1, 0.5)]
    left = [(x, y) for (x, y) in arc((-478, 111.5), 11.5, -math.pi / 2 - 0.1, -3 * math.pi / 2 + 0.1, 0.5)]
    write("hood_loop.json", [hand(top, rng), hand(bottom, rng), hand(right, rng), hand(left, rng)])


if __name__ == "__main__":
    main()
