#!/usr/bin/env bash
# CI stage: builds the libFuzzer harnesses with clang (ASan + UBSan, coverage
# in libdcservo and the harnesses), runs each for a bounded time from the seed
# corpus (fuzz/corpus/), copies any crash into fuzz/regressions/ (replayed by
# tests/scenario/fuzz_regressions_test.cpp), and appends "PASSED FAILED" to
# $DCSERVO_TEST_TALLY (one count per harness).
# FUZZ_SECONDS (default 60) bounds each run; the two harnesses run at once.
set -uo pipefail
cd "$(dirname "$0")/../.."
seconds=${FUZZ_SECONDS:-60}
tally=${DCSERVO_TEST_TALLY:-/dev/null}
# The clang build shared with sanitizers.sh; its flags and why: scripts/sanitized-build.sh.
build=$(bash scripts/sanitized-build.sh) || { echo "0 2" >> "$tally"; exit 1; }
if ! cmake --build "$build" -j"$(nproc)" --target fuzz_loader fuzz_controller > "$build/build-fuzz.log" 2>&1; then
  grep -E "error" "$build/build-fuzz.log" | head -40; tail -20 "$build/build-fuzz.log"; echo "0 2" >> "$tally"; exit 1
fi
# fuzz_one TARGET: one harness for $seconds from its seeds; its exit status in $build/fuzz-TARGET.rc.
fuzz_one() {
  local target=$1 work="$build/corpus-$1" log="$build/fuzz-$1.log"
  rm -rf "$build/artifacts-$target"; mkdir -p "$work" "$build/artifacts-$target"
  local seeds=("fuzz/corpus/$target"); [[ $target == loader ]] && seeds+=(scenarios/paper scenarios/robust scenarios/sweeps)
  "$build/fuzz/fuzz_$target" "$work" "${seeds[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$build/artifacts-$target/" -print_final_stats=1 > "$log" 2>&1
  echo $? > "$build/fuzz-$target.rc"
}
# The harnesses run side by side, one per core.
for target in loader controller; do fuzz_one "$target" & done
wait
passed=0; failed=0
for target in loader controller; do
  log="$build/fuzz-$target.log"
  rc=$(cat "$build/fuzz-$target.rc" 2>/dev/null || echo 1)
  execs=$(grep -E "stat::number_of_executed_units" "$log" | awk '{print $2}')
  echo "fuzz_$target: exit $rc, ${execs:-?} executions in ${seconds} s"
  crashes=$(find "$build/artifacts-$target" -type f | wc -l)
  if ((rc != 0 || crashes > 0)); then
    failed=$((failed + 1))
    for f in "$build/artifacts-$target"/*; do
      [[ -f "$f" ]] && cp "$f" "fuzz/regressions/$target/$(basename "$f")" && echo "kept $f as fuzz/regressions/$target/$(basename "$f")"
    done
    tail -30 "$log"
  else
    passed=$((passed + 1))
  fi
done
echo "$passed $failed" >> "$tally"
((failed == 0))
