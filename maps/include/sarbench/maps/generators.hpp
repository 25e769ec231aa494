#pragma once
// Seeded world generators. Deterministic on every machine: they draw from sarbench::Rng only, in the
// order documented at each generator, and use no std:: distributions.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::maps {

using ParamList = std::vector<std::pair<std::string, std::string>>;

/// The random_forest world of Fast-Planner / EGO-Planner (ego-planner-reference.md section 4).
struct ForestOptions {
  std::uint64_t seed = 1;
  double size_x_m = 40.0, size_y_m = 40.0, size_z_m = 3.0;  ///< map centred on (0, 0) in x/y, z from 0
  double resolution_m = 0.1;
  int pillars = 200;
  int hoops = 200;
  double min_pillar_distance_m = 1.2;                   ///< between pillar centres (2-D)
  double width_min_m = 0.5, width_max_m = 0.7;          ///< w ~ U(width_min, width_max)
  double width_scale_min = 0.5, width_scale_max = 1.5;  ///< k ~ U(.,.); pillar side = w * k
  double height_min_m = 0.0, height_max_m = 3.0;        ///< drawn again for every voxel column of a pillar
  double hoop_z_min_m = 0.7, hoop_z_max_m = 0.8;
  double hoop_radius_h_min_m = 0.5, hoop_radius_h_max_m = 0.7;
  double hoop_radius_v_min_m = 0.7, hoop_radius_v_max_m = 1.2;
  double hoop_yaw_max_rad = 0.5;  ///< yaw ~ U(-max, max)
  double clear_radius_m = 2.0;    ///< no obstacle centre within this of the start and goal points
  double start_x_m = -18.0, start_y_m = 0.0, goal_x_m = 19.0, goal_y_m = 0.0;
};

/// mockamap's "perlin" world: 3-D Perlin noise thresholded at its (1 - fill) quantile.
struct PerlinOptions {
  std::uint64_t seed = 127;
  double size_x_m = 40.0, size_y_m = 40.0, size_z_m = 3.0;
  double resolution_m = 0.1;
  double fill = 0.12;        ///< fraction of voxels occupied
  double complexity = 0.05;  ///< base frequency, cycles per voxel
  int fractal = 1;           ///< octaves
  double attenuation = 0.1;  ///< amplitude factor per octave
};

/// A 3-D maze of corridors, carved by a randomised depth-first search over a lattice of cells.
struct MazeOptions {
  std::uint64_t seed = 1;
  int cells_x = 8, cells_y = 8, cells_z = 2;
  double corridor_m = 1.0;  ///< corridor width (cell size)
  double wall_m = 0.2;      ///< wall thickness
  double resolution_m = 0.1;
  double loop_fraction = 0.0;  ///< share of remaining walls knocked out to add loops
};

VoxelGrid generate_forest(const ForestOptions& o);
VoxelGrid generate_perlin(const PerlinOptions& o);
VoxelGrid generate_maze(const MazeOptions& o);

/// Every parameter of an options struct as key=value, in a fixed order (for echoing in outputs).
ParamList parameters_of(const ForestOptions& o);
ParamList parameters_of(const PerlinOptions& o);
ParamList parameters_of(const MazeOptions& o);

/// True if `spec` names a generator ("forest", "perlin", "maze", optionally followed by ":k=v,k=v").
bool is_generator_spec(const std::string& spec);
/// Splits "name:k=v,..." into the name and its pairs; UsageError for an item without '='.
std::pair<std::string, ParamList> parse_generator_spec(const std::string& spec);
/// What generating would allocate, found without generating: the grid's geometry, and the generator's peak
/// in bit planes of that geometry (the grid's one; perlin holds 64 more, its noise values and their sorted
/// copy). Throws UsageError as generate_named does for bad parameters.
struct GeneratorFootprint {
  GridGeometry geometry;
  int planes = 1;
};
GeneratorFootprint generator_footprint(const std::string& name, const ParamList& overrides);
/// Generates from "name:k=v,...". Unknown keys and bad values throw UsageError naming the key.
/// `params_out` receives every effective parameter.
VoxelGrid generate_from_spec(const std::string& spec, ParamList* params_out = nullptr);
/// Generates by name from key=value pairs (the CLI's `world generate`).
VoxelGrid generate_named(const std::string& name, const ParamList& overrides,
                         ParamList* params_out = nullptr);

}  // namespace sarbench::maps
