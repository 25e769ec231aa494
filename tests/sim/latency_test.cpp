// The latency model: work profiles, their checks and fits, and the latency of one replan.
#include "sarbench/sim/latency.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/error.hpp"

namespace sarbench::sim {
namespace {

TEST(Latency, WorkProfilesAreCheckedFieldByField) {
  EXPECT_NO_THROW(check_work_profile(default_work_profile(), "p.json"));
  const auto error_of = [](const nlohmann::json& p) -> std::string {
    try {
      check_work_profile(p, "p.json");
    } catch (const InputError& e) {
      return e.where();
    }
    return "no error";
  };
  // `{}` once ended in nlohmann's type_error ("internal") when the first plan was costed.
  EXPECT_EQ(error_of(nlohmann::json::object()), "p.json: front_end");
  EXPECT_EQ(error_of(nlohmann::json::array()), "p.json: (root)");
  nlohmann::json p = default_work_profile();
  p["front_end"].erase("default");
  EXPECT_EQ(error_of(p), "p.json: front_end.default");
  p = default_work_profile();
  p["front_end"]["astar"]["per_expansion_s"] = "fast";
  EXPECT_EQ(error_of(p), "p.json: front_end.astar.per_expansion_s");
  p = default_work_profile();
  p["optimizer"]["fixed_s"] = -1;
  EXPECT_EQ(error_of(p), "p.json: optimizer.fixed_s");
  p = default_work_profile();
  p["optimizer"].erase("per_evaluation_s");
  EXPECT_EQ(error_of(p), "p.json: optimizer.per_evaluation_s");
}

TEST(Latency, WorkIsCountedWithTheFrontEndsOwnCoefficients) {
  LatencyModel m;  // work, the shipped profile
  PlanWork w;
  w.front_end_ran = true;
  w.front_end = "astar";
  w.expansions = 1000;
  w.optimizer_ran = true;
  w.evaluations = 200;
  w.segment_expansions = 50;
  w.wall_s = 7.0;  // not read in work mode
  const nlohmann::json p = default_work_profile();
  const double optimizer = p["optimizer"]["fixed_s"].get<double>() +
                           200 * p["optimizer"]["per_evaluation_s"].get<double>() +
                           50 * p["optimizer"]["per_segment_expansion_s"].get<double>();
  const auto front = [&](const char* name) {
    return p["front_end"][name]["fixed_s"].get<double>() +
           1000 * p["front_end"][name]["per_expansion_s"].get<double>();
  };
  EXPECT_NEAR(modelled_latency(m, w), front("astar") + optimizer, 1e-15);
  w.front_end = "ompl:RRTConnect";  // not in the profile: its default entry
  EXPECT_NEAR(modelled_latency(m, w), front("default") + optimizer, 1e-15);
  w.optimizer_ran = false;  // the front end failed: only its search is paid for
  EXPECT_NEAR(modelled_latency(m, w), front("default"), 1e-15);
  w.front_end_ran = false;  // EGO's polynomial initialisation
  w.optimizer_ran = true;
  EXPECT_NEAR(modelled_latency(m, w), optimizer, 1e-15);
  m.profile = p;
  m.profile["optimizer"]["fixed_s"] = 1.0;  // a given profile is the one used
  EXPECT_NEAR(modelled_latency(m, w), optimizer - p["optimizer"]["fixed_s"].get<double>() + 1.0, 1e-12);
}

TEST(Latency, WallBudgetAndZeroModes) {
  PlanWork w;
  w.wall_s = 0.02;
  w.expansions = 10000;
  LatencyModel m;
  m.mode = LatencyMode::kWall;
  m.wall_factor = 3.0;
  EXPECT_DOUBLE_EQ(modelled_latency(m, w), 0.06);
  m.mode = LatencyMode::kBudget;
  m.budget_s = 0.25;
  EXPECT_DOUBLE_EQ(modelled_latency(m, w), 0.25);
  m.mode = LatencyMode::kZero;
  EXPECT_EQ(modelled_latency(m, w), 0.0);
}

// calibrate recovers the coefficients of runs that follow the model exactly.
TEST(Latency, CalibrationRecoversExactCoefficients) {
  nlohmann::json report = {{"runs", nlohmann::json::array()}};
  for (int k = 1; k <= 6; ++k) {
    const double e = 1000.0 * k, ev = 100.0 * k + 7 * (k % 3), seg = 40.0 * (k % 4);
    report["runs"].push_back({{"planner", "astar"},
                              {"success", true},
                              {"metrics",
                               {{"expansions", e},
                                {"front_end_time_s", 2e-3 + 1e-6 * e},
                                {"evaluations", ev},
                                {"segment_expansions", seg},
                                {"optimizer_time_s", 5e-4 + 3e-6 * ev + 2e-7 * seg}}}});
  }
  report["runs"].push_back({{"planner", "astar"}, {"success", false}, {"metrics", nlohmann::json::object()}});
  const nlohmann::json p = calibrate_work_profile(report, "r.json");
  EXPECT_NO_THROW(check_work_profile(p, "fit"));
  EXPECT_NEAR(p["front_end"]["astar"]["fixed_s"].get<double>(), 2e-3, 1e-12);
  EXPECT_NEAR(p["front_end"]["astar"]["per_expansion_s"].get<double>(), 1e-6, 1e-15);
  EXPECT_EQ(p["front_end"]["astar"]["runs"], 6);
  EXPECT_NEAR(p["optimizer"]["fixed_s"].get<double>(), 5e-4, 1e-10);
  EXPECT_NEAR(p["optimizer"]["per_evaluation_s"].get<double>(), 3e-6, 1e-12);
  EXPECT_NEAR(p["optimizer"]["per_segment_expansion_s"].get<double>(), 2e-7, 1e-12);
  EXPECT_THROW(calibrate_work_profile(nlohmann::json::object(), "r.json"), InputError);
}

}  // namespace
}  // namespace sarbench::sim
