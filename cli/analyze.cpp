// sarbench analyze bidir: per query of one world, the fewest expansions any front-to-end bidirectional
// search can make (the minimum vertex cover of the must-expand pairs), beside A*'s and each bidirectional
// search's expansions (docs/bidirectional.md).
#include <spdlog/spdlog.h>

#include <sstream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/bidir_analysis.hpp"
#include "sarbench/eval/provenance.hpp"

namespace sarbench::cli {
namespace {

struct AnalyzeArgs {
  WorldOptions world;
  QueryOptions queries;
  std::string planners = "astar,bidir_astar,mm,nbs,dibbs", output;
  std::vector<std::string> params;
  std::string segments_of, init = "frontend";
  std::vector<std::string> segment_params;
  eval::BidirAnalysisOptions o;
};

// The summary: the bound and each search relative to A*, and where halving A* is within reach.
std::string summary_text(const nlohmann::json& report) {
  const auto& s = report["summary"];
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(3);
  if (report.contains("replans")) {
    std::int64_t ok = 0;
    for (const auto& r : report["replans"]) ok += r["success"].get<bool>();
    os << " the segment searches of " << report["options"]["segments_of"]["label"].get<std::string>()
       << "'s optimizer on " << report["replans"].size() << " world queries (" << ok
       << " successful replans)\n";
  }
  const auto median = [](const nlohmann::json& x) {
    return x["n"].get<std::size_t>() ? x["median"].get<double>() : 0.0;
  };
  os << " " << s["analysed"].get<std::int64_t>() << " of " << s["queries"].get<std::size_t>()
     << " queries analysed; lower bound / A* expansions: median " << median(s["bound_over_astar"]) << "; on "
     << s["queries_where_half_of_astar_is_reachable"].get<std::int64_t>()
     << " queries a front-to-end search could expand half of A*'s or fewer\n"
     << " against A*'s must-expand set (f < C*; empty on "
     << s["queries_without_candidates"].get<std::int64_t>() << " queries): bound / it median "
     << median(s["bound_over_astar_must_expand"]) << ", at most half on "
     << s["queries_where_half_of_astar_must_expand_is_reachable"].get<std::int64_t>() << " queries\n";
  for (const auto& [name, p] : s["planners"].items())
    os << "  " << name << ": expansions / A* median " << median(p["expansions_over_astar"])
       << ", / lower bound median " << median(p["expansions_over_bound"]) << "; at most half of A*'s on "
       << p["queries_at_most_half_of_astar"].get<std::int64_t>() << " queries\n";
  return os.str();
}

// The configuration whose optimizer's segment searches are analysed: --segments-of, --init, and
// --segment-param for the front end (NAME.param=value) and the optimizer (ego.name=value).
eval::PlannerConfig segments_config(const AnalyzeArgs& a) {
  eval::PlannerConfig c;
  c.name = c.label = a.segments_of;
  c.optimizer = eval::OptimizerKind::kEgo;
  c.init = eval::kEgoInits.parse<UsageError>(a.init, "--init");
  for (const std::string& p : a.segment_params) {
    const std::string prefix = p.substr(0, p.find('.'));
    if (prefix == "ego")
      c.ego_settings.push_back(p);
    else if (prefix == c.name)
      c.settings.push_back(p);
    else
      throw UsageError("--segment-param " + p, "expected ego.name=value or " + c.name + ".param=value");
  }
  eval::validate_config(c);
  return c;
}

void run_analyze_bidir(AnalyzeArgs& a) {
  check_outputs({a.output});
  eval::WorldSpec w = a.world.spec();
  w.name = std::filesystem::path(w.source).filename().string();
  w.inflation();  // validates --kernel and --unknown before anything runs
  w.unknown_policy();
  w.queries = a.queries.spec("analyze bidir");
  a.o.planners = split(a.planners);
  a.o.settings = a.params;
  for (const std::string& p : a.params) {
    const std::string prefix = p.substr(0, p.find('.'));
    if (std::find(a.o.planners.begin(), a.o.planners.end(), prefix) == a.o.planners.end())
      throw UsageError("--param " + p, "names no planner of --planners");
  }
  if (!a.segments_of.empty())
    a.o.segments_of = segments_config(a);
  else if (!a.segment_params.empty() || a.init != "frontend")
    throw UsageError(a.segment_params.empty() ? "--init" : "--segment-param", "needs --segments-of");
  a.o.progress = [](std::size_t done, std::size_t total) {
    if (done == total || done % 50 == 0) spdlog::info("analyze bidir: {}/{} queries", done, total);
  };
  nlohmann::json report = eval::analyze_bidir(w, a.o);
  report["provenance"] = eval::provenance(process_argv());
  emit_report(a.output, report, summary_text(report));
}

}  // namespace

void register_analyze_command(CLI::App& app) {
  CLI::App* analyze = app.add_subcommand("analyze", "Analyses beyond benchmarking");
  analyze->require_subcommand(1);
  auto a = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = analyze->add_subcommand(
      "bidir",
      "Per query: the optimal cost, the fewest expansions any front-to-end bidirectional search can make "
      "(minimum vertex cover of the must-expand pairs), and A*'s and each bidirectional search's expansions");
  cmd->add_option("--world", a->world.world, "World file or generator spec")->required();
  add_world_options(*cmd, a->world, true);
  add_query_options(*cmd, a->queries);
  cmd->add_option("--planners", a->planners, "Optimal grid searches to compare (A* always runs)")
      ->capture_default_str();
  cmd->add_option("--param", a->params, "name.param=value for one of --planners, e.g. mm.fraction=0.25");
  cmd->add_option("--connectivity", a->o.bound.grid.connectivity,
                  "6, 18 or 26, for every search and the bound")
      ->capture_default_str()
      ->check(CLI::IsMember({6, 18, 26}));
  cmd->add_flag("--corner-cutting", a->o.bound.grid.corner_cutting,
                "Allow diagonal moves past blocked voxels (off: the MovingAI rule)");
  cmd->add_option("--max-nodes", a->o.bound.max_nodes,
                  "Per query and end: at most this many Dijkstra expansions below C* (else status too_large)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--time-limit", a->o.time_limit_s, "Per query and search, seconds (else status timeout)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->o.seed, "Random and local queries, query samples, bootstrap intervals")
      ->capture_default_str();
  cmd->add_option("--segments-of", a->segments_of,
                  "Analyse the EGO optimizer's own segment searches instead: run this front end and the "
                  "optimizer on every query and record each segment search")
      ->group("Segment searches");
  cmd->add_option("--init", a->init,
                  "With --segments-of: the optimizer's initial curve, frontend or polynomial")
      ->capture_default_str()
      ->group("Segment searches");
  cmd->add_option("--segment-param", a->segment_params,
                  "With --segments-of: ego.name=value for the optimizer (e.g. ego.smoothness=paper) or "
                  "FRONT.param=value for its front end")
      ->group("Segment searches");
  cmd->add_option("--jobs", a->o.jobs, "Worker threads (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("-o,--output", a->output, "Report (JSON); default stdout");
  cmd->callback([a] { run_analyze_bidir(*a); });
}

}  // namespace sarbench::cli
