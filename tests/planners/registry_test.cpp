#include "sarbench/planners/registry.hpp"

#include <gtest/gtest.h>

#include <type_traits>

#include "sarbench/core/error.hpp"

namespace sarbench::planners {
namespace {

TEST(Registry, ListsBuiltinsWithCapabilities) {
  const auto& reg = default_registry();
  const auto names = reg.names();
  ASSERT_EQ(names.size(), 4U + 24U);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 4),
            (std::vector<std::string>{"astar", "dijkstra", "bidir_astar", "kino_astar"}));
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
