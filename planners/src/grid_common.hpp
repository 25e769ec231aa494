#pragma once
// Pieces A*, Dijkstra and bidirectional A* share: parameter declarations, engine set-up, results.

#include <chrono>
#include <vector>

#include "grid_engine.hpp"
#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners::detail {

void declare_grid_params(ParamSet& params, GridSearchOptions& o, bool with_weight);

/// Engine configuration for the options on this map; the moves come from `moves` (rebuilt only when the
/// options or the resolution change).
SearchConfig make_config(const GridSearchOptions& o, const CollisionMap& map, bool heuristic,
                         MoveTable& moves);

/// Validates endpoints (snap radius: the options' when set, else the problem's); false if invalid.
bool prepare(const PlanningProblem& problem, const GridSearchOptions& o, PlanResult& result, Index3& s,
             Index3& g);

/// Fills waypoints, voxels, cost and length from a voxel path.
void set_path(PlanResult& r, const std::vector<Index3>& voxels, double cost, const GridGeometry& g);

/// Status for a termination stop.
void set_stopped(PlanResult& r, StopReason why, std::int64_t expansions);

/// Checks the budget on every call and the clock every 1024 expansions; on a stop fills r and returns true.
inline bool should_stop(const Termination& t, std::int64_t expansions, PlanResult& r) {
  if (expansions >= t.budget()) {
    set_stopped(r, StopReason::kBudget, expansions);
    return true;
  }
  if ((expansions & 1023) == 0 && t.check(expansions) == StopReason::kDeadline) {
    set_stopped(r, StopReason::kDeadline, expansions);
    return true;
  }
  return false;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sarbench::planners::detail
