#!/usr/bin/env python3
"""Speed profile of a mission: scripts/motion_stats.py OUT_DIR [OUT_DIR ...]

Reads OUT_DIR/trajectory.csv of `stem run` (standard library only) and prints the mean speed, the
share of the time nearly stopped (< 0.05 m/s), the number of stops (entries into that state after
the first motion) and the share of the time above 0.45 m/s, up to the end of the episode.
"""
import csv
import math
import sys


def stats(path):
    rows = list(csv.DictReader(open(path + "/trajectory.csv")))
    t = [float(r["t_s"]) for r in rows]
    v = [math.sqrt(sum(float(r[k]) ** 2 for k in ("vx_m_s", "vy_m_s", "vz_m_s"))) for r in rows]
    dt = [t[i + 1] - t[i] for i in range(len(t) - 1)]
    total = sum(dt)
    slow = sum(d for d, s in zip(dt, v) if s < 0.05)
    fast = sum(d for d, s in zip(dt, v) if s > 0.45)
    moved, stops, stopped = False, 0, True
    for s in v:
        if s >= 0.05:
            moved, stopped = True, False
        elif moved and not stopped:
            stops, stopped = stops + 1, True
    length = sum(math.dist([float(rows[i][k]) for k in ("x_m", "y_m", "z_m")],
                           [float(rows[i + 1][k]) for k in ("x_m", "y_m", "z_m")]) for i in range(len(rows) - 1))
    return (f"{path}: {total:.1f} s, {length:.1f} m, mean speed {length / total:.3f} m/s, "
            f"nearly stopped {100 * slow / total:.1f}% of the time, {stops} stops, "
            f"above 0.45 m/s {100 * fast / total:.1f}%")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for p in sys.argv[1:]:
        print(stats(p.rstrip("/")))
