#include "sarbench/eval/bidir_analysis.hpp"

#include <atomic>
#include <cmath>
#include <mutex>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/eval/pipeline.hpp"
#include "sarbench/eval/stats.hpp"
#include "sarbench/planners/registry.hpp"

namespace sarbench::eval {

namespace {

// The planners of one worker, configured alike (settings, the bound's grid options).
std::vector<std::unique_ptr<planners::Planner>> make_planners(const BidirAnalysisOptions& o) {
  std::vector<std::unique_ptr<planners::Planner>> out;
  for (const std::string& name : o.planners) {
    auto p = planners::default_registry().create(name);
    if (!p->spec().grid || !p->spec().optimal)
      throw UsageError("--planners", "'" + name + "' is not an optimal grid search");
    p->params().set("connectivity", std::to_string(o.bound.grid.connectivity), "--connectivity");
    p->params().set("corner_cutting", o.bound.grid.corner_cutting ? "true" : "false", "--corner-cutting");
    for (const std::string& s : o.settings)
      if (s.rfind(name + ".", 0) == 0) planners::apply_setting(*p, s);
    if (!p->optimal_with_current_params())
      throw UsageError(
          "--param",
          "'" + name + "' is not optimal with these settings: the bound compares optimal searches");
    out.push_back(std::move(p));
  }
  return out;
}

// One query: the bound (C* from A*'s run) and every planner's expansions and cost.
nlohmann::json analyse_query(const maps::CollisionMap& map, const Query& q, std::size_t index,
                             const BidirAnalysisOptions& o,
                             std::vector<std::unique_ptr<planners::Planner>>& searches) {
  planners::PlanningProblem prob{&map, q.start, q.goal};
  // Each search has its own time limit (a deadline shared by all of them would leave the later ones what the
  // earlier ones left over).
  const auto limit = [&] { return planners::Termination::after_seconds(o.time_limit_s); };
  // A* first: its cost is C* for the bound; the other searches run only on queries the bound covers.
  const std::size_t astar =
      static_cast<std::size_t>(std::find(o.planners.begin(), o.planners.end(), "astar") - o.planners.begin());
  std::vector<planners::PlanResult> results(searches.size());
  std::vector<std::int64_t> below_cstar(searches.size(), -1);
  results[astar] = searches[astar]->solve(prob, limit());
  std::optional<double> cstar;
  if (results[astar].solved()) cstar = results[astar].cost;
  const planners::BidirBound b = planners::bidirectional_lower_bound(prob, o.bound, limit(), cstar);
  nlohmann::json rec = {{"query", index},
                        {"start", vec3_json(q.start)},
                        {"goal", vec3_json(q.goal)},
                        {"status", planners::kBidirBoundStatuses.name(b.status)},
                        {"message", b.message}};
  if (q.source_line > 0) rec["source_line"] = q.source_line;
  if (b.status != planners::BidirBoundStatus::kComputed) return rec;
  rec["cost"] = b.cost;
  rec["epsilon"] = b.epsilon;
  rec["forward_candidates"] = b.forward_candidates;
  rec["backward_candidates"] = b.backward_candidates;
  rec["vertex_cover"] = b.vertex_cover;
  rec["forward_in_cover"] = b.forward_in_cover;
  rec["backward_in_cover"] = b.backward_in_cover;
  rec["meeting_g"] = b.meeting_g;
  rec["meeting_fraction"] = b.cost > 0 ? b.meeting_g / b.cost : 0.0;
  rec["dijkstra_expansions"] = b.dijkstra_expansions;
  if (q.reference_cost) rec["reference_cost"] = *q.reference_cost;
  for (std::size_t i = 0; i < searches.size(); ++i) {
    if (i == astar) continue;
    results[i] = searches[i]->solve(prob, limit());
    if (const auto* nbs = dynamic_cast<const planners::NbsPlanner*>(searches[i].get()))
      below_cstar[i] = nbs->strict_expansions();  // NBS's pairs with lb < C*
  }
  nlohmann::json runs = nlohmann::json::object();
  for (std::size_t i = 0; i < searches.size(); ++i) {
    const planners::PlanResult& r = results[i];
    nlohmann::json j = {{"status", planners::to_string(r.status)}, {"expansions", r.counters.expansions}};
    if (below_cstar[i] >= 0) j["expansions_below_cstar"] = below_cstar[i];
    if (r.solved()) {
      j["cost"] = r.cost;
      j["optimal"] = std::abs(r.cost - b.cost) <= 1e-9 * std::max(1.0, b.cost);
    }
    runs[o.planners[i]] = j;
  }
  rec["planners"] = runs;
  return rec;
}

nlohmann::json sample(const std::vector<double>& v, std::uint64_t seed) {
  const SampleSummary s = summarize_sample(v, seed);
  return {{"n", s.n},
          {"median", s.median},
          {"p5", s.p5},
          {"p95", s.p95},
          {"min", s.min},
          {"max", s.max},
          {"median_ci95", {s.median_ci95.first, s.median_ci95.second}}};
}

// Per planner: expansions relative to A* and to the bound; the bound relative to A*; and how often a
// front-to-end search could halve A*'s expansions (bound <= A* / 2) and how often each one did.
nlohmann::json summarise(const nlohmann::json& records, const BidirAnalysisOptions& o) {
  std::map<std::string, std::int64_t> statuses;
  std::vector<double> bound_over_astar, bound_over_candidates;
  std::map<std::string, std::vector<double>> over_astar, over_bound;
  std::map<std::string, std::int64_t> halved, not_optimal;
  std::int64_t halvable = 0, computed = 0, without_candidates = 0, halvable_by_candidates = 0;
  for (const auto& r : records) {
    ++statuses[r["status"].get<std::string>()];
    if (r["status"] != "computed") continue;
    const auto& runs = r["planners"];
    if (!runs.contains("astar") || !runs["astar"].contains("cost")) continue;
    ++computed;
    const double astar = runs["astar"]["expansions"].get<double>(), vc = r["vertex_cover"].get<double>();
    if (astar > 0) bound_over_astar.push_back(vc / astar);
    halvable += vc <= 0.5 * astar;
    // Against A*'s own must-expand set (f < C*), a bound of the same kind: where it is empty (the straight
    // line is free, every node ties at C*), neither bound says anything.
    const double fc = r["forward_candidates"].get<double>();
    if (fc > 0) {
      bound_over_candidates.push_back(vc / fc);
      halvable_by_candidates += vc <= 0.5 * fc;
    } else {
      ++without_candidates;
    }
    for (const std::string& name : o.planners) {
      const auto& run = runs[name];
      if (!run.contains("cost")) continue;
      not_optimal[name] += !run["optimal"].get<bool>();
      const double e = run["expansions"].get<double>();
      if (astar > 0) over_astar[name].push_back(e / astar);
      if (vc > 0) over_bound[name].push_back(e / vc);
      halved[name] += e <= 0.5 * astar;
    }
  }
  nlohmann::json per = nlohmann::json::object();
  for (const std::string& name : o.planners)
    per[name] = {
        {"expansions_over_astar", sample(over_astar[name], mix_seed(o.seed, fnv1a(name + "/astar")))},
        {"expansions_over_bound", sample(over_bound[name], mix_seed(o.seed, fnv1a(name + "/bound")))},
        {"queries_at_most_half_of_astar", halved[name]},
        {"queries_not_optimal", not_optimal[name]}};
  return {{"queries", records.size()},
          {"statuses", statuses},
          {"analysed", computed},
          {"bound_over_astar", sample(bound_over_astar, mix_seed(o.seed, fnv1a("bound/astar")))},
          {"queries_where_half_of_astar_is_reachable", halvable},
          {"queries_without_candidates", without_candidates},
          {"bound_over_astar_must_expand",
           sample(bound_over_candidates, mix_seed(o.seed, fnv1a("bound/candidates")))},
          {"queries_where_half_of_astar_must_expand_is_reachable", halvable_by_candidates},
          {"planners", per}};
}

// Runs fn(state, i) for i in [0, n) on at most `jobs` threads, one index per task, each thread with its own
// state from make() (as the benchmark runner does); the first exception is rethrown. Results go where fn
// puts them, by index, so they do not depend on the threads.
template <class Make, class Fn>
void parallel_for(std::size_t n, int jobs, Make make, Fn fn) {
  tbb::enumerable_thread_specific<decltype(make())> per_thread(make);
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(std::max(1, jobs)));
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n, 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) fn(per_thread.local(), i);
      },
      tbb::simple_partitioner());
}

// A segment search of the optimizer, as a query: the voxel centres it used, where it came from, and what
// the optimizer's search expanded.
struct Segment {
  Query query;
  bool valid = false;  // its endpoints resolved (else it is counted in its replan, not analysed)
  nlohmann::json origin;
};

// The world query `i` through front end -> EGO: its segment searches, and the replan's record.
std::vector<Segment> record_segments(const LoadedSuiteWorld& w, const Query& q, std::size_t i,
                                     const BidirAnalysisOptions& o, planners::Planner& front,
                                     planners::trajopt::EgoOptimizer& ego, nlohmann::json& replan) {
  std::vector<Segment> out;
  const std::string search = ego.options().segment_search;
  ego.set_segment_observer([&](const planners::PlanningProblem& p, const planners::PlanResult& r) {
    Segment s;
    s.valid =
        r.status != planners::PlanStatus::kStartInvalid && r.status != planners::PlanStatus::kGoalInvalid;
    s.query.start = s.valid ? r.start_used : p.start;
    s.query.goal = s.valid ? r.goal_used : p.goal;
    s.origin = {{"query", i},
                {"segment", out.size()},
                {"search", search},
                {"status", planners::to_string(r.status)},
                {"expansions", r.counters.expansions}};
    out.push_back(std::move(s));
  });
  planners::PlanningProblem prob{w.map.get(), q.start, q.goal};
  prob.seed = mix_seed(o.seed, i);
  const PipelineResult pr =
      run_pipeline(o.segments_of->polynomial() ? nullptr : &front, ego, prob, w.world.grid.occupied_bits(),
                   planners::Termination::after_seconds(o.time_limit_s));
  ego.set_segment_observer({});
  replan = {{"query", i},
            {"start", vec3_json(q.start)},
            {"goal", vec3_json(q.goal)},
            {"status", pr.status()},
            {"success", pr.success},
            {"segment_searches", out.size()},
            {"segment_searches_not_analysed",
             std::count_if(out.begin(), out.end(), [](const Segment& s) { return !s.valid; })}};
  if (q.source_line > 0) replan["source_line"] = q.source_line;
  return out;
}

// With segments_of: every world query replanned, its valid segment searches as the queries to analyse
// (their origins beside them), each replan's record in `replans`.
std::vector<Query> segment_queries(const LoadedSuiteWorld& w, const std::vector<Query>& world_queries,
                                   const BidirAnalysisOptions& o, std::vector<nlohmann::json>& origins,
                                   nlohmann::json& replans) {
  std::vector<std::vector<Segment>> per_query(world_queries.size());
  std::vector<nlohmann::json> replan(world_queries.size());
  struct Pipeline {
    std::unique_ptr<planners::Planner> front;
    std::unique_ptr<planners::trajopt::EgoOptimizer> ego;
  };
  parallel_for(
      world_queries.size(), o.jobs,
      [&] {
        return Pipeline{make_planner(*o.segments_of), make_ego(*o.segments_of)};
      },
      [&](Pipeline& p, std::size_t i) {
        per_query[i] = record_segments(w, world_queries[i], i, o, *p.front, *p.ego, replan[i]);
      });
  std::vector<Query> queries;
  for (std::size_t i = 0; i < world_queries.size(); ++i) {
    replans.push_back(std::move(replan[i]));
    for (Segment& s : per_query[i]) {
      if (!s.valid) continue;
      queries.push_back(s.query);
      origins.push_back(std::move(s.origin));
    }
  }
  return queries;
}

}  // namespace

nlohmann::json analyze_bidir(const WorldSpec& world, const BidirAnalysisOptions& o) {
  BidirAnalysisOptions opts = o;
  if (std::find(opts.planners.begin(), opts.planners.end(), "astar") == opts.planners.end())
    opts.planners.insert(opts.planners.begin(), "astar");
  make_planners(opts);  // refuses bad names and settings before the world loads
  if (opts.segments_of) {
    if (!opts.segments_of->ego())
      throw UsageError("--segments-of", "'" + opts.segments_of->label + "' has no EGO optimizer");
    validate_config(*opts.segments_of);
  }
  const LoadedSuiteWorld w = load_suite_world(world);
  const std::vector<Query> world_queries = make_queries(world, *w.map, opts.seed);
  std::vector<Query> queries = world_queries;
  std::vector<nlohmann::json> origins;  // with segments_of: each query's origin
  nlohmann::json replans = nlohmann::json::array();
  if (opts.segments_of) queries = segment_queries(w, world_queries, opts, origins, replans);
  std::vector<nlohmann::json> records(queries.size());
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  parallel_for(
      queries.size(), opts.jobs, [&] { return make_planners(opts); },
      [&](std::vector<std::unique_ptr<planners::Planner>>& searches, std::size_t i) {
        records[i] = analyse_query(*w.map, queries[i], i, opts, searches);
        if (!origins.empty()) records[i]["origin"] = origins[i];
        const std::size_t d = ++done;
        if (opts.progress) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          opts.progress(d, queries.size());
        }
      });
  nlohmann::json recs = nlohmann::json::array();
  for (auto& r : records) recs.push_back(std::move(r));
  nlohmann::json info = w.info;
  info["name"] = world.name;
  nlohmann::json options = {{"queries", queries_json(world.queries, opts.seed)},
                            {"planners", opts.planners},
                            {"settings", opts.settings},
                            {"connectivity", opts.bound.grid.connectivity},
                            {"corner_cutting", opts.bound.grid.corner_cutting},
                            {"max_nodes", opts.bound.max_nodes},
                            {"time_limit_s", opts.time_limit_s},
                            {"seed", opts.seed},
                            {"segments_of", nullptr}};
  nlohmann::json report = {{"schema_version", 1}, {"kind", "bidir_bound"}, {"world", info}};
  if (opts.segments_of) {
    options["segments_of"] = config_json(*opts.segments_of);
    report["replans"] = std::move(replans);
  }
  report["options"] = std::move(options);
  report["queries"] = recs;
  report["summary"] = summarise(recs, opts);
  return report;
}

}  // namespace sarbench::eval
