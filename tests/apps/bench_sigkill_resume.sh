#!/usr/bin/env bash
# A `stem bench` killed with SIGKILL mid-run loses no finished episode: the episode files written
# before the kill are byte-identical after the resumed run, the resumed run counts them as
# already done and runs only the others, and the directory ends complete.
#   usage: bench_sigkill_resume.sh STEM_BINARY SCENE_FILE OUT_DIR
set -euo pipefail
stem="$1" scene="$2" out="$3"
trials=6
rm -rf "$out" "$out.before"
args=(bench --scenes "$scene" --methods greedy --trials "$trials" --time-limit 4 --jobs 1 --quiet
      --no-plots --out "$out")
"$stem" "${args[@]}" >"$out.first.log" 2>&1 &
pid=$!
# Kill as soon as two episodes are finished (the third is then running).
for _ in $(seq 6000); do
  n=$( (find "$out/episodes" -name '*.json' 2>/dev/null || true) | wc -l)
  [ "$n" -ge 2 ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.05
done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
(cd "$out/episodes" && sha256sum -- *.json) >"$out.before"
done_before=$(wc -l <"$out.before")
echo "killed with $done_before of $trials episodes finished"
if [ "$done_before" -lt 1 ] || [ "$done_before" -ge "$trials" ]; then
  echo "FAIL: the kill did not land mid-run ($done_before finished); first run log:"
  cat "$out.first.log"
  exit 1
fi
"$stem" "${args[@]}" >"$out.resume.log" 2>&1 || { cat "$out.resume.log"; exit 1; }
cat "$out.resume.log"
expected="stem bench: $((trials - done_before)) episodes run, $done_before already done, 0 remaining of $trials"
grep -qF "$expected" "$out.resume.log" || { echo "FAIL: expected '$expected'"; exit 1; }
(cd "$out/episodes" && sha256sum --quiet -c "$out.before") ||
  { echo "FAIL: an episode finished before the kill changed"; exit 1; }
after=$(find "$out/episodes" -name '*.json' | wc -l)
[ "$after" -eq "$trials" ] || { echo "FAIL: $after episode files, expected $trials"; exit 1; }
echo "PASS: $done_before finished episodes kept through SIGKILL, $trials complete after resume"
