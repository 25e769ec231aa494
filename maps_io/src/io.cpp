#include "sarbench/maps_io/io.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include "io_internal.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/maps/generators.hpp"

namespace sarbench::maps {

const char* to_string(WorldFormat f) {
  switch (f) {
    case WorldFormat::kOctomapBinary:
      return "octomap-bt";
    case WorldFormat::kOctomapFull:
      return "octomap-ot";
    case WorldFormat::kPcd:
      return "pcd";
    case WorldFormat::kPly:
      return "ply";
    case WorldFormat::kMovingAi:
      return "movingai-3dmap";
    case WorldFormat::kGenerated:
      return "generated";
  }
  return "?";
}

std::optional<WorldFormat> format_from_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".bt") return WorldFormat::kOctomapBinary;
  if (ext == ".ot") return WorldFormat::kOctomapFull;
  if (ext == ".pcd") return WorldFormat::kPcd;
  if (ext == ".ply") return WorldFormat::kPly;
  if (ext == ".3dmap") return WorldFormat::kMovingAi;
  return std::nullopt;
}

void check_geometry(const std::string& where, const GridGeometry& g) {
  if (!(g.resolution > 0.0) || !std::isfinite(g.resolution))
    throw InputError(where, "the grid resolution must be a positive number of metres");
  for (int k = 0; k < 3; ++k) {
    const char axis = "xyz"[k];
    if (g.size[k] < 1 || g.size[k] > GridGeometry::kMaxSize)
      throw InputError(where, std::string("the grid has ") + std::to_string(g.size[k]) + " voxels along " +
                                  axis + ", expected 1 to " + std::to_string(GridGeometry::kMaxSize));
    if (!std::isfinite(g.origin[k]) || !std::isfinite(g.origin[k] + g.size[k] * g.resolution))
      throw InputError(where, std::string("the grid's bounds along ") + axis + " are not finite numbers");
  }
}

void check_memory_budget(const std::string& where, const GridGeometry& g, std::size_t budget_bytes,
                         int planes) {
  check_geometry(where, g);
  const std::size_t plane = bit_plane_bytes(g);
  const std::size_t n = static_cast<std::size_t>(std::max(planes, 1));
  std::size_t need = 0;
  if (__builtin_mul_overflow(plane, n, &need)) need = std::numeric_limits<std::size_t>::max();
  if (need <= budget_bytes) return;
  // Memory scales with 1/resolution^3: suggest the resolution that fits.
  const double factor = std::cbrt(static_cast<double>(need) / static_cast<double>(budget_bytes));
  std::ostringstream os;
  os << "a grid of " << g.size.x() << " x " << g.size.y() << " x " << g.size.z() << " voxels at "
     << g.resolution << " m needs " << need / (1024 * 1024) << " MiB at the peak of its load (" << n
     << " bit planes of " << plane / (1024 * 1024) << " MiB), over the memory budget of "
     << budget_bytes / (1024 * 1024) << " MiB; use a coarser --resolution (at least "
     << std::ceil(g.resolution * factor * 1000.0) / 1000.0 << " m) or raise --memory-budget";
  throw InputError(where, os.str());
}

void check_generator_budget(const std::string& where, const std::string& name, const ParamList& kv,
                            std::size_t budget_bytes, int extra_planes) {
  const GeneratorFootprint f = generator_footprint(name, kv);
  // The generator's scratch is freed before the caller builds its collision map.
  check_memory_budget(where, f.geometry, budget_bytes, std::max(f.planes, 1 + extra_planes));
}

namespace {

/// The generator's pairs with --resolution applied: added when the spec has none, an error when it sets
/// another.
ParamList with_resolution(const std::string& spec, ParamList kv, const std::optional<double>& resolution_m) {
  if (!resolution_m) return kv;
  for (const auto& [k, v] : kv)
    if (k == "resolution") {
      char* end = nullptr;
      const double r = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || r != *resolution_m)
        throw UsageError("--resolution", "the generator spec " + spec + " sets resolution=" + v +
                                             ": give the resolution once");
      return kv;
    }
  std::ostringstream os;
  os.precision(17);
  os << *resolution_m;
  kv.emplace_back("resolution", os.str());
  return kv;
}

}  // namespace

namespace internal {

GridGeometry aligned_geometry(const std::string& where, const Vec3& lo, const Vec3& hi, double res) {
  GridGeometry g;
  g.resolution = res;
  for (int k = 0; k < 3; ++k) {
    const double a = std::floor(lo[k] / res + 1e-9);
    const double b = std::ceil(hi[k] / res - 1e-9);
    if (!(b - a <= GridGeometry::kMaxSize)) {  // also NaN and infinite bounds
      std::ostringstream os;
      os << "the world spans " << hi[k] - lo[k] << " m along "
         << "xyz"[k] << ": at " << res << " m that is "
         << "more than " << GridGeometry::kMaxSize << " voxels (a stray point far away, or a wrong unit?)";
      throw InputError(where, os.str());
    }
    g.origin[k] = a * res;
    g.size[k] = std::max(1, static_cast<int>(b - a));
  }
  return g;
}

}  // namespace internal

LoadedWorld load_world(const std::string& world, const LoadOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadedWorld out;
  out.report.source = world;
  const bool exists = std::filesystem::exists(world);
  if (!exists && is_generator_spec(world)) {
    out.report.format = WorldFormat::kGenerated;
    const auto [name, spec_kv] = parse_generator_spec(world);
    const ParamList kv = with_resolution(world, spec_kv, options.resolution_m);
    check_generator_budget(world, name, kv, options.memory_budget_bytes, options.extra_planes);
    out.grid = generate_named(name, kv, &out.report.parameters);
  } else {
    if (!exists)
      throw InputError(world,
                       "no such file (a world is a .bt, .ot, .pcd, .ply or .3dmap file, or a generator spec "
                       "such as forest:seed=1)");
    require_regular_file(world, "world file");
    const auto format = format_from_path(world);
    if (!format)
      throw InputError(world, "unknown world format '" + std::filesystem::path(world).extension().string() +
                                  "' (expected .bt, .ot, .pcd, .ply or .3dmap)");
    out.report.format = *format;
    switch (*format) {
      case WorldFormat::kOctomapBinary:
      case WorldFormat::kOctomapFull:
        out.grid = load_octomap(world, options, out.report);
        break;
      case WorldFormat::kPcd:
      case WorldFormat::kPly:
        out.grid = load_point_cloud(world, options, out.report);
        break;
      case WorldFormat::kMovingAi:
        out.grid = load_movingai(world, options, out.report);
        break;
      case WorldFormat::kGenerated:
        break;
    }
  }
  const VoxelCounts c = out.grid.counts();
  if (c.occupied > 0 && c.free == 0)
    out.report.warnings.push_back(
        "every known voxel is occupied: there is no free space to plan in (a broken map?)");
  out.report.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<std::string> planning_warnings(const LoadedWorld& world, UnknownPolicy unknown) {
  std::vector<std::string> out = world.report.warnings;
  const std::int64_t total = world.grid.geometry().num_voxels();
  const std::int64_t n = world.grid.counts().unknown;
  if (unknown == UnknownPolicy::kFree && total > 0 && 2 * n > total) {
    std::ostringstream os;
    os << "most voxels (" << (100 * n + total / 2) / total
       << " %) are unknown, never observed, and planned as free; treat them as occupied (--unknown occupied, "
          "or the suite key \"unknown\") to keep plans in observed free space";
    out.push_back(os.str());
  }
  return out;
}

void save_world(const VoxelGrid& grid, const std::string& path) {
  const auto format = format_from_path(path);
  if (!format || *format == WorldFormat::kOctomapFull || *format == WorldFormat::kPly)
    throw InputError(path, "cannot write this format (writers: .bt, .pcd, .3dmap)");
  switch (*format) {
    case WorldFormat::kOctomapBinary:
      internal::save_octomap_bt(grid, path);
      break;
    case WorldFormat::kPcd:
      internal::save_pcd(grid, path);
      break;
    case WorldFormat::kMovingAi:
      internal::save_movingai(grid, path);
      break;
    default:
      break;
  }
}

}  // namespace sarbench::maps
