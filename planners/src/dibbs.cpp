// DIBBS: dynamically improved bounds bidirectional search (Sewell and Jacobson, "Dynamically improved bounds
// bidirectional search", Artificial Intelligence 2021).
//
// Each side orders its open list by f-bar(n) = g(n) + h(n, its target) + (g(n) - h(n, its source)) =
// 2 g + h_to - h_from: the usual f plus how far g exceeds what the opposite heuristic promises. Along a move
// of cost c, g grows by c and each consistent heuristic changes by at most c, so f-bar never decreases (the
// engine's radix heap applies). It expands the side with the lower minimum f-bar and keeps U, the meet.cost
// s-t path seen; (min f-bar_F + min f-bar_B) / 2 is a lower bound on the cost of any path not yet found
// (Sewell and Jacobson prove it), so it stops when U reaches that bound. Tests check the cost against a
// brute-force Dijkstra and MovingAI's optimal costs.

#include <chrono>

#include "grid_common.hpp"
#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners {

struct DibbsPlanner::Impl {
  detail::SearchSide<detail::RadixHeap, detail::OpenKey::kDibbs> fwd, bwd;
  detail::MoveTable moves;
};

DibbsPlanner::DibbsPlanner() : impl_(std::make_unique<Impl>()) {
  spec_.name = "dibbs";
  spec_.description =
      "DIBBS (Sewell and Jacobson 2021): bidirectional search on f-bar = 2g + h_to - h_from with a "
      "dynamically improved lower bound, optimal";
  spec_.optimal = true;
  spec_.grid = true;
  spec_.bidirectional = true;
  detail::declare_grid_params(params_, options_, false);
}

DibbsPlanner::~DibbsPlanner() = default;

PlanResult DibbsPlanner::solve(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  Impl& m = *impl_;
  const auto start = detail::start_bidirectional(problem, options_, m.moves, m.fwd, m.bwd, r, t0);
  if (!start) return r;
  const Index3 s = start->s, g = start->g;
  detail::Meeting meet(s, g);  // U and the meeting node
  std::int64_t peak_open = 0;
  std::uint32_t slot;
  const auto expand = [&](auto& me, auto& other) {
    if (!me.pop(slot)) return;
    me.expand(slot, [&](int x, int y, int z, double ng) { meet.offer(other, x, y, z, ng); });
  };
  for (;;) {
    if (detail::should_stop(termination, m.fwd.expansions() + m.bwd.expansions(), r)) break;
    const double bf = m.fwd.top_f(), bb = m.bwd.top_f();  // minimum f-bar; infinity when empty
    if (meet.cost <= 0.5 * (bf + bb)) break;              // covers empty lists (infinite bound)
    peak_open =
        std::max<std::int64_t>(peak_open, static_cast<std::int64_t>(m.fwd.open_size() + m.bwd.open_size()));
    if (bf <= bb)
      expand(m.fwd, m.bwd);
    else
      expand(m.bwd, m.fwd);
  }
  detail::finish_bidirectional(r, m.fwd, m.bwd, meet, peak_open, problem.map->geometry(), t0);
  return r;
}

}  // namespace sarbench::planners
