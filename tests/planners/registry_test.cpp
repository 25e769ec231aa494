#include "sarbench/planners/registry.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace sarbench::planners
