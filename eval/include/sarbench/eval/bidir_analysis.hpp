#pragma once
// `sarbench analyze bidir`: per query of a world, the optimal cost, the lower bound on any front-to-end
// bidirectional search's expansions (planners/bidir_bound.hpp), and the expansions of A* and of each
// bidirectional search, with their ratios (docs/bidirectional.md).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/eval/benchmark.hpp"
#include "sarbench/eval/suite.hpp"
#include "sarbench/planners/bidir_bound.hpp"

namespace sarbench::eval {

struct BidirAnalysisOptions {
  /// Registry names; A* is the reference of the ratios and is always run.
  std::vector<std::string> planners = {"astar", "bidir_astar", "mm", "nbs", "dibbs"};
  std::vector<std::string> settings;  ///< "name.param=value" for the planners above
  planners::BidirBoundOptions bound;  ///< its grid options (connectivity, corner cutting) are every planner's
  double time_limit_s = 60.0;         ///< per query and search
  int jobs = 1;
  std::uint64_t seed = 1;  ///< random and local queries, query samples; the bootstrap intervals
  /// When set (an EGO configuration), the queries analysed are this optimizer's own segment searches: the
  /// pipeline (front end -> optimizer, without snapping, under time_limit_s) runs on every world query, and
  /// each segment search it makes is recorded with the voxel centres it started and ended at.
  std::optional<PlannerConfig> segments_of;
  std::function<void(std::size_t done, std::size_t total)> progress;
};

/// Loads `world`, makes its queries (or, with segments_of, records the optimizer's segment searches on
/// them) and analyses each (in parallel over `jobs` threads; the result does not depend on them). The
/// report: schema_version, kind "bidir_bound", world (its info), options, queries (one record each,
/// failures as data; a segment's origin and what the optimizer's own search expanded), replans (with
/// segments_of: each world query's pipeline status and its number of segment searches) and summary.
/// Provenance is the caller's.
nlohmann::json analyze_bidir(const WorldSpec& world, const BidirAnalysisOptions& options);

}  // namespace sarbench::eval
