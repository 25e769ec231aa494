// MovingAI 3-D voxel maps (Brewer & Sturtevant, SoCS 2018): "voxel W H D", then one "x y z" line per
// blocked voxel. Loaded exactly as given: resolution 1, origin 0, listed voxels occupied, all others free.

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "io_internal.hpp"
#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/maps_io/io.hpp"

namespace sarbench::maps {
namespace {

bool skip_spaces(const char*& p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p < end && *p != '\n';
}

bool parse_int(const char*& p, const char* end, long long& v) {
  if (!skip_spaces(p, end)) return false;
  const auto r = std::from_chars(p, end, v);
  if (r.ec != std::errc() || r.ptr == p) return false;
  p = r.ptr;
  return true;
}

}  // namespace

VoxelGrid load_movingai(const std::string& path, const LoadOptions& options, LoadReport& report) {
  (void)report;
  if (options.resolution_m && std::abs(*options.resolution_m - 1.0) > 1e-12)
    throw UsageError("--resolution", "MovingAI maps are defined at resolution 1 and cannot be resampled");
  const std::string bytes = read_input_file(path, "world file");
  const char* p = bytes.data();
  const char* end = p + bytes.size();
  long line = 1;
  // Header
  skip_spaces(p, end);
  if (end - p < 5 || std::string_view(p, 5) != "voxel")
    throw InputError(at_line(path, 1), "expected the header 'voxel W H D'");
  p += 5;
  long long w, h, d;
  if (!parse_int(p, end, w) || !parse_int(p, end, h) || !parse_int(p, end, d) || w <= 0 || h <= 0 || d <= 0)
    throw InputError(at_line(path, 1), "expected the header 'voxel W H D' with three positive sizes");
  if (skip_spaces(p, end)) throw InputError(at_line(path, 1), "unexpected text after 'voxel W H D'");
  if (w > (1 << 20) || h > (1 << 20) || d > (1 << 20))
    throw InputError(at_line(path, 1), "map size out of range");
  GridGeometry g;
  g.resolution = 1.0;
  g.size = Index3(static_cast<int>(w), static_cast<int>(h), static_cast<int>(d));
  check_memory_budget(path, g, options.memory_budget_bytes,
                      1 + options.extra_planes);  // every voxel known: one plane
  VoxelGrid grid(g, VoxelState::kFree);
  BitGrid& occ = grid.occupied_bits();
  while (p < end) {
    if (*p == '\n') {
      ++p;
      ++line;
      continue;
    }
    if (!skip_spaces(p, end)) continue;  // blank line
    long long x, y, z;
    if (!parse_int(p, end, x) || !parse_int(p, end, y) || !parse_int(p, end, z) || skip_spaces(p, end))
      throw InputError(at_line(path, line), "malformed voxel line: expected 'x y z' (three integers)");
    if (x < 0 || y < 0 || z < 0 || x >= w || y >= h || z >= d)
      throw InputError(at_line(path, line), "voxel " + std::to_string(x) + " " + std::to_string(y) + " " +
                                                std::to_string(z) + " is outside the map (" +
                                                std::to_string(w) + " x " + std::to_string(h) + " x " +
                                                std::to_string(d) + ")");
    occ.set(static_cast<int>(x), static_cast<int>(y), static_cast<int>(z), true);
  }
  return grid;
}

namespace internal {

void save_movingai(const VoxelGrid& grid, const std::string& path) {
  const GridGeometry& g = grid.geometry();
  if (std::abs(g.resolution - 1.0) > 1e-12 || g.origin.norm() > 1e-12)
    throw InputError(path, ".3dmap needs a grid at resolution 1 with origin 0 (this one: resolution " +
                               std::to_string(g.resolution) + " m)");
  write_file_atomic(path, [&](std::ostream& os) {
    os << "voxel " << g.size.x() << ' ' << g.size.y() << ' ' << g.size.z() << '\n';
    std::string buf;
    for (int z = 0; z < g.size.z(); ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x)
          if (grid.occupied(Index3(x, y, z))) {
            buf += std::to_string(x);
            buf += ' ';
            buf += std::to_string(y);
            buf += ' ';
            buf += std::to_string(z);
            buf += '\n';
          }
    os << buf;
  });
}

}  // namespace internal
}  // namespace sarbench::maps
