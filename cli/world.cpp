// sarbench world info | convert | generate | render
#include <spdlog/spdlog.h>

#include "common.hpp"
#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/provenance.hpp"
#include "sarbench/eval/suite.hpp"
#include "sarbench/maps/generators.hpp"
#include "sarbench/maps_io/render.hpp"

namespace sarbench::cli {
namespace {

struct InfoArgs {
  WorldOptions world;
  std::string output;
};
struct ConvertArgs {
  WorldOptions world;
  std::string output;
};
struct GenerateArgs {
  std::string generator;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> params;
  std::string output;
  double memory_budget_mib = 4096;
};
struct RenderArgs {
  WorldOptions world;
  std::optional<double> z;
  std::string output;
  int width = 800;
  bool show_inflation = false;
};

maps::LoadedWorld load(const WorldOptions& o) {
  maps::LoadedWorld w = maps::load_world(o.world, o.load_options());
  log_warnings(w, o.unknown_policy());
  return w;
}

void run_info(const InfoArgs& a) {
  const maps::LoadedWorld w = load(a.world);
  const maps::CollisionMap map(w.grid, a.world.inflation(), a.world.unknown_policy());
  nlohmann::json report = {{"schema_version", 1},
                           {"kind", "world_info"},
                           {"provenance", eval::provenance(process_argv())},
                           {"world", world_json(w, &map, a.world)}};
  report["world"]["peak_rss_bytes"] = eval::peak_rss_bytes();
  write_json(a.output, report);
  if (!a.output.empty()) {
    const maps::GridGeometry& g = w.grid.geometry();
    const maps::VoxelCounts c = w.grid.counts();
    const double n = static_cast<double>(g.num_voxels());
    spdlog::info(
        "{}: {} x {} x {} voxels at {} m, {:.1f} % occupied, {:.1f} % unknown, loaded in {:.2f} s; wrote {}",
        w.report.source, g.size.x(), g.size.y(), g.size.z(), g.resolution, 100.0 * c.occupied / n,
        100.0 * c.unknown / n, w.report.load_seconds, a.output);
  }
}

void run_convert(const ConvertArgs& a) {
  const maps::LoadedWorld w = load(a.world);
  maps::save_world(w.grid, a.output);
  spdlog::info("wrote {} ({} x {} x {} voxels)", a.output, w.grid.geometry().size.x(),
               w.grid.geometry().size.y(), w.grid.geometry().size.z());
}

void run_generate(const GenerateArgs& a) {
  maps::ParamList kv;  // without --seed the generator's own default seed, as in a spec (perlin: 127)
  if (a.seed) kv.emplace_back("seed", std::to_string(*a.seed));
  for (const std::string& p : a.params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos) throw UsageError("--param", "expected key=value, got '" + p + "'");
    kv.emplace_back(p.substr(0, eq), p.substr(eq + 1));
  }
  check_outputs({a.output});
  maps::check_generator_budget(a.generator, a.generator, kv,
                               static_cast<std::size_t>(a.memory_budget_mib * 1024.0 * 1024.0));
  maps::ParamList effective;
  const maps::VoxelGrid grid = maps::generate_named(a.generator, kv, &effective);
  maps::save_world(grid, a.output);
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : effective) params[k] = eval::json_scalar(v);
  const auto c = grid.counts();
  nlohmann::json report = {{"schema_version", 1},
                           {"kind", "world_generate"},
                           {"provenance", eval::provenance(process_argv())},
                           {"output", a.output},
                           {"generator", params},
                           {"voxels", {{"free", c.free}, {"occupied", c.occupied}, {"unknown", c.unknown}}}};
  write_json("-", report);
}

void run_render(const RenderArgs& a) {
  const maps::LoadedWorld w = load(a.world);
  std::optional<maps::CollisionMap> map;
  maps::RenderOptions ro;
  ro.z_m = a.z;
  ro.min_width_px = a.width;
  if (a.world.inflate_m > 0.0) {
    map.emplace(w.grid, a.world.inflation(), a.world.unknown_policy());
    ro.inflated = &*map;
  }
  maps::RenderLayout layout;
  const std::vector<unsigned char> png = maps::render_png(w.grid, ro, &layout);
  write_file_atomic(a.output, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  spdlog::info("wrote {} ({} x {} px, {} px per voxel)", a.output, layout.width, layout.height, layout.scale);
}

}  // namespace

void register_world_commands(CLI::App& app) {
  CLI::App* world = app.add_subcommand("world", "Inspect, convert, generate and render worlds");
  world->require_subcommand(1);

  auto info = std::make_shared<InfoArgs>();
  CLI::App* ci = world->add_subcommand(
      "info", "Describe a world as JSON: geometry, voxel counts, inflation, load time, memory");
  ci->add_option("world", info->world.world,
                 "World file (.bt .ot .pcd .ply .3dmap) or generator spec (forest:seed=1)")
      ->required();
  add_world_options(*ci, info->world, true);
  ci->add_option("-o,--output", info->output, "Write the JSON here (atomically) instead of stdout");
  ci->callback([info] { run_info(*info); });

  auto conv = std::make_shared<ConvertArgs>();
  CLI::App* cc = world->add_subcommand("convert", "Convert a world to .bt, .pcd or .3dmap");
  cc->add_option("input", conv->world.world, "World file or generator spec")->required();
  cc->add_option("output", conv->output, "Output file; the format follows the extension (.bt .pcd .3dmap)")
      ->required();
  add_world_options(*cc, conv->world, false);
  cc->callback([conv] { run_convert(*conv); });

  auto gen = std::make_shared<GenerateArgs>();
  CLI::App* cg =
      world->add_subcommand("generate", "Generate a seeded world (forest, perlin, maze) and write it");
  cg->add_option("generator", gen->generator, "forest | perlin | maze")
      ->required()
      ->check(CLI::IsMember({"forest", "perlin", "maze"}));
  cg->add_option("--seed", gen->seed,
                 "Seed of the generator's RNG (default: the generator's, as in a spec: forest 1, perlin 127, "
                 "maze 1)");
  cg->add_option("--param", gen->params,
                 "Generator parameter key=value (repeatable), e.g. pillars=400, resolution=0.1; "
                 "see README 'Generators' for every key and default");
  cg->add_option("-o,--output", gen->output, "Output world file (.bt .pcd .3dmap)")->required();
  cg->add_option("--memory-budget", gen->memory_budget_mib, "Refuse a world needing more than this, MiB")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cg->callback([gen] { run_generate(*gen); });

  auto ren = std::make_shared<RenderArgs>();
  CLI::App* cr =
      world->add_subcommand("render", "Render a horizontal slice (--z) or a top-down max projection as PNG");
  cr->add_option("world", ren->world.world, "World file or generator spec")->required();
  cr->add_option("--z", ren->z, "Slice height in metres (default: top-down max projection)");
  cr->add_option("--width", ren->width, "Minimum image width in pixels")->capture_default_str();
  add_world_options(*cr, ren->world, true);
  cr->add_option("-o,--output", ren->output, "PNG file")->required();
  cr->callback([ren] { run_render(*ren); });
}

}  // namespace sarbench::cli
