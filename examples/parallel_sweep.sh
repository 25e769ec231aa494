#!/bin/bash
# A sarbench sweep in N shards with GNU parallel, on this machine or several (--sshlogin), then merged.
#
#   examples/parallel_sweep.sh SUITE OUTDIR [N]
#
# Every shard is its own process (`--shard i/N`); rerunning the command resumes shards that were cut short.
# Across hosts, add e.g. `--sshlogin 8/host1,8/host2 --workdir .` (the suite and sarbench must exist there,
# and the shard reports must come back: `--return "$OUT/shard_{}.json"`).
set -euo pipefail
SUITE="${1:?usage: examples/parallel_sweep.sh SUITE OUTDIR [N]}"
OUT="${2:?usage: examples/parallel_sweep.sh SUITE OUTDIR [N]}"
N="${3:-$(nproc)}"
SB="${SARBENCH:-build/sarbench}"
mkdir -p "$OUT"
seq 0 $((N - 1)) | parallel --halt now,fail=1 --line-buffer \
  "[ -f $OUT/shard_{}.json ] || $SB bench $SUITE --shard {}/$N --resume --no-progress -o $OUT/shard_{}.json"
"$SB" report merge "$OUT"/shard_*.json -o "$OUT/report.json"
"$SB" report table2 "$OUT/report.json" -o "$OUT/table2.md"
echo "merged: $OUT/report.json, $OUT/table2.md"
