#include "sarbench/eval/suite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "sarbench/core/error.hpp"

namespace sarbench::eval {
namespace {

nlohmann::json minimal() {
  return nlohmann::json::parse(R"({
    "worlds": [{"name": "m", "source": "maze:cells_z=1", "queries": {"random": 3, "min_distance_m": 1}}],
    "planners": [{"planner": "astar"}, {"label": "b", "planner": "bidir_astar", "params": {"alternation": "lower_f"}}]
  })");
}

std::string error_of(const nlohmann::json& j) {
  try {
    parse_suite(j, "s.json");
  } catch (const InputError& e) {
    return e.where() + ": " + e.what();
  }
  return "";
}

TEST(Suite, ParsesWithDefaults) {
  const Suite s = parse_suite(minimal(), "s.json");
  ASSERT_EQ(s.worlds.size(), 1U);
  EXPECT_EQ(s.worlds[0].queries.kind, QuerySpec::Kind::kRandom);
  EXPECT_EQ(s.worlds[0].queries.count, 3);
  ASSERT_EQ(s.configs.size(), 2U);
  EXPECT_EQ(s.configs[0].label, "astar");
  EXPECT_EQ(s.configs[1].settings, std::vector<std::string>{"bidir_astar.alternation=lower_f"});
  EXPECT_EQ(s.seed, 1U);
  EXPECT_EQ(s.trials, 1);
  const nlohmann::json j = suite_json(s);
  EXPECT_EQ(j["planners"][1]["params"]["alternation"], "lower_f");
  EXPECT_EQ(j["worlds"][0]["queries"]["seed"], 1);
}

TEST(Suite, ErrorsNameTheField) {
  auto j = minimal();
  j["planners"][0]["optimzer"] = "ego";
  EXPECT_EQ(error_of(j), "s.json.planners[0].optimzer: unknown key");
  j = minimal();
  j["trials"] = "two";
  EXPECT_EQ(error_of(j), "s.json.trials: expected an integer");
  j = minimal();
  j["planners"][1]["label"] = "astar";
  EXPECT_EQ(error_of(j), "s.json.planners[1].label: duplicate label 'astar'");
  j = minimal();
  j["planners"][0]["planner"] = "rrt";
  EXPECT_NE(error_of(j).find("s.json.planners[0]: rrt: unknown planner"), std::string::npos) << error_of(j);
  j = minimal();
  j["planners"][0]["params"] = {{"bogus", 1}};
  EXPECT_NE(error_of(j).find("unknown parameter 'bogus'"), std::string::npos) << error_of(j);
  j = minimal();
  j["worlds"][0]["queries"] = {{"random", 3}, {"local", 3}};
  EXPECT_EQ(error_of(j), "s.json.worlds[0].queries: expected exactly one of file, random or local");
  j = minimal();
  j["worlds"][0].erase("queries");
  EXPECT_EQ(error_of(j), "s.json.worlds[0].queries: expected the world's queries (or suite-level queries)");
  j = minimal();
  j["ratios"] = {{{"numerator", "b"}, {"denominator", "zzz"}}};
  EXPECT_EQ(error_of(j), "s.json.ratios[0].denominator: names no planner label: 'zzz'");
  j = minimal();
  j["planners"][0]["ego"] = {{"max_vel", 3}};
  EXPECT_NE(error_of(j).find("need optimizer ego"), std::string::npos) << error_of(j);
}

// The suite's mission block takes every mission option (the form mission reports record), records all of
// them, and replays from what it records; the options each run sets are refused.
TEST(Suite, MissionBlockTakesEveryOptionAndRecordsThem) {
  auto j = minimal();
  j["mission"] = {{"sensor", {{"preset", "d435i"}, {"max_range_m", 4.0}}},
                  {"step_us", 5000},
                  {"target_speed_fraction", 0.5},
                  {"pd", {{"kp", 4.0}}},
                  {"latency", {{"mode", "budget"}, {"budget_s", 0.2}}}};
  const Suite s = parse_suite(j, "s.json");
  EXPECT_EQ(s.mission.sensor.max_range_m, 4.0);
  EXPECT_EQ(s.mission.step_us, 5000);
  EXPECT_EQ(s.mission.target_speed_fraction, 0.5);
  EXPECT_EQ(s.mission.pd_kp, 4.0);
  EXPECT_EQ(s.mission.latency.budget_s, 0.2);
  nlohmann::json recorded = sim::to_json(s.mission);
  for (const char* k : {"seed", "inflate_m", "trace"}) recorded.erase(k);
  EXPECT_EQ(suite_json(s)["mission"], recorded);
  const Suite again = parse_suite(suite_input_json(s), "input");
  EXPECT_EQ(suite_json(again)["mission"], recorded);
  EXPECT_EQ(suite_fingerprint(again), suite_fingerprint(s));
  for (const char* k : {"seed", "inflate_m", "trace"}) {
    j = minimal();
    j["mission"] = {{k, 1}};
    EXPECT_NE(error_of(j).find(std::string("s.json.mission.") + k + ": set per run"), std::string::npos)
        << error_of(j);
  }
  j = minimal();
  j["mission"] = {{"sensor", {{"ray_step_deg", 0}}}};
  EXPECT_EQ(error_of(j), "s.json.mission.sensor.ray_step_deg: expected a value in [0.001, 90], got 0");
}

TEST(Suite, FilesAllowCommentsAndResolvePathsAgainstTheirDirectory) {
  const auto dir = std::filesystem::temp_directory_path() / "sarbench_suite_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "s.json";
  std::ofstream(path) << "// a comment\n{\"worlds\": [{\"source\": \"w.bt\", /* inline */ \"queries\": "
                         "{\"file\": \"q.csv\"}}],\n"
                         "\"planners\": [{\"planner\": \"astar\"}]}\n";
  const Suite s = load_suite_file(path.string());
  EXPECT_EQ(s.worlds[0].source, (dir / "w.bt").string());
  EXPECT_EQ(s.worlds[0].queries.file, (dir / "q.csv").string());
  EXPECT_EQ(s.worlds[0].name, "w.bt");
  std::ofstream(path) << "{\n\"worlds\": [\n}\n";
  try {
    load_suite_file(path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path.string() + ":3");
  }
  // A number beyond double is an input error too (nlohmann throws out_of_range, not parse_error).
  std::ofstream(path) << "{\"seed\": 1e999, \"worlds\": []}\n";
  try {
    load_suite_file(path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path.string());
    EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Suite, BuiltinTable2ParsesAndFingerprintsAreStable) {
  const Suite t = builtin_suite("table2");
  EXPECT_EQ(t.name, "table2");
  std::vector<std::string> planners;
  for (const auto& c : t.configs) {
    planners.push_back(c.name);
    EXPECT_TRUE(c.ego());
  }
  EXPECT_NE(std::find(planners.begin(), planners.end(), "bidir_astar"), planners.end());
  EXPECT_NE(std::find(planners.begin(), planners.end(), "kino_astar"), planners.end());
  EXPECT_NE(std::find(planners.begin(), planners.end(), "dijkstra"), planners.end());
  EXPECT_EQ(suite_fingerprint(t), suite_fingerprint(builtin_suite("table2")));
  Suite u = t;
  u.seed = 2;
  EXPECT_NE(suite_fingerprint(t), suite_fingerprint(u));
  EXPECT_THROW(builtin_suite("nope"), UsageError);
}

TEST(Suite, SelectingConfigurationsKeepsTheirWorldsAndRatios) {
  const Suite t = builtin_suite("table2");
  const Suite s = select_configs(t, {"astar mission", "bidir_astar mission"}, "--configs");
  ASSERT_EQ(s.configs.size(), 2U);
  EXPECT_EQ(s.configs[0].label, "bidir_astar mission");  // suite order, not the list's
  EXPECT_EQ(s.configs[1].label, "astar mission");
  ASSERT_EQ(s.worlds.size(), 2U);  // the two single-plan worlds run none of them
  EXPECT_EQ(s.worlds[0].name, "forest-3m-missions");
  EXPECT_EQ(s.worlds[0].planners, (std::vector<std::string>{"bidir_astar mission", "astar mission"}));
  ASSERT_EQ(s.ratios.size(), 2U);
  EXPECT_EQ(s.ratios[0].metric, "mission_duration_s");
  EXPECT_NE(suite_fingerprint(s), suite_fingerprint(t));
  // A world without its own list runs every kept configuration.
  const Suite m = select_configs(parse_suite(minimal(), "s.json"), {"b"}, "--configs");
  ASSERT_EQ(m.worlds.size(), 1U);
  ASSERT_EQ(m.configs.size(), 1U);
  EXPECT_EQ(m.configs_of(0), std::vector<int>{0});
  try {
    select_configs(t, {"astar", "nope"}, "--configs");
    ADD_FAILURE() << "an unknown label was accepted";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.where(), "--configs");
    EXPECT_NE(std::string(e.what()).find("'nope' is not a configuration of suite 'table2'"),
              std::string::npos);
  }
  EXPECT_THROW(select_configs(t, {}, "--configs"), UsageError);
}

TEST(Suite, QueryCountsAreKnownBeforeLoading) {
  Suite s = parse_suite(minimal(), "s.json");
  s.worlds[0].queries.count = 10;
  s.worlds[0].queries.stride = 3;
  EXPECT_EQ(count_queries(s.worlds[0]), 4U);
  s.worlds[0].queries.max = 2;
  EXPECT_EQ(count_queries(s.worlds[0]), 2U);
  const LoadedSuiteWorld w = load_suite_world(s.worlds[0]);
  EXPECT_EQ(make_queries(s.worlds[0], *w.map, s.seed).size(), 2U);
  EXPECT_EQ(w.info["name"], "m");
}

TEST(Suite, QuerySampleIsASeededSubsetInOrderAndReplays) {
  const std::filesystem::path csv = std::filesystem::temp_directory_path() / "sarbench_sample_queries.csv";
  {
    std::ofstream out(csv);
    out << "sx,sy,sz,gx,gy,gz\n";
    for (int i = 0; i < 40; ++i) out << i * 0.1 << ",0,0," << i * 0.1 << ",1,0\n";
  }
  Suite s = parse_suite(minimal(), "s.json");
  WorldSpec& spec = s.worlds[0];
  spec.queries.kind = QuerySpec::Kind::kFile;
  spec.queries.file = csv.string();
  spec.queries.stride = 2;  // lines 2, 4, ..., 40: 20 queries
  spec.queries.sample = 8;
  EXPECT_EQ(count_queries(spec), 8U);
  const LoadedSuiteWorld w = load_suite_world(spec);
  const auto lines = [&](const WorldSpec& ws, std::uint64_t suite_seed) {
    std::vector<int> at;
    for (const Query& q : make_queries(ws, *w.map, suite_seed)) at.push_back(q.source_line);
    return at;
  };
  const std::vector<int> a = lines(spec, 1);
  ASSERT_EQ(a.size(), 8U);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end());  // no query twice
  for (const int line : a) EXPECT_EQ(line % 2, 0) << "line " << line << " is not one of the strided queries";
  EXPECT_EQ(lines(spec, 1), a);
  EXPECT_NE(lines(spec, 2), a);  // the suite seed draws the sample
  spec.queries.seed = 1;
  EXPECT_EQ(lines(spec, 2), a);  // unless the queries have their own
  spec.queries.max = 3;
  EXPECT_EQ(lines(spec, 1), std::vector<int>(a.begin(), a.begin() + 3));
  spec.queries.max = -1;
  spec.queries.sample = 100;  // more than there are: all of them
  EXPECT_EQ(lines(spec, 1).size(), 20U);
  // The report's suite block replays the same sample, with the seed it was drawn with.
  spec.queries.seed.reset();
  spec.queries.sample = 8;
  s.seed = 1;
  const nlohmann::json input = suite_json(s)["input"];
  EXPECT_EQ(input["worlds"][0]["queries"]["seed"], 1);
  const Suite back = parse_suite(input, "r.json");
  EXPECT_EQ(lines(back.worlds[0], 999), a);
  nlohmann::json bad = minimal();
  bad["worlds"][0]["queries"]["sample"] = -2;
  EXPECT_EQ(error_of(bad), "s.json.worlds[0].queries.sample: expected -1 (all) or a count >= 0");
  std::filesystem::remove(csv);
}

}  // namespace
}  // namespace sarbench::eval
