#include "sarbench/eval/queries.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/core/rng.hpp"

namespace sarbench::eval {

std::vector<Query> load_3dscen(const std::string& path, const maps::GridGeometry& g) {
  std::ifstream in = open_input_file(path, "query file");
  std::string line;
  int n = 0;
  std::vector<Query> out;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line.rfind("version", 0) != 0)
        throw InputError(at_line(path, 1), "expected 'version 1' (.3dscen header)");
      continue;
    }
    if (n == 2 || line.find_first_not_of(" \t") == std::string::npos) continue;  // the map name
    std::istringstream ls(line);
    int v[6];
    std::string cost_text;
    double ratio;
    if (!(ls >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> cost_text >> ratio))
      throw InputError(at_line(path, n), "expected 'sx sy sz gx gy gz optimal_cost ratio'");
    double cost;
    try {
      cost = std::stod(cost_text);
    } catch (...) {
      throw InputError(at_line(path, n), "optimal_cost '" + cost_text + "' is not a number");
    }
    const std::size_t dot = cost_text.find('.');
    const int decimals = dot == std::string::npos ? 0 : static_cast<int>(cost_text.size() - dot - 1);
    Query q;
    q.start = g.center(maps::Index3(v[0], v[1], v[2]));
    q.goal = g.center(maps::Index3(v[3], v[4], v[5]));
    q.reference_cost = cost * g.resolution;
    q.reference_rounding = 0.5 * std::pow(10.0, -decimals) * g.resolution;
    q.source_line = n;
    out.push_back(q);
  }
  return out;
}

std::vector<Query> load_csv(const std::string& path, int map_id) {
  std::ifstream in = open_input_file(path, "query file");
  std::string line;
  int n = 0;
  bool forest_gen = false;
  std::vector<Query> out;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line[0] == '#' || std::isalpha(static_cast<unsigned char>(line[0]))) {
      if (line.find("map_id") != std::string::npos) forest_gen = true;
      continue;
    }
    std::vector<double> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      const bool number =
          end != cell.c_str() && std::string_view(end).find_first_not_of(" \t") == std::string::npos;
      if (!number || !std::isfinite(v))
        throw InputError(at_line(path, n),
                         "expected finite numbers separated by commas, got '" + cell.substr(0, 40) + "'");
      f.push_back(v);
    }
    const std::size_t expect = forest_gen ? 8 : 6;
    if (f.size() != expect)
      throw InputError(at_line(path, n),
                       "expected " + std::to_string(expect) + " columns (" +
                           (forest_gen ? "trial,map_id,sx,sy,sz,gx,gy,gz" : "sx,sy,sz,gx,gy,gz") + "), got " +
                           std::to_string(f.size()));
    const std::size_t o = forest_gen ? 2 : 0;
    if (forest_gen && (f[1] != std::floor(f[1]) || std::abs(f[1]) > 1e9))
      throw InputError(at_line(path, n), "map_id must be a whole number");
    if (forest_gen && map_id >= 0 && static_cast<int>(f[1]) != map_id) continue;
    Query q;
    q.start = maps::Vec3(f[o], f[o + 1], f[o + 2]);
    q.goal = maps::Vec3(f[o + 3], f[o + 4], f[o + 5]);
    q.source_line = n;
    out.push_back(q);
  }
  return out;
}

std::vector<Query> load_queries(const std::string& path, const maps::GridGeometry& g, int map_id) {
  if (!std::filesystem::exists(path)) throw InputError(path, "no such query file");
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".3dscen") return load_3dscen(path, g);
  if (ext == ".csv") return load_csv(path, map_id);
  throw InputError(path, "unknown query file format (expected .3dscen or .csv)");
}

std::vector<Query> random_queries(const maps::CollisionMap& map, int count, std::uint64_t seed,
                                  double min_distance_m, double max_distance_m) {
  const maps::GridGeometry& g = map.geometry();
  Rng rng(seed);
  std::vector<Query> out;
  const auto total = static_cast<std::uint64_t>(g.num_voxels());
  for (int i = 0; i < count; ++i) {
    bool ok = false;
    for (int attempt = 0; attempt < 100000 && !ok; ++attempt) {
      const maps::Index3 a = g.unlinear(static_cast<std::int64_t>(rng.below(total)));
      const maps::Index3 b = g.unlinear(static_cast<std::int64_t>(rng.below(total)));
      if (map.blocked(a) || map.blocked(b)) continue;
      const double d = (g.center(a) - g.center(b)).norm();
      if (d < min_distance_m || d > max_distance_m) continue;
      out.push_back(Query{g.center(a), g.center(b), std::nullopt, 0});
      ok = true;
    }
    if (!ok)
      throw InputError("--random-queries",
                       "could not find free start/goal pairs at least " + std::to_string(min_distance_m) +
                           " m apart" +
                           (max_distance_m < 1e300 ? " and at most " + std::to_string(max_distance_m) + " m"
                                                   : std::string()));
  }
  return out;
}

std::vector<Query> random_local_queries(const maps::CollisionMap& map, int count, std::uint64_t seed,
                                        double length_m, double z_m) {
  const maps::GridGeometry& g = map.geometry();
  const maps::Vec3 lo = g.origin, hi = g.max_corner();
  Rng rng(seed);
  std::vector<Query> out;
  for (int i = 0; i < count; ++i) {
    bool ok = false;
    for (int attempt = 0; attempt < 100000 && !ok; ++attempt) {
      const maps::Vec3 s(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), z_m);
      const double th = rng.uniform(0, 6.283185307179586);
      const maps::Vec3 e = s + length_m * maps::Vec3(std::cos(th), std::sin(th), 0);
      if (!g.contains(s) || !g.contains(e) || map.blocked_at(s) || map.blocked_at(e)) continue;
      out.push_back(Query{s, e, std::nullopt, 0});
      ok = true;
    }
    if (!ok) throw InputError("--local-queries", "could not find free local start/goal pairs");
  }
  return out;
}

}  // namespace sarbench::eval
