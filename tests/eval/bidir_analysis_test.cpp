#include "sarbench/eval/bidir_analysis.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/pipeline.hpp"

namespace sarbench::eval {
namespace {

WorldSpec small_forest() {
  WorldSpec w;
  w.name = "f";
  w.source = "forest:seed=2,pillars=30,hoops=5,size_x=10,size_y=10";
  w.queries.kind = QuerySpec::Kind::kRandom;
  w.queries.count = 6;
  w.queries.min_distance_m = 5;
  return w;
}

std::int64_t total(const nlohmann::json& report, const std::string& planner) {
  std::int64_t n = 0;
  for (const auto& q : report["queries"])
    if (q["status"] == "computed") n += q["planners"][planner]["expansions"].get<std::int64_t>();
  return n;
}

// What the report records is what ran: the fraction and the connectivity change the searches they name.
TEST(BidirAnalysis, RecordedSettingsReachTheSearches) {
  BidirAnalysisOptions o;
  o.planners = {"mm"};
  const nlohmann::json mm = analyze_bidir(small_forest(), o);
  EXPECT_EQ(mm["options"]["planners"], nlohmann::json({"astar", "mm"}));  // A* is always the reference
  ASSERT_EQ(mm["queries"].size(), 6U);
  for (const auto& q : mm["queries"]) {
    ASSERT_EQ(q["status"], "computed") << q["message"];
    EXPECT_TRUE(q["planners"]["mm"]["optimal"].get<bool>());
    EXPECT_LE(q["vertex_cover"].get<std::int64_t>(), q["planners"]["mm"]["expansions"].get<std::int64_t>());
  }
  o.settings = {"mm.fraction=0.2"};
  const nlohmann::json fmm = analyze_bidir(small_forest(), o);
  EXPECT_EQ(fmm["options"]["settings"], nlohmann::json({"mm.fraction=0.2"}));
  EXPECT_NE(total(mm, "mm"), total(fmm, "mm"));
  EXPECT_EQ(total(mm, "astar"), total(fmm, "astar"));
  o.bound.grid.connectivity = 6;
  const nlohmann::json six = analyze_bidir(small_forest(), o);
  EXPECT_EQ(six["options"]["connectivity"], 6);
  EXPECT_GT(six["queries"][0]["cost"].get<double>(), mm["queries"][0]["cost"].get<double>());
  EXPECT_GT(six["queries"][0]["planners"]["mm"]["cost"].get<double>(),
            mm["queries"][0]["planners"]["mm"]["cost"].get<double>());
}

// The recorded query block is the one that ran: parsed back as a suite's, it gives the same queries; its seed
// draws them.
TEST(BidirAnalysis, RecordedQueriesReplay) {
  BidirAnalysisOptions o;
  o.planners = {"bidir_astar"};
  o.seed = 4;
  const nlohmann::json r = analyze_bidir(small_forest(), o);
  const nlohmann::json& block = r["options"]["queries"];
  EXPECT_EQ(block["random"], 6);
  EXPECT_EQ(block["seed"], 4);
  const Suite s =
      parse_suite({{"worlds", {{{"name", "f"}, {"source", small_forest().source}, {"queries", block}}}},
                   {"planners", {{{"planner", "astar"}}}}},
                  "replay");
  o.seed = 99;  // the block's own seed decides
  const nlohmann::json again = analyze_bidir(s.worlds[0], o);
  ASSERT_EQ(again["queries"].size(), r["queries"].size());
  for (std::size_t i = 0; i < r["queries"].size(); ++i) {
    EXPECT_EQ(again["queries"][i]["start"], r["queries"][i]["start"]);
    EXPECT_EQ(again["queries"][i]["planners"], r["queries"][i]["planners"]);
  }
  const nlohmann::json other = analyze_bidir(small_forest(), o);
  EXPECT_NE(other["queries"][0]["start"], r["queries"][0]["start"]);
}

TEST(BidirAnalysis, RefusesSearchesWithoutTheBoundsGuarantees) {
  BidirAnalysisOptions o;
  o.planners = {"kino_astar"};
  EXPECT_THROW(analyze_bidir(small_forest(), o), UsageError);
  o.planners = {"astar"};
  o.settings = {"astar.weight=2"};  // weighted A* is not optimal: its settings would be refused per run
  EXPECT_THROW(analyze_bidir(small_forest(), o), UsageError);
}

// With segments_of, the queries are the optimizer's own segment searches: as many as its stats count, with
// the endpoints it used (so the same search expands the same nodes again), and its settings reach them.
TEST(BidirAnalysis, SegmentSearchesAreTheOptimizersOwn) {
  WorldSpec w;
  w.name = "f";
  w.source = "forest:seed=1,pillars=60,hoops=20,size_x=12,size_y=12";
  w.inflate_m = 0.099;
  w.queries.kind = QuerySpec::Kind::kLocal;
  w.queries.count = 12;
  BidirAnalysisOptions o;
  o.planners = {"bidir_astar"};
  o.jobs = 2;
  PlannerConfig c;
  c.name = c.label = "bidir_astar";
  c.optimizer = OptimizerKind::kEgo;
  c.init = EgoInit::kPolynomial;
  o.segments_of = c;
  const nlohmann::json r = analyze_bidir(w, o);
  ASSERT_EQ(r["replans"].size(), 12U);
  EXPECT_EQ(r["options"]["segments_of"]["optimizer"]["init"], "polynomial");
  // The replans themselves, run here apart: their stats count the searches recorded.
  const LoadedSuiteWorld lw = load_suite_world(w);
  const std::vector<Query> queries = make_queries(w, *lw.map, o.seed);
  std::size_t searches = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    auto ego = make_ego(c);
    planners::PlanningProblem p{lw.map.get(), queries[i].start, queries[i].goal};
    const PipelineResult pr = run_pipeline(nullptr, *ego, p, lw.world.grid.occupied_bits(),
                                           planners::Termination::after_seconds(60));
    EXPECT_EQ(r["replans"][i]["segment_searches"], pr.ego.stats.segment_searches) << "query " << i;
    EXPECT_EQ(r["replans"][i]["success"], pr.success);
    searches += static_cast<std::size_t>(pr.ego.stats.segment_searches);
  }
  ASSERT_GT(searches, 12U);
  ASSERT_EQ(r["queries"].size(), searches);  // every one resolved its endpoints here
  for (const auto& q : r["queries"]) {
    ASSERT_EQ(q["status"], "computed") << q["message"];
    EXPECT_EQ(q["origin"]["search"], "bidir_astar");
    if (q["origin"]["status"] == "solved") {
      EXPECT_EQ(q["planners"]["bidir_astar"]["expansions"], q["origin"]["expansions"]);
    }
  }
  // The optimizer's settings reach the replans: another segment search, other searches recorded.
  o.segments_of->ego_settings = {"ego.ctrl_pt_dist=0.3"};
  const nlohmann::json coarse = analyze_bidir(w, o);
  EXPECT_EQ(coarse["options"]["segments_of"]["optimizer"]["params"]["ctrl_pt_dist"], "0.3");
  EXPECT_NE(coarse["queries"].size(), r["queries"].size());
  o.jobs = 1;
  o.segments_of->ego_settings.clear();
  EXPECT_EQ(analyze_bidir(w, o)["queries"], r["queries"]);  // whatever the thread count
  o.segments_of->optimizer = OptimizerKind::kNone;
  EXPECT_THROW(analyze_bidir(w, o), UsageError);
}

}  // namespace
}  // namespace sarbench::eval
