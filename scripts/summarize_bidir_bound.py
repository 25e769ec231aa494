#!/usr/bin/env python3
"""Markdown tables of `sarbench analyze bidir` reports: one row per report, world queries and the optimizer's
segment searches apart (scripts/bench_bidir_bound)."""
import glob
import json
import os
import statistics
import sys


def med(xs):
    return statistics.median(xs) if xs else float("nan")


def table(reports):
    rows = []
    pooled = {"bound": [], "planners": {}}
    for path, r in reports:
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
    return "\n".join(out)


def per_replan(reports):
    """Per replan (a world query's segment searches together, the work of one replan): the searches'
    summed expansions, bound and must-expand set."""
    head = ["world", "segment searches", "replans with one", "A* expansions per search (median / p90 / max)",
            "bidir_astar / A* per replan (median)", "<= half", "bound / A* must-expand per replan (median)",
            "<= half", "bidir_astar / A* summed over all", "bound / A* must-expand summed over all"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for path, r in reports:
        qs = [q for q in r["queries"] if q["status"] == "computed"]
        per = {}
        for q in qs:
            d = per.setdefault(q["origin"]["query"], [0, 0, 0, 0])
            d[0] += q["planners"]["astar"]["expansions"]
            d[1] += q["planners"]["bidir_astar"]["expansions"]
            d[2] += q["vertex_cover"]
            d[3] += q["forward_candidates"]
        a = sorted(q["planners"]["astar"]["expansions"] for q in qs)
        rb = [d[1] / d[0] for d in per.values() if d[0] > 0]
        rv = [d[2] / d[3] for d in per.values() if d[3] > 0]
        tot = [sum(d[i] for d in per.values()) for i in range(4)]
        out.append("| " + " | ".join([
            os.path.basename(path)[:-5], str(len(qs)), str(len(per)),
            f"{med(a):.0f} / {a[int(0.9 * len(a))] if a else 0} / {a[-1] if a else 0}",
            f"{med(rb):.3f}", f"{sum(x <= 0.5 for x in rb)}/{len(rb)}", f"{med(rv):.3f}",
            f"{sum(x <= 0.5 for x in rv)}/{len(rv)}", f"{tot[1] / tot[0]:.3f}" if tot[0] else "nan",
            f"{tot[2] / tot[3]:.3f}" if tot[3] else "nan"]) + " |")
    return "\n".join(out)


def pooled(reports):
    """The pooled figures results/bidir-bound/README.md quotes."""
    qs = [q for _, r in reports for q in r["queries"] if q["status"] == "computed"]
    cand = [q for q in qs if q["forward_candidates"] > 0]
    ba = [q["vertex_cover"] / q["planners"]["astar"]["expansions"] for q in qs
          if q["planners"]["astar"]["expansions"] > 0]
    one_side = sum(q["vertex_cover"] == min(q["forward_candidates"], q["backward_candidates"]) for q in cand)
    fwd = sum(q["vertex_cover"] == q["forward_candidates"] and q["forward_in_cover"] == q["forward_candidates"]
              and q["backward_in_cover"] == 0 for q in cand)
    lines = [f"- analysed {len(qs)}, with must-expand candidates {len(cand)}",
             f"- bound / A* expansions: median {med(ba):.3f}, at most half on {sum(x <= 0.5 for x in ba)}",
             f"- the bound is the smaller whole side on {one_side} of {len(cand)} (the forward side on {fwd})"]
    strict = [q["planners"]["nbs"]["expansions_below_cstar"] / q["vertex_cover"] for q in qs
              if "nbs" in q["planners"] and "expansions_below_cstar" in q["planners"]["nbs"] and q["vertex_cover"] > 0]
    if strict:
        total = sum(q["planners"]["nbs"]["expansions"] > 2 * q["vertex_cover"] for q in qs if "nbs" in q["planners"])
        lines.append(f"- NBS below C* / bound: median {med(strict):.2f}, max {max(strict):.2f}; "
                     f"total above 2 VC on {total}")
    if any("dibbs" in q["planners"] for q in qs):
        below = sum(q["planners"]["dibbs"]["expansions"] < q["vertex_cover"] for q in qs if "dibbs" in q["planners"])
        lines.append(f"- DIBBS below the bound on {below}")
    not_opt = sum(not run.get("optimal", True) for q in qs for run in q["planners"].values())
    lines.append(f"- searches without the optimal cost: {not_opt}")
    return "\n".join(lines)


def main(folder):
    reports = [(p, json.load(open(p))) for p in sorted(glob.glob(os.path.join(folder, "*.json")))]
    world = [(p, r) for p, r in reports if "replans" not in r]
    segments = [(p, r) for p, r in reports if "replans" in r]
    print("World queries:\n\n" + table(world) + "\n\n" + pooled(world))
    if segments:
        print("\nThe EGO optimizer's own segment searches (analyze bidir --segments-of):\n\n" + table(segments))
        print("\n" + pooled(segments) + "\n\nThe same, per replan:\n\n" + per_replan(segments))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/bidir-bound/reports")
