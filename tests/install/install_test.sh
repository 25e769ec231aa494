#!/usr/bin/env bash
# Installs sarbench the two ways a user does and uses it from outside the source tree (issue 21):
#   1. cmake --install into a temporary prefix, then builds and runs examples/consumer against it;
#   2. the Debian packages (cpack -G DEB), installed with apt-get: sarbench on PATH, its plotting script
#      found beside it, and the consumer built against /usr.
# Needs root (apt-get) for step 2; without root it runs step 1 only and says so. Usage: install_test.sh [BUILD]
set -euo pipefail
cd "$(dirname "$0")/../.."
SRC="$(pwd)"
BUILD="$(cd "${1:-build}" && pwd)"
WORK="$(mktemp -d)"
installed_debs=0
cleanup() {
  if [ "${installed_debs}" = 1 ]; then apt-get remove -y -q sarbench sarbench-dev >/dev/null || true; fi
  rm -rf "${WORK}"
}
trap cleanup EXIT

consumer() {  # consumer PREFIX LABEL: configure, build and run examples/consumer against PREFIX
  cmake -S "${SRC}/examples/consumer" -B "${WORK}/consumer-$2" -DCMAKE_PREFIX_PATH="$1" >/dev/null
  cmake --build "${WORK}/consumer-$2" -j"$(nproc)" >/dev/null
  # libompl leads the lookup order (sarbench::ompl's link option), or OMPL's informed samplers crash.
  readelf -d "${WORK}/consumer-$2/plan_forest" | grep -m1 NEEDED | grep -q libompl
  "${WORK}/consumer-$2/plan_forest" | tee "${WORK}/consumer-$2.out"
  grep -q "free over the full length: yes" "${WORK}/consumer-$2.out"
}

echo "== cmake --install into ${WORK}/prefix"
cmake --install "${BUILD}" --prefix "${WORK}/prefix" >/dev/null
"${WORK}/prefix/bin/sarbench" --version
test -r "${WORK}/prefix/share/sarbench/sarbench_plots.py"
test -r "${WORK}/prefix/lib/cmake/sarbench/sarbench-config.cmake"
consumer "${WORK}/prefix" prefix

if [ "$(id -u)" != 0 ]; then
  echo "SKIPPED: the Debian packages need root to install (apt-get)"
  exit 0
fi
echo "== Debian packages"
(cd "${BUILD}" && rm -f sarbench*.deb && cpack -G DEB >/dev/null)
debs=("${BUILD}"/sarbench_*_amd64.deb "${BUILD}"/sarbench-dev_*_amd64.deb)
ls -l "${debs[@]}"
DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${debs[@]}" >/dev/null
installed_debs=1
test "$(dpkg-query -W -f='${Status}' sarbench)" = "install ok installed"
# /usr/local/bin may hold a set-up install; the package's own binary is /usr/bin/sarbench.
/usr/bin/sarbench --version
cd "${WORK}"
/usr/bin/sarbench plan --world forest:seed=1 --inflate 0.099 --start=-18,0,1 --goal=19,0,1 \
  --planner bidir_astar --optimizer ego -o plan.json
/usr/bin/sarbench plot trajectory plan.json -o figs --format png
test -s figs/plan_trajectory.png || { ls figs; exit 1; }
consumer /usr deb
echo "install test passed"
