#!/bin/bash
# A sarbench sweep on a Slurm cluster: one shard per array task, then one merge job. Run it where you submit
# jobs (the login node), not through sbatch:
#
#   examples/slurm_sweep.sh SUITE OUTDIR N [SBATCH_OPTION...]
#   examples/slurm_sweep.sh my_suite.json results/sweep 16 --time=02:00:00 --mem=4G --cpus-per-task=2
#
# It submits every shard of OUTDIR that has no report yet as one job array (task i runs
# `sarbench bench SUITE --shard i/N --resume -o OUTDIR/shard_i.json`) and a merge job that starts when the
# array has ended and writes OUTDIR/report.json and OUTDIR/table2.md. The merge fails, saying which shards
# lack runs, if any task was cancelled, timed out or failed. Whatever happened, the same command finishes
# the sweep: it resubmits only the unfinished shards (they resume from their journals) and a new merge.
# SBATCH options go to both jobs; SARBENCH_BENCH_OPTIONS (e.g. "--memory-budget 3500") to every shard's bench.
# docs/clusters.md has the workflow, array limits, memory and journals.
set -euo pipefail
usage="usage: examples/slurm_sweep.sh SUITE OUTDIR N [SBATCH_OPTION...]"
mode=submit
case "${1:-}" in --task | --merge) mode="${1#--}" && shift ;; esac
SUITE="${1:?$usage}"
OUT="${2:?$usage}"
N="${3:?$usage}"
shift 3
if ! [[ "$N" =~ ^[1-9][0-9]*$ ]]; then
  echo "slurm_sweep.sh: N (the shard count) must be a positive integer, not '$N'" >&2
  exit 2
fi
SB="${SARBENCH:-build/sarbench}"
again="${SARBENCH_SWEEP_AGAIN:-examples/slurm_sweep.sh $SUITE $OUT $N}"

# "0-3,5,7-9" for the indices given in increasing order.
ranges() {
  local out="" first="" last=""
  for i in "$@"; do
    if [ -n "$last" ] && [ "$i" -eq $((last + 1)) ]; then
      last=$i
      continue
    fi
    [ -z "$first" ] || out+="${out:+,}$first$([ "$last" = "$first" ] || echo "-$last")"
    first=$i
    last=$i
  done
  [ -z "$first" ] || out+="${out:+,}$first$([ "$last" = "$first" ] || echo "-$last")"
  echo "$out"
}

case $mode in
task)
  i="${SLURM_ARRAY_TASK_ID:?slurm_sweep.sh --task runs inside a Slurm array task}"
  # exec: sarbench itself gets Slurm's SIGTERM (time limit, scancel), lets its runs in flight finish and
  # keeps a consistent journal; a wrapper shell would die at once, and the merge could start while the
  # last runs are still being written.
  # shellcheck disable=SC2086 # SARBENCH_BENCH_OPTIONS is a list of options
  exec "$SB" bench "$SUITE" --shard "$i/$N" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --no-progress \
    -o "$OUT/shard_$i.json" ${SARBENCH_BENCH_OPTIONS:-}
  ;;
merge)
  inputs=()
  for ((i = 0; i < N; i++)); do
    if [ -f "$OUT/shard_$i.json" ]; then
      inputs+=("$OUT/shard_$i.json")
    elif [ -f "$OUT/shard_$i.json.journal.jsonl" ]; then
      inputs+=("$OUT/shard_$i.json.journal.jsonl")  # a shard cut short: its finished runs
    fi
  done
  if [ ${#inputs[@]} -eq 0 ] || ! "$SB" report merge "${inputs[@]}" -o "$OUT/report.json"; then
    echo "slurm_sweep.sh: the sweep in $OUT is not complete (see $OUT/slurm-*.out); finish it with: $again" >&2
    exit 1
  fi
  exec "$SB" report table2 "$OUT/report.json" -o "$OUT/table2.md" --csv "$OUT/table2.csv"
  ;;
esac

# Submission.
command -v sbatch >/dev/null || {
  echo "slurm_sweep.sh: sbatch not found: run this where Slurm jobs are submitted" >&2
  exit 2
}
SB="$(realpath "$(command -v "$SB" || echo "$SB")")"
[ -x "$SB" ] || {
  echo "slurm_sweep.sh: $SB is not an executable (set SARBENCH=path/to/sarbench)" >&2
  exit 2
}
"$SB" bench "$SUITE" --print-suite >/dev/null  # a bad suite fails here, not in every task
mkdir -p "$OUT"
OUT="$(realpath "$OUT")"
[ "${SUITE#builtin:}" != "$SUITE" ] || SUITE="$(realpath "$SUITE")"
self="$(realpath "$0")"
export SARBENCH="$SB" SARBENCH_SWEEP_AGAIN="$self $SUITE $OUT $N"

# A sweep whose jobs are still queued or running is not submitted twice.
if [ -s "$OUT/slurm_jobs" ]; then
  active="$(squeue -h -o %A -j "$(paste -sd, "$OUT/slurm_jobs")" 2>/dev/null | sort -u | paste -sd, || true)"
  if [ -n "$active" ]; then
    echo "slurm_sweep.sh: jobs $active of this sweep are still queued or running: wait for them (or scancel" \
      "them) and run this again" >&2
    exit 1
  fi
fi

todo=()
for ((i = 0; i < N; i++)); do [ -f "$OUT/shard_$i.json" ] || todo+=("$i"); done
if [ ${#todo[@]} -eq 0 ] && [ -f "$OUT/report.json" ]; then
  echo "the sweep is complete: $OUT/report.json"
  exit 0
fi
jobs=()
dependency=()
if [ ${#todo[@]} -gt 0 ]; then
  array="$(ranges "${todo[@]}")${SARBENCH_ARRAY_LIMIT:+%$SARBENCH_ARRAY_LIMIT}"
  # --signal: SIGTERM a minute before the time limit, so that the runs in flight finish in time.
  id="$(sbatch --parsable --array="$array" --job-name=sarbench-shard --output="$OUT/slurm-%A_%a.out" \
    --signal=B:TERM@60 "$@" "$self" --task "$SUITE" "$OUT" "$N")"
  jobs+=("${id%%;*}")
  dependency=(--dependency="afterany:${id%%;*}")
  echo "submitted shards $array of $N as array job ${id%%;*}"
fi
id="$(sbatch --parsable "${dependency[@]}" --job-name=sarbench-merge --output="$OUT/merge-%j.out" "$@" \
  "$self" --merge "$SUITE" "$OUT" "$N")"
jobs+=("${id%%;*}")
printf '%s\n' "${jobs[@]}" >"$OUT/slurm_jobs"
echo "submitted the merge as job ${id%%;*}: it writes $OUT/report.json and $OUT/table2.md"
