#!/usr/bin/env python3
"""Prints the paper's comparison and ablation tables with our numbers beside them.

Usage: scripts/paper_tables.py DIR   (DIR = the --out directory of `stem bench --preset paper`)

Reads DIR/episodes.csv only (standard library, no plotting). Our columns: success % (target found
within the time limit), t* mean +- sample std and median over the successful episodes, t_f mean
+- std over all episodes, exploration complete %, and paired wins: in how many trials STEM found
the target earlier than the method (a trial where only one of the two found it counts for that
one). When the episodes carry `first_seen_s.*` columns (stem >= this script), a last table gives,
per method, the median time at which the first target-related clue came into view against t*.
"""
import csv
import statistics
import sys
from collections import defaultdict

# The paper's tables (success %, t* mean, std, t_f mean, std).
PAPER = {
    ("earthquake", "fuel-original"): (5, 79.8, 0.0, 107.3, 17.3),
    ("earthquake", "fuel-complete"): (100, 76.6, 33.5, 129.4, 12.9),
    ("earthquake", "stem"): (100, 56.9, 22.8, 139.9, 11.9),
    ("cave", "fuel-original"): (40, 65.0, 14.8, 93.6, 30.7),
    ("cave", "fuel-complete"): (90, 95.3, 26.6, 166.4, 31.5),
    ("cave", "stem"): (90, 64.1, 20.3, 130.7, 19.8),
    ("earthquake", "greedy"): (100, 71.1, 39.1, 210.5, 25.8),
    ("earthquake", "tsp"): (100, 65.3, 26.7, 128.5, 10.8),
    ("cave", "greedy"): (50, 64.9, 18.1, 175.8, 35.8),
    ("cave", "tsp"): (85, 93.7, 19.9, 134.1, 23.5),
}
NAMES = {"fuel-original": "FUEL-original", "fuel-complete": "FUEL-complete", "stem": "STEM (WMLP)",
         "greedy": "Greedy", "tsp": "TSP (paper: TSP-LKH)"}
TABLES = [("Comparison study with baselines", ["fuel-original", "fuel-complete", "stem"]),
          ("Planner ablation", ["greedy", "tsp", "stem"])]
# Clues related to the target in each scene family (priority >= 5 in the built-in tables).
CLUES = ["blood", "dog", "helmet", "rubble", "radio", "flashlight", "table", "carpet", "plant"]


def mean_std(values):
    if not values:
        return "--"
    s = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.1f} +- {s:.1f}"


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    path = sys.argv[1].rstrip("/") + "/episodes.csv"
    try:
        rows = list(csv.DictReader(open(path)))
    except OSError as e:
        sys.exit(f"paper_tables.py: cannot read {path}: {e}")
    by = defaultdict(dict)  # (scene, method) -> trial -> row
    for r in rows:
        by[(r["scene"], r["method"])][int(r["trial"])] = r

    def t_star(r):
        return float(r["time_to_target_s"]) if r["target_found"] == "true" else None

    for title, methods in TABLES:
        print(f"\n### {title}\n")
        print("| Env | Method | Paper success | Paper t* (s) | Paper t_f (s) | **Ours success** | "
              "**Ours t* (s)** | Ours t* median | **Ours t_f (s)** | Ours complete | "
              "STEM earlier (paired) |")
        print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for scene in ["earthquake", "cave"]:
            for m in methods:
                trials = by.get((scene, m))
                if not trials:
                    continue
                found = [t_star(r) for r in trials.values() if t_star(r) is not None]
                tf = [float(r["exploration_time_s"]) for r in trials.values()]
                complete = sum(r["exploration_complete"] == "true" for r in trials.values())
                n = len(trials)
                p = PAPER.get((scene, m))
                paper = (f"{p[0]}% | {p[1]} +- {p[2]} | {p[3]} +- {p[4]}" if p else "| |")
                wins = "--"
                if m != "stem" and (scene, "stem") in by:
                    stem = by[(scene, "stem")]
                    w = total = 0
                    for k, r in trials.items():
                        if k not in stem:
                            continue
                        a, b = t_star(stem[k]), t_star(r)
                        if a is None and b is None:
                            continue
                        total += 1
                        w += b is None or (a is not None and a < b)
                    wins = f"{w}/{total}"
                median = f"{statistics.median(found):.1f}" if found else "--"
                print(f"| {scene} | {NAMES[m]} | {paper} | {100 * len(found) // n}% "
                      f"({len(found)}/{n}) | {mean_std(found)} | {median} | {mean_std(tf)} | "
                      f"{complete}/{n} | {wins} |")

    clue_columns = [c for c in rows[0].keys() if c.startswith("first_seen_s.")] if rows else []
    if clue_columns:
        print("\n### When the first clue came into view (median over trials)\n")
        print("| Env | Method | first clue seen (s) | t* (s) | t* - first clue (s) | clue labels |")
        print("|---|---|---:|---:|---:|---|")
        for (scene, m), trials in sorted(by.items()):
            firsts, stars, gaps, labels = [], [], [], set()
            for r in trials.values():
                seen = {c[len("first_seen_s."):]: float(r[c]) for c in clue_columns
                        if r.get(c) and c[len("first_seen_s."):] in CLUES}
                if not seen:
                    continue
                label, first = min(seen.items(), key=lambda kv: kv[1])
                labels.add(label)
                firsts.append(first)
                if t_star(r) is not None:
                    stars.append(t_star(r))
                    gaps.append(t_star(r) - first)
            if firsts:
                med = lambda v: f"{statistics.median(v):.1f}" if v else "--"
                print(f"| {scene} | {m} | {med(firsts)} | {med(stars)} | {med(gaps)} | "
                      f"{', '.join(sorted(labels))} |")


if __name__ == "__main__":
    main()
