#!/bin/bash
# dcservo sweep as a Slurm job array (docs/sweeps.md): array task k runs
# shard k of N (`dcservo sweep FILE --shard k/N`, N = the array's size), and
# one dependent job merges the shards into OUT.
#
#   jid=$(sbatch --parsable --array=0-15 scripts/slurm/sweep.sbatch SWEEP.toml OUT)
#   sbatch --dependency=afterok:$jid --export=ALL,DCSERVO_SWEEP_MERGE=16 scripts/slurm/sweep.sbatch SWEEP.toml OUT
#
# Shard k writes OUT.shards/k/ (runs.csv, summary.json); the merge writes OUT/
# (the same files as one whole `dcservo sweep SWEEP.toml --out OUT`).
# Environment: DCSERVO (the dcservo binary, default `dcservo` on PATH),
# SLURM_CPUS_PER_TASK (threads per task, default every core of the node).
#SBATCH --job-name=dcservo-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=dcservo-sweep-%A_%a.out
set -euo pipefail

sweep_file=${1:?usage: sweep.sbatch SWEEP.toml OUT}
out=${2:?usage: sweep.sbatch SWEEP.toml OUT}
dcservo=${DCSERVO:-dcservo}
jobs=${SLURM_CPUS_PER_TASK:-0}

if [[ -n "${DCSERVO_SWEEP_MERGE:-}" ]]; then
  count=$DCSERVO_SWEEP_MERGE
  dirs=()
  for ((k = 0; k < count; k++)); do dirs+=("$out.shards/$k"); done
  exec "$dcservo" sweep merge "${dirs[@]}" --out "$out"
fi

task=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-(N-1), or set DCSERVO_SWEEP_MERGE=N to merge}
count=${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set (Slurm sets it for job arrays)}
# An array may start at another index (--array=1-16): shard numbers are offsets from its minimum.
first=${SLURM_ARRAY_TASK_MIN:-0}
shard=$((task - first))
mkdir -p "$out.shards"
exec "$dcservo" sweep "$sweep_file" --shard "$shard/$count" --jobs "$jobs" --out "$out.shards/$shard" --quiet
