"""Writes bumped-superellipses.points.json: a synthetic population of closed outlines.

Twelve superellipses |x/a|^n + |y/b|^n = 1 (n from 2.5 to 4, b/a from 0.55 to 0.75), each
with one bump (a radial Gaussian of height 0.18 and width 0.3 rad) at an angle that moves
from 60 to 120 degrees across the shapes. Each outline is sampled at 100 points that start
at a different place on the curve and run at a different speed, as a tracing program would
give them: the correspondence between the point lists is unknown, which is what
`splinessm optimize` on closed curves recovers. Python standard library only, seeded:
running it again writes the same file.
"""

import json
import math
import os
import random

N_SHAPES = 12
N_POINTS = 100


def outline(i, rng):
    f = i / (N_SHAPES - 1)
    n = 2.5 + 1.5 * rng.random()
    a, b = 1.0, 0.55 + 0.2 * rng.random()
    bump = math.radians(60.0 + 60.0 * f)
    start = rng.random()
    speed = 0.25 * (rng.random() - 0.5)
    phase = rng.random()
    points = []
    for j in range(N_POINTS):
        s = j / N_POINTS
        # A monotone warp of the parameter: s + speed sin(2 pi (s + phase)) / (2 pi).
        w = s + start + speed * math.sin(2 * math.pi * (s + phase)) / (2 * math.pi)
        t = 2 * math.pi * w
        c, d = math.cos(t), math.sin(t)
        x = a * math.copysign(abs(c) ** (2 / n), c)
        y = b * math.copysign(abs(d) ** (2 / n), d)
        angle = math.atan2(y, x)
        off = math.remainder(angle - bump, 2 * math.pi)
        k = 1.0 + 0.18 * math.exp(-0.5 * (off / 0.3) ** 2)
        points.append([round(k * x, 6), round(k * y, 6)])
    return {"type": "points", "name": f"outline-{i + 1:02d}", "points": points}


def main():
    rng = random.Random(20261217)
    shapes = [outline(i, rng) for i in range(N_SHAPES)]
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "bumped-superellipses.points.json"), "w") as f:
        json.dump({"shapes": shapes}, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
