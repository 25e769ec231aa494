#pragma once
// Pieces the grid searches share: parameter declarations, engine set-up, results.

#include <chrono>
#include <optional>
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

/// Where a bidirectional search runs: its endpoints' voxels and the engine configuration of both sides.
struct BidirectionalStart {
  Index3 s, g;
  SearchConfig cfg;
};

/// The set-up every bidirectional search shares: resolves the endpoints (nullopt when one is invalid, with r
/// filled and timed from t0), configures the engine, and starts the forward side from s and the backward side
/// from g.
template <class Forward, class Backward>
std::optional<BidirectionalStart> start_bidirectional(const PlanningProblem& problem,
                                                      const GridSearchOptions& o, MoveTable& moves,
                                                      Forward& fwd, Backward& bwd, PlanResult& r,
                                                      std::chrono::steady_clock::time_point t0) {
  BidirectionalStart b;
  if (!prepare(problem, o, r, b.s, b.g)) {
    r.wall_seconds = seconds_since(t0);
    return std::nullopt;
  }
  b.cfg = make_config(o, *problem.map, true, moves);
  fwd.start(b.cfg, b.s, b.g);
  bwd.start(b.cfg, b.g, b.s);
  return b;
}

/// The best s-t path a bidirectional search has seen: its cost (U, or mu) and the node where its two sides
/// meet on it.
struct Meeting {
  double cost = kInf;
  Index3 node = Index3::Zero();
  Meeting(const Index3& s, const Index3& g) : cost(s == g ? 0.0 : kInf), node(s) {}
  /// One side improved (x, y, z) to g: a path through it costs g plus the other side's g there.
  template <class Other>
  void offer(Other& other, int x, int y, int z, double g) {
    const double og = other.g_of(x, y, z);
    if (g + og < cost) {
      cost = g + og;
      node = Index3(x, y, z);
    }
  }
};

/// A bidirectional search's result, unless a termination stop set it: the path through the meeting node
/// (the forward side's path to it, then the backward side's reversed) or no_path; the two sides' counters;
/// the wall time since t0.
template <class Forward, class Backward>
void finish_bidirectional(PlanResult& r, Forward& fwd, Backward& bwd, const Meeting& meet,
                          std::int64_t peak_open, const GridGeometry& geo,
                          std::chrono::steady_clock::time_point t0) {
  if (r.message.empty()) {
    if (meet.cost < kInf) {
      const Index3& m = meet.node;
      std::vector<Index3> path = fwd.path_to(m.x(), m.y(), m.z());
      const std::vector<Index3> back = bwd.path_to(m.x(), m.y(), m.z());  // t ... meet
      for (auto it = back.rbegin() + 1; it != back.rend(); ++it) path.push_back(*it);
      set_path(r, path, meet.cost, geo);
    } else {
      r.status = PlanStatus::kNoPath;
      r.message = "start and goal are in different free components (" +
                  std::to_string(fwd.expansions() + bwd.expansions()) + " expansions)";
    }
  }
  r.counters.expansions = fwd.expansions() + bwd.expansions();
  r.counters.generated = fwd.generated() + bwd.generated();
  r.counters.reexpansions = fwd.reexpansions() + bwd.reexpansions();
  r.counters.peak_open = peak_open;
  r.counters.peak_memory_bytes = fwd.memory_bytes() + bwd.memory_bytes();
  r.wall_seconds = seconds_since(t0);
}

}  // namespace sarbench::planners::detail
