#!/bin/bash
# A sweep on a real one-node Slurm cluster, end to end (docs/clusters.md):
#   1. installs slurm-wlm and munge if they are missing (Debian's packages; skips, saying why, where that
#      cannot be done), starts munged, slurmctld and slurmd on localhost from tests/distributed/slurm.conf.in
#      in a private folder;
#   2. runs tests/distributed/sweep_suite.json unsharded, then as an array of 3 shards with
#      examples/slurm_sweep.sh, and cancels shard 1 mid-run;
#   3. checks that the merge job fails and names the shard, that the cancelled shard stopped cleanly
#      (journal kept, no report), finishes the sweep by rerunning examples/slurm_sweep.sh, and checks that
#      the merged report agrees with the unsharded one in every deterministic field (sarbench report diff);
#   4. stops the daemons it started.
# Usage: tests/distributed/slurm_e2e.sh (SARBENCH: the executable, default build/sarbench; SARBENCH_SLURM_KEEP=1
# keeps the cluster's folder). About a minute.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
SB="$(realpath "${SARBENCH:-$ROOT/build/sarbench}")"
SUITE="$ROOT/tests/distributed/sweep_suite.json"
N=3
PORT="${SARBENCH_SLURM_PORT:-16817}"

say() { echo "slurm_e2e: $*"; }
skip() {
  say "SKIPPED: $*"
  exit 0
}

[ -x "$SB" ] || {
  echo "slurm_e2e: $SB is not an executable (build first, or set SARBENCH)" >&2
  exit 2
}
[ "$(id -u)" = 0 ] || skip "the one-node cluster's daemons run as root; run this as root"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  command -v apt-get >/dev/null || skip "slurm-wlm and munge are not installed and there is no apt-get"
  say "installing slurm-wlm and munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null ||
    skip "apt-get could not install slurm-wlm and munge"
fi
for p in "$PORT" $((PORT + 1)); do
  if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
    skip "port $p is in use (set SARBENCH_SLURM_PORT to another base port)"
  fi
done

W="$(mktemp -d /tmp/sarbench-slurm.XXXXXX)"
chmod 755 "$W"
mkdir -p "$W/state" "$W/spool"
export SLURM_CONF="$W/slurm.conf"
mem_mib=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
sed -e "s|@DIR@|$W|g" -e "s|@CPUS@|$(nproc)|" -e "s|@MEM@|$mem_mib|" -e "s|@PORT1@|$((PORT + 1))|" \
  -e "s|@PORT@|$PORT|" "$ROOT/tests/distributed/slurm.conf.in" >"$SLURM_CONF"

stop_daemons() {
  local rc=$?
  scancel --quiet --user=root 2>/dev/null || true
  for d in slurmd slurmctld munged; do
    [ -f "$W/$d.pid" ] && kill "$(cat "$W/$d.pid")" 2>/dev/null || true
  done
  for d in slurmd slurmctld munged; do
    for _ in $(seq 50); do
      [ -f "$W/$d.pid" ] && kill -0 "$(cat "$W/$d.pid")" 2>/dev/null || break
      sleep 0.1
    done
  done
  if [ "$rc" -ne 0 ] || [ -n "${SARBENCH_SLURM_KEEP:-}" ]; then
    for f in "$W"/sweep/*.out "$W/slurmctld.log" "$W/slurmd.log"; do
      [ -f "$f" ] && { echo "--- $f (last lines)" && tail -n 15 "$f"; } >&2
    done
    echo "slurm_e2e: files kept in $W" >&2
  else
    rm -rf "$W"
  fi
}
trap stop_daemons EXIT
fail() {
  echo "slurm_e2e: FAILED: $*" >&2
  exit 1
}

# A one-second poll until the command succeeds, for at most $1 seconds.
wait_for() {
  local limit=$1 what=$2
  shift 2
  for ((t = 0; t < limit * 10; t++)); do
    "$@" && return 0
    sleep 0.1
  done
  fail "timed out after ${limit} s waiting for $what"
}
job_state() { scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -n 1 | cut -d= -f2; }
job_ended() {
  case "$(job_state "$1")" in
  COMPLETED | FAILED | CANCELLED | TIMEOUT | OUT_OF_MEMORY | NODE_FAIL) return 0 ;;
  *) return 1 ;;
  esac
}
node_idle() { [ "$(sinfo -h -o %T 2>/dev/null)" = idle ]; }
runs_in() { grep -c '"type": *"run"' "$1" 2>/dev/null || true; }
journal_has_runs() { [ "$(runs_in "$1")" -ge "$2" ] 2>/dev/null; }

say "starting munged, slurmctld and slurmd in $W (ports $PORT, $((PORT + 1)))"
dd if=/dev/urandom of="$W/munge.key" bs=1024 count=1 status=none
chmod 600 "$W/munge.key"
/usr/sbin/munged --force --key-file="$W/munge.key" --socket="$W/munge.socket" --pid-file="$W/munged.pid" \
  --log-file="$W/munged.log" --seed-file="$W/munged.seed" || skip "munged does not start here ($W/munged.log)"
/usr/sbin/slurmctld -i || skip "slurmctld does not start here"
/usr/sbin/slurmd -N localhost || skip "slurmd does not start here"
wait_for 60 "the node to be idle" node_idle
say "cluster up: $(sinfo -h -o '%P %D node, %c CPUs, %T')"

start=$SECONDS
"$SB" bench "$SUITE" --no-progress -o "$W/full.json" 2>"$W/full.log"
say "unsharded run: $((SECONDS - start)) s"

cd "$ROOT"
start=$SECONDS
SARBENCH="$SB" examples/slurm_sweep.sh "$SUITE" "$W/sweep" "$N" | sed 's/^/  /'
array="$(head -n 1 "$W/sweep/slurm_jobs")"
merge="$(tail -n 1 "$W/sweep/slurm_jobs")"
journal="$W/sweep/shard_1.json.journal.jsonl"
wait_for 120 "shard 1 to journal its first runs" journal_has_runs "$journal" 2
[ ! -f "$W/sweep/shard_1.json" ] || fail "shard 1 finished before it could be cancelled: lengthen the suite"
scancel "${array}_1"
say "cancelled task ${array}_1 after $(runs_in "$journal") runs"
wait_for 300 "the merge job $merge to end" job_ended "$merge"
[ "$(job_state "$merge")" = FAILED ] || fail "the merge of the incomplete sweep ended $(job_state "$merge"), not FAILED"
grep -q "runs are missing: shard 1/$N has" "$W/sweep/merge-$merge.out" ||
  fail "the merge did not name shard 1 ($(tail -n 2 "$W/sweep/merge-$merge.out"))"
grep -q "interrupted after .* the journal .* is consistent" "$W/sweep/slurm-${array}_1.out" ||
  fail "the cancelled shard did not stop cleanly ($(tail -n 2 "$W/sweep/slurm-${array}_1.out"))"
[ -f "$journal" ] && [ ! -f "$W/sweep/shard_1.json" ] && [ ! -f "$W/sweep/report.json" ] ||
  fail "after the cancel: expected shard 1's journal and no shard 1 report or merged report"
say "the merge failed as it must: $(grep -o 'runs are missing: [^:]*' "$W/sweep/merge-$merge.out")"

SARBENCH="$SB" examples/slurm_sweep.sh "$SUITE" "$W/sweep" "$N" | sed 's/^/  /'
resumed="$(head -n 1 "$W/sweep/slurm_jobs")"
merge="$(tail -n 1 "$W/sweep/slurm_jobs")"
wait_for 300 "the merge job $merge to end" job_ended "$merge"
[ "$(job_state "$merge")" = COMPLETED ] || fail "the final merge ended $(job_state "$merge")"
grep -q "runs came from the journal" "$W/sweep/slurm-${resumed}_1.out" ||
  fail "the resubmitted shard 1 did not resume from its journal"
[ -f "$W/sweep/table2.md" ] || fail "no Table II after the merge"
"$SB" report diff "$W/full.json" "$W/sweep/report.json" | sed 's/^/  /' ||
  fail "the merged report differs from the unsharded one"
say "sharded sweep with a cancelled task: $((SECONDS - start)) s; the merged report equals the unsharded one"
say "PASSED"
