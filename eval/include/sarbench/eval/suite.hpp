#pragma once
// Benchmark suites: worlds, queries, planner configurations, trials, budgets and seeds in one JSON file
// (comments allowed), parsed strictly (unknown keys and wrong types are errors naming the field). The
// format is documented in docs/suites.md; `builtin_suite("table2")` is the suite embedded in the binary.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/eval/benchmark.hpp"
#include "sarbench/eval/queries.hpp"
#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps_io/io.hpp"
#include "sarbench/sim/mission.hpp"

namespace sarbench::eval {

/// Where a world's queries come from.
struct QuerySpec {
  enum class Kind { kFile, kRandom, kLocal } kind = Kind::kRandom;
  std::string file;  ///< kFile: .3dscen or .csv
  int map_id = -1;   ///< kFile, forest_gen CSV: keep this map_id only (-1: all)
  int count = 10;    ///< kRandom, kLocal
  double min_distance_m = 0.0, max_distance_m = 1e300;  ///< kRandom
  double length_m = 7.5, height_m = 1.0;                ///< kLocal
  std::optional<std::uint64_t> seed;                    ///< kRandom, kLocal; default: the suite seed
  int stride = 1;                                       ///< every k-th query
  /// A seeded uniform sample of this many of the strided queries, kept in their order (-1: all); the
  /// seed is `seed` (default: the suite seed), so a file's sample is reproducible.
  int sample = -1;
  int max = -1;  ///< at most this many (-1: all), after stride and sample
};

struct WorldSpec {
  std::string name;    ///< unique within the suite
  std::string source;  ///< a world file or a generator spec
  std::optional<double> resolution_m;
  double margin_m = 0.5;
  double inflate_m = 0.0;
  std::string kernel = "cube";
  std::string unknown = "free";
  double memory_budget_mib = 4096;
  QuerySpec queries;
  std::vector<std::string> planners;  ///< labels of the configurations run on this world (empty: all)

  maps::LoadOptions load_options() const;
  maps::InflationOptions inflation() const;    ///< throws UsageError for a bad kernel
  maps::UnknownPolicy unknown_policy() const;  ///< throws UsageError for a bad policy
  /// Everything that decides the loaded world and its collision map (source, resolution, margin, memory
  /// budget, inflation, kernel, unknown policy): two entries with the same key share one load.
  std::string load_key() const;
};

/// A ratio summarised in reports: metric of `numerator` / metric of `denominator`, per query.
struct RatioSpec {
  std::string numerator, denominator, metric;
};

struct Suite {
  std::string name = "custom";
  std::string description;
  std::uint64_t seed = 1;
  int trials = 1;
  RunOptions run;
  std::vector<WorldSpec> worlds;
  std::vector<PlannerConfig> configs;
  std::vector<RatioSpec>
      ratios;  ///< always also: every configuration against the first, in time_s and expansions
  sim::MissionOptions mission;  ///< for configurations with mode "mission"

  /// Indices of the configurations run on world w, in suite order.
  std::vector<int> configs_of(std::size_t w) const;
};

/// The suite as a suite file says it (parse_suite's input): every setting, the CLI's overrides applied.
/// Parsing it gives the same suite (same fingerprint); reports carry it as suite.input, which is how
/// `sarbench replay` reruns a report from the report alone.
nlohmann::json suite_input_json(const Suite& s);

/// Parses a suite; `where` prefixes errors (the file name). Relative world and query paths are resolved
/// against `base_dir`, and ${VAR} is replaced by the environment variable VAR. Throws InputError.
/// Planner names are looked up in `registry` (which must outlive the suite's planners).
Suite parse_suite(const nlohmann::json& j, const std::string& where, const std::string& base_dir = "",
                  const planners::PlannerRegistry& registry = planners::default_registry());

/// Reads and parses a suite file (JSON with // and /* */ comments).
Suite load_suite_file(const std::string& path,
                      const planners::PlannerRegistry& registry = planners::default_registry());

/// Names of the suites embedded in the binary, and their JSON text.
std::vector<std::string> builtin_suite_names();
std::string builtin_suite_text(const std::string& name);  ///< throws UsageError for an unknown name
Suite builtin_suite(const std::string& name);

/// The suite restricted to the configurations with these labels (suite order kept): worlds whose own
/// configuration list keeps none are dropped, and ratios lose any side that was removed. Throws
/// UsageError naming `where` for a label the suite does not have, or an empty list.
Suite select_configs(Suite s, const std::vector<std::string>& labels, const std::string& where);

/// A world's query block as suite files write it (the kind's fields, seed where it draws, stride, sample,
/// max): recorded in reports, parsed back by parse_suite.
nlohmann::json queries_json(const QuerySpec& q, std::uint64_t suite_seed);

/// The effective suite as JSON (every default written out): recorded in reports and journals.
nlohmann::json suite_json(const Suite& s);

/// A stable fingerprint of the effective suite (hex FNV-1a of suite_json's compact dump): journals and
/// shards of one sweep must share it.
std::string suite_fingerprint(const Suite& s);

/// A loaded world: the grid, its collision map, and the world's report block.
struct LoadedSuiteWorld {
  maps::LoadedWorld world;
  std::unique_ptr<maps::CollisionMap> map;
  nlohmann::json info;
};
LoadedSuiteWorld load_suite_world(const WorldSpec& spec);

/// The queries of a loaded world (stride and max applied).
std::vector<Query> make_queries(const WorldSpec& spec, const maps::CollisionMap& map,
                                std::uint64_t suite_seed);

/// The number of queries `make_queries` will return, without loading the world (reads a query file).
std::size_t count_queries(const WorldSpec& spec);

/// The world part of a report: geometry, counts, inflation, policy, load statistics, warnings.
nlohmann::json world_json(const maps::LoadedWorld& w, const maps::CollisionMap* map, double inflate_m,
                          const std::string& kernel, const std::string& unknown);

/// A number when `text` is one, else the string.
nlohmann::json json_scalar(const std::string& text);

}  // namespace sarbench::eval
