#include "sarbench/sim/latency.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "sarbench/core/error.hpp"

namespace sarbench::sim {

namespace {

double profile_value(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

}  // namespace

nlohmann::json default_work_profile() {
  // Least-squares fits of front-end search time on expansions and of optimizer time on evaluations and
  // segment-search expansions, over the successful runs of results/table2.json (2026-12-14).
  return {{"name",
           "vm-2026-12-14 (least squares over the plan runs of the first results/table2.json, as sarbench "
           "calibrate fits)"},
          {"front_end",
           {{"astar", {{"fixed_s", 5.58e-4}, {"per_expansion_s", 9.23e-7}}},
            {"bidir_astar", {{"fixed_s", 1.04e-3}, {"per_expansion_s", 9.69e-7}}},
            {"dijkstra", {{"fixed_s", 5.01e-3}, {"per_expansion_s", 3.09e-7}}},
            {"kino_astar", {{"fixed_s", 4.13e-3}, {"per_expansion_s", 3.43e-5}}},
            {"default", {{"fixed_s", 1.0e-3}, {"per_expansion_s", 1.0e-6}}}}},
          {"optimizer",
           {{"fixed_s", 5.25e-4}, {"per_evaluation_s", 3.06e-6}, {"per_segment_expansion_s", 3.2e-7}}}};
}

nlohmann::json calibrate_work_profile(const nlohmann::json& report, const std::string& where) {
  if (!report.contains("runs")) throw InputError(where, "expected a benchmark report with runs");
  std::map<std::string, std::vector<std::pair<double, double>>> fe;  // planner -> (expansions, seconds)
  std::vector<std::array<double, 4>> opt;  // 1, evaluations, segment expansions, seconds
  for (const auto& r : report["runs"]) {
    if (!r.value("success", false)) continue;
    const auto& m = r["metrics"];
    if (m.contains("front_end_time_s") && m.contains("expansions"))
      fe[r["planner"].get<std::string>()].emplace_back(m["expansions"].get<double>(),
                                                       m["front_end_time_s"].get<double>());
    if (m.contains("optimizer_time_s") && m.contains("evaluations"))
      opt.push_back({1.0, m["evaluations"].get<double>(), m.value("segment_expansions", 0.0),
                     m["optimizer_time_s"].get<double>()});
  }
  nlohmann::json front = nlohmann::json::object();
  for (const auto& [name, pts] : fe) {
    if (pts.size() < 3) continue;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [x, y] : pts) sx += x, sy += y, sxx += x * x, sxy += x * y;
    const double n = static_cast<double>(pts.size()), den = n * sxx - sx * sx;
    double slope = den > 0 ? (n * sxy - sx * sy) / den : 0.0;
    slope = std::max(0.0, slope);
    const double fixed = std::max(0.0, (sy - slope * sx) / n);
    front[name] = {{"fixed_s", fixed}, {"per_expansion_s", slope}, {"runs", pts.size()}};
  }
  if (front.empty()) throw InputError(where, "no front end with 3 or more successful runs to fit");
  front["default"] = front.begin().value();
  nlohmann::json optimizer = default_work_profile()["optimizer"];
  if (opt.size() >= 4) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const auto& r : opt) {
      const Eigen::Vector3d x(r[0], r[1], r[2]);
      a += x * x.transpose();
      b += x * r[3];
    }
    const Eigen::Vector3d c = a.ldlt().solve(b).cwiseMax(0.0);
    optimizer = {{"fixed_s", c[0]},
                 {"per_evaluation_s", c[1]},
                 {"per_segment_expansion_s", c[2]},
                 {"runs", opt.size()}};
  }
  const auto& prov = report.value("provenance", nlohmann::json::object());
  return {{"name", "calibrated from " + where + " (" + prov.value("host", "?") + ", " +
                       prov.value("cpu_model", "?") + ", " + prov.value("date", "?") + ")"},
          {"front_end", front},
          {"optimizer", optimizer}};
}

void check_work_profile(const nlohmann::json& profile, const std::string& where) {
  const auto fail = [&](const std::string& field, const std::string& what) {
    throw InputError(where + ": " + field, what + " (a work profile as sarbench calibrate writes it)");
  };
  const auto coefficients = [&](const nlohmann::json& block, const std::string& field,
                                std::initializer_list<const char*> keys) {
    if (!block.is_object()) fail(field, "expected an object");
    for (const char* k : keys) {
      const auto it = block.find(k);
      if (it == block.end()) fail(field + "." + k, "missing");
      if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < 0)
        fail(field + "." + k, "expected a non-negative number of seconds");
    }
  };
  if (!profile.is_object()) fail("(root)", "expected an object");
  const auto fe = profile.find("front_end");
  if (fe == profile.end() || !fe->is_object()) fail("front_end", "expected an object of front ends");
  if (!fe->contains("default")) fail("front_end.default", "missing (used for front ends not listed)");
  for (const auto& [name, block] : fe->items())
    coefficients(block, "front_end." + name, {"fixed_s", "per_expansion_s"});
  const auto op = profile.find("optimizer");
  if (op == profile.end()) fail("optimizer", "missing");
  coefficients(*op, "optimizer", {"fixed_s", "per_evaluation_s", "per_segment_expansion_s"});
}

double modelled_latency(const LatencyModel& m, const PlanWork& w) {
  switch (m.mode) {
    case LatencyMode::kWall:
      return w.wall_s * m.wall_factor;
    case LatencyMode::kBudget:
      return m.budget_s;
    case LatencyMode::kZero:
      return 0.0;
    case LatencyMode::kWork:
      break;
  }
  static const nlohmann::json kDefault = default_work_profile();  // built once, not per replan
  const nlohmann::json& profile = m.profile.is_null() ? kDefault : m.profile;
  const auto& fronts = profile["front_end"];
  const auto& fp = !w.front_end_ran               ? nlohmann::json::object()
                   : fronts.contains(w.front_end) ? fronts[w.front_end]
                                                  : fronts["default"];
  const auto& op = profile["optimizer"];
  return (w.front_end_ran ? profile_value(fp, "fixed_s") +
                                profile_value(fp, "per_expansion_s") * static_cast<double>(w.expansions)
                          : 0.0) +
         (!w.optimizer_ran
              ? 0.0
              : profile_value(op, "fixed_s") +
                    profile_value(op, "per_evaluation_s") * static_cast<double>(w.evaluations) +
                    profile_value(op, "per_segment_expansion_s") * static_cast<double>(w.segment_expansions));
}

}  // namespace sarbench::sim
