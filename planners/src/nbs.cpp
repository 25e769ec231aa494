// NBS: near-optimal bidirectional search (Chen, Holte, Zilles, Sturtevant, "Front-to-end bidirectional
// heuristic search with near-optimal node expansions", IJCAI 2017).
//
// Each side's open nodes are split into a waiting list ordered by f (the engine's open list) and a ready list
// ordered by g. CLB, the current lower bound, only grows: every waiting node with f <= CLB moves to ready;
// then if gmin(ready_F) + gmin(ready_B) + epsilon <= CLB, the two ready minima form a pair whose
// lb = max(f_F(u), f_B(v), g_F(u) + g_B(v) + epsilon) is at most CLB, and both are expanded; otherwise CLB
// rises to the least of fmin(waiting_F), fmin(waiting_B) and gmin(ready_F) + gmin(ready_B) + epsilon. So
// pairs are expanded in order of lb, and NBS stops when CLB >= U (the meet.cost path seen). With consistent
// heuristics every pair with lb < C* has a side expanded by any admissible front-to-end search, and NBS
// expands both sides of at most one such pair per cover vertex: at most twice the minimum vertex cover
// (Chen et al. 2017 prove the bound), plus the pairs with lb = C* it may expand before U reaches C*.
//
// Ready lists hold (g, slot) entries; a node moved twice (a stale waiting entry) or expanded since is
// skipped when it comes up.

#include <algorithm>
#include <chrono>
#include <queue>

#include "grid_common.hpp"
#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners {

namespace {

// The waiting lists are true heaps (the engine's 4-ary OpenList), not the radix heap A* uses: NBS expands
// ready nodes whose f lies below the waiting list's minimum, so children may have f below it too, which a
// monotone queue would raise (and hold back past CLB).
using Side = detail::SearchSide<detail::OpenList>;

class ReadyList {
 public:
  void clear() { heap_ = {}; }
  void push(double g, std::uint32_t slot) { heap_.push({g, slot}); }
  /// Least g of a ready node (infinity when none); drops entries of expanded nodes.
  double gmin(Side& side) {
    while (!heap_.empty() && side.closed(heap_.top().slot)) heap_.pop();
    return heap_.empty() ? detail::kInf : heap_.top().g;
  }
  std::uint32_t pop() {
    const std::uint32_t s = heap_.top().slot;
    heap_.pop();
    return s;
  }

 private:
  struct Entry {
    double g;
    std::uint32_t slot;
    bool operator>(const Entry& o) const { return g > o.g || (g == o.g && slot > o.slot); }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
};

// Moves every waiting node with f <= clb to the ready list.
void make_ready(Side& side, ReadyList& ready, double clb) {
  std::uint32_t slot;
  while (side.top_f() <= clb && side.take(slot)) ready.push(side.node(slot).g, slot);
}

}  // namespace

struct NbsPlanner::Impl {
  Side fwd, bwd;
  ReadyList ready_fwd, ready_bwd;
  detail::MoveTable moves;
};

NbsPlanner::NbsPlanner() : impl_(std::make_unique<Impl>()) {
  spec_.name = "nbs";
  spec_.description =
      "NBS (Chen et al. 2017): expands the pair of least lower bound, optimal, within twice the fewest "
      "expansions of any front-to-end search";
  spec_.optimal = true;
  spec_.grid = true;
  spec_.bidirectional = true;
  detail::declare_grid_params(params_, options_, false);
}

NbsPlanner::~NbsPlanner() = default;

PlanResult NbsPlanner::solve(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  Impl& m = *impl_;
  const auto start = detail::start_bidirectional(problem, options_, m.moves, m.fwd, m.bwd, r, t0);
  if (!start) return r;
  const Index3 s = start->s, g = start->g;
  const detail::SearchConfig& cfg = start->cfg;
  m.ready_fwd.clear();
  m.ready_bwd.clear();
  double epsilon = detail::kInf;
  for (const detail::Move& mv : *cfg.moves) epsilon = std::min(epsilon, mv.cost);
  detail::Meeting meet(s, g);  // U and the meeting node
  double clb = 0.0;
  std::vector<double> pair_bounds;  // the CLB of each expanded pair (non-decreasing)
  std::int64_t peak_open = 0;
  const auto expand = [&](Side& me, Side& other, std::uint32_t slot) {
    me.close(slot);
    me.expand(slot, [&](int x, int y, int z, double ng) { meet.offer(other, x, y, z, ng); });
  };
  for (;;) {
    if (detail::should_stop(termination, m.fwd.expansions() + m.bwd.expansions(), r)) break;
    // PrepareBest: raise CLB until a ready pair has lb <= CLB (or the lists run out).
    bool pair = false;
    while (clb < meet.cost) {
      make_ready(m.fwd, m.ready_fwd, clb);
      make_ready(m.bwd, m.ready_bwd, clb);
      const double gf = m.ready_fwd.gmin(m.fwd), gb = m.ready_bwd.gmin(m.bwd);
      if (gf + gb + epsilon <= clb) {
        pair = true;
        break;
      }
      const double next = std::min({m.fwd.top_f(), m.bwd.top_f(), gf + gb + epsilon});
      if (next == detail::kInf) break;  // a side has nothing left: no pair remains
      clb = std::max(clb, next);
    }
    if (!pair || clb >= meet.cost) break;
    peak_open =
        std::max<std::int64_t>(peak_open, static_cast<std::int64_t>(m.fwd.open_size() + m.bwd.open_size()));
    const std::uint32_t u = m.ready_fwd.pop(), v = m.ready_bwd.pop();
    pair_bounds.push_back(clb);
    expand(m.fwd, m.bwd, u);
    expand(m.bwd, m.fwd, v);
  }
  // The expansions of pairs with lb < C* (Chen et al.'s bound covers these; ties at C* come on top).
  const double strict = meet.cost - 1e-9 * std::max(1.0, meet.cost);
  strict_expansions_ =
      2 * static_cast<std::int64_t>(std::lower_bound(pair_bounds.begin(), pair_bounds.end(), strict) -
                                    pair_bounds.begin());
  detail::finish_bidirectional(r, m.fwd, m.bwd, meet, peak_open, problem.map->geometry(), t0);
  return r;
}

}  // namespace sarbench::planners
