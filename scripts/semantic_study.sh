#!/usr/bin/env bash
# The semantic study of docs/results.md (issue 13) in one command:
#   scripts/semantic_study.sh [OUT_DIR] [JOBS]      (default out/study, 2 jobs)
# Runs the paper protocol (2 scenes x 7 methods x 20 trials), the semantic ablation (switches of
# `stem` off / of `stem-paper` on, 10 trials of the paper scenes and seeds 0-4 of both generated
# families) and the generalisation protocol (seeds 0-19 of both families, 5 methods), then prints
# the tables. Every bench is resumable: re-running continues where it stopped.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-out/study}"
JOBS="${2:-2}"
STEM="${STEM:-build/release/apps/stem/stem}"
ABL=config/ablation
VARIANTS="$ABL/stem-no-belief.yaml,$ABL/stem-no-range.yaml,$ABL/stem-no-fallback.yaml"
VARIANTS="$VARIANTS,$ABL/stem-paper+belief.yaml,$ABL/stem-paper+range.yaml,$ABL/stem-paper+fallback.yaml"
GEN5=$(for f in earthquake-gen cave-gen; do for s in 0 1 2 3 4; do printf '%s:%s,' "$f" "$s"; done; done)
GEN5="${GEN5%,}"

"$STEM" bench --preset paper --jobs "$JOBS" --out "$OUT/paper"
"$STEM" bench --preset semantic-ablation --jobs "$JOBS" --out "$OUT/ablation"
"$STEM" bench --scenes "$GEN5" --methods "stem,stem-paper,$VARIANTS" --trials 1 --start-disc 0 \
  --start-yaw 0 --jobs "$JOBS" --out "$OUT/ablation-gen"
"$STEM" bench --preset generalisation --jobs "$JOBS" --out "$OUT/gen"

echo "## Comparison (paper scenes)"; scripts/study_tables.py "$OUT/paper"
echo; echo "## Semantic ablation (paper scenes, 10 trials)"
scripts/study_tables.py "$OUT/ablation"
echo; echo "## Semantic ablation (generated families, seeds 0-4)"
scripts/study_tables.py "$OUT/ablation-gen"
echo; echo "## Generalisation (seeds 0-19)"; scripts/study_tables.py "$OUT/gen"
