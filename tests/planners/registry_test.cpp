#include "sarbench/planners/registry.hpp"

#include <gtest/gtest.h>

#include <type_traits>

#include "sarbench/core/error.hpp"
#include "sarbench/planners/grid_search.hpp"
#include "sarbench/planners/trajopt/ego_optimizer.hpp"
#include "tests/planners/renamed_astar.hpp"

namespace sarbench::planners {
namespace {

TEST(Registry, ListsBuiltinsWithCapabilities) {
  const auto& reg = default_registry();
  const auto names = reg.names();
  ASSERT_EQ(names.size(), 7U + 24U);
  EXPECT_EQ(
      std::vector<std::string>(names.begin(), names.begin() + 7),
      (std::vector<std::string>{"astar", "dijkstra", "bidir_astar", "mm", "nbs", "dibbs", "kino_astar"}));
  EXPECT_TRUE(reg.spec("mm").bidirectional && reg.spec("mm").optimal && reg.spec("mm").grid);
  EXPECT_TRUE(reg.has("ompl:BITstar"));
  EXPECT_TRUE(reg.create("ompl:RRTstar")->spec().sampling);
  EXPECT_TRUE(reg.create("bidir_astar")->spec().bidirectional);
  EXPECT_TRUE(reg.create("kino_astar")->spec().kinodynamic);
  EXPECT_TRUE(reg.create("dijkstra")->spec().optimal);
  EXPECT_THROW(reg.create("rrt"), UsageError);
}

TEST(Registry, SettingsByNameAndErrors) {
  auto p = default_registry().create("astar");
  EXPECT_TRUE(apply_setting(*p, "astar.weight=1.5"));
  EXPECT_EQ(p->params().values().at("weight"), "1.5");
  EXPECT_FALSE(apply_setting(*p, "dijkstra.connectivity=6"));
  EXPECT_THROW(apply_setting(*p, "astar.bogus=1"), UsageError);
  EXPECT_THROW(apply_setting(*p, "astar.weight=abc"), UsageError);
  EXPECT_THROW(apply_setting(*p, "astar.weight=0.5"), UsageError);  // below the range
  EXPECT_THROW(apply_setting(*p, "astar.tie_break=random"), UsageError);
  EXPECT_THROW(apply_setting(*p, "weight=2"), UsageError);
}

// Every parameter of every planner says what it means: OMPL's too (they were listed as "OMPL parameter of
// RRT" with no meaning or unit).
TEST(Registry, EveryParameterHasAMeaning) {
  const auto& reg = default_registry();
  int ompl_params = 0;
  for (const std::string& name : reg.names()) {
    const auto p = reg.create(name);
    for (const auto& info : p->params().all()) {
      EXPECT_GT(info.doc.size(), 20U) << name << "." << info.name;
      EXPECT_EQ(info.doc.find("see OMPL's documentation"), std::string::npos) << name << "." << info.name;
      EXPECT_EQ(info.doc.find("OMPL parameter of"), std::string::npos) << name << "." << info.name;
      if (name.rfind("ompl:", 0) == 0) ++ompl_params;
    }
  }
  EXPECT_GT(ompl_params, 100);
}

// A copy of a planner would share the ParamSet's setters with the original (they point into it): copies
// are refused at compile time, for planners and for the ParamSet itself.
static_assert(!std::is_copy_constructible_v<Planner> && !std::is_copy_assignable_v<Planner>);
static_assert(!std::is_copy_constructible_v<ParamSet> && !std::is_move_constructible_v<ParamSet>);

// A bad OMPL parameter value is refused when it is set (a usage error), not when the run plans.
TEST(Registry, OmplParameterValuesAreCheckedWhenSet) {
  auto p = default_registry().create("ompl:RRT");
  EXPECT_TRUE(apply_setting(*p, "ompl:RRT.range=0.5"));
  EXPECT_EQ(p->params().values().at("range"), "0.5");
  EXPECT_THROW(apply_setting(*p, "ompl:RRT.range=abc"), UsageError);
  EXPECT_EQ(p->params().values().at("range"), "0.5");  // unchanged by the refused value
}

// SST's radii are recorded as what runs: "auto" (5 and 2 voxels), not OMPL's 5 m and 3 m.
TEST(Registry, SstRecordsTheRadiiItRuns) {
  auto p = default_registry().create("ompl:SST");
  EXPECT_EQ(p->params().values().at("selection_radius"), "auto");
  EXPECT_EQ(p->params().values().at("pruning_radius"), "auto");
  EXPECT_TRUE(apply_setting(*p, "ompl:SST.pruning_radius=0.2"));
  EXPECT_TRUE(apply_setting(*p, "ompl:SST.pruning_radius=auto"));
}

}  // namespace
}  // namespace sarbench::planners

namespace sarbench::planners {
namespace {

using testing::RenamedAStar;

TEST(Registry, EmbeddingProgramsRegisterTheirOwnPlanners) {
  int calls = 0;
  PlannerRegistry reg = builtin_registry();
  reg.add("counting_grid", [&calls] { return std::make_unique<RenamedAStar>("counting_grid", &calls); });
  EXPECT_TRUE(reg.has("counting_grid"));
  EXPECT_FALSE(default_registry().has("counting_grid"));
  EXPECT_EQ(reg.segment_searches(), (std::vector<std::string>{"astar", "dijkstra", "bidir_astar", "mm", "nbs",
                                                              "dibbs", "counting_grid"}));
  EXPECT_TRUE(reg.spec("counting_grid").grid);
  EXPECT_FALSE(reg.spec("kino_astar").grid);
  EXPECT_THROW(reg.add("astar", [] { return std::make_unique<AStarPlanner>(true); }), UsageError);  // taken
  EXPECT_THROW(reg.add("renamed", [] { return std::make_unique<AStarPlanner>(true); }),
               UsageError);  // its name

  // The EGO optimizer takes its segment searches from its registry, by capability: an optimal grid search.
  trajopt::EgoOptimizer ego(reg);
  ego.params().set("segment_search", "counting_grid", "test");
  trajopt::EgoOptimizer builtin;
  EXPECT_THROW(builtin.params().set("segment_search", "counting_grid", "test"), UsageError);
  EXPECT_THROW(ego.params().set("segment_search", "kino_astar", "test"), UsageError);
  std::string why;
  EXPECT_TRUE(ego.options().validate(&why, reg)) << why;
  EXPECT_FALSE(ego.options().validate(&why));  // not in the default registry
  // A wall across the line: the optimizer resolves colliding segments with the registered search.
  maps::GridGeometry g;
  g.origin = Vec3(-1, -4, 0);
  g.resolution = 0.1;
  g.size = Index3(100, 80, 30);
  maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  for (int y = 28; y < 44; ++y)
    for (int z = 0; z < 30; ++z)
      for (int x = 49; x < 51; ++x) grid.set_state(Index3(x, y, z), maps::VoxelState::kOccupied);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  trajopt::EgoProblem prob;
  prob.map = &map;
  prob.start = Vec3(0, 0, 1.5);
  prob.goal = Vec3(7.5, 0, 1.5);
  const trajopt::EgoResult r = ego.optimize(prob, Termination::after_seconds(10));
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.stats.segment_searches, 0);
  EXPECT_EQ(calls, r.stats.segment_searches);
}

}  // namespace
}  // namespace sarbench::planners
