#!/bin/bash
# A sarbench sweep as a Slurm job array: one shard per array task, then one merge job.
#
#   sbatch --array=0-15 examples/slurm_sweep.sh my_suite.json results/sweep
#   (the script submits the merge itself, after every array task has ended)
#
# Each task runs `sarbench bench SUITE --shard i/N`, with i/N taken from SLURM_ARRAY_TASK_ID and
# SLURM_ARRAY_TASK_COUNT. A task cut short by its time limit gets SIGTERM, stops cleanly and keeps its
# journal: resubmit the same array index and it resumes (--resume) without repeating finished runs.
#SBATCH --job-name=sarbench
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
SUITE="${1:?usage: sbatch --array=0-N examples/slurm_sweep.sh SUITE OUTDIR}"
OUT="${2:?usage: sbatch --array=0-N examples/slurm_sweep.sh SUITE OUTDIR}"
SB="${SARBENCH:-build/sarbench}"
mkdir -p "$OUT"
i="$SLURM_ARRAY_TASK_ID"
[ -f "$OUT/shard_$i.json" ] || "$SB" bench "$SUITE" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --no-progress -o "$OUT/shard_$i.json"
# The first task to start queues the merge, to run once the whole array has ended.
if [ "$i" = "${SLURM_ARRAY_TASK_MIN:-0}" ]; then
  sbatch --dependency="afterany:${SLURM_ARRAY_JOB_ID}" --job-name=sarbench-merge --output="$OUT/merge.out" \
    --wrap "$SB report merge $OUT/shard_*.json -o $OUT/report.json && $SB report table2 $OUT/report.json -o $OUT/table2.md"
fi
