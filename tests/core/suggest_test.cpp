#include "sarbench/core/suggest.hpp"

#include <gtest/gtest.h>

namespace sarbench {
namespace {

TEST(Suggest, EditDistance) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3);
  EXPECT_EQ(edit_distance("", "abc"), 3);
  EXPECT_EQ(edit_distance("RRT", "rrt"), 0);  // case-insensitive
}

TEST(Suggest, NearestNamesAndTheirOrder) {
  const std::vector<std::string> commands = {"world", "planners", "plan", "bench", "replay", "report"};
  EXPECT_EQ(nearest_names("plann", commands), (std::vector<std::string>{"plan", "planners"}));
  EXPECT_EQ(nearest_names("bnch", commands), (std::vector<std::string>{"bench"}));
  EXPECT_TRUE(nearest_names("xyz", commands).empty());
  const std::vector<std::string> planners = {"astar", "bidir_astar", "ompl:RRT", "ompl:RRTstar"};
  EXPECT_EQ(nearest_names("rrtstar", planners)[0], "ompl:RRTstar");  // the name after "family:" counts
  EXPECT_EQ(did_you_mean("bidir_astr", planners), " (did you mean bidir_astar?)");
  EXPECT_EQ(did_you_mean("zzzzzzzz", planners), "");
}

}  // namespace
}  // namespace sarbench
