#include "grid_common.hpp"

namespace sarbench::planners::detail {

void declare_grid_params(ParamSet& params, GridSearchOptions& o, bool with_weight) {
  params.declare_int("connectivity", &o.connectivity, "neighbours per voxel: 6, 18 or 26", 6, 26);
  params.declare_bool("corner_cutting", &o.corner_cutting,
                      "allow diagonal moves past blocked voxels of the spanned box (off: the MovingAI rule)");
  if (with_weight)
    params.declare_double("weight", &o.weight, "heuristic weight; > 1 is weighted A* (faster, not optimal)",
                          1.0, 100.0);
  params.declare_choice("tie_break", &o.tie_break, "among equal f, expand the larger or the smaller g first",
                        kTieBreaks);
  params.declare_double(
      "snap_radius", &o.snap_radius_m,
      "move a blocked start/goal to the nearest free voxel within this many metres (0: off)", 0.0, 100.0);
}

SearchConfig make_config(const GridSearchOptions& o, const CollisionMap& map, bool heuristic,
                         MoveTable& moves) {
  SearchConfig c;
  c.map = &map;
  c.moves = &moves.get(o.connectivity, o.corner_cutting, map.geometry().resolution);
  c.heuristic = heuristic;
  c.manhattan = o.connectivity == 6;
  c.weight = heuristic ? o.weight : 1.0;
  c.high_g = o.tie_break == TieBreak::kHighG;
  c.reopen_closed = heuristic && o.weight > 1.0;
  return c;
}

bool prepare(const PlanningProblem& problem, const GridSearchOptions& o, PlanResult& result, Index3& s,
             Index3& g) {
  if (o.connectivity != 6 && o.connectivity != 18 && o.connectivity != 26) {
    result.status = PlanStatus::kError;
    result.message = "connectivity must be 6, 18 or 26";
    return false;
  }
  PlanningProblem p = problem;
  if (o.snap_radius_m > 0.0) p.snap_radius_m = o.snap_radius_m;
  if (!resolve_endpoints(p, result)) return false;
  const GridGeometry& geo = problem.map->geometry();
  s = geo.index_of(result.start_used);
  g = geo.index_of(result.goal_used);
  return true;
}

void set_path(PlanResult& r, const std::vector<Index3>& voxels, double cost, const GridGeometry& g) {
  r.status = PlanStatus::kSolved;
  r.voxels = voxels;
  r.waypoints.clear();
  for (const Index3& v : voxels) r.waypoints.push_back(g.center(v));
  r.cost = cost;
  r.length_m = polyline_length(r.waypoints);
}

void set_stopped(PlanResult& r, StopReason why, std::int64_t expansions) {
  r.status = why == StopReason::kDeadline ? PlanStatus::kTimeout : PlanStatus::kBudgetExhausted;
  r.message =
      (why == StopReason::kDeadline ? "deadline reached after " : "expansion budget exhausted after ") +
      std::to_string(expansions) + " expansions";
}

}  // namespace sarbench::planners::detail
