#pragma once
// Query sets for benchmarks: MovingAI .3dscen files, ETH forest_gen CSV files, and seeded random queries.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sarbench/maps/collision_map.hpp"

namespace sarbench::eval {

struct Query {
  maps::Vec3 start = maps::Vec3::Zero();  ///< metres
  maps::Vec3 goal = maps::Vec3::Zero();
  std::optional<double> reference_cost;  ///< optimal cost from the query file (metres), when given
  /// Half a unit in the last printed decimal of the reference cost (metres): .3dscen files print 8
  /// decimals, so a cost within 5e-9 of the printed value matches it.
  double reference_rounding = 0.0;
  int source_line = 0;  ///< line in the query file (0 for generated queries)
};

/// MovingAI .3dscen: "version 1", the map name, then "sx sy sz gx gy gz optimal_cost ratio" lines in voxel
/// coordinates; start/goal become voxel centres of `g`, the cost is scaled by the resolution.
/// Throws InputError naming the line for malformed lines.
std::vector<Query> load_3dscen(const std::string& path, const maps::GridGeometry& g);

/// CSV "sx,sy,sz,gx,gy,gz" in metres, or the forest_gen layout "#trial,map_id,start_x,...,end_z" (a
/// header line naming map_id selects that layout). With map_id >= 0 only rows of that map are kept.
std::vector<Query> load_csv(const std::string& path, int map_id);

/// Loads by extension (.3dscen or .csv).
std::vector<Query> load_queries(const std::string& path, const maps::GridGeometry& g, int map_id);

/// `count` random queries between free voxel centres min_distance_m to max_distance_m apart. Draw order:
/// for each query, attempts of {start voxel, goal voxel} (each one Rng::below over all voxels) until both
/// are free and their distance is in range, up to 100000 attempts per query.
std::vector<Query> random_queries(const maps::CollisionMap& map, int count, std::uint64_t seed,
                                  double min_distance_m, double max_distance_m = 1e300);

/// Local queries as in EGO's replanning: a free start at height z, and a free goal exactly `length_m` away
/// at the same height in a uniformly drawn direction, both inside the map. Draw order per attempt: start
/// x, start y (uniform in the map), heading angle.
std::vector<Query> random_local_queries(const maps::CollisionMap& map, int count, std::uint64_t seed,
                                        double length_m, double z_m);

}  // namespace sarbench::eval
