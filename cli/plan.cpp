// sarbench plan: one query with one planner.
#include <spdlog/spdlog.h>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/benchmark.hpp"
#include "sarbench/eval/pipeline.hpp"
#include "sarbench/eval/provenance.hpp"
#include "sarbench/planners/registry.hpp"

namespace sarbench::cli {
namespace {

struct PlanArgs {
  WorldOptions world;
  std::string start, goal, planner = "astar", output;
  std::vector<std::string> params;
  double time_limit_s = 10.0;
  std::int64_t budget = -1;
  double snap_m = 0.0;
  std::uint64_t seed = 1;
  std::string optimizer = "none", segment_search, init = "frontend";
  double sample_rate_hz = 20.0;
  bool inflate_given = false;  ///< --inflate on the command line
};

/// EGO's map inflation in its reference configuration (0.099 m: one voxel at 0.1 m), the default of a plan
/// into the optimizer, as of the built-in suite's worlds: its trajectory keeps a voxel from the obstacles.
constexpr double kEgoDefaultInflationM = 0.099;

// The configuration the flags describe: the same construction path as bench's suites (eval::make_planner,
// eval::make_ego), so a plan and a one-query bench run the same settings.
eval::PlannerConfig plan_config(const PlanArgs& a) {
  eval::PlannerConfig c;
  c.name = c.label = a.planner;
  c.optimizer = eval::kOptimizerKinds.parse(a.optimizer, "--optimizer");
  for (const std::string& s : a.params) {
    const bool ego = s.rfind("ego.", 0) == 0;
    if (ego && a.optimizer == "none")
      throw UsageError("--param " + s, "ego.* parameters need --optimizer ego");
    if (!ego && s.rfind(a.planner + ".", 0) != 0)
      throw UsageError("--param " + s, "the prefix names another planner than '" + a.planner + "'");
    (ego ? c.ego_settings : c.settings).push_back(s);
  }
  if (c.ego()) {
    c.init = eval::kEgoInits.parse(a.init, "--init");
    c.segment_search = a.segment_search;
  } else if (!a.segment_search.empty() || a.init != "frontend") {
    throw UsageError(!a.segment_search.empty() ? "--segment-search" : "--init", "needs --optimizer ego");
  }
  eval::validate_config(c);
  return c;
}

int run_plan(PlanArgs a) {
  const maps::Vec3 start = parse_vec3("--start", a.start), goal = parse_vec3("--goal", a.goal);
  const eval::PlannerConfig config = plan_config(a);
  // A plan into the optimizer is not flown into obstacles by default: without --inflate it uses EGO's.
  if (config.ego() && !a.inflate_given) a.world.inflate_m = kEgoDefaultInflationM;
  const std::string inflation_source = a.inflate_given ? "--inflate"
                                       : config.ego()  ? "EGO's 0.099 m (default with --optimizer ego)"
                                                       : "none (default without the optimizer)";
  const auto planner = eval::make_planner(config);
  const auto ego = config.ego() ? eval::make_ego(config) : nullptr;
  const maps::LoadedWorld w = maps::load_world(a.world.world, a.world.load_options());
  log_warnings(w, a.world.unknown_policy());
  const maps::CollisionMap map(w.grid, a.world.inflation(), a.world.unknown_policy());
  planners::PlanningProblem prob;
  prob.map = &map;
  prob.start = start;
  prob.goal = goal;
  prob.snap_radius_m = a.snap_m;
  prob.seed = a.seed;
  planners::Termination term = planners::Termination::after_seconds(a.time_limit_s);
  if (a.budget >= 0) term.set_budget(a.budget);
  nlohmann::json planner_json = eval::config_json(config);
  const nlohmann::json optimizer_json = planner_json["optimizer"];
  planner_json.erase("optimizer");  // recorded with its parameters under "optimizer" below
  nlohmann::json report = {{"schema_version", 1},
                           {"kind", "plan"},
                           {"provenance", eval::provenance(process_argv())},
                           {"world", world_json(w, &map, a.world)},
                           {"inflation_source", inflation_source},
                           {"planner", planner_json},
                           {"problem",
                            {{"start", {start.x(), start.y(), start.z()}},
                             {"goal", {goal.x(), goal.y(), goal.z()}},
                             {"snap_radius_m", a.snap_m},
                             {"time_limit_s", a.time_limit_s},
                             {"expansion_budget", a.budget},
                             {"seed", a.seed}}}};
  if (ego) {
    report["problem"]["init"] = to_string(config.init);
    report["optimizer"] = optimizer_json;
    const eval::PipelineResult r = eval::run_pipeline(config.polynomial() ? nullptr : planner.get(), *ego,
                                                      prob, w.grid.occupied_bits(), term);
    report["result"] = eval::pipeline_json(r, a.sample_rate_hz);
    write_json(a.output, report);
    if (!a.output.empty() && r.success)
      spdlog::info("{} + ego: {}, {:.2f} m, {:.2f} s at up to {:.2f} m/s, planned in {:.1f} ms; wrote {}",
                   config.polynomial() ? "polynomial" : a.planner, r.status(), r.metrics.length_m,
                   r.metrics.duration_s, r.metrics.max_speed, 1e3 * r.total_s, a.output);
    if (!r.success)
      throw Failure{kExitFailed, "ego", r.status() + (r.ego.message.empty() ? "" : ": " + r.ego.message)};
    return kExitOk;
  }
  const planners::PlanResult r = planner->solve(prob, term);
  report["result"] = eval::plan_result_json(r, true);
  write_json(a.output, report);
  if (!a.output.empty() && r.solved())
    spdlog::info("{}: solved, {:.2f} m, {} expansions, {:.2f} ms; wrote {}", a.planner, r.length_m,
                 r.counters.expansions, 1e3 * r.wall_seconds, a.output);
  if (!r.solved())
    throw Failure{kExitFailed, a.planner, std::string(planners::to_string(r.status)) + ": " + r.message};
  return kExitOk;
}

}  // namespace

void register_plan_command(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan one query with one front end; exit 1 if it finds no path");
  cmd->add_option("--world", a->world.world, "World file or generator spec")->required();
  cmd->add_option("--start", a->start, "Start x,y,z in metres")->required();
  cmd->add_option("--goal", a->goal, "Goal x,y,z in metres")->required();
  cmd->add_option("--planner", a->planner, "Planner name (see sarbench planners)")->capture_default_str();
  cmd->add_option("--param", a->params,
                  "Planner parameter planner.name=value (repeatable), e.g. astar.weight=1.5");
  cmd->add_option("--time-limit", a->time_limit_s, "Wall-clock limit, seconds")->capture_default_str();
  cmd->add_option("--budget", a->budget, "Expansion budget (-1: none)")->capture_default_str();
  cmd->add_option("--snap-radius", a->snap_m,
                  "Move a blocked start/goal to the nearest free voxel within this, metres")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed for randomised planners")->capture_default_str();
  cmd->add_option(
         "--optimizer", a->optimizer,
         "none, or ego: the front end's path into EGO's B-spline optimizer (parameters: --param ego.NAME=V; "
         "smoothness/feasibility = paper (default) or reference)")
      ->capture_default_str();
  cmd->add_option("--segment-search", a->segment_search,
                  "Grid search that resolves colliding segments in EGO with --init frontend: bidir_astar "
                  "(paper, default), astar (EGO), dijkstra; with --init polynomial it is --planner");
  cmd->add_option("--init", a->init,
                  "EGO initial trajectory: frontend (the planner's path) or polynomial (EGO's own)")
      ->capture_default_str()
      ->check(CLI::IsMember({"frontend", "polynomial"}));
  cmd->add_option("--sample-rate", a->sample_rate_hz, "Trajectory samples per second in the report (0: none)")
      ->capture_default_str();
  add_world_options(*cmd, a->world, true);
  cmd->add_option("-o,--output", a->output, "Write the JSON here (atomically) instead of stdout");
  cmd->get_option("--inflate")
      ->description(
          "Inflate obstacles by this radius, metres, rounded up to whole voxels (default: 0, or "
          "EGO's 0.099 with --optimizer ego)")
      ->default_str("");
  cmd->callback([a, cmd] {
    a->inflate_given = cmd->get_option("--inflate")->count() > 0;
    run_plan(*a);
  });
}

}  // namespace sarbench::cli
