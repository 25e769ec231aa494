#pragma once
// Loading and writing worlds. A WORLD argument is a file (.bt, .ot, .pcd, .ply, .3dmap) or a generator
// spec such as "forest:seed=3,pillars=400" (see generators.hpp).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps/generators.hpp"
#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::maps {

enum class WorldFormat { kOctomapBinary, kOctomapFull, kPcd, kPly, kMovingAi, kGenerated };
const char* to_string(WorldFormat f);
/// Format from a file name's extension; nullopt for an unknown extension.
std::optional<WorldFormat> format_from_path(const std::string& path);

struct LoadOptions {
  /// Voxel size in metres. Octomaps: the tree's own resolution when unset. Point clouds: 0.1 m when unset.
  /// MovingAI maps are always loaded at resolution 1 (a set value other than 1 is an error).
  std::optional<double> resolution_m;
  /// Margin added around a point cloud's bounds, metres.
  double pcd_margin_m = 0.5;
  /// Refuse a load whose peak would need more than this many bytes: the grid's bit planes (one when every
  /// voxel is known, two otherwise; a generator's scratch too) and `extra_planes`.
  std::size_t memory_budget_bytes = std::size_t{4} << 30;
  /// Bit planes of the grid's geometry the caller will hold beside the grid, counted against the budget:
  /// a collision map and its construction's scratch plane (CollisionMap::construction_planes).
  int extra_planes = 0;
};

struct LoadReport {
  WorldFormat format = WorldFormat::kGenerated;
  std::string source;  ///< the path or the generator spec
  double load_seconds = 0.0;
  // Point clouds:
  std::int64_t points_read = 0;
  std::int64_t points_dropped_nonfinite = 0;
  // Octomaps:
  double tree_resolution_m = 0.0;
  std::int64_t tree_nodes = 0;
  std::int64_t tree_leaves = 0;
  std::vector<std::string> warnings;
  /// Generator parameters (as key=value strings), when generated.
  std::vector<std::pair<std::string, std::string>> parameters;
};

struct LoadedWorld {
  VoxelGrid grid;
  LoadReport report;
};

/// Loads a file or generates a world from a spec. Throws InputError naming the file (and line) for
/// missing, unreadable, malformed or over-budget input; never returns a partial grid.
LoadedWorld load_world(const std::string& world, const LoadOptions& options = {});

/// The load's warnings, and one more when most voxels are unknown and `unknown` plans them as free (a real
/// map's unobserved space: walls may hide there).
std::vector<std::string> planning_warnings(const LoadedWorld& world, UnknownPolicy unknown);

/// Writes `grid` in the format given by the extension of `path` (.bt, .pcd, .3dmap), atomically.
/// .bt: occupied and known-free voxels as leaves (unknown left out) at the grid's resolution; the grid's
/// origin must be a whole number of voxels from OctoMap's key origin (it is for grids loaded from .bt and
/// for the generators). .pcd: occupied voxel centres (binary), with a comment line recording the grid
/// geometry so that sarbench reads the same grid back. .3dmap: requires resolution 1 and origin 0.
void save_world(const VoxelGrid& grid, const std::string& path);

// Individual loaders (used by load_world; exposed for tests and embedding).
VoxelGrid load_octomap(const std::string& path, const LoadOptions& options, LoadReport& report);
VoxelGrid load_point_cloud(const std::string& path, const LoadOptions& options, LoadReport& report);
VoxelGrid load_movingai(const std::string& path, const LoadOptions& options, LoadReport& report);

/// Throws InputError at `where` unless g is a usable grid: a positive finite resolution, 1 to
/// GridGeometry::kMaxSize voxels per axis, finite bounds.
void check_geometry(const std::string& where, const GridGeometry& g);

/// check_geometry, then an InputError when `planes` bit planes of geometry g would exceed the budget,
/// suggesting a coarser resolution.
void check_memory_budget(const std::string& where, const GridGeometry& g, std::size_t budget_bytes,
                         int planes);

/// check_memory_budget for generating `name` with `kv` (generator_footprint), with `extra_planes` held
/// beside the grid afterwards.
void check_generator_budget(const std::string& where, const std::string& name, const ParamList& kv,
                            std::size_t budget_bytes, int extra_planes = 0);

}  // namespace sarbench::maps
