#pragma once
// `sarbench analyze bidir`: per query of a world, the optimal cost, the lower bound on any front-to-end
// bidirectional search's expansions (planners/bidir_bound.hpp), and the expansions of A* and of each
// bidirectional search, with their ratios (docs/bidirectional.md).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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
  std::uint64_t seed = 1;  ///< random and local queries; the bootstrap intervals
  std::function<void(std::size_t done, std::size_t total)> progress;
};

/// Loads `world`, makes its queries and analyses each (in parallel over `jobs` threads; the result does not
/// depend on them). The report: schema_version, kind "bidir_bound", world (its info), options, queries
/// (one record each, failures as data) and summary. Provenance is the caller's.
nlohmann::json analyze_bidir(const WorldSpec& world, const BidirAnalysisOptions& options);

}  // namespace sarbench::eval
