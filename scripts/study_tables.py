#!/usr/bin/env python3
"""Tables of the semantic study (docs/results.md, issue 13) from `stem bench` outputs.

Usage: scripts/study_tables.py [--reference METHOD] [--against METHOD] DIR [DIR ...]

Reads DIR/episodes.csv of every DIR (standard library only) and prints, per scene (and per
generated family: earthquake-gen:N -> earthquake-gen, paired by scene seed), one row per method:
success %, t* mean +- sample std and median over the successful episodes, t* mean / the
reference's (default fuel-complete), t_f mean +- std, exploration complete, and for every method
other than --against (default stem) the paired comparison with it: in how many pairs --against
found the target earlier (pairs where neither found it are left out), and the two-sided Wilcoxon
signed-rank p-value on t* with failed trials counted at the time limit (exact permutation
distribution over the signs, average ranks for ties, zero differences dropped).
"""
import argparse
import csv
import statistics
from collections import defaultdict


def wilcoxon_p(diffs):
    """Two-sided exact p-value of the Wilcoxon signed-rank test (None when no non-zero pair)."""
    d = [x for x in diffs if x != 0]
    n = len(d)
    if n == 0:
        return None
    order = sorted(range(n), key=lambda i: abs(d[i]))
    ranks = [0.0] * n
    i = 0
    while i < n:
        j = i
        while j + 1 < n and abs(d[order[j + 1]]) == abs(d[order[i]]):
            j += 1
        for k in range(i, j + 1):
            ranks[order[k]] = (i + j) / 2 + 1
        i = j + 1
    doubled = [int(round(2 * r)) for r in ranks]  # ties give half ranks: count in halves
    w_plus = sum(r for r, x in zip(doubled, d) if x > 0)
    total = sum(doubled)
    counts = [0] * (total + 1)  # distribution of the positive rank sum under random signs
    counts[0] = 1
    for r in doubled:
        for s in range(total, r - 1, -1):
            counts[s] += counts[s - r]
    n_all = 2 ** n
    low = sum(counts[: w_plus + 1]) / n_all
    high = sum(counts[w_plus:]) / n_all
    return min(1.0, 2 * min(low, high))


def family(scene):
    """earthquake-gen:3 -> earthquake-gen; other scenes are their own group."""
    return scene.split(":")[0]


def mean_std(values):
    if not values:
        return "--"
    s = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.1f} +- {s:.1f}"


def load(dirs):
    rows = []
    for d in dirs:
        path = d.rstrip("/") + "/episodes.csv"
        try:
            with open(path) as f:
                rows += list(csv.DictReader(f))
        except OSError as e:
            raise SystemExit(f"study_tables.py: cannot read {path}: {e}")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference", default="fuel-complete")
    ap.add_argument("--against", default="stem")
    ap.add_argument("dirs", nargs="+")
    args = ap.parse_args()

    rows = load(args.dirs)
    # group -> method -> pair key -> row; a pair key is (scene, trial) so families pair by seed.
    groups = defaultdict(lambda: defaultdict(dict))
    methods_in_order = []
    for r in rows:
        g = family(r["scene"])
        groups[g][r["method"]][(r["scene"], int(r["trial"]))] = r
        if r["method"] not in methods_in_order:
            methods_in_order.append(r["method"])

    def t_star(r):
        return float(r["time_to_target_s"]) if r["target_found"] == "true" else None

    def t_or_limit(r):
        t = t_star(r)
        return t if t is not None else float(r["time_limit_s"])

    print("| scene | method | success | t* (s) | t* median | t* / " + args.reference +
          " | t_f (s) | complete | " + args.against + " earlier (paired) | Wilcoxon p |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for g in sorted(groups):
        by_method = groups[g]
        ref = by_method.get(args.reference, {})
        ref_t = [t for t in (t_star(r) for r in ref.values()) if t is not None]
        against = by_method.get(args.against, {})
        for m in methods_in_order:
            if m not in by_method:
                continue
            eps = by_method[m]
            ts = [t for t in (t_star(r) for r in eps.values()) if t is not None]
            tf = [float(r["exploration_time_s"]) for r in eps.values()]
            complete = sum(r["exploration_complete"] == "true" for r in eps.values())
            ratio = f"{statistics.mean(ts) / statistics.mean(ref_t):.2f}" if ts and ref_t else "--"
            paired, p_text = "--", "--"
            if m != args.against and against:
                keys = sorted(set(eps) & set(against))
                earlier = both = 0
                diffs = []
                for k in keys:
                    a, b = t_star(against[k]), t_star(eps[k])
                    diffs.append(t_or_limit(against[k]) - t_or_limit(eps[k]))
                    if a is None and b is None:
                        continue
                    both += 1
                    earlier += (b is None) or (a is not None and a < b)
                paired = f"{earlier}/{both}"
                p = wilcoxon_p(diffs)
                p_text = "--" if p is None else f"{p:.3g}"
            median = f"{statistics.median(ts):.1f}" if ts else "--"
            print(f"| {g} | {m} | {100 * len(ts) / len(eps):.0f}% ({len(ts)}/{len(eps)}) | "
                  f"{mean_std(ts)} | {median} | {ratio} | {mean_std(tf)} | {complete}/{len(eps)} | "
                  f"{paired} | {p_text} |")


if __name__ == "__main__":
    main()
