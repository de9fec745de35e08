#!/usr/bin/env bash
# Benchmarks: builds the Google Benchmark suite (Release) and runs it, then the
# side by side with the plain NumPy loop on the sixteen paper runs.
#   scripts/bench.sh [--duration S] [--repetitions N] [--no-numpy] [--filter REGEX]
# --duration: seconds per paper run in the NumPy comparison (default 10; the
#   NumPy loop needs about a minute for 16 × 10 s). Build folder: $BUILD_DIR
#   (default build-perf). Results: docs/performance.md explains them.
set -euo pipefail
cd "$(dirname "$0")/.."
duration=10
repetitions=5
numpy=1
filter=.
while (($#)); do
  case "$1" in
    --duration) duration=$2; shift 2 ;;
    --repetitions) repetitions=$2; shift 2 ;;
    --no-numpy) numpy=0; shift ;;
    --filter) filter=$2; shift 2 ;;
    *) sed -n '2,8p' "$0"; exit 2 ;;
  esac
done
build=${BUILD_DIR:-build-perf}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DDCSERVO_BUILD_BENCHMARKS=ON > /dev/null
cmake --build "$build" -j"$(nproc)" --target dcservo_bench dcservo_paper_runs
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
"$build/bench/dcservo_bench" --benchmark_filter="$filter" --benchmark_repetitions="$repetitions" \
  --benchmark_report_aggregates_only=true --benchmark_display_aggregates_only=true
if ((numpy)); then
  echo "== side by side with the NumPy loop (/usr/bin/python3, $duration s per run)"
  /usr/bin/python3 bench/reference/compare.py --runner "$build/bench/dcservo_paper_runs" --duration "$duration"
fi
