#!/usr/bin/python3
"""Compact summaries of sarbench benchmark reports.

summarize_bench.py REPORT.json            -> the report without its per-run rows (stdout)
summarize_bench.py --markdown S.json ...  -> a Markdown table of summaries and ratios (stdout)
"""
import json
import sys


def relative_paths(x):
    """Paths into the shared data folder, rewritten relative to the repository root (../shared/data/...)."""
    if isinstance(x, str):
        i = x.find("/shared/data/")
        return "../shared/data/" + x[i + len("/shared/data/"):] if i >= 0 else x
    if isinstance(x, list):
        return [relative_paths(v) for v in x]
    if isinstance(x, dict):
        return {k: relative_paths(v) for k, v in x.items()}
    return x


def compact(path):
    with open(path) as f:
        r = json.load(f)
    r.pop("runs", None)
    r["world"].pop("warnings", None)
    return relative_paths(r)


def markdown(paths):
    out = ["# Front-end benchmark results", "",
           "Produced by `scripts/bench_frontends ../shared/data` (one job; times are wall-clock medians on the machine",
           "in each file's provenance). `matched` = share of runs whose cost equals the reference optimal cost to 1e-9.",
           "Ratios: bidir_astar / astar per query (solved by both), median and geometric mean.", "",
           "| set | world | planner | runs | solved | matched | median ms | p95 ms | median expansions | expansions/s | peak memory MiB (max) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    ratios = []
    for p in paths:
        with open(p) as f:
            r = json.load(f)
        name = p.split("/")[-1].replace(".json", "")
        world = r["world"]["source"].split("/")[-1]
        for s in r["summary"]:
            m = s.get("matched_reference")
            out.append("| %s | %s | %s | %d | %d | %s | %.3f | %.3f | %.0f | %.3g | %s |" % (
                name, world, s["planner"], s["runs"], s["solved"], "-" if m is None else "%.4f" % m,
                1e3 * s["time_s"]["median"], 1e3 * s["time_s"]["p95"], s["expansions"]["median"],
                s["expansions_per_second"], "%.1f" % (s.get("peak_memory_bytes_max", 0) / 2**20)))
        for q in r.get("ratios", []):
            ratios.append("| %s | %s / %s | %d | %.3f | %.3f | %.3f | %.3f |" % (
                name, q["planner"], q["baseline"], q["queries"], q["expansions_ratio"]["median"],
                q["expansions_ratio"]["geometric_mean"], q["time_ratio"]["median"], q["time_ratio"]["geometric_mean"]))
    out += ["", "| set | ratio | queries | expansions median | expansions geo-mean | time median | time geo-mean |",
            "|---|---|---|---|---|---|---|"] + ratios
    return "\n".join(out) + "\n"


def ego_markdown(paths):
    out = ["# EGO local-replanning results", "",
           "Produced by `scripts/bench_ego` (one job; see each file's provenance for the machine). A run succeeds",
           "only if its trajectory is collision-free over its FULL length (inflated map, 0.01 s samples, chords",
           "traversed exactly) and within the limits (5 % tolerance). `own check` = collision-free over the first",
           "2/3 (EGO's criterion) among runs the optimizer itself reported as successful. Times: the full replan",
           "(initialisation + rebound + refinement, segment searches included), median and p95.", "",
           "| set | segment search | runs | success | own check (2/3) | median ms | p95 ms | refined | median rebounds | median duration s | median mean speed m/s |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in paths:
        with open(p) as f:
            r = json.load(f)
        name = p.split("/")[-1].replace(".json", "")
        for s in r["summary"]:
            o = s["optimizer"]
            out.append("| %s | %s | %d | %.3f | %d | %.3f | %.3f | %d | %.0f | %.2f | %.2f |" % (
                name, s["planner"], s["runs"], s["success_rate"], o["collision_free_first_two_thirds"],
                1e3 * o["time_s"]["median"], 1e3 * o["time_s"]["p95"], o["refined"], o["rebounds_median"],
                o["duration_s_median"] or 0, o["mean_speed_mps_median"] or 0))
    return "\n".join(out) + "\n"


def frontends_markdown(paths):
    out = ["# Every front end into the EGO optimizer", "",
           "Produced by `scripts/bench_ego_frontends ../shared/data` (one job). Success = the optimized trajectory is",
           "collision-free over its full length and feasible. Times are medians: the front end's search, the",
           "optimizer, and the whole plan.", "",
           "| world | front end | runs | success | front end ms | optimizer ms | plan ms | duration s | mean speed m/s |",
           "|---|---|---|---|---|---|---|---|---|"]
    for p in paths:
        with open(p) as f:
            r = json.load(f)
        world = r["world"]["source"].split("/")[-1]
        for s in r["summary"]:
            o = s["optimizer"]
            out.append("| %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f |" % (
                world, s["planner"], s["runs"], s["success_rate"], 1e3 * o.get("front_end_time_s_median", float("nan")),
                1e3 * o["time_s"]["median"], 1e3 * o["plan_time_s"]["median"],
                o["duration_s_median"] or 0, o["mean_speed_mps_median"] or 0))
    return "\n".join(out) + "\n"


def ompl_markdown(paths):
    out = ["# OMPL baselines", "",
           "Produced by `scripts/bench_ompl ../shared/data` (first-solution mode, 1 s per run, two jobs). Success",
           "counts exact solutions only (approximate ones are recorded as `approximate`). Length ratio: path",
           "length / the grid-optimal length (A*, equal to Dijkstra's) on the same query and inflation (median, p95);\n"
           "any-angle paths can be slightly shorter than the 26-connected optimum (ratios just below 1).", "",
           "| world | planner | runs | success | median time to first solution ms | length ratio median | length ratio p95 | statuses |",
           "|---|---|---|---|---|---|---|---|"]
    for p in paths:
        with open(p) as f:
            r = json.load(f)
        world = r["world"]["source"].split("/")[-1]
        ratios = {q["planner"]: q for q in r.get("ratios", [])}
        for s in r["summary"]:
            q = ratios.get(s["planner"])
            lr = q["length_ratio"] if q else None
            out.append("| %s | %s | %d | %.2f | %.2f | %s | %s | %s |" % (
                world, s["planner"], s["runs"], s["success_rate"], 1e3 * s["time_s"]["median"],
                "%.3f" % lr["median"] if lr and lr["median"] == lr["median"] else "-",
                "%.3f" % lr["p95"] if lr and lr["p95"] == lr["p95"] else "-",
                ", ".join("%s %d" % kv for kv in sorted(s["statuses"].items()))))
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    if sys.argv[1] == "--ompl":
        sys.stdout.write(ompl_markdown(sys.argv[2:]))
    elif sys.argv[1] == "--frontends":
        sys.stdout.write(frontends_markdown(sys.argv[2:]))
    elif sys.argv[1] == "--ego":
        sys.stdout.write(ego_markdown(sys.argv[2:]))
    elif sys.argv[1] == "--markdown":
        sys.stdout.write(markdown(sys.argv[2:]))
    else:
        json.dump(compact(sys.argv[1]), sys.stdout, indent=2)
        sys.stdout.write("\n")
