#include "sarbench/sim/vehicle_map.hpp"

#include <algorithm>
#include <cmath>

namespace sarbench::sim {

using maps::Index3;

VehicleMap::VehicleMap(const maps::GridGeometry& g, double ceiling_m, MapUpdate update)
    : grid_(g, maps::VoxelState::kUnknown) {
  ceiling_z_ = static_cast<int>(std::clamp(std::floor((ceiling_m - g.origin.z()) / g.resolution), 0.0,
                                           static_cast<double>(g.size.z())));
  for (int z = ceiling_z_; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x) grid_.set_state(Index3(x, y, z), maps::VoxelState::kOccupied);
  const auto logit = [](double p) { return std::log(p / (1.0 - p)); };
  switch (update) {
    case MapUpdate::kEgo:
      hit_ = logit(0.65), miss_ = logit(0.35), lo_ = logit(0.12), hi_ = logit(0.90), occ_ = logit(0.80);
      break;
    case MapUpdate::kOctomap:
      hit_ = logit(0.7), miss_ = logit(0.4), lo_ = logit(0.1192), hi_ = logit(0.971), occ_ = logit(0.5);
      break;
    case MapUpdate::kFirstHit:
      break;
  }
  log_odds_ = update != MapUpdate::kFirstHit;
  if (log_odds_) {
    l_.assign(static_cast<std::size_t>(g.num_voxels()), 0.0f);
    stamp_.assign(static_cast<std::size_t>(g.num_voxels()), 0u);
  }
}

}  // namespace sarbench::sim
