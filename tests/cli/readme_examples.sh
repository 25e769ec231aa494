#!/usr/bin/env bash
# Runs every `sarbench ...` example of the README's command table as written, with the sarbench under test
# first on PATH, from a scratch folder beside the checkout (so ../shared/data resolves as in the checkout,
# and out/ is the scratch folder's). Examples that read results/table2.json (written by the main job) are
# skipped when it is absent. Usage: readme_examples.sh SARBENCH_BINARY SOURCE_DIR
set -uo pipefail
bin="$1"
src="$(cd "$2" && pwd)"
work="$(mktemp -d "$(dirname "${src}")/.sarbench-readme-XXXXXX")"
trap 'rm -rf "${work}"' EXIT
if [ ! -d "${work}/../shared/data/worlds" ]; then
  echo "SKIPPED: ../shared/data is not beside the checkout"
  exit 0
fi
ln -s "${src}/examples" "${work}/examples"
ln -s "${src}/results" "${work}/results"
mkdir -p "${work}/bin"
ln -s "${bin}" "${work}/bin/sarbench"
export PATH="${work}/bin:${PATH}"
cd "${work}"

mapfile -t cmds < <(grep '^| `' "${src}/README.md" | grep -o '`sarbench [^`]*`' | sed 's/^`//; s/`$//' |
                    grep -v '^sarbench [a-z-]*$' | grep ' ')
failed=0
ran=0
for cmd in "${cmds[@]}"; do
  if [[ "${cmd}" == *results/table2.json* && ! -f "${src}/results/table2.json" ]]; then
    echo "skipped (no results/table2.json; run the main job): ${cmd}"
    continue
  fi
  start=$(date +%s)
  bash -c "${cmd}" >"${work}/stdout" 2>"${work}/stderr"
  rc=$?
  if [ "${rc}" = 0 ]; then
    echo "ok ($(($(date +%s) - start)) s): ${cmd}"
    ran=$((ran + 1))
  elif [ "${rc}" = 4 ] && [[ "${cmd}" == *"sarbench gate"* ]]; then
    # The gate's documented answer when only timing ratios moved (a loaded machine): the command worked.
    echo "ok, timing ratios only (exit 4) ($(($(date +%s) - start)) s): ${cmd}"
    ran=$((ran + 1))
  else
    echo "FAILED (exit ${rc}): ${cmd}"
    tail -5 "${work}/stderr"
    failed=1
  fi
done
echo "${ran} README examples ran"
[ "${ran}" -ge 15 ] || { echo "expected at least 15 examples, the README's table changed shape?"; failed=1; }
exit "${failed}"
