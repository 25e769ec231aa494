#pragma once
// The fewest expansions any front-to-end bidirectional search can make on a query (Eckerle, Chen, Sturtevant,
// Zilles, Holte, "Sufficient conditions for node expansion in bidirectional heuristic search", ICAPS 2017;
// Chen, Holte, Zilles, Sturtevant, "Front-to-end bidirectional heuristic search with near-optimal node
// expansions", IJCAI 2017).
//
// With C* the optimal cost and epsilon the cheapest move, every pair (u in the forward space, v in the
// backward space) with max(f_F(u), f_B(v), g_F(u) + g_B(v) + epsilon) < C* (g the true distances from the
// start and to the goal, f = g + h with the consistent octile heuristic) must have u or v expanded by any
// admissible front-to-end algorithm. The minimum vertex cover of that bipartite graph is therefore a lower
// bound on such an algorithm's expansions. Here the graph is a chain graph: u's neighbours are the v with
// g_B(v) < C* - epsilon - g_F(u), nested by g_F(u). A smallest cover therefore takes the forward
// candidates with g_F below some x and the backward candidates that remaining forward ones reach; the bound
// is the minimum of that count over x (the meeting point in g: forward expands below x, backward below
// C* - epsilon - x). Cost: two Dijkstra searches bounded by C* (every node with g < C* from each end, what
// Dijkstra's front end expands) and a sort of the candidates.

#include <cstdint>
#include <optional>
#include <string>

#include "sarbench/planners/grid_search.hpp"

namespace sarbench::planners {

struct BidirBoundOptions {
  GridSearchOptions grid;               ///< connectivity, corner cutting (the searches' cost model)
  std::int64_t max_nodes = 20'000'000;  ///< per Dijkstra search: beyond it the query is too large
};

enum class BidirBoundStatus { kComputed, kNoPath, kTooLarge, kTimeout, kInvalid };
inline constexpr Choices<BidirBoundStatus, 5> kBidirBoundStatuses{
    {{{BidirBoundStatus::kComputed, "computed"},
      {BidirBoundStatus::kNoPath, "no_path"},
      {BidirBoundStatus::kTooLarge, "too_large"},
      {BidirBoundStatus::kTimeout, "timeout"},
      {BidirBoundStatus::kInvalid, "invalid"}}}};

struct BidirBound {
  BidirBoundStatus status = BidirBoundStatus::kInvalid;
  std::string message;
  double cost = 0;                       ///< C*, metres
  double epsilon = 0;                    ///< the cheapest move, metres
  std::int64_t forward_candidates = 0;   ///< forward nodes with f_F < C* (what A* must expand)
  std::int64_t backward_candidates = 0;  ///< backward nodes with f_B < C*
  std::int64_t vertex_cover = 0;         ///< the lower bound on a bidirectional search's expansions
  std::int64_t forward_in_cover = 0, backward_in_cover = 0;
  double meeting_g = 0;                  ///< x: the cover's forward nodes have g_F < x
  std::int64_t dijkstra_expansions = 0;  ///< the work of the two bounded searches
};

/// The bound for one query (its start and goal snapped as the grid searches snap them). `termination`
/// bounds the searches' time. `known_cost`: C*, when the caller has solved the query optimally already (with
/// the same grid options); otherwise an A* search finds it.
BidirBound bidirectional_lower_bound(const PlanningProblem& problem, const BidirBoundOptions& options,
                                     const Termination& termination = Termination(),
                                     std::optional<double> known_cost = std::nullopt);

}  // namespace sarbench::planners
