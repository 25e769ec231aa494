// verify: stored trajectories re-checked against the world, independently of the optimizer's verification.
#include "sarbench/eval/verify.hpp"

#include <gtest/gtest.h>

#include "report_inputs.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/suite.hpp"

namespace sarbench::eval {
namespace {

nlohmann::json report_with_trajectories(bool save) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "name": "verify", "seed": 3,
    "worlds": [{"name": "forest", "source": "forest:seed=2,pillars=30,hoops=5,size_x=10,size_y=10,start_x=-4,goal_x=4",
                "inflate_m": 0.099, "queries": {"local": 6, "length_m": 4}}],
    "planners": [{"label": "astar+ego", "planner": "astar", "optimizer": "ego"},
                 {"label": "poly+ego", "planner": "bidir_astar", "optimizer": "ego", "init": "polynomial"}]
  })");
  j["save_trajectories"] = save;
  const Suite s = parse_suite(j, "verify");
  return testing::report_of(s, run_sweep(s, {}));
}

TEST(Verify, StoredTrajectoriesAgreeWithTheirRecords) {
  const nlohmann::json r = report_with_trajectories(true);
  const VerifyResult v = verify_report(r, "report");
  ASSERT_GE(v.checks.size(), 10U);  // every run whose optimizer produced a curve (12 runs)
  EXPECT_EQ(v.checks.size() + v.runs_without_trajectory, 12U);
  EXPECT_EQ(v.disagreements, 0U);
  for (const TrajectoryCheck& c : v.checks) {
    EXPECT_GT(c.dense.samples, 100U);
    if (c.recorded_success) {
      EXPECT_TRUE(c.dense.free_inflated && c.dense.free_raw && c.dense.within_limits && c.dense.endpoints_ok)
          << c.run;
      EXPECT_LE(std::max(c.dense.start_offset_m, c.dense.goal_offset_m),
                0.01);  // EGO's polynomial: within millimetres
    }
  }
  EXPECT_THROW(verify_report(report_with_trajectories(false), "report"), InputError);  // none stored
}

// A trajectory moved into an obstacle, or off its start, is caught, whatever the record says.
TEST(Verify, ATamperedTrajectoryDisagrees) {
  nlohmann::json r = report_with_trajectories(true);
  std::size_t i = 0;
  while (!r["runs"][i]["success"].get<bool>()) ++i;
  auto& cps = r["runs"][i]["optimizer"]["trajectory"]["control_points"];
  nlohmann::json moved = r;
  for (auto& p : moved["runs"][i]["optimizer"]["trajectory"]["control_points"]) p[2] = -5.0;  // below the map
  VerifyResult v = verify_report(moved, "report");
  EXPECT_EQ(v.disagreements, 1U);
  nlohmann::json shifted = r;
  for (std::size_t k = 0; k < 3; ++k)
    shifted["runs"][i]["optimizer"]["trajectory"]["control_points"][k][0] = cps[k][0].get<double>() + 0.05;
  v = verify_report(shifted, "report");
  EXPECT_EQ(v.disagreements, 1U);
  bool found = false;
  for (const auto& c : v.checks)
    if (c.run == r["runs"][i]["run"].get<std::size_t>()) found = !c.dense.endpoints_ok;
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace sarbench::eval
