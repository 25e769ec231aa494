#include "sarbench/eval/figures.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/export.hpp"
#include "sarbench/eval/suite.hpp"
#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps_io/io.hpp"

namespace sarbench::eval {

namespace {

void need(bool ok, const std::string& where, const std::string& what) {
  if (!ok) throw InputError(where, what);
}

void need_kind(const nlohmann::json& r, const char* kind, const std::string& where,
               const std::string& figure) {
  need(r.is_object() && r.value("kind", "") == kind, where,
       "the " + figure + " figure reads a '" + kind + "' report, this is '" +
           (r.is_object() ? r.value("kind", "?") : std::string("?")) + "'");
}

// The plan's world, reloaded as the report describes it, projected top-down over the trajectory's height
// band around the trajectory: one string per row (y), one character per cell (x): 0 free, 1 inflated, 2
// occupied.
nlohmann::json map_projection(const nlohmann::json& world, const std::vector<maps::Vec3>& pts,
                              const std::string& where) {
  maps::LoadOptions lo;
  const std::string format = world.value("format", "");
  if (format != "generated" && format != "movingai-3dmap")
    lo.resolution_m = world["resolution_m"].get<double>();
  const maps::LoadedWorld w = maps::load_world(world["source"].get<std::string>(), lo);
  maps::InflationOptions inf;
  if (world.contains("inflation")) {
    inf.radius_m = world["inflation"]["requested_m"].get<double>();
    const auto k = maps::inflation_kernel_from_string(world["inflation"]["kernel"].get<std::string>());
    need(k.has_value(), where, "unknown inflation kernel");
    inf.kernel = *k;
  }
  const auto policy = maps::unknown_policy_from_string(world.value("unknown_policy", "free"));
  need(policy.has_value(), where, "unknown unknown_policy");
  const maps::CollisionMap map(w.grid, inf, *policy);
  const maps::GridGeometry& g = w.grid.geometry();
  maps::Vec3 lo_p = pts.front(), hi_p = pts.front();
  for (const auto& p : pts) lo_p = lo_p.cwiseMin(p), hi_p = hi_p.cwiseMax(p);
  const double margin = 3.0;
  const maps::Index3 a = g.index_of(lo_p - maps::Vec3(margin, margin, 0.3)).cwiseMax(maps::Index3::Zero());
  const maps::Index3 b =
      g.index_of(hi_p + maps::Vec3(margin, margin, 0.3)).cwiseMin(g.size - maps::Index3::Ones());
  nlohmann::json rows = nlohmann::json::array();
  for (int y = a.y(); y <= b.y(); ++y) {
    std::string row;
    for (int x = a.x(); x <= b.x(); ++x) {
      char c = '0';
      for (int z = a.z(); z <= b.z() && c != '2'; ++z) {
        const maps::Index3 i(x, y, z);
        if (w.grid.occupied(i))
          c = '2';
        else if (map.blocked(i))
          c = '1';
      }
      row += c;
    }
    rows.push_back(row);
  }
  return {
      {"origin", {g.origin.x() + a.x() * g.resolution, g.origin.y() + a.y() * g.resolution}},
      {"resolution", g.resolution},
      {"width", b.x() - a.x() + 1},
      {"height", b.y() - a.y() + 1},
      {"z_range", {g.origin.z() + a.z() * g.resolution, g.origin.z() + (b.z() + 1) * g.resolution}},
      {"rows", rows},
      {"source", world["source"]},
      {"inflation_m", world.contains("inflation") ? world["inflation"]["effective_m"] : nlohmann::json(0.0)}};
}

// An optimizer parameter as a number (parameters are recorded as strings).
double param_number(const nlohmann::json& r, const char* name, const std::string& where) {
  need(
      r.contains("optimizer") && r["optimizer"].contains("params") && r["optimizer"]["params"].contains(name),
      where, std::string("no optimizer parameter ") + name + " in the report");
  const auto& v = r["optimizer"]["params"][name];
  const nlohmann::json n = v.is_string() ? json_scalar(v.get<std::string>()) : v;
  need(n.is_number(), where, std::string("optimizer parameter ") + name + " is not a number");
  return n.get<double>();
}

const nlohmann::json& plan_trajectory(const nlohmann::json& r, const std::string& where) {
  need(r.contains("result") && r["result"].contains("trajectory") &&
           r["result"]["trajectory"].contains("samples"),
       where,
       "no optimized trajectory in this plan report: run `sarbench plan ... --optimizer ego --sample-rate "
       "20`");
  return r["result"]["trajectory"];
}

std::vector<nlohmann::json> trajectory_figure(const nlohmann::json& r, const std::string& stem,
                                              const std::string& where) {
  need_kind(r, "plan", where, "trajectory");
  // The front-end path: result.front_end.waypoints after the optimizer, result.waypoints without it (a plan
  // without the optimizer draws its path alone).
  const bool optimized = r.contains("result") && r["result"].contains("trajectory");
  nlohmann::json path = nlohmann::json::array();
  if (r.contains("result")) {
    const auto& res = r["result"];
    if (optimized && res.contains("front_end") && res["front_end"].contains("waypoints"))
      path = res["front_end"]["waypoints"];
    else if (!optimized && res.contains("waypoints"))
      path = res["waypoints"];
  }
  if (!optimized && path.empty()) plan_trajectory(r, where);  // neither: the error says what to run
  std::vector<maps::Vec3> pts;
  nlohmann::json samples = nlohmann::json::array(), control_points = nlohmann::json::array();
  if (optimized) {
    const auto& tr = plan_trajectory(r, where);
    for (const auto& s : tr["samples"]) {
      pts.emplace_back(s["p"][0].get<double>(), s["p"][1].get<double>(), s["p"][2].get<double>());
      const double v = std::hypot(s["v"][0].get<double>(), s["v"][1].get<double>(), s["v"][2].get<double>());
      samples.push_back({{"t", s["t"]}, {"p", s["p"]}, {"speed", v}});
    }
    need(!pts.empty(), where, "the trajectory has no samples");
    control_points = tr["control_points"];
  } else {
    for (const auto& p : path) pts.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  const std::string label = r["planner"]["label"].get<std::string>();
  return {{{"figure", "trajectory"},
           {"name", stem + "_trajectory"},
           {"title", optimized ? label + " + EGO" : label + " (front end only)"},
           {"map", map_projection(r["world"], pts, where)},
           {"path", path},
           {"control_points", control_points},
           {"samples", samples},
           {"start", r["problem"]["start"]},
           {"goal", r["problem"]["goal"]},
           {"max_vel", optimized ? nlohmann::json(param_number(r, "max_vel", where)) : nlohmann::json()}}};
}

std::vector<nlohmann::json> profiles_figure(const nlohmann::json& r, const std::string& stem,
                                            const std::string& where) {
  need_kind(r, "plan", where, "profiles");
  const auto& tr = plan_trajectory(r, where);
  nlohmann::json samples = nlohmann::json::array();
  for (const auto& s : tr["samples"]) samples.push_back({{"t", s["t"]}, {"v", s["v"]}, {"a", s["a"]}});
  return {{{"figure", "profiles"},
           {"name", stem + "_profiles"},
           {"title", r["planner"]["label"].get<std::string>() + " + EGO"},
           {"samples", samples},
           {"max_vel", param_number(r, "max_vel", where)},
           {"max_acc", param_number(r, "max_acc", where)}}};
}

std::vector<std::string> summary_worlds(const nlohmann::json& r) {
  std::vector<std::string> out;
  for (const auto& s : r["summary"]) {
    const std::string w = s["world"].get<std::string>();
    if (std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
  }
  return out;
}

std::string safe(const std::string& s) {
  std::string o;
  for (const char c : s) o += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return o == "_" ? "all" : o;
}

std::vector<nlohmann::json> planners_figure(const nlohmann::json& r, const std::string& stem,
                                            const std::string& where) {
  need_kind(r, "benchmark", where, "planners");
  std::vector<nlohmann::json> out;
  for (const std::string& world : summary_worlds(r)) {
    nlohmann::json configs = nlohmann::json::array();
    for (const auto& s : r["summary"]) {
      if (s["world"] != world) continue;
      const std::string label = s["config"].get<std::string>();
      nlohmann::json times = nlohmann::json::array(), lengths = nlohmann::json::array(),
                     durations = nlohmann::json::array();
      bool mission = false;
      for (const auto& run : r["runs"]) {
        if (run["config"] != label || (world != "*" && run["world"] != world) || !run["success"].get<bool>())
          continue;
        const auto& m = run["metrics"];
        if (m.contains("mission_duration_s")) {
          // A mission: its planning time (wall, summed over the replans), the distance flown and the mission
          // duration; time_s would be the simulator's wall time.
          mission = true;
          if (m.contains("wall_planning_seconds")) times.push_back(m["wall_planning_seconds"]);
          if (m.contains("distance_m")) lengths.push_back(m["distance_m"]);
          durations.push_back(m["mission_duration_s"]);
          continue;
        }
        times.push_back(m["time_s"]);
        if (m.contains("length_m")) lengths.push_back(m["length_m"]);
        if (m.contains("duration_s")) durations.push_back(m["duration_s"]);
      }
      configs.push_back({{"label", label},
                         {"mode", mission ? "mission" : "plan"},
                         {"success_rate", s["success_rate"]},
                         {"success_ci95", s["success_ci95"]},
                         {"runs", s["runs"]},
                         {"time_s", times},
                         {"length_m", lengths},
                         {"duration_s", durations}});
    }
    out.push_back({{"figure", "planners"},
                   {"name", stem + "_planners_" + safe(world)},
                   {"title", world == "*" ? "all worlds" : world},
                   {"configs", configs}});
  }
  return out;
}

std::vector<nlohmann::json> table2_figure(const nlohmann::json& r, const std::string& stem,
                                          const std::string& where) {
  need_kind(r, "benchmark", where, "table2");
  std::vector<nlohmann::json> out;
  const auto stat = [](const nlohmann::json& s, const char* m) {
    if (!s["metrics"].contains(m)) return nlohmann::json(nullptr);
    const auto& x = s["metrics"][m];
    return nlohmann::json{{"median", x["median"]}, {"ci95", x["median_ci95"]}};
  };
  for (const std::string& world : summary_worlds(r)) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& s : r["summary"]) {
      if (s["world"] != world || s["optimizer"].is_null()) continue;
      const PaperRow* paper = paper_table2_row(s["planner"].get<std::string>());
      rows.push_back({{"label", s["config"]},
                      {"mission_time_s", stat(s, "mission_time_s")},
                      {"kinematic_mission_time_s", stat(s, "kinematic_mission_time_s")},
                      {"plan_time_s", stat(s, "plan_time_s")},
                      {"mean_speed_mps", stat(s, "mean_speed_mps")},
                      // Closed-loop mission rows: the simulated mission, not a plan.
                      {"mission_duration_s", stat(s, "mission_duration_s")},
                      {"hover_before_motion_s", stat(s, "hover_before_motion_s")},
                      {"wall_planning_seconds", stat(s, "wall_planning_seconds")},
                      {"average_speed_mps", stat(s, "average_speed_mps")},
                      {"paper", paper ? nlohmann::json{{"name", paper->name},
                                                       {"time_s", paper->time_s},
                                                       {"speed_mps", paper->speed_mps}}
                                      : nlohmann::json(nullptr)}});
    }
    if (rows.empty()) continue;
    out.push_back({{"figure", "table2"},
                   {"name", stem + "_table2_" + safe(world)},
                   {"title", world == "*" ? "all worlds" : world},
                   {"rows", rows}});
  }
  need(!out.empty(), where,
       "no configuration with the EGO optimizer: the Table II figure needs `\"optimizer\": \"ego\"` runs");
  return out;
}

std::vector<nlohmann::json> bidir_figure(const nlohmann::json& r, const std::string& stem,
                                         const std::string& where) {
  need_kind(r, "benchmark", where, "bidir");
  std::string a_label, b_label;
  for (const auto& c : r["suite"]["planners"]) {
    if (c["planner"] == "astar" && a_label.empty()) a_label = c["label"].get<std::string>();
    if (c["planner"] == "bidir_astar" && b_label.empty()) b_label = c["label"].get<std::string>();
  }
  need(!a_label.empty() && !b_label.empty(), where,
       "the bidir figure needs an astar and a bidir_astar configuration");
  std::map<std::tuple<std::string, int, int>, std::pair<const nlohmann::json*, const nlohmann::json*>> pairs;
  for (const auto& run : r["runs"]) {
    if (!run["success"].get<bool>()) continue;
    auto& p = pairs[{run["world"].get<std::string>(), run["query"].get<int>(), run["trial"].get<int>()}];
    if (run["config"] == a_label) p.first = &run;
    if (run["config"] == b_label) p.second = &run;
  }
  nlohmann::json points = nlohmann::json::array();
  for (const auto& [key, p] : pairs) {
    if (!p.first || !p.second) continue;
    const auto& ma = (*p.first)["metrics"];
    const auto& mb = (*p.second)["metrics"];
    points.push_back({{"world", std::get<0>(key)},
                      {"astar_expansions", ma["expansions"]},
                      {"bidir_expansions", mb["expansions"]},
                      {"astar_time_s", ma["front_end_time_s"]},
                      {"bidir_time_s", mb["front_end_time_s"]}});
  }
  need(!points.empty(), where, "no query solved by both " + a_label + " and " + b_label);
  return {{{"figure", "bidir"},
           {"name", stem + "_bidir"},
           {"astar", a_label},
           {"bidir", b_label},
           {"points", points}}};
}

// Per analysed query of an `analyze bidir` report: A*'s expansions and must-expand set, the bound, and each
// bidirectional search's expansions.
std::vector<nlohmann::json> bidir_bound_figure(const nlohmann::json& r, const std::string& stem,
                                               const std::string& where) {
  need_kind(r, "bidir_bound", where, "bidir-bound");
  nlohmann::json points = nlohmann::json::array();
  std::vector<std::string> searches;
  for (const auto& n : r["options"]["planners"])
    if (n != "astar") searches.push_back(n.get<std::string>());
  for (const auto& q : r["queries"]) {
    if (q["status"] != "computed" || !q["planners"]["astar"].contains("cost")) continue;
    nlohmann::json p = {{"astar", q["planners"]["astar"]["expansions"]},
                        {"astar_must_expand", q["forward_candidates"]},
                        {"bound", q["vertex_cover"]}};
    for (const std::string& n : searches)
      if (q["planners"][n].contains("cost")) p[n] = q["planners"][n]["expansions"];
    points.push_back(p);
  }
  need(!points.empty(), where, "no analysed query with A* solved");
  return {{{"figure", "bidir-bound"},
           {"name", stem + "_bidir_bound"},
           {"title", r["world"].value("name", stem)},
           {"searches", searches},
           {"points", points}}};
}

std::vector<nlohmann::json> mission_figure(const nlohmann::json& r, const std::string& stem,
                                           const std::string& where) {
  need_kind(r, "mission", where, "mission");
  need(r.contains("trace"), where, "no trace in this mission report: run `sarbench mission ... --trace`");
  const auto& tr = r["trace"];
  const auto& geo = tr["geometry"];
  const double res = geo["resolution"].get<double>();
  const double ox = geo["origin"][0].get<double>(), oy = geo["origin"][1].get<double>();
  // Top-down projection of what the vehicle sensed, and of the true world, over its flight band.
  std::vector<maps::Vec3> pts;
  for (const auto& st : tr["states"])
    pts.emplace_back(st["p"][0].get<double>(), st["p"][1].get<double>(), st["p"][2].get<double>());
  need(!pts.empty(), where, "the trace has no states");
  nlohmann::json truth = map_projection(r["world"], pts, where);
  const int x0 = static_cast<int>(std::llround((truth["origin"][0].get<double>() - ox) / res));
  const int y0 = static_cast<int>(std::llround((truth["origin"][1].get<double>() - oy) / res));
  const int w = truth["width"].get<int>(), h = truth["height"].get<int>();
  const double zlo = truth["z_range"][0].get<double>(), zhi = truth["z_range"][1].get<double>();
  std::vector<std::string> sensed(static_cast<std::size_t>(h), std::string(static_cast<std::size_t>(w), '0'));
  for (const auto& v : tr["sensed_occupied_voxels"]) {
    const int x = v[0].get<int>() - x0, y = v[1].get<int>() - y0;
    const double z = geo["origin"][2].get<double>() + (v[2].get<double>() + 0.5) * res;
    if (x >= 0 && y >= 0 && x < w && y < h && z >= zlo && z <= zhi)
      sensed[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)] = '2';
  }
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : tr["events"])
    events.push_back({{"t_s", e["t_s"]},
                      {"reason", e["reason"]},
                      {"status", e["status"]},
                      {"start", e.value("start", nlohmann::json(nullptr))},
                      {"path", e.value("front_end_path", nlohmann::json::array())}});
  return {{{"figure", "mission"},
           {"name", stem + "_mission"},
           {"title", r["planner"]["label"].get<std::string>() +
                         " mission: " + r["result"]["status"].get<std::string>()},
           {"map", truth},
           {"sensed_rows", sensed},
           {"states", tr["states"]},
           {"events", events},
           {"start", r["problem"]["start"]},
           {"goal", r["problem"]["goal"]},
           {"metrics", r["result"]["metrics"]}}};
}

std::vector<nlohmann::json> detection_figure(const nlohmann::json& r, const std::string& stem,
                                             const std::string& where) {
  need_kind(r, "detect_eval", where, "detection");
  // Schema 2 keeps the COCO results in a "coco" block; schema 1 had them at the top.
  const nlohmann::json& c = r.contains("coco") ? r["coco"] : r;
  need(c.contains("pr_curves") && c.contains("recall_thresholds"), where,
       "no precision-recall curves in this report: they come with `sarbench detect-eval --metric coco`");
  return {{{"figure", "detection"},
           {"name", stem + "_detection"},
           {"recall_thresholds", c["recall_thresholds"]},
           {"pr_curves", c["pr_curves"]},
           {"per_class", c["per_class"]},
           {"stats", c["stats"]}}};
}

}  // namespace

const std::vector<FigureKind>& figure_kinds() {
  static const std::vector<FigureKind> k = {
      {"trajectory", "plan",
       "the optimized trajectory over a top-down map projection, coloured by speed (paper Fig. 9)"},
      {"profiles", "plan", "velocity and acceleration (norm and per axis) against the limits"},
      {"planners", "benchmark",
       "planning time (log) and path length / duration box plots, success rates with intervals"},
      {"table2", "benchmark", "the paper's Table II values beside sarbench's, with intervals"},
      {"bidir", "benchmark", "bidirectional A* against A* per query: expansions and time, log-log"},
      {"bidir-bound", "bidir_bound",
       "per query, expansions relative to A*: the lower bound on any bidirectional search, and each search"},
      {"detection", "detect_eval", "precision-recall curves per class and object size, AP per class"},
      {"mission", "mission",
       "a mission: the true and the sensed map, the flown path coloured by speed, the replans"}};
  return k;
}

std::vector<nlohmann::json> figure_data(const std::string& kind, const nlohmann::json& report,
                                        const std::string& stem, const std::string& where) {
  if (kind == "trajectory") return trajectory_figure(report, stem, where);
  if (kind == "profiles") return profiles_figure(report, stem, where);
  if (kind == "planners") return planners_figure(report, stem, where);
  if (kind == "table2") return table2_figure(report, stem, where);
  if (kind == "bidir") return bidir_figure(report, stem, where);
  if (kind == "bidir-bound") return bidir_bound_figure(report, stem, where);
  if (kind == "detection") return detection_figure(report, stem, where);
  if (kind == "mission") return mission_figure(report, stem, where);
  std::string names;
  for (const auto& k : figure_kinds()) names += std::string(names.empty() ? "" : ", ") + k.name;
  throw UsageError("plot", "unknown figure kind '" + kind + "' (" + names + ")");
}

}  // namespace sarbench::eval
