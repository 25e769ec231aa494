// Bidirectional A* (front-to-end, after Pohl 1971 and Kwa's BS*), with a stopping rule that is correct
// for consistent heuristics.
//
// Notation: F searches from s with h_F(n) = h(n, t); B searches from t with h_B(n) = h(n, s) (the grid's
// moves are symmetric, so B runs on the same graph). mu is the cost of the best s-t path found so far:
// whenever either side improves g_D(n) and the other side has a finite g_D'(n), mu = min(mu, g_F + g_B).
//
// Stopping rule: stop when mu <= max(min f_F, min f_B) over the open lists (or either list is empty).
//
// Proof of optimality. Let P be an optimal s-t path of cost C* and suppose C* < mu when we stop.
// (1) While t is not closed in F, some node n of P is open in F with g_F(n) = g*(s, n): the first node
//     of P that is not closed in F has a closed predecessor on P (or is s), and since h_F is consistent,
//     a closed node's g_F is optimal, so n was reached through that predecessor at its optimal cost.
//     Then f_F(n) = g*(s, n) + h_F(n) <= g*(s, n) + d(n, t) = C* (h_F is admissible), so
//     min f_F <= C* < mu. The same argument gives min f_B <= C* < mu unless s is closed in B.
// (2) If t is closed in F, then every node of P was reached in F with its optimal g_F, t among them;
//     t has g_B(t) = 0, so when g_F(t) was set mu became <= g_F(t) = C*. Symmetrically for s in B.
// (3) An empty open list in F means every node reachable from s is closed in F with optimal g_F, so (2)
//     applies to any node of P that B has reached optimally; B always has such a node (the last node of
//     P that is not closed in B, or s), and when the later of its two g values was set, mu <= C*.
// So at a stop with both lists non-empty, max(min f_F, min f_B) <= C* < mu contradicts the rule; and
// the other exits contradict (2) and (3). Hence mu = C* and the path through the meeting node is
// optimal. Tests check the cost against unidirectional A*, Dijkstra and brute-force Dijkstra.

#include <chrono>

#include "grid_common.hpp"
#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners {

struct BidirectionalAStarPlanner::Impl {
  detail::SearchSide<detail::RadixHeap> fwd, bwd;
  detail::MoveTable moves;
};

BidirectionalAStarPlanner::BidirectionalAStarPlanner() : impl_(std::make_unique<Impl>()) {
  spec_.name = "bidir_astar";
  spec_.description =
      "bidirectional A* (the seed paper's front end), optimal stopping rule for consistent heuristics";
  spec_.optimal = true;
  spec_.grid = true;
  spec_.bidirectional = true;
  detail::declare_grid_params(params_, options_.grid, false);
  params_.declare_choice(
      "alternation", &options_.alternation,
      "which side expands next: strictly alternate, the side with the smaller open list, or the "
      "side with the lower best f",
      kAlternations);
  params_.declare_choice(
      "stop", &options_.stop,
      "optimal: stop when mu <= max(min f_F, min f_B); first_meet: stop at the first meeting "
      "(not optimal)",
      kBidirectionalStops);
}

BidirectionalAStarPlanner::~BidirectionalAStarPlanner() = default;

PlanResult BidirectionalAStarPlanner::solve(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  auto& F = impl_->fwd;
  auto& B = impl_->bwd;
  const auto start = detail::start_bidirectional(problem, options_.grid, impl_->moves, F, B, r, t0);
  if (!start) return r;
  const Index3 s = start->s, g = start->g;

  detail::Meeting meet(s, g);  // mu and the meeting node
  const bool first_meet = options_.stop == BidirectionalStop::kFirstMeet;
  const Alternation policy = options_.alternation;
  bool forward_turn = true;
  std::int64_t peak_open = 0;
  std::uint32_t slot;

  auto expand = [&](auto& me, auto& other) {
    if (!me.pop(slot)) return;
    me.expand(slot, [&](int x, int y, int z, double ng) { meet.offer(other, x, y, z, ng); });
  };

  for (;;) {
    if (detail::should_stop(termination, F.expansions() + B.expansions(), r)) break;
    if (first_meet && meet.cost < detail::kInf) break;
    const double ff = F.top_f(), fb = B.top_f();  // infinity when a list is empty
    if (meet.cost <= std::max(ff, fb)) break;     // the stopping rule (covers empty lists: max = inf)
    peak_open = std::max<std::int64_t>(peak_open, static_cast<std::int64_t>(F.open_size() + B.open_size()));
    bool fwd = true;
    switch (policy) {
      case Alternation::kAlternate:
        fwd = forward_turn;
        break;
      case Alternation::kSmallerOpen:
        fwd = F.open_size() <= B.open_size();
        break;
      case Alternation::kLowerF:
        fwd = ff <= fb;
        break;
    }
    forward_turn = !forward_turn;
    if (fwd)
      expand(F, B);
    else
      expand(B, F);
  }
  detail::finish_bidirectional(r, F, B, meet, peak_open, problem.map->geometry(), t0);
  return r;
}

}  // namespace sarbench::planners
