#!/bin/bash
# A sarbench sweep in N shards with GNU parallel, on this machine or several (--sshlogin), then merged.
#
#   examples/parallel_sweep.sh SUITE OUTDIR [N]
#
# Every shard is its own process (`--shard i/N`); running the command again resumes shards that were cut
# short (after a failure, Ctrl-C or a lost host) and merges once every shard has its report.
# Across hosts, add e.g. `--sshlogin 8/host1,8/host2 --workdir .` (the suite and sarbench must exist there,
# and the shard reports must come back: `--return "$OUT/shard_{}.json"`).
set -euo pipefail
SUITE="${1:?usage: examples/parallel_sweep.sh SUITE OUTDIR [N]}"
OUT="${2:?usage: examples/parallel_sweep.sh SUITE OUTDIR [N]}"
N="${3:-$(nproc)}"
SB="${SARBENCH:-build/sarbench}"
mkdir -p "$OUT"
# When a shard fails, the others are asked to stop (SIGTERM, not parallel's default SIGKILL 350 ms later):
# each lets its runs in flight finish, keeps its journal and says so; up to 10 minutes are allowed for that.
# --ungroup passes their messages through as they come.
if ! seq 0 $((N - 1)) | parallel --halt now,fail=1 --termseq TERM,600000,KILL,25 --ungroup \
  "[ -f $OUT/shard_{}.json ] || exec $SB bench $SUITE --shard {}/$N --resume --no-progress -o $OUT/shard_{}.json"; then
  echo "parallel_sweep.sh: a shard failed (its error is above); the others stopped after their runs in flight" \
    "and kept their journals in $OUT. Fix the cause and run the same command again: finished runs are not" \
    "repeated." >&2
  exit 1
fi
"$SB" report merge "$OUT"/shard_*.json -o "$OUT/report.json"
"$SB" report table2 "$OUT/report.json" -o "$OUT/table2.md"
echo "merged: $OUT/report.json, $OUT/table2.md"
