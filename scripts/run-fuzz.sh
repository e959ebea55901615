#!/usr/bin/env bash
# Runs every libFuzzer target of build/fuzz for N seconds each (make fuzz FUZZ_SECONDS=N) and fails
# on any finding (crash, sanitizer report, leak, timeout, out-of-memory). The seed corpus
# tests/fuzz/corpus/<target>/ is read, never written: new inputs go to build/fuzz/work/<target>/
# and findings to build/fuzz/findings/<target>/ (crash-*, leak-*, timeout-*, oom-*).
#   usage: scripts/run-fuzz.sh SECONDS [TARGET...]     (env: FUZZ_BUILD, FUZZ_TIMEOUT, FUZZ_JOBS)
set -uo pipefail
cd "$(dirname "$0")/.."
seconds="${1:?usage: run-fuzz.sh SECONDS [TARGET...]}"
shift
build="${FUZZ_BUILD:-build/fuzz}"
timeout_s="${FUZZ_TIMEOUT:-1}"  # a single input running longer than this is a hang
if [ "$#" -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in tests/fuzz/fuzz_*.cpp; do t="${f#tests/fuzz/fuzz_}"; targets+=("${t%.cpp}"); done
fi
failed=()
# Third-party leaks only (tests/lsan.supp); a leak with a stem frame is still a finding.
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
for t in "${targets[@]}"; do
  bin="$build/tests/fuzz/fuzz_$t"
  if [ ! -x "$bin" ]; then echo "run-fuzz: $bin missing (build the fuzz preset)"; exit 2; fi
  work="$build/work/$t" findings="$build/findings/$t"
  mkdir -p "$work" "$findings"
  dict=()
  [ -f "tests/fuzz/dict/$t.dict" ] && dict=(-dict="tests/fuzz/dict/$t.dict")
  log="$build/findings/$t.log"
  echo "run-fuzz: $t for ${seconds}s"
  # A malloc of more than 2 GiB or an RSS above it is a finding (-malloc_limit_mb defaults to it).
  "$bin" -max_total_time="$seconds" -timeout="$timeout_s" -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$findings/" "${dict[@]}" \
    "$work" "tests/fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  grep -E '^stat::(number_of_executed_units|peak_rss_mb|new_units_added)|^#[0-9]+.*DONE' "$log" |
    sed "s/^/  $t: /"
  grep -E 'cov: [0-9]+' -o "$log" | tail -n 1 | sed "s/^/  $t: /"
  if [ "$rc" -ne 0 ]; then
    echo "run-fuzz: $t FAILED (exit $rc); log $log; findings:"
    ls "$findings"
    grep -E '^==[0-9]+==ERROR|^SUMMARY|runtime error|fuzz: ' "$log" | head -n 5
    failed+=("$t")
  fi
done
if [ "${#failed[@]}" -gt 0 ]; then
  echo "run-fuzz: findings in ${failed[*]} (inputs in $build/findings/)"
else
  echo "run-fuzz: ${#targets[@]} targets, ${seconds}s each, no finding"
fi
echo "fuzz: $((${#targets[@]} - ${#failed[@]})) passed, ${#failed[@]} failed"
[ "${#failed[@]}" -eq 0 ]
