#!/usr/bin/env bash
# CI stage: builds the libFuzzer harnesses with clang (ASan + UBSan), runs each
# for a bounded time from the seed corpus (fuzz/corpus/), copies any crash into
# fuzz/regressions/ (replayed by tests/fuzz_regressions_test.cpp), and appends
# "PASSED FAILED" to $DCSERVO_TEST_TALLY (one count per harness).
# FUZZ_SECONDS (default 60) bounds each run.
set -uo pipefail
cd "$(dirname "$0")/../.."
seconds=${FUZZ_SECONDS:-60}
build=build-fuzz
tally=${DCSERVO_TEST_TALLY:-/dev/null}
mkdir -p "$build"
if ! CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDCSERVO_BUILD_FUZZERS=ON \
     -DDCSERVO_BUILD_TESTS=OFF -DDCSERVO_BUILD_PYTHON=OFF -DDCSERVO_BUILD_BENCHMARKS=OFF > "$build/configure.log" 2>&1 ||
   ! cmake --build "$build" -j"$(nproc)" --target fuzz_loader fuzz_controller > "$build/build.log" 2>&1; then
  tail -40 "$build/configure.log" "$build/build.log"; echo "0 2" >> "$tally"; exit 1
fi
passed=0; failed=0
for target in loader controller; do
  work="$build/corpus-$target"; rm -rf "$build/artifacts-$target"; mkdir -p "$work" "$build/artifacts-$target"
  log="$build/fuzz-$target.log"
  seeds=("fuzz/corpus/$target"); [[ $target == loader ]] && seeds+=(scenarios/paper scenarios/robust scenarios/sweeps)
  "$build/fuzz/fuzz_$target" "$work" "${seeds[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$build/artifacts-$target/" -print_final_stats=1 > "$log" 2>&1
  rc=$?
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
