#!/usr/bin/env bash
# Benchmarks: builds the Google Benchmark suite (Release) and runs it, then the
# side by side with the peers on the sixteen paper runs: the plain NumPy loop
# and the Numba-compiled loop (python3-numba), in one run of compare.py.
#   scripts/bench.sh [--duration S] [--repetitions N] [--no-numpy] [--no-peers] [--filter REGEX]
# --duration: seconds per paper run in the comparison (default 10; the
#   NumPy loop needs about a minute for 16 × 10 s). --no-numpy: the Numba peer
#   only. Build folder: $BUILD_DIR (default build-perf). Results:
#   docs/performance.md explains them.
set -euo pipefail
cd "$(dirname "$0")/.."
duration=10
repetitions=5
numpy=1
peers=1
filter=.
while (($#)); do
  case "$1" in
    --duration) duration=$2; shift 2 ;;
    --repetitions) repetitions=$2; shift 2 ;;
    --no-numpy) numpy=0; shift ;;
    --no-peers) peers=0; shift ;;
    --filter) filter=$2; shift 2 ;;
    *) sed -n '2,10p' "$0"; exit 2 ;;
  esac
done
build=${BUILD_DIR:-build-perf}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DDCSERVO_BUILD_BENCHMARKS=ON > /dev/null
cmake --build "$build" -j"$(nproc)" --target dcservo_bench dcservo_paper_runs
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
"$build/bench/dcservo_bench" --benchmark_filter="$filter" --benchmark_repetitions="$repetitions" \
  --benchmark_report_aggregates_only=true --benchmark_display_aggregates_only=true
if ((peers)); then
  list=()
  ((numpy)) && list+=(numpy)
  if /usr/bin/python3 -c "import numba" 2> /dev/null; then list+=(numba); else echo "(no python3-numba: the Numba peer is left out)"; fi
  list=$(IFS=,; echo "${list[*]}")
  echo "== side by side with the peers ($list; /usr/bin/python3, $duration s per run)"
  /usr/bin/python3 bench/reference/compare.py --runner "$build/bench/dcservo_paper_runs" --duration "$duration" --peers "$list"
fi
