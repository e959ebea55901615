#!/usr/bin/env bash
# The semantic study of docs/results.md (issue 13) in one command:
#   scripts/semantic_study.sh [OUT_DIR] [JOBS]      (default out/study, 2 jobs)
# Runs the paper protocol (2 scenes x 7 methods x 20 trials, full episodes: t* and t_f), the
# generalisation protocol (seeds 0-19 of both generated families, 5 methods, episodes end at the
# target: success and t* only) and the semantic ablation (stem and stem-paper with each switch of
# `stem` off / on, 5 trials of the paper scenes, ending at the target), then prints the tables.
# Every bench is resumable: re-running continues where it stopped.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-out/study}"
JOBS="${2:-2}"
STEM="${STEM:-build/release/apps/stem/stem}"

"$STEM" bench --preset paper --jobs "$JOBS" --out "$OUT/paper"
"$STEM" bench --preset generalisation --stop-on-target --jobs "$JOBS" --out "$OUT/gen"
"$STEM" bench --preset semantic-ablation --trials 5 --stop-on-target --jobs "$JOBS" \
  --out "$OUT/ablation"

echo "## Comparison (paper scenes)"; scripts/study_tables.py "$OUT/paper"
echo; echo "## Generalisation (seeds 0-19, one trial each)"; scripts/study_tables.py "$OUT/gen"
echo; echo "## Semantic ablation (paper scenes, 5 trials)"; scripts/study_tables.py "$OUT/ablation"
