#!/usr/bin/env python3
"""The detect-eval part of the CI gate (docs/ci-gate.md), run by scripts/gate.

Generates the seeded 500k-detection COCO set of scripts/gen_coco_scale.py (6 s), runs `sarbench detect-eval`
on it three times and compares with results/gate/detect_eval.json:
- the twelve COCO statistics and the predictions block must be equal (exact doubles): a change of what is
  computed or how the file is read fails;
- the median peak resident memory (the child's own maxrss, which load does not change) may exceed the
  baseline's by at most the baseline's tolerance: reading the whole file at once again, or a copy of it,
  fails.
Timing is left to the bench gate's same-run ratios: a command's wall time on a shared machine is not a
figure to gate on. Exit 1 and one line per failed check; --update rewrites the baseline on purpose.
Usage: scripts/gate_detect_eval.py [--sarbench build/sarbench] [--baseline FILE] [--update]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run_once(sarbench, folder):
    out = os.path.join(folder, "report.json")
    cmd = [sarbench, "--quiet", "detect-eval", "--gt", os.path.join(folder, "gt.json"), "--pred",
           os.path.join(folder, "results.json"), "-o", out]
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"gate_detect_eval: {' '.join(cmd)} failed")
    report = json.load(open(out))
    return report, usage.ru_maxrss / 1024.0  # KiB -> MiB


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sarbench", default="build/sarbench")
    ap.add_argument("--baseline", default="results/gate/detect_eval.json")
    ap.add_argument("--update", action="store_true")
    a = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as folder:
        subprocess.run([sys.executable, os.path.join(here, "gen_coco_scale.py"), "--out", folder, "--seed", "1"],
                       check=True, stdout=subprocess.DEVNULL)
        runs = [run_once(a.sarbench, folder) for _ in range(3)]
    report = runs[0][0]
    current = {"stats": report["coco"]["stats"],
               "predictions": {k: v for k, v in report["predictions"].items() if k != "source"},
               "peak_rss_mib": statistics.median(r[1] for r in runs)}
    if a.update:
        current["rss_tolerance"] = 1.25
        current["set"] = "scripts/gen_coco_scale.py --seed 1 (5000 images, 500,000 detections)"
        with open(a.baseline, "w") as f:
            json.dump(current, f, indent=2)
            f.write("\n")
        print(f"gate_detect_eval: baseline written to {a.baseline}")
        return 0
    base = json.load(open(a.baseline))
    failed = []
    for r, _ in runs:
        if r["coco"]["stats"] != base["stats"]:
            failed.append(f"COCO statistics changed: {r['coco']['stats']} (baseline {base['stats']})")
            break
    if current["predictions"] != base["predictions"]:
        failed.append(f"predictions block changed: {current['predictions']} (baseline {base['predictions']})")
    limit = base["peak_rss_mib"] * base["rss_tolerance"]
    if current["peak_rss_mib"] > limit:
        failed.append(f"peak memory {current['peak_rss_mib']:.0f} MiB above {limit:.0f} MiB "
                      f"({base['rss_tolerance']} x the baseline's {base['peak_rss_mib']:.0f} MiB)")
    for f in failed:
        print("gate_detect_eval: " + f, file=sys.stderr)
    if failed:
        return 1
    print(f"gate_detect_eval passed: 12 statistics equal, peak memory {current['peak_rss_mib']:.0f} MiB "
          f"(limit {limit:.0f} MiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
