#include <chrono>

#include "grid_common.hpp"
#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners {

namespace {

// The A* loop, on either open-list type.
template <class Side>
void search(Side& side, const Index3& g, const Termination& termination, const maps::GridGeometry& geo,
            PlanResult& r) {
  std::uint32_t slot;
  for (;;) {
    const std::int64_t n = side.expansions();
    if (detail::should_stop(termination, n, r)) break;
    if (!side.pop(slot)) {
      r.status = PlanStatus::kNoPath;
      r.message =
          "the start's free component does not contain the goal (" + std::to_string(n) + " expansions)";
      break;
    }
    const detail::Node cur = side.node(slot);
    if (cur.x == g.x() && cur.y == g.y() && cur.z == g.z()) {
      detail::set_path(r, side.path_to(g.x(), g.y(), g.z()), cur.g, geo);
      break;
    }
    side.expand(slot, [](int, int, int, double) {});
  }
  r.counters.expansions = side.expansions();
  r.counters.generated = side.generated();
  r.counters.reexpansions = side.reexpansions();
  r.counters.peak_open = side.peak_open();
  r.counters.peak_memory_bytes = side.memory_bytes();
}

}  // namespace

struct AStarPlanner::Impl {
  detail::SearchSide<detail::RadixHeap> monotone;  // consistent heuristic (weight 1) and Dijkstra
  detail::SearchSide<detail::OpenList> weighted;   // weighted A*: f is not monotone
  detail::MoveTable moves;
};

AStarPlanner::AStarPlanner(bool use_heuristic)
    : use_heuristic_(use_heuristic), impl_(std::make_unique<Impl>()) {
  spec_.name = use_heuristic ? "astar" : "dijkstra";
  spec_.description = use_heuristic
                          ? "A* with the consistent 3-D octile heuristic (weighted A* with weight > 1)"
                          : "Dijkstra's algorithm (the A* engine without a heuristic)";
  spec_.optimal = true;
  spec_.grid = true;
  detail::declare_grid_params(params_, options_, use_heuristic);
}

AStarPlanner::~AStarPlanner() = default;

PlanResult AStarPlanner::solve(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  Index3 s, g;
  if (detail::prepare(problem, options_, r, s, g)) {
    const detail::SearchConfig cfg =
        detail::make_config(options_, *problem.map, use_heuristic_, impl_->moves);
    if (cfg.reopen_closed) {
      impl_->weighted.start(cfg, s, g);
      search(impl_->weighted, g, termination, problem.map->geometry(), r);
    } else {
      impl_->monotone.start(cfg, s, g);
      search(impl_->monotone, g, termination, problem.map->geometry(), r);
    }
  }
  r.wall_seconds = detail::seconds_since(t0);
  return r;
}

}  // namespace sarbench::planners
