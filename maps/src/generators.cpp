#include "sarbench/maps/generators.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <variant>
#include <vector>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"

namespace sarbench::maps {
namespace {

constexpr double kPi = 3.14159265358979323846;

GridGeometry box_geometry(const Vec3& origin, const Vec3& extent, double res) {
  if (!(res > 0.0)) throw UsageError("resolution", "must be positive");
  GridGeometry g;
  g.origin = origin;
  g.resolution = res;
  for (int k = 0; k < 3; ++k) {
    if (!(extent[k] > 0.0)) throw UsageError("size", "map extents must be positive");
    if (!(extent[k] / res <= GridGeometry::kMaxSize) ||
        !std::isfinite(origin[k]))  // 1e300 m, or 1e-300 m voxels
      throw UsageError(std::string("size_") + "xyz"[k], "at most " + std::to_string(GridGeometry::kMaxSize) +
                                                            " voxels along an axis (size / resolution)");
    g.size[k] = std::max(1, static_cast<int>(std::lround(extent[k] / res)));
  }
  return g;
}

// ---- Parameter tables: one list of (name, field) per options struct, used for echo and for parsing.
using Field = std::variant<double*, int*, std::uint64_t*>;
struct Entry {
  const char* name;
  Field field;
};

std::vector<Entry> table(ForestOptions& o) {
  return {{"seed", &o.seed},
          {"size_x", &o.size_x_m},
          {"size_y", &o.size_y_m},
          {"size_z", &o.size_z_m},
          {"resolution", &o.resolution_m},
          {"pillars", &o.pillars},
          {"hoops", &o.hoops},
          {"min_pillar_distance", &o.min_pillar_distance_m},
          {"width_min", &o.width_min_m},
          {"width_max", &o.width_max_m},
          {"width_scale_min", &o.width_scale_min},
          {"width_scale_max", &o.width_scale_max},
          {"height_min", &o.height_min_m},
          {"height_max", &o.height_max_m},
          {"hoop_z_min", &o.hoop_z_min_m},
          {"hoop_z_max", &o.hoop_z_max_m},
          {"hoop_radius_h_min", &o.hoop_radius_h_min_m},
          {"hoop_radius_h_max", &o.hoop_radius_h_max_m},
          {"hoop_radius_v_min", &o.hoop_radius_v_min_m},
          {"hoop_radius_v_max", &o.hoop_radius_v_max_m},
          {"hoop_yaw_max", &o.hoop_yaw_max_rad},
          {"clear_radius", &o.clear_radius_m},
          {"start_x", &o.start_x_m},
          {"start_y", &o.start_y_m},
          {"goal_x", &o.goal_x_m},
          {"goal_y", &o.goal_y_m}};
}
std::vector<Entry> table(PerlinOptions& o) {
  return {{"seed", &o.seed},
          {"size_x", &o.size_x_m},
          {"size_y", &o.size_y_m},
          {"size_z", &o.size_z_m},
          {"resolution", &o.resolution_m},
          {"fill", &o.fill},
          {"complexity", &o.complexity},
          {"fractal", &o.fractal},
          {"attenuation", &o.attenuation}};
}
std::vector<Entry> table(MazeOptions& o) {
  return {{"seed", &o.seed},
          {"cells_x", &o.cells_x},
          {"cells_y", &o.cells_y},
          {"cells_z", &o.cells_z},
          {"corridor", &o.corridor_m},
          {"wall", &o.wall_m},
          {"resolution", &o.resolution_m},
          {"loop_fraction", &o.loop_fraction}};
}

// Shortest text that reads back to the same value.
std::string format_field(const Field& f) {
  char buf[64];
  const auto r = std::visit([&](auto* p) { return std::to_chars(buf, buf + sizeof(buf), *p); }, f);
  return std::string(buf, r.ptr);
}

void parse_field(const std::string& gen, const std::string& key, const std::string& value, const Field& f) {
  std::istringstream is(value);
  bool ok = false;
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        T v{};
        if constexpr (std::is_same_v<T, std::uint64_t>) {
          if (!value.empty() && value[0] == '-') return;
        }
        if (is >> v && (is >> std::ws).eof()) {
          if constexpr (std::is_same_v<T, double>) {
            if (!std::isfinite(v)) return;
          }
          *p = v;
          ok = true;
        }
      },
      f);
  if (!ok) throw UsageError(gen + "." + key, "bad value '" + value + "'");
}

template <class Options>
ParamList echo(Options o) {
  ParamList out;
  for (const Entry& e : table(o)) out.emplace_back(e.name, format_field(e.field));
  return out;
}

template <class Options>
Options apply(const std::string& gen, const ParamList& overrides) {
  Options o;
  auto t = table(o);
  for (const auto& [k, v] : overrides) {
    const std::string& key = k;  // a lambda may not capture a structured binding before C++20 in clang 14
    auto it = std::find_if(t.begin(), t.end(), [&](const Entry& e) { return key == e.name; });
    if (it == t.end()) {
      std::string names;
      for (const Entry& e : t) names += std::string(names.empty() ? "" : ", ") + e.name;
      throw UsageError(gen + "." + k, "unknown generator parameter (known: " + names + ")");
    }
    parse_field(gen, k, v, it->field);
  }
  return o;
}

// ---- Improved Perlin noise (Perlin 2002), permutation drawn from the seeded RNG.
class Perlin {
 public:
  explicit Perlin(Rng& rng) {
    std::array<int, 256> p{};
    std::iota(p.begin(), p.end(), 0);
    for (int i = 255; i > 0; --i)
      std::swap(p[i], p[rng.below(static_cast<std::uint64_t>(i) + 1)]);  // Fisher-Yates
    for (int i = 0; i < 512; ++i) perm_[i] = p[i & 255];
  }
  double noise(double x, double y, double z) const {
    const int X = static_cast<int>(std::floor(x)) & 255, Y = static_cast<int>(std::floor(y)) & 255,
              Z = static_cast<int>(std::floor(z)) & 255;
    x -= std::floor(x);
    y -= std::floor(y);
    z -= std::floor(z);
    const double u = fade(x), v = fade(y), w = fade(z);
    const int A = perm_[X] + Y, AA = perm_[A] + Z, AB = perm_[A + 1] + Z, B = perm_[X + 1] + Y,
              BA = perm_[B] + Z, BB = perm_[B + 1] + Z;
    return lerp(
        w,
        lerp(v, lerp(u, grad(perm_[AA], x, y, z), grad(perm_[BA], x - 1, y, z)),
             lerp(u, grad(perm_[AB], x, y - 1, z), grad(perm_[BB], x - 1, y - 1, z))),
        lerp(v, lerp(u, grad(perm_[AA + 1], x, y, z - 1), grad(perm_[BA + 1], x - 1, y, z - 1)),
             lerp(u, grad(perm_[AB + 1], x, y - 1, z - 1), grad(perm_[BB + 1], x - 1, y - 1, z - 1))));
  }

 private:
  static double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
  static double lerp(double t, double a, double b) { return a + t * (b - a); }
  static double grad(int hash, double x, double y, double z) {
    const int h = hash & 15;
    const double u = h < 8 ? x : y, v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    return ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);
  }
  std::array<int, 512> perm_{};
};

/// forest and perlin: centred on (0, 0) in x and y, from 0 in z.
template <class Options>
GridGeometry centred_geometry(const Options& o) {
  return box_geometry(Vec3(-o.size_x_m / 2, -o.size_y_m / 2, 0.0), Vec3(o.size_x_m, o.size_y_m, o.size_z_m),
                      o.resolution_m);
}
GridGeometry maze_geometry(const MazeOptions& o) {
  const Index3 cells(o.cells_x, o.cells_y, o.cells_z);
  if (cells.minCoeff() < 1) throw UsageError("maze.cells_x", "cell counts must be at least 1");
  if (!(o.corridor_m > 0) || !(o.wall_m > 0))
    throw UsageError("maze.corridor", "corridor and wall must be positive");
  const Vec3 extent = cells.cast<double>() * (o.corridor_m + o.wall_m) + Vec3::Constant(o.wall_m);
  return box_geometry(Vec3::Zero(), extent, o.resolution_m);
}

}  // namespace

// Draw order (forest): for each pillar, up to 1000 attempts of {x, y}; on acceptance {w, k}, then one
// height per voxel column (columns x-major within y, i.e. for dy { for dx }). Then for each hoop, up to
// 1000 attempts of {x, y}; on acceptance {z, horizontal radius, vertical radius, yaw}.
VoxelGrid generate_forest(const ForestOptions& o) {
  const GridGeometry g = centred_geometry(o);
  if (o.pillars < 0 || o.hoops < 0) throw UsageError("forest.pillars", "counts must be non-negative");
  VoxelGrid grid(g, VoxelState::kFree);
  Rng rng(o.seed);
  const double res = g.resolution;
  auto near_ends = [&](double x, double y) {
    return std::hypot(x - o.start_x_m, y - o.start_y_m) < o.clear_radius_m ||
           std::hypot(x - o.goal_x_m, y - o.goal_y_m) < o.clear_radius_m;
  };
  auto snap = [&](double v, int axis) {
    return g.origin[axis] + (std::floor((v - g.origin[axis]) / res) + 0.5) * res;
  };
  auto mark = [&](const Vec3& p) {
    const Index3 i = g.index_of(p);
    if (g.in_bounds(i)) grid.set_state(i, VoxelState::kOccupied);
  };
  // Accepted centres in a spatial hash of cells twice the minimum distance wide: a centre closer than that
  // distance lies in the same or a neighbouring cell, so the test sees exactly the centres a scan of all of
  // them would reject on (the same worlds, byte for byte), in O(1) per attempt instead of O(pillars).
  // (At least a voxel wide: cell indices stay within the grid's 2^24 voxels per axis.)
  const double cell = std::max(2.0 * o.min_pillar_distance_m, res);
  std::unordered_map<std::int64_t, std::vector<Vec3>> centres;
  const auto cell_of = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  const auto key = [](std::int64_t cx, std::int64_t cy) { return cx * 4294967311LL + cy; };
  const auto too_close = [&](double x, double y) {
    if (!(o.min_pillar_distance_m > 0)) return false;  // nothing is closer than a distance <= 0
    const std::int64_t cx = cell_of(x), cy = cell_of(y);
    for (std::int64_t i = cx - 1; i <= cx + 1; ++i)
      for (std::int64_t j = cy - 1; j <= cy + 1; ++j) {
        const auto it = centres.find(key(i, j));
        if (it == centres.end()) continue;
        for (const Vec3& c : it->second)
          if (std::hypot(c.x() - x, c.y() - y) < o.min_pillar_distance_m) return true;
      }
    return false;
  };
  for (int n = 0; n < o.pillars; ++n) {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const double x = snap(rng.uniform(-o.size_x_m / 2, o.size_x_m / 2), 0);
      const double y = snap(rng.uniform(-o.size_y_m / 2, o.size_y_m / 2), 1);
      if (near_ends(x, y)) continue;
      if (too_close(x, y)) continue;
      if (o.min_pillar_distance_m > 0) centres[key(cell_of(x), cell_of(y))].emplace_back(x, y, 0.0);
      const double w = rng.uniform(o.width_min_m, o.width_max_m);
      const double k = rng.uniform(o.width_scale_min, o.width_scale_max);
      const int cells = static_cast<int>(std::ceil(w * k / res));
      for (int dy = -(cells / 2); dy < cells - cells / 2; ++dy)
        for (int dx = -(cells / 2); dx < cells - cells / 2; ++dx) {
          const double h = rng.uniform(o.height_min_m, o.height_max_m);
          const int top = static_cast<int>(std::ceil(h / res));
          for (int z = 0; z < top; ++z) mark(Vec3(x + dx * res, y + dy * res, (z + 0.5) * res));
        }
      break;
    }
  }
  for (int n = 0; n < o.hoops; ++n) {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const double x = snap(rng.uniform(-o.size_x_m / 2, o.size_x_m / 2), 0);
      const double y = snap(rng.uniform(-o.size_y_m / 2, o.size_y_m / 2), 1);
      if (near_ends(x, y)) continue;
      const double z = rng.uniform(o.hoop_z_min_m, o.hoop_z_max_m);
      const double rh = rng.uniform(o.hoop_radius_h_min_m, o.hoop_radius_h_max_m);
      const double rv = rng.uniform(o.hoop_radius_v_min_m, o.hoop_radius_v_max_m);
      const double yaw = rng.uniform(-o.hoop_yaw_max_rad, o.hoop_yaw_max_rad);
      // A one-voxel ellipse in the local y-z plane, yawed about z.
      const int steps = static_cast<int>(std::ceil(2 * kPi / 0.025));
      for (int s = 0; s <= steps; ++s) {
        const double th = -kPi + s * 0.025;
        const double ly = std::cos(th) * rh, lz = std::sin(th) * rv;
        mark(Vec3(x - std::sin(yaw) * ly, y + std::cos(yaw) * ly, z + lz));
      }
      break;
    }
  }
  return grid;
}

// Draw order (perlin): 255 draws of the Fisher-Yates shuffle of the permutation table; nothing else.
VoxelGrid generate_perlin(const PerlinOptions& o) {
  const GridGeometry g = centred_geometry(o);
  if (!(o.fill >= 0.0 && o.fill <= 1.0)) throw UsageError("perlin.fill", "must be in [0, 1]");
  if (o.fractal < 1) throw UsageError("perlin.fractal", "must be at least 1");
  Rng rng(o.seed);
  const Perlin perlin(rng);
  const std::int64_t n = g.num_voxels();
  std::vector<float> v(static_cast<std::size_t>(n));
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x) {
        double f = o.complexity, amp = 1.0, sum = 0.0;
        for (int k = 0; k < o.fractal; ++k) {
          sum += amp * perlin.noise(f * x, f * y, f * z);
          f *= 2.0;
          amp *= o.attenuation;
        }
        v[static_cast<std::size_t>(g.linear(Index3(x, y, z)))] = static_cast<float>(sum);
      }
  VoxelGrid grid(g, VoxelState::kFree);
  const auto k = static_cast<std::int64_t>(std::floor(static_cast<double>(n) * o.fill));
  if (k > 0) {
    std::vector<float> sorted = v;
    std::nth_element(sorted.begin(), sorted.begin() + (n - k), sorted.end());
    const float threshold = sorted[static_cast<std::size_t>(n - k)];  // the k largest values are >= threshold
    std::int64_t placed = 0;
    for (std::int64_t i = 0; i < n && placed < k; ++i)
      if (v[static_cast<std::size_t>(i)] > threshold) {
        grid.set_state(g.unlinear(i), VoxelState::kOccupied);
        ++placed;
      }
    for (std::int64_t i = 0; i < n && placed < k; ++i)  // ties at the threshold, in index order
      if (v[static_cast<std::size_t>(i)] == threshold) {
        grid.set_state(g.unlinear(i), VoxelState::kOccupied);
        ++placed;
      }
  }
  return grid;
}

// Draw order (maze): the depth-first carving draws one below(#unvisited neighbours) per step; then, with
// loop_fraction > 0, one uniform per remaining interior wall in (axis, z, y, x) order.
VoxelGrid generate_maze(const MazeOptions& o) {
  const GridGeometry g = maze_geometry(o);
  const Index3 cells(o.cells_x, o.cells_y, o.cells_z);
  const double period = o.corridor_m + o.wall_m;
  const auto cell_id = [&](const Index3& c) {
    return (static_cast<std::size_t>(c.z()) * cells.y() + c.y()) * cells.x() + c.x();
  };
  const std::size_t ncells = static_cast<std::size_t>(cells.x()) * cells.y() * cells.z();
  // open[axis][cell] : passage from cell to cell + e_axis
  std::array<std::vector<char>, 3> open;
  for (auto& a : open) a.assign(ncells, 0);
  std::vector<char> visited(ncells, 0);
  Rng rng(o.seed);
  std::vector<Index3> stack{Index3::Zero()};
  visited[0] = 1;
  const std::array<Index3, 6> dirs{Index3(1, 0, 0),  Index3(-1, 0, 0), Index3(0, 1, 0),
                                   Index3(0, -1, 0), Index3(0, 0, 1),  Index3(0, 0, -1)};
  while (!stack.empty()) {
    const Index3 c = stack.back();
    std::array<int, 6> cand{};
    int nc = 0;
    for (int d = 0; d < 6; ++d) {
      const Index3 q = c + dirs[d];
      if ((q.array() >= 0).all() && (q.array() < cells.array()).all() && !visited[cell_id(q)]) cand[nc++] = d;
    }
    if (nc == 0) {
      stack.pop_back();
      continue;
    }
    const int d = cand[rng.below(static_cast<std::uint64_t>(nc))];
    const Index3 q = c + dirs[d];
    const int axis = d / 2;
    open[axis][cell_id(d % 2 == 0 ? c : q)] = 1;
    visited[cell_id(q)] = 1;
    stack.push_back(q);
  }
  if (o.loop_fraction > 0.0)
    for (int axis = 0; axis < 3; ++axis)
      for (int z = 0; z < cells.z(); ++z)
        for (int y = 0; y < cells.y(); ++y)
          for (int x = 0; x < cells.x(); ++x) {
            const Index3 c(x, y, z);
            if (c[axis] + 1 >= cells[axis] || open[axis][cell_id(c)]) continue;
            if (rng.uniform() < o.loop_fraction) open[axis][cell_id(c)] = 1;
          }
  VoxelGrid grid(g, VoxelState::kFree);
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x) {
        const Index3 i(x, y, z);
        const Vec3 p = g.center(i) - g.origin;
        Index3 c;
        int wall_axes = 0, wall_axis = -1;
        for (int k = 0; k < 3; ++k) {
          const double t = std::fmod(p[k], period);
          const int idx = static_cast<int>(std::floor(p[k] / period));
          if (t < o.wall_m) {
            ++wall_axes;
            wall_axis = k;
            c[k] = idx;  // wall slab idx lies between cells idx-1 and idx
          } else {
            c[k] = std::min(idx, cells[k] - 1);
          }
        }
        bool free = wall_axes == 0;
        if (wall_axes == 1 && c[wall_axis] >= 1 && c[wall_axis] < cells[wall_axis]) {
          Index3 lower = c;
          lower[wall_axis] -= 1;
          free = open[wall_axis][cell_id(lower)] != 0;
        }
        if (!free) grid.set_state(i, VoxelState::kOccupied);
      }
  return grid;
}

ParamList parameters_of(const ForestOptions& o) {
  return echo(o);
}
ParamList parameters_of(const PerlinOptions& o) {
  return echo(o);
}
ParamList parameters_of(const MazeOptions& o) {
  return echo(o);
}

bool is_generator_spec(const std::string& spec) {
  const std::string name = spec.substr(0, spec.find(':'));
  return name == "forest" || name == "perlin" || name == "maze";
}

VoxelGrid generate_named(const std::string& name, const ParamList& overrides, ParamList* params_out) {
  ParamList echoed;
  VoxelGrid grid;
  if (name == "forest") {
    const auto o = apply<ForestOptions>(name, overrides);
    grid = generate_forest(o);
    echoed = parameters_of(o);
  } else if (name == "perlin") {
    const auto o = apply<PerlinOptions>(name, overrides);
    grid = generate_perlin(o);
    echoed = parameters_of(o);
  } else if (name == "maze") {
    const auto o = apply<MazeOptions>(name, overrides);
    grid = generate_maze(o);
    echoed = parameters_of(o);
  } else {
    throw UsageError(name, "unknown generator (known: forest, perlin, maze)");
  }
  echoed.insert(echoed.begin(), {"generator", name});
  if (params_out) *params_out = echoed;
  return grid;
}

GeneratorFootprint generator_footprint(const std::string& name, const ParamList& overrides) {
  GeneratorFootprint f;
  if (name == "forest") {
    f.geometry = centred_geometry(apply<ForestOptions>(name, overrides));
  } else if (name == "perlin") {
    const auto o = apply<PerlinOptions>(name, overrides);
    f.geometry = centred_geometry(o);
    if (o.fill > 0.0) f.planes += 64;  // a float per voxel, and a sorted copy of them
  } else if (name == "maze") {
    f.geometry = maze_geometry(apply<MazeOptions>(name, overrides));
  } else {
    throw UsageError(name, "unknown generator (known: forest, perlin, maze)");
  }
  return f;
}

std::pair<std::string, ParamList> parse_generator_spec(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  std::pair<std::string, ParamList> out{spec.substr(0, colon), {}};
  if (colon != std::string::npos) {
    std::stringstream ss(spec.substr(colon + 1));
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item.empty()) continue;
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos) throw UsageError(spec, "expected key=value, got '" + item + "'");
      out.second.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    }
  }
  return out;
}

VoxelGrid generate_from_spec(const std::string& spec, ParamList* params_out) {
  const auto [name, kv] = parse_generator_spec(spec);
  return generate_named(name, kv, params_out);
}

}  // namespace sarbench::maps
