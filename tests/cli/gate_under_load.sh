#!/usr/bin/env bash
# The gate's verdict does not depend on machine load: with two busy loops per core running, the gate suite
# still passes against the committed baseline (deterministic metrics exactly; timing ratios as medians of
# per-query ratios, best of up to three repetitions). Usage: gate_under_load.sh SARBENCH SOURCE_DIR
set -euo pipefail
SB="$1"
SRC="$2"
TMP="$(mktemp -d)"
HOGS=()
cleanup() {
  for p in "${HOGS[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$TMP"
}
trap cleanup EXIT
for _ in $(seq 1 $((2 * $(nproc)))); do
  (while :; do :; done) &
  HOGS+=($!)
done
CURRENT=()
for rep in 1 2 3; do
  "$SB" --quiet bench "$SRC/results/gate/suite.json" --jobs "$(nproc)" --no-progress -o "$TMP/c$rep.json"
  CURRENT+=(--current "$TMP/c$rep.json")
  rc=0
  "$SB" gate --baseline "$SRC/results/gate/baseline.json" "${CURRENT[@]}" --rules "$SRC/results/gate/rules.json" || rc=$?
  if [ "$rc" = 0 ]; then echo "gate passed under load after $rep run(s)"; exit 0; fi
  [ "$rc" = 4 ] || exit "$rc"
done
exit 1
