#!/usr/bin/env python3
"""Runs bench_route and writes the "Route solvers (bench_route)" section of docs/benchmarks.md.

Usage: scripts/bench_route_table.py [--bench build/bench/bench/bench_route] [--repetitions 3]
                                    [--compare OLD_BENCH] [--json out.json] [--from-json out.json]
                                    [--doc docs/benchmarks.md]
Medians over the repetitions (each repetition of a literature instance uses another seed).
With --compare, the planner benchmarks of OLD_BENCH (an older bench_route binary) run interleaved
with the new ones, repetition by repetition, and the planner tables show both side by side.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SECTION = "## Route solvers (`bench_route`)"

# Literature values of ../shared/reference/mlp_tsp.md (closed MLP, TSP optimum, GILS-RVND seconds).
LITERATURE = [
    ("dantzig42", 12528, 699, 0.16), ("swiss42", 22327, 1273, 0.16), ("att48", 209320, 10628, 0.32),
    ("gr48", 102378, 5046, 0.33), ("hk48", 247926, 11461, 0.30), ("eil51", 10178, 426, 0.49),
    ("berlin52", 143721, 7542, 0.46), ("brazil58", 512361, 25395, 0.78), ("st70", 20557, 675, 1.65),
    ("eil76", 17976, 538, 2.64), ("pr76", 3455242, 108159, 2.31), ("gr96", 2097170, 55209, 6.19),
    ("rat99", 57986, 1211, 11.27), ("kroA100", 983128, 21282, 8.59), ("kroB100", 986008, 22141, 9.21),
    ("kroC100", 961324, 20749, 8.17), ("kroD100", 976965, 21294, 8.46), ("kroE100", 971266, 22068, 8.31),
    ("rd100", 340047, 7910, 8.52), ("eil101", 27513, 629, 12.76), ("lin105", 603910, 14379, 8.42),
    ("pr107", 2026626, 44303, 10.89),
]


def run(bench, repetitions, out, bench_filter=None):
    cmd = [bench, "--benchmark_format=json", f"--benchmark_out={out}", "--benchmark_out_format=json",
           f"--benchmark_repetitions={repetitions}"]
    if bench_filter:
        cmd.append(f"--benchmark_filter={bench_filter}")
    print("running:", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def run_all(bench, repetitions, out, compare):
    """Runs everything into `out` (one JSON with all runs) and, with `compare`, the old binary's
    planner benchmarks interleaved with the new ones into out + ".before"."""
    if not compare:
        run(bench, repetitions, out)
        return
    new, old = [], []
    for r in range(repetitions):
        for binary, runs in ((compare, old), (bench, new)):
            path = f"{out}.{'before' if runs is old else 'after'}.{r}"
            run(binary, 1, path, "BM_Planner")
            runs.append(path)
    path = f"{out}.literature"
    run(bench, repetitions, path, "BM_Literature")
    new.append(path)
    for paths, target in ((new, out), (old, out + ".before")):
        merged = None
        for p in paths:
            with open(p) as f:
                data = json.load(f)
            if merged is None:
                merged = data
            else:
                merged["benchmarks"] += data["benchmarks"]
        with open(target, "w") as f:
            json.dump(merged, f)


def medians(path):
    with open(path) as f:
        data = json.load(f)
    groups = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        groups.setdefault(b["run_name"], []).append(b)
    result = {}
    for name, runs in groups.items():
        keys = [k for k, v in runs[0].items() if isinstance(v, (int, float))]
        result[name] = {k: statistics.median(r[k] for r in runs if k in r) for k in keys}
        result[name]["runs"] = len(runs)
    return data.get("context", {}), result


def fmt(x, digits=2):
    return f"{x:.{digits}f}"


def fmt_t(x):
    """A time to reach a target within a 1 s run; the run's end when it never got there."""
    return "> 1000" if x >= 1000.0 else fmt(x)


def table(context, m, repetitions, command, before=None, before_label="the previous bench_route binary"):
    lines = [SECTION, ""]
    lines.append(f"Command: `{command}` (Release build, `make bench` or the `bench` preset; "
                 f"{repetitions} repetitions, medians; literature repetitions use seeds 1..{repetitions}).")
    if before is not None:
        lines.append(f"`before` columns: {before_label} (`--compare`), its planner benchmarks "
                     "run interleaved with the new ones, repetition by repetition, on the same machine.")
    load = context.get("load_avg", [])
    load = " / ".join(f"{x:.1f}" for x in load) if load else "?"
    lines.append(f"Machine: {context.get('num_cpus', '?')} CPUs at {context.get('mhz_per_cpu', '?')} MHz, "
                 f"load average at start {load} (shared with other jobs: wall times of time-limited "
                 "runs are pessimistic when the load exceeds the core count).")
    lines.append("")
    lines.append("### Planner-sized WMLP instances")
    lines.append("")
    lines.append("Random viewpoints in a 30 x 30 x 4 m box with yaw, travel time = max(distance / 1 m/s, "
                 "yaw change / 1 rad/s), gains in [1, 100); default budget (100 rounds), seed 1. "
                 "`gap` = objective above the best LNS value found in 1 s on the same instance.")
    lines.append("")
    lines.append("| N | LNS ms (CPU) | LNS gap % | TSP ms (CPU) | TSP gap % | greedy ms (CPU) | greedy gap % |")
    lines.append("|---|---|---|---|---|---|---|")
    for n in (10, 20, 50, 100):
        row = [str(n)]
        for s in ("lns", "tsp", "greedy"):
            b = m.get(f"BM_Planner/{s}/{n}")
            row += [fmt(b["cpu_time"], 3), fmt(b["gap_pct"])] if b else ["-", "-"]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append("Anytime LNS: wall time until the best tour is within 1% / 0.5% of the value the same run "
                 "reaches in 1 s (5 instances, seed 1: median / max), rounds to 0.5% (median) and rounds "
                 "per ms (wall). The target is each run's own 1 s best, so a faster binary may have to reach a "
                 "better value (e.g. more rounds to 0.5% at N = 200)."
                 + (" LNS 100 rounds = the `BM_Planner/lns` CPU time." if before is not None else ""))
    lines.append("")
    if before is not None:
        lines.append("| N | LNS 100 rounds ms before | after | within 1% ms before | after | "
                     "within 0.5% ms before | after | rounds to 0.5% before | after | rounds/ms before | after |")
        lines.append("|---|---|---|---|---|---|---|---|---|---|---|")
    else:
        lines.append("| N | within 1% ms | within 0.5% ms | rounds to 0.5% | rounds/ms |")
        lines.append("|---|---|---|---|---|")
    for n in (10, 20, 50, 100, 200):
        a = m.get(f"BM_PlannerAnytime/{n}/iterations:1")
        if not a:
            continue
        cells = lambda x: [f"{fmt(x['t1pct_ms'])} / {fmt(x['t1pct_max_ms'])}" if x else "-",
                           f"{fmt(x['t05pct_ms'])} / {fmt(x['t05pct_max_ms'])}" if x and "t05pct_ms" in x else "-",
                           fmt(x["r05pct"], 0) if x and "r05pct" in x else "-",
                           fmt(x["rounds_per_ms"]) if x and "rounds_per_ms" in x else "-"]
        if before is not None:
            b = before.get(f"BM_PlannerAnytime/{n}/iterations:1")
            lb, la = before.get(f"BM_Planner/lns/{n}"), m.get(f"BM_Planner/lns/{n}")
            row = [str(n), fmt(lb["cpu_time"], 2) if lb else "-", fmt(la["cpu_time"], 2) if la else "-"]
            for x, y in zip(cells(b), cells(a)):
                row += [x, y]
        else:
            row = [str(n)] + cells(a)
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    warm = [(n, m.get(f"BM_PlannerWarm/{n}/iterations:1")) for n in (50, 100, 200)]
    if any(w for _, w in warm):
        lines.append("Warm start, one planning iteration later: the previous instance solved with the default "
                     "100 rounds, then 5 viewpoints removed, 5 new ones added, the others and the start moved by "
                     "~0.3 m / 0.1 rad and gains by +-10%. Cold = cheapest insertion of all nodes; warm = the "
                     "previous tour mapped to the remaining nodes (`warmStartOrder`, RouteProblem::initial_order), "
                     "the new nodes by cheapest insertion. Reference = cold LNS 1 s (seed 1); the runs use seed 2 "
                     "(1 s limit; `> 1000` = not reached). 5 instances, medians (max).")
        lines.append("")
        lines.append("| N | first tour gap % cold | warm | within 0.5% ms cold | warm | 100 rounds gap % cold | warm | 100 rounds ms cold | warm |")
        lines.append("|---|---|---|---|---|---|---|---|---|")
        for n, w in warm:
            if not w:
                continue
            lines.append(f"| {n} | {fmt(w['cold_start_gap_pct'])} | {fmt(w['warm_start_gap_pct'])} | "
                         f"{fmt_t(w['cold_t05pct_ms'])} ({fmt_t(w['cold_t05pct_max_ms'])}) | "
                         f"{fmt_t(w['warm_t05pct_ms'])} ({fmt_t(w['warm_t05pct_max_ms'])}) | "
                         f"{fmt(w['cold_100r_gap_pct'])} | {fmt(w['warm_100r_gap_pct'])} | "
                         f"{fmt(w['cold_100r_ms'])} | {fmt(w['warm_100r_ms'])} |")
        lines.append("")
    lines.append("### TSPLIB literature set")
    lines.append("")
    lines.append("Closed MLP (return counted) by LNS with a 2 s limit and closed TSP by the TSP solver with a "
                 "1 s limit; gap to the literature value (proven optimum or best known, `mlp_tsp.md`); "
                 "`t best` = wall time of the last improvement. GILS-RVND s = published mean time to "
                 "reach the value [SSVO12].")
    lines.append("")
    lines.append("| instance | closed MLP ref | LNS gap % | t best ms | GILS-RVND s | TSP opt | TSP gap % | t best ms |")
    lines.append("|---|---|---|---|---|---|---|---|")
    mlp_gaps, tsp_gaps = [], []
    for name, mlp, tsp, gils in LITERATURE:
        a = m.get(f"BM_LiteratureMlp/{name}/iterations:1")
        b = m.get(f"BM_LiteratureTsp/{name}/iterations:1")
        if a:
            mlp_gaps.append(a["gap_pct"])
        if b:
            tsp_gaps.append(b["gap_pct"])
        lines.append(f"| {name} | {mlp} | {fmt(a['gap_pct']) if a else '-'} | "
                     f"{fmt(a['t_best_ms'], 0) if a else '-'} | {gils} | {tsp} | "
                     f"{fmt(b['gap_pct']) if b else '-'} | {fmt(b['t_best_ms'], 0) if b else '-'} |")
    if mlp_gaps:
        lines.append(f"| **mean / max** | | **{fmt(statistics.mean(mlp_gaps))} / {fmt(max(mlp_gaps))}** | | | | "
                     f"**{fmt(statistics.mean(tsp_gaps)) if tsp_gaps else '-'} / "
                     f"{fmt(max(tsp_gaps)) if tsp_gaps else '-'}** | |")
    lines.append("")
    a50 = m.get("BM_PlannerAnytime/50/iterations:1")
    a100 = m.get("BM_PlannerAnytime/100/iterations:1")
    if mlp_gaps and tsp_gaps:
        ok = lambda c: "met" if c else "NOT met"
        lines.append("Issue 6 targets: closed MLP mean gap <= 0.5% and max <= 2% within 2 s: "
                     f"{fmt(statistics.mean(mlp_gaps))}% / {fmt(max(mlp_gaps))}%, "
                     f"{ok(statistics.mean(mlp_gaps) <= 0.5 and max(mlp_gaps) <= 2.0)}; TSP mean gap <= 0.5% "
                     f"within 1 s: {fmt(statistics.mean(tsp_gaps))}%, {ok(statistics.mean(tsp_gaps) <= 0.5)}"
                     + (f"; N = 50 within 1% in 10 ms: median {fmt(a50['t1pct_ms'])} ms wall, "
                        f"{ok(a50['t1pct_ms'] <= 10.0)}" if a50 else "") + ".")
        if a100 and "t05pct_ms" in a100:
            lines.append("")
            lines.append(f"Issue 15 target: N = 100 within 0.5% of the 1 s best in 10 ms: median "
                         f"{fmt(a100['t05pct_ms'])} ms wall (max {fmt(a100['t05pct_max_ms'])}), "
                         f"{ok(a100['t05pct_ms'] <= 10.0)}"
                         + (f"; in CPU time (median rounds to 0.5% x the CPU time per round of "
                            f"`BM_Planner/lns/100`, an estimate free of the machine's load): "
                            f"{fmt(a100['r05pct'] * m['BM_Planner/lns/100']['cpu_time'] / 100.0, 1)} ms"
                            if "BM_Planner/lns/100" in m and "r05pct" in a100 else "") + ".")
        lines.append("")
    return "\n".join(lines) + "\n"


def write_section(doc, text):
    with open(doc) as f:
        content = f.read()
    start = content.find(SECTION)
    if start < 0:
        content = content.rstrip("\n") + "\n\n" + text
    else:
        end = content.find("\n## ", start + len(SECTION))
        content = content[:start] + text + (content[end + 1:] if end >= 0 else "")
    with open(doc, "w") as f:
        f.write(content)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--bench", default=os.path.join(ROOT, "build/bench/bench/bench_route"))
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--compare", help="an older bench_route binary: planner tables side by side")
    parser.add_argument("--compare-label", default="the previous bench_route binary",
                        help="how the table names the --compare binary")
    parser.add_argument("--json", default="/tmp/bench_route.json")
    parser.add_argument("--from-json", help="skip running, use this bench_route JSON output")
    parser.add_argument("--doc", default=os.path.join(ROOT, "docs/benchmarks.md"))
    args = parser.parse_args()
    path = args.from_json or args.json
    if not args.from_json:
        run_all(args.bench, args.repetitions, path, args.compare)
    context, m = medians(path)
    before = medians(path + ".before")[1] if os.path.exists(path + ".before") and (
        args.compare or args.from_json) else None
    command = f"scripts/bench_route_table.py --repetitions {args.repetitions}" + (
        " --compare OLD_BENCH" if before is not None else "")
    write_section(args.doc, table(context, m, args.repetitions, command, before, args.compare_label))
    print(f"wrote {args.doc}", file=sys.stderr)


if __name__ == "__main__":
    main()
