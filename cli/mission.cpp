// sarbench mission: one closed-loop flight through an unknown world (the vehicle sees only what its sensor
// shows it), replanning with a front end into the EGO optimizer.
#include <spdlog/spdlog.h>

#include <map>
#include <optional>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/benchmark.hpp"
#include "sarbench/eval/pipeline.hpp"
#include "sarbench/eval/provenance.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/planners/registry.hpp"
#include "sarbench/sim/mission.hpp"

namespace sarbench::cli {
namespace {

struct MissionArgs {
  WorldOptions world;
  std::string start, goal, planner = "bidir_astar", init = "frontend", profile, output;
  sim::SensorPreset sensor = sim::SensorPreset::kD435i;
  std::vector<std::string> params;
  sim::MissionOptions o;
  std::optional<double> ray_step_deg;  ///< --ray-step (default: the sensor preset's)
  std::string optimizer = "ego";
  bool inflate_given = false;  ///< --inflate on the command line; otherwise the vehicle's radius
};

// The command-line flag of a mission option (validate_mission_options names the option's field).
std::string flag_of(const std::string& field) {
  static const std::map<std::string, std::string> flags = {{"sensor.ray_step_deg", "--ray-step"},
                                                           {"latency.wall_factor", "--wall-factor"},
                                                           {"latency.budget_s", "--budget-s"},
                                                           {"horizon_m", "--horizon"},
                                                           {"replan_distance_m", "--replan-distance"},
                                                           {"timeout_s", "--timeout"},
                                                           {"radius_m", "--radius"},
                                                           {"inflate_m", "--inflate"}};
  const auto it = flags.find(field);
  return it == flags.end() ? field : it->second;
}

void run_mission_command(MissionArgs& a) {
  const maps::Vec3 start = parse_vec3("--start", a.start), goal = parse_vec3("--goal", a.goal);
  eval::PlannerConfig c;
  c.name = c.label = a.planner;
  c.optimizer = eval::OptimizerKind::kEgo;
  c.mode = eval::RunMode::kMission;
  c.init = eval::kEgoInits.parse(a.init, "--init");
  for (const std::string& s : a.params) (s.rfind("ego.", 0) == 0 ? c.ego_settings : c.settings).push_back(s);
  eval::validate_config(c);
  // The same construction path as bench's mission runs: with --init polynomial the planner is the segment
  // search, with its --param settings.
  const auto front = eval::make_planner(c);
  const auto ego_ptr = eval::make_ego(c);
  planners::trajopt::EgoOptimizer& ego = *ego_ptr;
  a.o.sensor = sim::sensor_preset(a.sensor);
  if (a.ray_step_deg) a.o.sensor.ray_step_deg = *a.ray_step_deg;
  // A vehicle of known radius is not flown into obstacles by default: without --inflate the vehicle's map
  // is inflated by its radius (0.15 m rounds up to 0.2 m at 0.1 m voxels, clear of the collision check).
  if (!a.inflate_given) a.world.inflate_m = a.o.radius_m;
  a.o.inflate_m = a.world.inflate_m;
  try {
    sim::validate_mission_options(a.o);
  } catch (const UsageError& e) {  // the option's flag on the command line
    throw UsageError(flag_of(e.where()), e.what());
  }
  if (!a.profile.empty()) {
    a.o.latency.profile = eval::read_json_file(a.profile);
    sim::check_work_profile(a.o.latency.profile, a.profile);
  }
  const maps::LoadedWorld w = maps::load_world(a.world.world, a.world.load_options());
  log_warnings(w, maps::UnknownPolicy::kFree);  // the true world: its unknown voxels are free
  maps::VoxelGrid truth = w.grid;
  if (!truth.all_known()) truth.mark_all_known();  // the true world: unknown voxels of a file are free
  const sim::MissionResult r =
      sim::run_mission(truth, start, goal, c.polynomial() ? nullptr : front.get(), ego, a.o);
  nlohmann::json planner_json = eval::config_json(c);
  const nlohmann::json optimizer_json = planner_json["optimizer"];
  nlohmann::json report = {
      {"schema_version", 2},
      {"kind", "mission"},
      {"provenance", eval::provenance(process_argv())},
      {"world", world_json(w, nullptr, a.world)},
      {"planner", planner_json},
      {"problem", {{"start", {start.x(), start.y(), start.z()}}, {"goal", {goal.x(), goal.y(), goal.z()}}}},
      {"options", sim::to_json(a.o)},
      {"inflation_source", a.inflate_given ? "--inflate" : "radius_m (default)"},
      {"optimizer", optimizer_json},
      {"result", {{"status", to_string(r.status)}, {"message", r.message}, {"metrics", r.metrics}}}};
  if (a.o.trace) report["trace"] = r.trace;
  write_json(a.output, report);
  spdlog::info(
      "{}: {} after {:.2f} s simulated ({:.2f} m, {:.2f} m/s, {} replans, {:.3f} s modelled planning)",
      a.planner, to_string(r.status), r.metrics["mission_duration_s"].get<double>(),
      r.metrics["distance_m"].get<double>(), r.metrics["average_speed_mps"].get<double>(),
      r.metrics["replans"].get<int>(), r.metrics["modelled_planning_s"].get<double>());
  if (r.status != sim::MissionStatus::kReached)
    throw Failure{kExitFailed, "mission", to_string(r.status) + (r.message.empty() ? "" : ": " + r.message)};
}

}  // namespace

void register_mission_command(CLI::App& app) {
  auto a = std::make_shared<MissionArgs>();
  CLI::App* cmd = app.add_subcommand("mission",
                                     "Fly one closed-loop mission through an unknown world (sensing, map "
                                     "building, replanning); exit 1 unless reached");
  cmd->add_option("--world", a->world.world, "The TRUE world: file or generator spec")->required();
  cmd->add_option("--start", a->start, "Start x,y,z in metres")->required();
  cmd->add_option("--goal", a->goal, "Goal x,y,z in metres")->required();
  cmd->add_option("--planner", a->planner, "Front end run at every replan (see sarbench planners)")
      ->capture_default_str();
  cmd->add_option("--init", a->init,
                  "EGO initialisation: frontend (the front end's path) or polynomial (the front end resolves "
                  "colliding segments)")
      ->capture_default_str()
      ->check(CLI::IsMember({"frontend", "polynomial"}));
  cmd->add_option("--param", a->params,
                  "Planner parameter planner.name=value or ego.name=value (repeatable)");
  add_choice(*cmd, "--sensor", a->sensor, sim::kSensorPresets,
             "d435i (87x58 deg, 0.2-5 m, occlusion), ego (120-deg cone, 5 m, no occlusion), fastplanner "
             "(half space, no occlusion)");
  cmd->add_option("--ray-step", a->ray_step_deg, "Angle between depth rays, degrees (d435i default 0.5)");
  add_choice(*cmd, "--latency", a->o.latency.mode, sim::kLatencyModes,
             "Compute latency: work (counted work x profile; reproducible), wall (measured x "
             "--wall-factor), zero, budget");
  cmd->add_option("--wall-factor", a->o.latency.wall_factor, "With --latency wall")->capture_default_str();
  cmd->add_option("--budget-s", a->o.latency.budget_s, "With --latency budget: seconds per plan")
      ->capture_default_str();
  cmd->add_option("--profile", a->profile,
                  "Work profile JSON (from sarbench calibrate); default: the shipped one");
  add_choice(*cmd, "--guide", a->o.guide, sim::kGuides,
             "line (EGO: straight to the goal, local target 7.5 m ahead) or frontend (the front end's "
             "path to the goal)");
  cmd->add_option("--horizon", a->o.horizon_m, "Local target distance, metres")->capture_default_str();
  cmd->add_option("--replan-distance", a->o.replan_distance_m,
                  "Replan after this far along the current trajectory, metres")
      ->capture_default_str();
  cmd->add_option("--timeout", a->o.timeout_s, "Mission time limit, seconds (-1: 10 + 5 x distance / v_max)")
      ->capture_default_str();
  cmd->add_option("--radius", a->o.radius_m, "Vehicle radius for collisions with the true world, metres")
      ->capture_default_str();
  add_choice(*cmd, "--map-update", a->o.map_update, sim::kMapUpdates,
             "Vehicle map update: first_hit, ego (EGO's log-odds) or octomap");
  add_choice(*cmd, "--tracking", a->o.tracking, sim::kTrackings,
             "ideal, or pd (point mass, gains 5.8 / 3.5, 1/30 s lag)");
  add_choice(*cmd, "--emergency", a->o.emergency, sim::kEmergencyStops,
             "Emergency stop: instant (EGO) or brake (at a_max)");
  cmd->add_option("--seed", a->o.seed,
                  "Seed of everything random (noise, dropped frames, randomised planners)")
      ->capture_default_str();
  cmd->add_flag("--trace", a->o.trace,
                "Record states at 20 Hz, every replan (paths, control points) and the sensed map");
  cmd->add_option("--optimizer", a->optimizer, "ego (missions always fly EGO's trajectories)")
      ->capture_default_str()
      ->check(CLI::IsMember({"ego"}));
  add_world_options(*cmd, a->world, true);
  cmd->get_option("--inflate")
      ->description(
          "Inflate the vehicle's map by this radius, metres, rounded up to whole voxels (default: --radius)")
      ->default_str("");
  cmd->add_option("-o,--output", a->output, "Write the JSON report here (atomically) instead of stdout");
  cmd->callback([a, cmd] {
    a->inflate_given = cmd->get_option("--inflate")->count() > 0;
    run_mission_command(*a);
  });
}

void register_calibrate_command(CLI::App& app) {
  struct CalibrateArgs {
    std::string report, output;
  };
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand("calibrate",
                                     "Fit a mission work profile (per-unit compute costs) to a benchmark "
                                     "report measured on this machine, e.g. "
                                     "the main job's results/table2.json");
  cmd->add_option("report", a->report, "Benchmark report with front ends into EGO")->required();
  cmd->add_option("-o,--output", a->output, "Write the profile here (atomically) instead of stdout");
  cmd->callback([a] {
    const nlohmann::json r = eval::read_report(a->report, nlohmann::json::object());
    write_json(a->output, sim::calibrate_work_profile(r, a->report));
  });
}

}  // namespace sarbench::cli
