#pragma once
// The vehicle's map: what its sensor saw of the true world, voxel by voxel (unknown until seen).

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "sarbench/core/choices.hpp"
#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::sim {

/// How observations update a voxel: first_hit (one hit marks a voxel occupied, a ray through it frees it),
/// ego (EGO's log-odds: hit 0.65, miss 0.35, clamp 0.12/0.90, occupied above 0.80) and octomap (OctoMap's
/// defaults: 0.7/0.4, clamp 0.1192/0.971, occupied above 0.5).
enum class MapUpdate { kFirstHit, kEgo, kOctomap };
inline constexpr Choices<MapUpdate, 3> kMapUpdates{
    {{{MapUpdate::kFirstHit, "first_hit"}, {MapUpdate::kEgo, "ego"}, {MapUpdate::kOctomap, "octomap"}}}};
inline const char* to_string(MapUpdate u) {
  return kMapUpdates.name(u);
}

/// Voxels above the virtual ceiling start (and stay) occupied.
class VehicleMap {
 public:
  VehicleMap(const maps::GridGeometry& g, double ceiling_m, MapUpdate update = MapUpdate::kFirstHit);

  /// Log-odds models update a voxel at most once per frame (as EGO's raycasting does).
  void begin_frame() { ++frame_; }
  bool log_odds() const { return log_odds_; }
  /// One observation of voxel i: a hit (occupied) or a ray passing through it (free). Inline: a sensor
  /// frame marks tens of thousands of voxels.
  void mark(const maps::Index3& i, bool occupied) {
    if (i.z() >= ceiling_z_) return;
    bool occ = occupied;
    if (log_odds_) {
      const auto& g = grid_.geometry();
      const std::size_t k = (static_cast<std::size_t>(i.z()) * g.size.y() + i.y()) * g.size.x() + i.x();
      if (stamp_[k] == frame_) return;
      stamp_[k] = frame_;
      float& l = l_[k];
      l = static_cast<float>(std::clamp(l + (occupied ? hit_ : miss_), lo_, hi_));
      occ = l > occ_;
    }
    const maps::VoxelState s = occ ? maps::VoxelState::kOccupied : maps::VoxelState::kFree;
    if (grid_.state(i) == s) return;
    if (grid_.state(i) == maps::VoxelState::kUnknown) ++known_;
    grid_.set_state(i, s);
    dirty_ = true;
  }
  /// Seen and free (any update model).
  bool seen_free(const maps::Index3& i) const {
    return grid_.known_bits().get(i) && !grid_.occupied_bits().get(i);
  }
  /// Fast path of mark(i, false) for the rays: most voxels a ray crosses are known free already.
  void mark_free(const maps::Index3& i) {
    if (log_odds_ || !seen_free(i)) mark(i, false);
  }
  const maps::VoxelGrid& grid() const { return grid_; }
  /// Changed since the last clean(): the planning map built from it is stale.
  bool dirty() const { return dirty_; }
  void clean() { dirty_ = false; }
  /// Voxels seen at least once (below the ceiling).
  std::int64_t known() const { return known_; }

 private:
  maps::VoxelGrid grid_;
  int ceiling_z_ = 0;
  bool dirty_ = true;
  bool log_odds_ = false;
  double hit_ = 0, miss_ = 0, lo_ = 0, hi_ = 0, occ_ = 0;
  std::vector<float> l_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t frame_ = 1;
  std::int64_t known_ = 0;
};

}  // namespace sarbench::sim
