#!/usr/bin/env bash
# Soak: N consecutive episodes in one `stem bench --jobs 1` process, sampling its resident memory
# (VmRSS) once a second. Writes OUT/rss.csv (seconds, finished episodes, rss_mb) and prints the RSS
# after every 5th episode; fails when the RSS after the last episode exceeds the RSS after episode
# 5 by more than MAX_GROWTH_PCT percent (default 10).
#   usage: scripts/soak.sh STEM_BINARY [EPISODES=50] [OUT=out/soak]   (env: SOAK_SCENE, SOAK_METHOD,
#          SOAK_TIME_LIMIT, MAX_GROWTH_PCT)
set -euo pipefail
stem="${1:?usage: soak.sh STEM_BINARY [EPISODES] [OUT]}"
episodes="${2:-50}"
out="${3:-out/soak}"
scene="${SOAK_SCENE:-tests/data/mission/room.yaml}"
method="${SOAK_METHOD:-stem}"
limit="${SOAK_TIME_LIMIT:-20}"
max_growth="${MAX_GROWTH_PCT:-10}"
rm -rf "$out/bench"
mkdir -p "$out"
"$stem" bench --scenes "$scene" --methods "$method" --trials "$episodes" --time-limit "$limit" \
  --jobs 1 --quiet --no-plots --out "$out/bench" >"$out/bench.log" 2>&1 &
pid=$!
echo "seconds,episodes,rss_mb" >"$out/rss.csv"
start=$(date +%s)
while kill -0 "$pid" 2>/dev/null; do
  rss_kb=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  n=$( (find "$out/bench/episodes" -name '*.json' 2>/dev/null || true) | wc -l)
  [ -n "$rss_kb" ] && echo "$(($(date +%s) - start)),$n,$((rss_kb / 1024))" >>"$out/rss.csv"
  sleep 1
done
wait "$pid" || { echo "soak: stem bench failed"; cat "$out/bench.log"; exit 1; }
# Per-episode curve: the largest RSS sampled while k episodes were finished.
awk -F, -v every=5 -v maxg="$max_growth" -v total="$episodes" '
  NR > 1 { if ($3 > peak[$2]) peak[$2] = $3; last = $2 }
  END {
    printf "soak: %d episodes; RSS [MiB] after episode k (peak while k were finished):\n", total
    for (k = every; k <= last; k += every) if (k in peak) printf "  k=%-3d %d\n", k, peak[k]
    ref = peak[every]; end = peak[last]
    if (ref == 0) { print "soak: too few samples"; exit 1 }
    growth = 100.0 * (end - ref) / ref
    printf "soak: RSS %d MiB after episode %d, %d MiB at the end (%+.1f%%)\n", ref, every, end, growth
    if (growth > maxg) { printf "soak: FAIL: RSS grew more than %s%%\n", maxg; exit 1 }
    print "soak: PASS: flat resident memory"
  }' "$out/rss.csv"
