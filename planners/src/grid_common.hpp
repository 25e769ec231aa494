#pragma once
// Pieces A*, Dijkstra and bidirectional A* share: parameter declarations, engine set-up, results.

#include <chrono>
#include <vector>

#include "grid_engine.hpp"
#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners::detail {


void declare_grid_params(ParamSet& params, GridSearchOptions& o, bool with_weight);

/// Engine configuration for the options on this map; moves are cached in `moves` (rebuilt when needed).
SearchConfig make_config(const GridSearchOptions& o, const CollisionMap& map, bool heuristic,
                               std::vector<Move>& moves);

/// Validates endpoints (snap radius: the options' when set, else the problem's); false if invalid.
bool prepare(const PlanningProblem& problem, const GridSearchOptions& o, PlanResult& result, Index3& s, Index3& g);

/// Fills waypoints, voxels, cost and length from a voxel path.
void set_path(PlanResult& r, const std::vector<Index3>& voxels, double cost, const GridGeometry& g);

/// Status for a termination stop.
void set_stopped(PlanResult& r, StopReason why, std::int64_t expansions);

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sarbench::planners::detail
