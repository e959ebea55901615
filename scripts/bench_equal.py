#!/usr/bin/env python3
"""Exit 0 when two `stem bench` directories hold the same results bit for bit, else print what
differs and exit 1.

Usage: scripts/bench_equal.py DIR_A DIR_B

Compared: manifest.json, summary.json and summary.md byte for byte; episodes.csv with the same
header and the same rows on every deterministic column; the same episodes/*.json files, equal
after removing the timing keys of their summary. The timing columns are those of
isTimingColumn (apps/stem/bench_runner.cpp, docs/bench.md): wall_time_s, real_time_factor,
planning_ms.*, iteration_ms.*, stage_ms.*; they depend on the machine and its load.
Floats are compared through their shortest round-trip text (Python's repr), so equal text means
equal bits (and 0.0 differs from -0.0).
"""
import csv
import json
import os
import sys

TIMING_KEYS = ("wall_time_s", "real_time_factor")
TIMING_PREFIXES = ("planning_ms", "iteration_ms", "stage_ms")


def is_timing(column):
    return column in TIMING_KEYS or column.split(".")[0] in TIMING_PREFIXES


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def canonical_episode(path):
    with open(path) as f:
        record = json.load(f)
    summary = record.get("summary", {})
    for key in list(summary):
        if is_timing(key):
            del summary[key]
    return json.dumps(record, sort_keys=True)


def deterministic_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    keep = [i for i, c in enumerate(header) if not is_timing(c)]
    return header, [[row[i] for i in keep] for row in rows[1:]], [header[i] for i in keep]


def compare(a, b):
    diffs = []
    for name in ("manifest.json", "summary.json", "summary.md"):
        if read_bytes(os.path.join(a, name)) != read_bytes(os.path.join(b, name)):
            diffs.append(f"{name} differs")

    header_a, rows_a, columns = deterministic_rows(os.path.join(a, "episodes.csv"))
    header_b, rows_b, _ = deterministic_rows(os.path.join(b, "episodes.csv"))
    if header_a != header_b:
        diffs.append("episodes.csv: the headers differ")
    elif len(rows_a) != len(rows_b):
        diffs.append(f"episodes.csv: {len(rows_a)} rows against {len(rows_b)}")
    else:
        for n, (ra, rb) in enumerate(zip(rows_a, rows_b), start=2):
            for column, va, vb in zip(columns, ra, rb):
                if va != vb:
                    diffs.append(f"episodes.csv line {n}, column {column}: {va} != {vb}")

    files_a = sorted(os.listdir(os.path.join(a, "episodes")))
    files_b = sorted(os.listdir(os.path.join(b, "episodes")))
    if files_a != files_b:
        diffs.append(f"episodes/: different files: {sorted(set(files_a) ^ set(files_b))}")
    for name in sorted(set(files_a) & set(files_b)):
        if canonical_episode(os.path.join(a, "episodes", name)) != canonical_episode(
                os.path.join(b, "episodes", name)):
            diffs.append(f"episodes/{name} differs (beyond the timing keys)")
    return diffs, len(rows_a), len(files_a)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    diffs, rows, files = compare(sys.argv[1], sys.argv[2])
    if diffs:
        print(f"bench_equal: {sys.argv[1]} and {sys.argv[2]} differ:")
        for d in diffs:
            print("  " + d)
        sys.exit(1)
    print(f"bench_equal: identical ({rows} episodes.csv rows, {files} episode files; "
          "timing columns excluded)")


if __name__ == "__main__":
    main()
