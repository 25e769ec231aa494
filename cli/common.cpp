#include "common.hpp"

#include <spdlog/spdlog.h>

#include <iostream>
#include <sstream>

#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/provenance.hpp"
#include "sarbench/eval/suite.hpp"

namespace sarbench::cli {
namespace {
std::vector<std::string> g_argv;
}

const std::vector<std::string>& process_argv() {
  return g_argv;
}
void set_process_argv(int argc, char** argv) {
  g_argv.assign(argv, argv + argc);
}

void write_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text;
    std::cout.flush();
    return;
  }
  write_file_atomic(path, text);
}

void check_outputs(const std::vector<std::string>& files, const std::vector<std::string>& folders) {
  for (const std::string& f : files)
    if (!f.empty()) check_output_path(f);
  for (const std::string& d : folders)
    if (!d.empty()) check_output_folder(d);
}

void write_json(const std::string& path, const nlohmann::json& report) {
  write_output(path, eval::dump_report(report));
}

void emit_report(const std::string& path, const nlohmann::json& report, const std::string& summary) {
  if (path.empty() || path == "-") {
    std::cerr << summary;
    write_json("-", report);
  } else {
    write_json(path, report);
    std::cout << summary;
  }
}

eval::WorldSpec WorldOptions::spec() const {
  eval::WorldSpec w;
  w.source = world;
  w.resolution_m = resolution_m;
  w.margin_m = margin_m;
  w.inflate_m = inflate_m;
  w.kernel = kernel;
  w.unknown = unknown;
  w.memory_budget_mib = memory_budget_mib;
  return w;
}

maps::LoadOptions WorldOptions::load_options() const {
  return spec().load_options();
}
maps::InflationOptions WorldOptions::inflation() const {
  return spec().inflation();
}
maps::UnknownPolicy WorldOptions::unknown_policy() const {
  return spec().unknown_policy();
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

eval::QuerySpec QueryOptions::spec(const std::string& command) const {
  eval::QuerySpec q;
  if (!file.empty()) {
    q.kind = eval::QuerySpec::Kind::kFile;
    q.file = file;
    q.map_id = map_id;
  } else if (local > 0) {
    q.kind = eval::QuerySpec::Kind::kLocal;
    q.count = local;
    q.length_m = length_m;
    q.height_m = height_m;
  } else if (random > 0) {
    q.kind = eval::QuerySpec::Kind::kRandom;
    q.count = random;
    q.min_distance_m = min_distance_m;
    q.max_distance_m = max_distance_m;
  } else {
    throw UsageError(command, "give --queries FILE, --random-queries N or --local-queries N with --world");
  }
  q.stride = stride;
  q.sample = sample;
  q.max = max;
  return q;
}

void add_query_options(CLI::App& cmd, QueryOptions& q, const std::string& group) {
  std::vector<CLI::Option*> added = {
      cmd.add_option("--queries", q.file,
                     "Query file: MovingAI .3dscen (voxel coordinates, optimal costs) or CSV in metres"),
      cmd.add_option("--map-id", q.map_id, "forest_gen CSV: keep only the rows of this map_id (-1: all)")
          ->capture_default_str(),
      cmd.add_option("--random-queries", q.random, "Generate N random queries between free voxels"),
      cmd.add_option("--min-distance", q.min_distance_m,
                     "Random queries: minimum start-goal distance, metres")
          ->capture_default_str(),
      cmd.add_option("--max-distance", q.max_distance_m,
                     "Random queries: maximum start-goal distance, metres"),
      cmd.add_option("--local-queries", q.local,
                     "Generate N local queries (EGO replanning): free start, goal --query-length away"),
      cmd.add_option("--query-length", q.length_m, "Local queries: start-goal distance, metres")
          ->capture_default_str(),
      cmd.add_option("--query-height", q.height_m, "Local queries: height, metres")->capture_default_str(),
      cmd.add_option("--max-queries", q.max, "Use at most this many queries (-1: all)")
          ->capture_default_str(),
      cmd.add_option("--query-stride", q.stride, "Use every k-th query")
          ->capture_default_str()
          ->check(CLI::PositiveNumber),
      cmd.add_option("--query-sample", q.sample,
                     "Use a uniform sample of N of the (strided) queries, in file order, drawn with --seed")
          ->check(CLI::NonNegativeNumber)};
  if (!group.empty())
    for (CLI::Option* o : added) o->group(group);
}

void add_world_options(CLI::App& cmd, WorldOptions& o, bool planning) {
  cmd.add_option("--resolution", o.resolution_m,
                 "Voxel size in metres (default: the octree's own; 0.1 for point clouds; 1 for MovingAI)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--margin", o.margin_m, "Margin around a point cloud's bounds, metres")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--memory-budget", o.memory_budget_mib, "Refuse grids needing more than this, MiB")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  if (!planning) return;
  cmd.add_option("--inflate", o.inflate_m,
                 "Inflate obstacles by this robot radius, metres; rounded up to whole voxels (reported)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--kernel", o.kernel, "Inflation kernel: cube (EGO) or sphere")->capture_default_str();
  cmd.add_option("--unknown", o.unknown, "Unknown voxels are free or occupied for planning")
      ->capture_default_str();
}

nlohmann::json world_json(const maps::LoadedWorld& w, const maps::CollisionMap* map, const WorldOptions& o) {
  return eval::world_json(w, map, o.inflate_m, o.kernel, o.unknown);
}

maps::Vec3 parse_vec3(const std::string& option, const std::string& text) {
  std::stringstream ss(text);
  maps::Vec3 v;
  char c1 = 0, c2 = 0;
  if (!(ss >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || !(ss >> std::ws).eof() ||
      !v.allFinite())
    throw UsageError(option, "expected x,y,z in metres, got '" + text + "'");
  return v;
}

void log_warnings(const maps::LoadedWorld& w, maps::UnknownPolicy unknown) {
  for (const auto& m : maps::planning_warnings(w, unknown)) spdlog::warn("{}: {}", w.report.source, m);
}

}  // namespace sarbench::cli
