// MM and fMM: bidirectional heuristic search that meets in the middle (Holte, Felner, Sharon, Sturtevant,
// "Bidirectional search that is guaranteed to meet in the middle", AAAI 2016; the fraction p of Shaham,
// Felner, Chen, Sturtevant, "The minimal set of states that must be expanded in a front-to-end
// bidirectional search", SoCS 2017).
//
// Each side orders its open list by the priority pr_F(n) = max(f_F(n), g_F(n) / p) (forward) and
// pr_B(n) = max(f_B(n), g_B(n) / (1 - p)) (backward); p = 1/2 gives MM's max(f, 2g). Both terms grow along
// any path when h is consistent, so each side's priorities are monotone (the engine's radix heap), and a
// node is expanded with its optimal g: a suboptimal g raises both terms strictly, so the open node of an
// optimal path to it, whose priority is at most the optimal one, leaves first.
//
// MM expands the side whose minimum priority is lower (C = min(prmin_F, prmin_B)) and keeps U, the cost of
// the meet.cost s-t path seen (updated whenever a side improves a node the other side has reached). It stops
// when U <= max(C, fmin_F, fmin_B, gmin_F + gmin_B + epsilon), epsilon the cheapest move. While an optimal
// path of cost C* < U is not yet found, each of the four terms is at most C* (C for MM's priority: Holte et
// al. 2016 prove it; fmin from A*'s argument: an optimal path has a node open in F with its optimal g, and f
// <= C* there; gmin_F + gmin_B + epsilon: the path has a node open in F and a later one open in B with their
// optimal g, at least one move apart). So at the stop U = C*. fmin and gmin are read from lazy heaps beside
// the open lists (an entry is live while its node is open at that g). Tests check the cost against A* and
// MovingAI's optimal costs.

#include <chrono>
#include <queue>

#include "grid_common.hpp"
#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners {

namespace {

// The least f or g over a side's open nodes: entries pushed when a node's g improves, dropped when their
// node is closed or has a lower g now.
class OpenMinimum {
 public:
  void clear() { heap_ = {}; }
  void push(double value, double g, const Index3& v) { heap_.push({value, g, v.x(), v.y(), v.z()}); }
  template <class Side>
  double top(Side& side) {
    while (!heap_.empty()) {
      const Entry& e = heap_.top();
      if (!side.closed_at(e.x, e.y, e.z) && side.g_of(e.x, e.y, e.z) == e.g) return e.value;
      heap_.pop();
    }
    return detail::kInf;
  }

 private:
  struct Entry {
    double value, g;
    int x, y, z;
    bool operator>(const Entry& o) const { return value > o.value; }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
};

}  // namespace

struct MmPlanner::Impl {
  detail::SearchSide<detail::RadixHeap, detail::OpenKey::kMm> fwd, bwd;
  OpenMinimum fmin_fwd, fmin_bwd, gmin_fwd, gmin_bwd;
  detail::MoveTable moves;
};

MmPlanner::MmPlanner() : impl_(std::make_unique<Impl>()) {
  spec_.name = "mm";
  spec_.description =
      "MM / fMM (Holte et al. 2016, Shaham et al. 2017): bidirectional search meeting at the fraction p of "
      "the optimal cost, optimal";
  spec_.optimal = true;
  spec_.grid = true;
  spec_.bidirectional = true;
  detail::declare_grid_params(params_, options_.grid, false);
  params_.declare_double(
      "fraction", &options_.fraction,
      "fMM's meeting fraction p: forward priority max(f, g/p), backward max(f, g/(1-p)); 0.5 "
      "is MM",
      0.01, 0.99);
}

MmPlanner::~MmPlanner() = default;

PlanResult MmPlanner::solve(const PlanningProblem& problem, const Termination& termination) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  Impl& m = *impl_;
  m.fwd.set_g_scale(1.0 / options_.fraction);
  m.bwd.set_g_scale(1.0 / (1.0 - options_.fraction));
  const auto start = detail::start_bidirectional(problem, options_.grid, m.moves, m.fwd, m.bwd, r, t0);
  if (!start) return r;
  const Index3 s = start->s, g = start->g;
  for (OpenMinimum* q : {&m.fmin_fwd, &m.fmin_bwd, &m.gmin_fwd, &m.gmin_bwd}) q->clear();
  m.fmin_fwd.push(m.fwd.h(s.x(), s.y(), s.z()), 0.0, s);
  m.gmin_fwd.push(0.0, 0.0, s);
  m.fmin_bwd.push(m.bwd.h(g.x(), g.y(), g.z()), 0.0, g);
  m.gmin_bwd.push(0.0, 0.0, g);
  double epsilon = detail::kInf;  // the cheapest move
  for (const detail::Move& mv : *start->cfg.moves) epsilon = std::min(epsilon, mv.cost);

  detail::Meeting meet(s, g);  // U and the meeting node
  std::int64_t peak_open = 0;
  std::uint32_t slot;
  const auto expand = [&](auto& me, auto& other, OpenMinimum& fmin, OpenMinimum& gmin) {
    if (!me.pop(slot)) return;
    me.expand(slot, [&](int x, int y, int z, double ng) {
      const Index3 v(x, y, z);
      fmin.push(ng + me.h(x, y, z), ng, v);
      gmin.push(ng, ng, v);
      meet.offer(other, x, y, z, ng);
    });
  };
  for (;;) {
    if (detail::should_stop(termination, m.fwd.expansions() + m.bwd.expansions(), r)) break;
    const double pf = m.fwd.top_f(), pb = m.bwd.top_f();  // minimum priorities; infinity when empty
    const double bound = std::max({std::min(pf, pb), m.fmin_fwd.top(m.fwd), m.fmin_bwd.top(m.bwd),
                                   m.gmin_fwd.top(m.fwd) + m.gmin_bwd.top(m.bwd) + epsilon});
    if (meet.cost <= bound) break;  // covers empty lists (infinite bound)
    peak_open =
        std::max<std::int64_t>(peak_open, static_cast<std::int64_t>(m.fwd.open_size() + m.bwd.open_size()));
    if (pf <= pb)
      expand(m.fwd, m.bwd, m.fmin_fwd, m.gmin_fwd);
    else
      expand(m.bwd, m.fwd, m.fmin_bwd, m.gmin_bwd);
  }
  detail::finish_bidirectional(r, m.fwd, m.bwd, meet, peak_open, problem.map->geometry(), t0);
  return r;
}

}  // namespace sarbench::planners
