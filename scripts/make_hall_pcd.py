#!/usr/bin/env python3
"""Writes a synthetic ASCII PCD map for the loading benchmark (docs/benchmarks.md, issue 15):
a 20 x 30 m hall, 2.5 m high walls and fifteen 0.5 m pillars on a 5 m grid, sampled uniformly on
the surfaces with a fixed seed.

Usage: scripts/make_hall_pcd.py OUT.pcd [POINTS]   (default 1000000 points)
Standard library only.
"""
import math
import random
import sys


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 1000000
    if count <= 0:
        sys.exit(f"POINTS = {count}: must be > 0")
    rng = random.Random(1)
    points = []
    while len(points) < count:
        z = rng.uniform(0.0, 2.5)
        if rng.random() < 0.5:  # perimeter walls
            t = rng.uniform(0.0, 100.0)
            if t < 20:
                points.append((t, 0.0, z))
            elif t < 50:
                points.append((20.0, t - 20, z))
            elif t < 70:
                points.append((70 - t, 30.0, z))
            else:
                points.append((0.0, 100 - t, z))
        else:  # pillars at (5 + 5 i, 5 + 5 j)
            cx, cy = 5 + 5 * rng.randrange(3), 5 + 5 * rng.randrange(5)
            a = rng.uniform(0.0, 2 * math.pi)
            points.append((cx + 0.25 * math.cos(a), cy + 0.25 * math.sin(a), z))
    with open(out, "w") as f:
        f.write("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
        f.write(f"WIDTH {count}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {count}\nDATA ascii\n")
        for p in points:
            f.write("%.3f %.3f %.3f\n" % p)


if __name__ == "__main__":
    main()
