#!/usr/bin/env python3
"""Markdown table of `sarbench analyze bidir` reports: one row per world (scripts/bench_bidir_bound)."""
import glob
import json
import os
import statistics
import sys


def med(xs):
    return statistics.median(xs) if xs else float("nan")


def main(folder):
    rows = []
    pooled = {"bound": [], "planners": {}}
    for path in sorted(glob.glob(os.path.join(folder, "*.json"))):
        r = json.load(open(path))
        s = r["summary"]
        names = r["options"]["planners"]
        ok = [q for q in r["queries"] if q["status"] == "computed"]
        fc = [q for q in ok if q["forward_candidates"] > 0]
        bound = [q["vertex_cover"] / q["forward_candidates"] for q in fc]
        pooled["bound"] += bound
        row = [os.path.basename(path)[:-5], str(s["queries"]), str(s["analysed"]),
               ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items()) if k != "computed") or "-",
               f"{med(bound):.3f}", f"{sum(b <= 0.5 for b in bound)}/{len(bound)}"]
        for n in names:
            if n == "astar":
                continue
            ratios = [q["planners"][n]["expansions"] / q["planners"]["astar"]["expansions"]
                      for q in ok if "cost" in q["planners"][n] and q["planners"]["astar"]["expansions"] > 0]
            over_bound = [q["planners"][n]["expansions"] / q["vertex_cover"]
                          for q in ok if "cost" in q["planners"][n] and q["vertex_cover"] > 0]
            pooled["planners"].setdefault(n, ([], []))
            pooled["planners"][n][0].extend(ratios)
            pooled["planners"][n][1].extend(over_bound)
            row += [f"{med(ratios):.3f}", f"{med(over_bound):.2f}", str(sum(x <= 0.5 for x in ratios))]
        rows.append(row)
    names = [n for n in pooled["planners"]]
    head = ["world", "queries", "analysed", "other statuses", "bound / A* must-expand (median)",
            "bound <= half"]
    for n in names:
        head += [f"{n} / A*", f"{n} / bound", f"{n} <= half A*"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    b = pooled["bound"]
    last = ["**all**", str(sum(int(r[1]) for r in rows)), str(sum(int(r[2]) for r in rows)), "",
            f"{med(b):.3f}", f"{sum(x <= 0.5 for x in b)}/{len(b)}"]
    for n in names:
        ra, rb = pooled["planners"][n]
        last += [f"{med(ra):.3f}", f"{med(rb):.2f}", str(sum(x <= 0.5 for x in ra))]
    out.append("| " + " | ".join(last) + " |")
    print("\n".join(out))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/bidir-bound/reports")
