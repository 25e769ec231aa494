#include "sarbench/planners/bidir_bound.hpp"

#include <algorithm>

#include "grid_common.hpp"

namespace sarbench::planners {

namespace {

// Dijkstra from `source` over every node with g < bound; the g of those with g + h(target) < bound (the
// side's candidates), in expansion order. False (status set) when the search is too large or out of time.
bool candidates_below(detail::SearchSide<detail::RadixHeap>& side, const detail::SearchConfig& cfg,
                      const Index3& source, const Index3& target, double bound, const BidirBoundOptions& o,
                      const Termination& termination, std::vector<double>& out, BidirBound& b) {
  side.start(cfg, source, target);
  const detail::Heuristic h{target.x(), target.y(),   target.z(), cfg.map->geometry().resolution,
                            true,       cfg.manhattan};
  std::uint32_t slot = 0;
  while (side.top_f() < bound) {  // Dijkstra: the key is g
    if (side.expansions() >= o.max_nodes) {
      b.status = BidirBoundStatus::kTooLarge;
      b.message = "more than " + std::to_string(o.max_nodes) + " nodes below C* from one end (max_nodes)";
      return false;
    }
    if ((side.expansions() & 1023) == 0 && termination.check(side.expansions()) == StopReason::kDeadline) {
      b.status = BidirBoundStatus::kTimeout;
      b.message = "deadline reached after " + std::to_string(side.expansions()) + " expansions";
      return false;
    }
    side.pop(slot);
    const detail::Node n = side.node(slot);
    if (n.g + h(n.x, n.y, n.z) < bound) out.push_back(n.g);
    side.expand(slot, [](int, int, int, double) {});
  }
  b.dijkstra_expansions += side.expansions();
  return true;
}

// The smallest vertex cover of the chain graph u ~ v iff a_u + b_v < limit: the k forward nodes of least g
// and the backward nodes the others reach, minimised over k.
void smallest_cover(std::vector<double>& a, std::vector<double>& bv, double limit, BidirBound& b) {
  std::sort(a.begin(), a.end());
  std::sort(bv.begin(), bv.end());
  b.vertex_cover = static_cast<std::int64_t>(a.size());  // k = all forward candidates
  b.forward_in_cover = b.vertex_cover;
  b.backward_in_cover = 0;
  b.meeting_g = b.cost;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto reach =
        static_cast<std::int64_t>(std::lower_bound(bv.begin(), bv.end(), limit - a[k]) - bv.begin());
    const std::int64_t size = static_cast<std::int64_t>(k) + reach;
    if (size < b.vertex_cover) {
      b.vertex_cover = size;
      b.forward_in_cover = static_cast<std::int64_t>(k);
      b.backward_in_cover = reach;
      b.meeting_g = a[k];
    }
  }
}

}  // namespace

BidirBound bidirectional_lower_bound(const PlanningProblem& problem, const BidirBoundOptions& o,
                                     const Termination& termination, std::optional<double> known_cost) {
  BidirBound b;
  PlanResult ends;
  Index3 s, t;
  if (!detail::prepare(problem, o.grid, ends, s, t)) {
    b.message = ends.message;
    return b;
  }
  if (known_cost) {
    b.cost = *known_cost;
  } else {
    AStarPlanner astar(true);
    astar.options() = o.grid;
    const PlanResult best = astar.solve(problem, termination);
    if (best.status == PlanStatus::kNoPath) {
      b.status = BidirBoundStatus::kNoPath;
      b.message = best.message;
      return b;
    }
    if (!best.solved()) {
      b.status =
          best.status == PlanStatus::kTimeout ? BidirBoundStatus::kTimeout : BidirBoundStatus::kInvalid;
      b.message = best.message;
      return b;
    }
    b.cost = best.cost;
  }
  detail::MoveTable moves;
  const detail::SearchConfig cfg = detail::make_config(o.grid, *problem.map, false, moves);
  b.epsilon = detail::kInf;
  for (const detail::Move& m : *cfg.moves) b.epsilon = std::min(b.epsilon, m.cost);
  // Strict comparisons with C* allow for its last bits: A* and Dijkstra add the same move costs in other
  // orders.
  const double bound = b.cost - 1e-9 * std::max(1.0, b.cost);
  std::vector<double> fwd, bwd;
  detail::SearchSide<detail::RadixHeap> side;
  if (!candidates_below(side, cfg, s, t, bound, o, termination, fwd, b)) return b;
  if (!candidates_below(side, cfg, t, s, bound, o, termination, bwd, b)) return b;
  b.forward_candidates = static_cast<std::int64_t>(fwd.size());
  b.backward_candidates = static_cast<std::int64_t>(bwd.size());
  smallest_cover(fwd, bwd, bound - b.epsilon, b);
  b.status = BidirBoundStatus::kComputed;
  return b;
}

}  // namespace sarbench::planners
