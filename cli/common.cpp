#include "common.hpp"

#include <spdlog/spdlog.h>

#include <iostream>
#include <sstream>

#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/provenance.hpp"

namespace sarbench::cli {
namespace {
std::vector<std::string> g_argv;
}

const std::vector<std::string>& process_argv() { return g_argv; }
void set_process_argv(int argc, char** argv) { g_argv.assign(argv, argv + argc); }

nlohmann::json json_scalar(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  return j.is_number() ? j : nlohmann::json(text);
}

void write_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text;
    std::cout.flush();
    return;
  }
  write_file_atomic(path, text);
}

void write_json(const std::string& path, const nlohmann::json& report) { write_output(path, eval::dump_report(report)); }

maps::LoadOptions WorldOptions::load_options() const {
  maps::LoadOptions l;
  l.resolution_m = resolution_m;
  l.pcd_margin_m = margin_m;
  l.memory_budget_bytes = static_cast<std::size_t>(memory_budget_mib * 1024.0 * 1024.0);
  return l;
}

maps::InflationOptions WorldOptions::inflation() const {
  maps::InflationOptions i;
  i.radius_m = inflate_m;
  const auto k = maps::inflation_kernel_from_string(kernel);
  if (!k) throw UsageError("--kernel", "expected cube or sphere, got '" + kernel + "'");
  i.kernel = *k;
  return i;
}

maps::UnknownPolicy WorldOptions::unknown_policy() const {
  const auto p = maps::unknown_policy_from_string(unknown);
  if (!p) throw UsageError("--unknown", "expected free or occupied, got '" + unknown + "'");
  return *p;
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
  cmd.add_option("--unknown", o.unknown, "Unknown voxels are free or occupied for planning")->capture_default_str();
}

nlohmann::json world_json(const maps::LoadedWorld& w, const maps::CollisionMap* map, const WorldOptions& o) {
  const maps::GridGeometry& g = w.grid.geometry();
  const maps::VoxelCounts c = w.grid.counts();
  const maps::Vec3 ext = g.extent();
  nlohmann::json j = {
      {"source", w.report.source},
      {"format", maps::to_string(w.report.format)},
      {"resolution_m", g.resolution},
      {"origin_m", {g.origin.x(), g.origin.y(), g.origin.z()}},
      {"size_voxels", {g.size.x(), g.size.y(), g.size.z()}},
      {"size_m", {ext.x(), ext.y(), ext.z()}},
      {"voxels", {{"total", g.num_voxels()}, {"free", c.free}, {"occupied", c.occupied}, {"unknown", c.unknown}}},
      {"unknown_policy", o.unknown},
      {"load_seconds", w.report.load_seconds},
      {"memory_bytes", {{"grid", w.grid.memory_bytes()}, {"collision_map", map ? map->memory_bytes() : 0}}},
      {"warnings", w.report.warnings},
  };
  if (map) {
    j["inflation"] = {{"requested_m", o.inflate_m},
                      {"kernel", o.kernel},
                      {"voxels", map->inflation_voxels()},
                      {"effective_m", map->effective_inflation_m()},
                      {"blocked_voxels", map->blocked_count()}};
  }
  if (!w.report.parameters.empty()) {
    nlohmann::json p = nlohmann::json::object();
    for (const auto& [k, v] : w.report.parameters) p[k] = json_scalar(v);
    j["generator"] = p;
  }
  if (w.report.format == maps::WorldFormat::kPcd || w.report.format == maps::WorldFormat::kPly)
    j["points"] = {{"read", w.report.points_read}, {"dropped_nonfinite", w.report.points_dropped_nonfinite}};
  if (w.report.format == maps::WorldFormat::kOctomapBinary || w.report.format == maps::WorldFormat::kOctomapFull)
    j["tree"] = {{"resolution_m", w.report.tree_resolution_m},
                 {"nodes", w.report.tree_nodes},
                 {"leaves", w.report.tree_leaves}};
  return j;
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

void log_warnings(const maps::LoadReport& r) {
  for (const auto& w : r.warnings) spdlog::warn("{}: {}", r.source, w);
}

}  // namespace sarbench::cli
