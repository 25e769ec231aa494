#!/usr/bin/python3
"""Compact summaries of sarbench benchmark reports (schema_version 2 or 3, docs/reports.md).

summarize_bench.py REPORT.json            -> the report without its per-run rows, plus per-summary figures
                                             that need the runs (stdout)
summarize_bench.py --markdown S.json ...  -> front-end table (summaries and bidir/A* ratios)
summarize_bench.py --ego S.json ...       -> EGO local-replanning table
summarize_bench.py --frontends S.json ... -> every front end into EGO
summarize_bench.py --ompl S.json ...      -> OMPL baselines
"""
import json
import sys

NAN = float("nan")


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
    if r.get("schema_version") not in (2, 3):
        sys.exit("%s: expected a benchmark report with schema_version 2 or 3" % path)
    # Figures that need the runs: EGO's own check (first 2/3 collision-free among optimizer successes),
    # refinements, and the peak search memory.
    extra = {}
    for run in r["runs"]:
        for key in ((run["world"], run["config"]), ("*", run["config"])):
            e = extra.setdefault(key, {"own_check_two_thirds": 0, "refined": 0, "optimizer_ran": 0})
            o = run.get("optimizer")
            if o and "metrics" in o:
                e["optimizer_ran"] += 1
                e["refined"] += int(o["counters"]["refined"])
                if o["status"] in ("success", "collides", "infeasible"):
                    e["own_check_two_thirds"] += int(o["metrics"]["collision_free_first_two_thirds"])
    for s in r["summary"]:
        s.update(extra.get((s["world"], s["config"]), {}))
    r.pop("runs", None)
    for w in r["worlds"]:
        w.pop("warnings", None)
    return relative_paths(r)


def load(path):
    with open(path) as f:
        return json.load(f)


def stat(s, metric, key="median"):
    m = s["metrics"].get(metric)
    return m[key] if m and m.get(key) is not None else NAN


def per_world(r):
    """Summaries of the report's worlds (the pooled '*' entries left out)."""
    return [s for s in r["summary"] if s["world"] != "*"]


def name_of(p):
    return p.split("/")[-1].replace(".json", "")


def markdown(paths):
    out = ["# Front-end benchmark results", "",
           "Produced by `scripts/bench_frontends ../shared/data` (one job; times are wall-clock medians over the",
           "solved runs on the machine in each file's provenance). `matched` = share of runs whose cost equals the",
           "reference optimal cost to 1e-9. expansions/s = total expansions / total search time of the solved runs.",
           "Ratios: per query (solved by both), median and geometric mean.", "",
           "| set | world | planner | runs | solved | matched | median ms | p95 ms | median expansions | expansions/s | peak memory MiB (max) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    ratios = []
    for p in paths:
        r = load(p)
        for s in per_world(r):
            m = s.get("matched_reference")
            t = stat(s, "time_s", "mean")
            out.append("| %s | %s | %s | %d | %d | %s | %.3f | %.3f | %.0f | %.3g | %.1f |" % (
                name_of(p), s["world"], s["config"], s["runs"], s["successes"], "-" if m is None else "%.4f" % m,
                1e3 * stat(s, "time_s"), 1e3 * stat(s, "time_s", "p95"), stat(s, "expansions"),
                stat(s, "expansions", "mean") / t if t > 0 else NAN, stat(s, "peak_memory_bytes", "max") / 2**20))
        by = {}
        for q in r.get("ratios", []):
            if q["world"] != "*" and q["metric"] in ("expansions", "time_s"):
                by.setdefault((q["numerator"], q["denominator"]), {})[q["metric"]] = q
        for (num, den), q in by.items():
            e, t = q.get("expansions"), q.get("time_s")
            if not e or not t:
                continue
            ratios.append("| %s | %s / %s | %d | %.3f | %.3f | %.3f | %.3f |" % (
                name_of(p), num, den, e["pairs"], e["median"], e["geometric_mean"], t["median"], t["geometric_mean"]))
    out += ["", "| set | ratio | queries | expansions median | expansions geo-mean | time median | time geo-mean |",
            "|---|---|---|---|---|---|---|"] + ratios
    return "\n".join(out) + "\n"


def ego_markdown(paths):
    out = ["# EGO local-replanning results", "",
           "Produced by `scripts/bench_ego` (one job; see each file's provenance for the machine). A run succeeds",
           "only if its trajectory is collision-free over its FULL length (inflated map, 0.01 s samples, chords",
           "traversed exactly) and within the limits (5 % tolerance). `own check` = collision-free over the first",
           "2/3 (EGO's criterion) among runs the optimizer itself reported as successful. Times: the full replan",
           "(initialisation + rebound + refinement, segment searches included), median and p95 over successful runs.", "",
           "| set | segment search | runs | success | own check (2/3) | median ms | p95 ms | refined | median rebounds | median duration s | median mean speed m/s |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in paths:
        for s in per_world(load(p)):
            out.append("| %s | %s | %d | %.3f | %d | %.3f | %.3f | %d | %.0f | %.2f | %.2f |" % (
                name_of(p), s["config"], s["runs"], s["success_rate"], s.get("own_check_two_thirds", 0),
                1e3 * stat(s, "optimizer_time_s"), 1e3 * stat(s, "optimizer_time_s", "p95"), s.get("refined", 0),
                stat(s, "rebounds"), stat(s, "duration_s"), stat(s, "mean_speed_mps")))
    return "\n".join(out) + "\n"


def frontends_markdown(paths):
    """One row per world and front end; reports over the same worlds (grid and OMPL front ends run in
    separate processes) are shown together. A set of several worlds (the forest_gen suite) gets its pooled
    rows instead, followed by each world's success rate per front end."""
    out = ["# Every front end into the EGO optimizer", "",
           "Produced by `scripts/bench_ego_frontends ../shared/data` (one job; the grid front ends and the OMPL ones",
           "in separate processes). Success = the optimized trajectory is collision-free over its full length and",
           "feasible. Times are medians over successful runs: the front end's search, the optimizer, and the",
           "whole plan. A set of several worlds is shown pooled (`all N worlds`), its per-world success rates below.",
           "", "| world | front end | runs | success | front end ms | optimizer ms | plan ms | duration s | mean speed m/s |",
           "|---|---|---|---|---|---|---|---|---|"]
    groups = {}
    for p in paths:
        r = load(p)
        g = groups.setdefault(tuple(w["name"] for w in r["worlds"]), {"suite": r["suite"]["name"], "summary": []})
        g["summary"] += r["summary"]
    per_world_tables = []
    for worlds, g in groups.items():
        rows = [s for s in g["summary"] if s["world"] != "*"]
        if len(worlds) > 1:
            rate = {(s["world"], s["config"]): s for s in rows}
            rows = [dict(s, world="all %d worlds (%s)" % (len(worlds), g["suite"]))
                    for s in g["summary"] if s["world"] == "*"]
            configs = [s["config"] for s in rows]
            per_world_tables += ["", "Success per world, %s:" % g["suite"], "",
                                 "| world | runs | " + " | ".join(configs) + " |", "|---|---|" + "---|" * len(configs)]
            for w in worlds:
                per_world_tables.append("| %s | %d | %s |" % (w, rate[(w, configs[0])]["runs"], " | ".join(
                    "%.2f" % rate[(w, c)]["success_rate"] for c in configs)))
        for s in rows:
            out.append("| %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f |" % (
                s["world"], s["config"], s["runs"], s["success_rate"], 1e3 * stat(s, "front_end_time_s"),
                1e3 * stat(s, "optimizer_time_s"), 1e3 * stat(s, "plan_time_s"), stat(s, "duration_s"),
                stat(s, "mean_speed_mps")))
    return "\n".join(out + per_world_tables) + "\n"


def ompl_markdown(paths):
    out = ["# OMPL baselines", "",
           "Produced by `scripts/bench_ompl ../shared/data` (first-solution mode, 1 s per run, two jobs). Success",
           "counts exact solutions only (approximate ones are recorded as `approximate`). Length ratio: path",
           "length / the grid-optimal length (A*, equal to Dijkstra's) on the same query and inflation (median, p95);\n"
           "any-angle paths can be slightly shorter than the 26-connected optimum (ratios just below 1).", "",
           "| world | planner | runs | success | median time to first solution ms | length ratio median | length ratio p95 | statuses |",
           "|---|---|---|---|---|---|---|---|"]
    for p in paths:
        r = load(p)
        ratios = {(q["world"], q["numerator"]): q for q in r.get("ratios", []) if q["metric"] == "length_m"}
        for s in per_world(r):
            q = ratios.get((s["world"], s["config"]))
            out.append("| %s | %s | %d | %.2f | %.2f | %s | %s | %s |" % (
                s["world"], s["config"], s["runs"], s["success_rate"], 1e3 * stat(s, "time_s"),
                "%.3f" % q["median"] if q else "-", "%.3f" % q["p95"] if q else "-",
                ", ".join("%s %d" % kv for kv in sorted(s["statuses"].items()))))
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    modes = {"--ompl": ompl_markdown, "--frontends": frontends_markdown, "--ego": ego_markdown, "--markdown": markdown}
    if sys.argv[1] in modes:
        sys.stdout.write(modes[sys.argv[1]](sys.argv[2:]))
    else:
        json.dump(compact(sys.argv[1]), sys.stdout, indent=2)
        sys.stdout.write("\n")
