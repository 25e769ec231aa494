#pragma once
// Optimal grid searches on a CollisionMap: A* (optionally weighted), Dijkstra, bidirectional A*, MM, NBS and
// DIBBS.
//
// Cost model (the MovingAI 3-D benchmark's, Brewer & Sturtevant 2018): 6-, 18- or 26-connected moves
// (default 26) costing their Euclidean length (1, sqrt2, sqrt3 voxels, times the resolution). Without
// corner cutting (the default), a move is legal only if every voxel of the box spanned by the two cells is
// free. Heuristic: the 3-D octile distance sqrt3*d1 + sqrt2*(d2-d1) + (d3-d2) (d1 <= d2 <= d3 the sorted
// |deltas|) for 18/26-connectivity, Manhattan for 6; both are consistent under their move sets.
//
// Open lists use lazy re-push: a node whose g improves is pushed again and the stale entry is skipped when
// popped (EGO's in-place update without re-push leaves its heap out of order). With a consistent heuristic
// the open list is a radix heap (f never decreases); weighted A* uses a 4-ary heap
// (planners/src/grid_engine.hpp). Ties in f are broken toward the larger g (deeper nodes first) by default.
//
// Memory grows with the nodes a search touches: node records live in 8x8x8 blocks allocated on first
// touch, found through a table with one 4-byte entry per block (BA3: 490,000 blocks, 2 MB).

#include <memory>
#include <string>

#include "sarbench/core/choices.hpp"
#include "sarbench/planners/planner.hpp"

namespace sarbench::planners {

/// Among equal f: expand the larger g first (deeper, the default) or the smaller.
enum class TieBreak { kHighG, kLowG };
inline constexpr Choices<TieBreak, 2> kTieBreaks{
    {{{TieBreak::kHighG, "high_g"}, {TieBreak::kLowG, "low_g"}}}};

/// Which side bidirectional A* expands next: alternate (F, B, F, ...), smaller_open (the side with fewer
/// open entries, Pohl's cardinality criterion) or lower_f (the side whose best f is lower).
enum class Alternation { kAlternate, kSmallerOpen, kLowerF };
inline constexpr Choices<Alternation, 3> kAlternations{{{{Alternation::kAlternate, "alternate"},
                                                         {Alternation::kSmallerOpen, "smaller_open"},
                                                         {Alternation::kLowerF, "lower_f"}}}};

/// When bidirectional A* stops: optimal (when mu <= max(min f_F, min f_B); proof in
/// bidirectional_astar.cpp) or first_meet (at the first meeting: faster, NOT optimal, what many
/// implementations do).
enum class BidirectionalStop { kOptimal, kFirstMeet };
inline constexpr Choices<BidirectionalStop, 2> kBidirectionalStops{
    {{{BidirectionalStop::kOptimal, "optimal"}, {BidirectionalStop::kFirstMeet, "first_meet"}}}};

struct GridSearchOptions {
  int connectivity = 26;        ///< 6, 18 or 26
  bool corner_cutting = false;  ///< allow diagonal moves past blocked box voxels (off: MovingAI rule)
  double weight = 1.0;          ///< heuristic weight; > 1 is weighted A* (bounded suboptimal, not optimal)
  TieBreak tie_break = TieBreak::kHighG;
  double snap_radius_m = 0.0;  ///< overrides the problem's snap radius when > 0
};

/// A* (heuristic on) or Dijkstra (heuristic off), single-target, stopping when the goal is expanded.
class AStarPlanner : public Planner {
 public:
  /// use_heuristic = false gives Dijkstra.
  explicit AStarPlanner(bool use_heuristic);
  ~AStarPlanner() override;
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& problem, const Termination& termination) override;
  bool optimal_with_current_params() const override { return options_.weight <= 1.0; }
  GridSearchOptions& options() { return options_; }

 private:
  struct Impl;
  PlannerSpec spec_;
  GridSearchOptions options_;
  bool use_heuristic_;
  std::unique_ptr<Impl> impl_;
};

struct BidirectionalOptions {
  GridSearchOptions grid;
  Alternation alternation = Alternation::kSmallerOpen;
  BidirectionalStop stop = BidirectionalStop::kOptimal;
};

class BidirectionalAStarPlanner : public Planner {
 public:
  BidirectionalAStarPlanner();
  ~BidirectionalAStarPlanner() override;
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& problem, const Termination& termination) override;
  bool optimal_with_current_params() const override {
    return options_.grid.weight <= 1.0 && options_.stop == BidirectionalStop::kOptimal;
  }
  BidirectionalOptions& options() { return options_; }

 private:
  struct Impl;
  PlannerSpec spec_;
  BidirectionalOptions options_;
  std::unique_ptr<Impl> impl_;
};

struct MmOptions {
  GridSearchOptions grid;
  /// fMM's meeting fraction p: the forward priority is max(f, g / p), the backward max(f, g / (1 - p)); 0.5
  /// is MM (max(f, 2 g) on both sides).
  double fraction = 0.5;
};

/// MM (Holte, Felner, Sharon, Sturtevant, AAAI 2016) and fMM (Shaham, Felner, Chen, Sturtevant 2017): a
/// bidirectional front-to-end search whose sides meet at the fraction p of the optimal cost. It expands the
/// side with the lower minimum priority and stops when the best path found costs no more than
/// max(C, fmin_F, fmin_B, gmin_F + gmin_B + epsilon) (C the lower minimum priority, epsilon the cheapest
/// move); optimal with consistent heuristics (planners/src/mm.cpp).
class MmPlanner : public Planner {
 public:
  MmPlanner();
  ~MmPlanner() override;
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& problem, const Termination& termination) override;
  MmOptions& options() { return options_; }

 private:
  struct Impl;
  PlannerSpec spec_;
  MmOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// NBS (Chen, Holte, Zilles, Sturtevant, IJCAI 2017): expands pairs (u, v) of least
/// lb = max(f_F(u), f_B(v), g_F(u) + g_B(v) + epsilon), both at once, and stops when the least lb reaches the
/// best path's cost; optimal, and within twice the fewest expansions of any front-to-end search
/// (planners/src/nbs.cpp, planners/bidir_bound.hpp).
class NbsPlanner : public Planner {
 public:
  NbsPlanner();
  ~NbsPlanner() override;
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& problem, const Termination& termination) override;
  GridSearchOptions& options() { return options_; }
  /// Of the last solve's expansions, those of pairs with lb < C* (the ones the 2 VC guarantee counts; NBS
  /// may expand pairs with lb = C* on top before it finds an optimal path).
  std::int64_t strict_expansions() const { return strict_expansions_; }

 private:
  struct Impl;
  PlannerSpec spec_;
  GridSearchOptions options_;
  std::unique_ptr<Impl> impl_;
  std::int64_t strict_expansions_ = 0;
};

/// DIBBS (Sewell and Jacobson, AIJ 2021): each side ordered by f-bar = 2g + h_to - h_from, the side with the
/// lower minimum expanded, stopping when the best path costs at most the mean of the two minima; optimal with
/// consistent heuristics (planners/src/dibbs.cpp).
class DibbsPlanner : public Planner {
 public:
  DibbsPlanner();
  ~DibbsPlanner() override;
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& problem, const Termination& termination) override;
  GridSearchOptions& options() { return options_; }

 private:
  struct Impl;
  PlannerSpec spec_;
  GridSearchOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sarbench::planners
