// Sweeps: thread count, shards, journals, resume after a kill, and the reports built from them.
#include "sarbench/eval/sweep.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/planners/grid_search.hpp"
#include "tests/eval/report_inputs.hpp"
#include "tests/planners/renamed_astar.hpp"

extern char** environ;

namespace sarbench::eval {
namespace {

namespace fs = std::filesystem;

Suite small_suite() {
  return parse_suite(nlohmann::json::parse(R"({
    "name": "sweep-test", "seed": 5, "trials": 2,
    "worlds": [
      {"name": "maze-a", "source": "maze:cells_x=4,cells_y=4,cells_z=1,resolution=0.2", "queries": {"random": 5, "min_distance_m": 1}},
      {"name": "maze-b", "source": "maze:cells_x=3,cells_y=3,cells_z=2,resolution=0.2,seed=2", "queries": {"random": 4}}
    ],
    "planners": [
      {"planner": "astar"}, {"planner": "bidir_astar"}, {"planner": "dijkstra"},
      {"label": "bidir+ego", "planner": "bidir_astar", "optimizer": "ego"}
    ],
    "ratios": [{"numerator": "bidir_astar", "denominator": "astar", "metric": "expansions"}]
  })"),
                     "test");
}

using testing::report_of;

// Equality with a readable failure: the JSON patch from a to b, not both documents.
void expect_same(const nlohmann::json& a, const nlohmann::json& b) {
  const nlohmann::json patch = nlohmann::json::diff(a, b);
  EXPECT_TRUE(patch.empty()) << patch.dump().substr(0, 3000);
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sarbench_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Sweep, ThreadCountDoesNotChangeResults) {
  const Suite s = small_suite();
  SweepOptions o;
  o.jobs = 1;
  const SweepResult one = run_sweep(s, o);
  o.jobs = 3;
  const SweepResult three = run_sweep(s, o);
  ASSERT_EQ(one.runs.size(), (5U + 4U) * 4 * 2);
  EXPECT_FALSE(one.interrupted);
  expect_same(strip_timings(report_of(s, one)), strip_timings(report_of(s, three)));
}

// A planner registered by an embedding program runs in a suite through the registry the suite was parsed
// with: the same results as the built-in it wraps, its own name in the report.
TEST(Sweep, SuitesRunPlannersOfTheRegistryTheyAreGiven) {
  planners::PlannerRegistry reg = planners::builtin_registry();
  reg.add("my_astar", [] { return std::make_unique<planners::testing::RenamedAStar>("my_astar"); });
  const auto suite = [](const char* planner) {
    nlohmann::json j = nlohmann::json::parse(R"({"name": "reg", "seed": 2,
      "worlds": [{"name": "m", "source": "maze:cells_x=3,cells_y=3,cells_z=1,resolution=0.2", "queries": {"random": 4}}],
      "planners": [{"planner": "astar", "optimizer": "ego", "ego": {"segment_search": "astar"}}]})");
    j["planners"][0]["planner"] = planner;
    j["planners"][0]["ego"]["segment_search"] = planner;
    return j;
  };
  EXPECT_THROW(parse_suite(suite("my_astar"), "s.json"), InputError);  // not a built-in
  const SweepResult mine = run_sweep(parse_suite(suite("my_astar"), "s.json", "", reg), {});
  const SweepResult builtin = run_sweep(parse_suite(suite("astar"), "s.json"), {});
  ASSERT_EQ(mine.runs.size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(mine.runs[i]["planner"], "my_astar");
    EXPECT_EQ(mine.runs[i]["metrics"]["expansions"], builtin.runs[i]["metrics"]["expansions"]) << i;
    EXPECT_EQ(mine.runs[i]["status"], builtin.runs[i]["status"]) << i;
  }
}

// OMPL's isolated runs fork; they run after the world's other runs (the journal is in execution order),
// while the report keeps the run matrix's order.
TEST(Sweep, RunsThatForkGoLastInTheirWorld) {
  const Suite s = parse_suite(nlohmann::json::parse(R"({
    "name": "fork-order", "seed": 3,
    "worlds": [{"name": "m", "source": "maze:cells_x=3,cells_y=3,cells_z=1,resolution=0.2", "queries": {"random": 3}}],
    "planners": [{"planner": "ompl:RRTConnect"}, {"planner": "astar"}]
  })"),
                              "test");
  const fs::path dir = temp_dir("fork_order");
  SweepOptions o;
  o.journal_path = (dir / "j.jsonl").string();
  const SweepResult r = run_sweep(s, o);
  ASSERT_EQ(r.runs.size(), 6U);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(r.runs[i]["config"], i % 2 == 0 ? "ompl:RRTConnect" : "astar");
  const Journal j = read_journal(o.journal_path);
  ASSERT_EQ(j.runs.size(), 6U);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(j.runs[i]["config"], i < 3 ? "astar" : "ompl:RRTConnect") << i;
  fs::remove_all(dir);
}

TEST(Sweep, ShardsMergedEqualTheUnshardedRun) {
  const Suite s = small_suite();
  const fs::path dir = temp_dir("shards");
  const SweepResult full = run_sweep(s, {});
  std::vector<std::string> paths;
  for (int i = 0; i < 3; ++i) {
    SweepOptions o;
    o.shard = {i, 3};
    o.jobs = 2;
    o.journal_path = (dir / ("shard" + std::to_string(i) + ".jsonl")).string();
    const SweepResult r = run_sweep(s, o);
    EXPECT_EQ(r.runs.size(), r.runs_in_shard);
    for (const auto& run : r.runs) EXPECT_EQ(run["run"].get<std::size_t>() % 3, static_cast<std::size_t>(i));
    if (i < 2) {
      paths.push_back(o.journal_path);  // two shards as journals, one as a report
    } else {
      const std::string rp = (dir / "shard2.json").string();
      std::ofstream(rp) << report_of(s, r, {{2, 3}}).dump();
      paths.push_back(rp);
    }
  }
  std::vector<std::string> warnings;
  ReportInputs merged = merge_inputs(paths, &warnings);
  EXPECT_TRUE(warnings.empty());
  merged.provenance = {{"argv", {"test"}}};
  const nlohmann::json m = build_report(std::move(merged));
  EXPECT_TRUE(m["matrix"]["complete"].get<bool>());
  EXPECT_EQ(m["matrix"]["shards"].size(), 3U);
  expect_same(strip_timings(m), strip_timings(report_of(s, full)));
  EXPECT_EQ(missing_runs(merge_inputs(paths, nullptr)), "");
  // A missing shard is reported, not hidden, and so is a shard cut short.
  ReportInputs partial = merge_inputs({paths[0], paths[1]}, nullptr);
  const std::size_t total = full.runs_total;
  EXPECT_EQ(missing_runs(partial), std::to_string(total - partial.runs.size()) + " of " +
                                       std::to_string(total) + " runs are missing: shard 2/3 none");
  EXPECT_EQ(total - partial.runs.size(), total / 3);  // shard 2/3: indices 2, 5, ...
  partial.runs.erase(partial.runs.begin());           // run 0, of shard 0
  EXPECT_NE(missing_runs(partial).find(": shard 0/3 has " + std::to_string((total + 2) / 3 - 1) + " of " +
                                       std::to_string((total + 2) / 3) + ", shard 2/3 none"),
            std::string::npos);
  EXPECT_FALSE(build_report(std::move(partial))["matrix"]["complete"].get<bool>());
  fs::remove_all(dir);
}

// The runs of one world entry without their place in the matrix: what must not depend on how the world
// was loaded (shared with the entry before, or alone).
std::vector<nlohmann::json> entry_runs(const SweepResult& r, const std::string& world) {
  std::vector<nlohmann::json> out;
  for (const auto& run : r.runs)
    if (run["world"] == world) {
      nlohmann::json j = strip_timings(run);
      j.erase("run");
      j.erase("world");
      out.push_back(j);
    }
  return out;
}

TEST(Sweep, EntriesOfOneWorldShareOneLoad) {
  const std::string a = R"("source": "maze:cells_x=4,cells_y=4,cells_z=1,resolution=0.2")";
  const std::string b = R"("source": "maze:cells_x=3,cells_y=3,cells_z=2,resolution=0.2,seed=2")";
  const auto suite = [](const std::string& worlds) {
    return parse_suite(
        nlohmann::json::parse(R"({"name": "share", "seed": 5, "worlds": [)" + worlds +
                              R"(], "planners": [{"planner": "astar"}, {"planner": "dijkstra"}]})"),
        "test");
  };
  const auto entry = [](const std::string& name, const std::string& source, const std::string& rest) {
    return R"({"name": ")" + name + R"(", )" + source + ", " + rest + "}";
  };
  const std::string a1 = entry("a1", a, R"("queries": {"random": 4})");
  const std::string a2 = entry("a2", a, R"("queries": {"random": 3, "seed": 9})");
  const std::string a3 = entry("a3", a, R"("inflate_m": 0.2, "queries": {"random": 3})");
  const std::string a4 = entry("a4", a, R"("queries": {"random": 4})");
  const SweepResult shared = run_sweep(
      suite(a1 + "," + a2 + "," + entry("b", b, R"("queries": {"random": 3})") + "," + a4 + "," + a3), {});
  // a1, a2 and a4 (a1 again, after b) share a load; b is another world; a3 inflates otherwise.
  EXPECT_EQ(shared.worlds_loaded, 3U);
  for (const std::string name : {"a1", "a2", "a3"}) {
    const std::string alone = name == "a1" ? a1 : name == "a2" ? a2 : a3;
    const SweepResult one = run_sweep(suite(alone), {});
    EXPECT_EQ(one.worlds_loaded, 1U);
    EXPECT_EQ(entry_runs(shared, name), entry_runs(one, name)) << name;
    EXPECT_FALSE(entry_runs(one, name).empty());
    EXPECT_EQ(strip_timings(shared.worlds[name]), strip_timings(one.worlds[name])) << name;
  }
  // A run's seed derives from its world's name; the rest of a4's runs are a1's.
  auto a4_runs = entry_runs(shared, "a4"), a1_runs = entry_runs(shared, "a1");
  for (auto* runs : {&a4_runs, &a1_runs})
    for (auto& r : *runs) r.erase("seed");
  EXPECT_EQ(a4_runs, a1_runs);
  EXPECT_NE(shared.worlds["a3"]["inflation"], shared.worlds["a1"]["inflation"]);
}

TEST(Sweep, MergeRefusesAnotherSuite) {
  const fs::path dir = temp_dir("merge_other");
  Suite a = small_suite(), b = small_suite();
  b.seed = 6;
  SweepOptions o;
  o.journal_path = (dir / "a.jsonl").string();
  o.shard = {0, 4};
  run_sweep(a, o);
  o.journal_path = (dir / "b.jsonl").string();
  run_sweep(b, o);
  EXPECT_THROW(merge_inputs({(dir / "a.jsonl").string(), (dir / "b.jsonl").string()}, nullptr), InputError);
  fs::remove_all(dir);
}

TEST(Sweep, StopFlagLeavesAConsistentJournalThatResumes) {
  const Suite s = small_suite();
  const fs::path dir = temp_dir("stop");
  std::atomic<bool> stop{false};
  SweepOptions o;
  o.journal_path = (dir / "j.jsonl").string();
  o.stop = &stop;
  o.progress = [&](const SweepProgress& p) {
    if (p.done >= 10) stop = true;
  };
  const SweepResult first = run_sweep(s, o);
  EXPECT_TRUE(first.interrupted);
  EXPECT_GE(first.runs.size(), 10U);
  EXPECT_LT(first.runs.size(), first.runs_in_shard);
  // Without --resume an existing journal is not overwritten.
  SweepOptions again;
  again.journal_path = o.journal_path;
  EXPECT_THROW(run_sweep(s, again), UsageError);
  // A partial last line (a process killed mid-write) is dropped on resume.
  { std::ofstream(o.journal_path, std::ios::app) << R"({"type": "run", "record": {"run": 9)"; }
  const Journal j = read_journal(o.journal_path);
  EXPECT_TRUE(j.partial_tail);
  EXPECT_EQ(j.runs.size(), first.runs.size());
  again.resume = true;
  const SweepResult rest = run_sweep(s, again);
  EXPECT_FALSE(rest.interrupted);
  EXPECT_EQ(rest.resumed, first.runs.size());
  EXPECT_EQ(rest.runs.size(), rest.runs_in_shard);
  EXPECT_FALSE(read_journal(o.journal_path).partial_tail);
  EXPECT_EQ(read_journal(o.journal_path).runs.size(), rest.runs_in_shard);
  expect_same(strip_timings(report_of(s, rest)), strip_timings(report_of(s, run_sweep(s, {}))));
  // A journal of another shard or suite is refused.
  SweepOptions other = again;
  other.shard = {1, 2};
  EXPECT_THROW(run_sweep(s, other), InputError);
  fs::remove_all(dir);
}

// Runs the sarbench binary; returns its pid.
pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0);
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::size_t journal_runs(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) n += line.find("\"type\":\"run\"") != std::string::npos;
  return n;
}

// A sweep slow enough to be interrupted: Dijkstra across a larger maze.
const char* kSlowSuite = R"({"name": "slow", "seed": 3,
  "worlds": [{"name": "maze", "source": "maze:cells_x=10,cells_y=10,cells_z=2,resolution=0.1", "queries": {"random": 60, "min_distance_m": 3}}],
  "planners": [{"planner": "dijkstra"}, {"planner": "astar"}]})";

void kill_and_resume(int sig, int expected_exit) {
  const fs::path dir = temp_dir("kill" + std::to_string(sig));
  const std::string suite = (dir / "suite.json").string(), out = (dir / "report.json").string(),
                    journal = out + ".journal.jsonl";
  std::ofstream(suite) << kSlowSuite;
  const pid_t pid = spawn({SARBENCH_BIN, "bench", suite, "-o", out, "--no-progress"});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (journal_runs(journal) < 8 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, sig);
  EXPECT_EQ(wait_for(pid), expected_exit);
  ASSERT_FALSE(fs::exists(out)) << "the sweep finished before it was interrupted: make the suite slower";
  const std::size_t before = journal_runs(journal);
  EXPECT_GE(before, 8U);
  EXPECT_LT(before, 120U);
  EXPECT_EQ(
      wait_for(spawn({SARBENCH_BIN, "bench", suite, "-o", out, "--resume", "--no-progress", "--jobs", "2"})),
      0);
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(journal));  // removed once the report holds every run
  const nlohmann::json resumed = read_json_file(out);
  ASSERT_EQ(resumed["runs"].size(), 120U);
  for (std::size_t i = 0; i < 120; ++i) EXPECT_EQ(resumed["runs"][i]["run"].get<std::size_t>(), i);
  const std::string fresh = (dir / "fresh.json").string();
  EXPECT_EQ(wait_for(spawn({SARBENCH_BIN, "bench", suite, "-o", fresh, "--no-progress"})), 0);
  expect_same(strip_timings(resumed), strip_timings(read_json_file(fresh)));
  fs::remove_all(dir);
}

TEST(Sweep, KilledChildResumesWithNoRunMissingOrDuplicated) {
  kill_and_resume(SIGKILL, 128 + SIGKILL);
}

TEST(Sweep, SigintStopsCleanlyAndResumes) {
  kill_and_resume(SIGINT, 130);
}

TEST(Sweep, ShardSpecs) {
  EXPECT_EQ(parse_shard("2/3", "--shard").index, 2);
  EXPECT_EQ(parse_shard("2/3", "--shard").count, 3);
  EXPECT_THROW(parse_shard("3/3", "--shard"), UsageError);
  EXPECT_THROW(parse_shard("1", "--shard"), UsageError);
  EXPECT_THROW(parse_shard("a/b", "--shard"), UsageError);
  EXPECT_THROW(parse_shard("1/2x", "--shard"), UsageError);
}

}  // namespace
}  // namespace sarbench::eval

namespace sarbench::eval {
namespace {

TEST(Sweep, WorldsRunTheirOwnPlannersAndMissionsAreRuns) {
  const Suite s = parse_suite(nlohmann::json::parse(R"({
    "name": "missions", "seed": 4,
    "worlds": [
      {"name": "plans", "source": "forest:seed=3,pillars=40,hoops=0", "inflate_m": 0.099, "planners": ["astar"],
       "queries": {"local": 3, "length_m": 4}},
      {"name": "flights", "source": "forest:seed=3,pillars=40,hoops=0", "inflate_m": 0.099, "planners": ["astar mission"],
       "queries": {"local": 2, "length_m": 6}}
    ],
    "planners": [{"planner": "astar"},
                 {"label": "astar mission", "planner": "astar", "optimizer": "ego", "mode": "mission"}],
    "mission": {"sensor": "d435i", "ray_step_deg": 2.0}
  })"),
                              "test");
  std::size_t total = 0;
  world_offsets(s, &total);
  EXPECT_EQ(total, 5U);
  // Progress counts the missions left (the ETA prices them apart from the plans) and says which finished.
  SweepOptions o;
  std::vector<std::size_t> missions_left;
  int finished_missions = 0;
  o.progress = [&](const SweepProgress& p) {
    missions_left.push_back(p.missions_left);
    finished_missions += p.finished_mission;
  };
  const SweepResult r = run_sweep(s, o);
  ASSERT_FALSE(missions_left.empty());
  EXPECT_EQ(missions_left.front(), 2U);
  EXPECT_EQ(missions_left.back(), 0U);
  EXPECT_EQ(finished_missions, 2);
  ASSERT_EQ(r.runs.size(), 5U);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(r.runs[i]["config"], "astar");
  for (std::size_t i = 3; i < 5; ++i) {
    EXPECT_EQ(r.runs[i]["config"], "astar mission");
    EXPECT_EQ(r.runs[i]["status"], "reached") << r.runs[i]["message"];
    EXPECT_GT(r.runs[i]["metrics"]["mission_duration_s"].get<double>(), 2.0);
  }
  const nlohmann::json rep = testing::report_of(s, r);
  for (const auto& sm : rep["summary"])
    EXPECT_GT(sm["runs"].get<int>(), 0);  // no empty (world, planner) rows
  EXPECT_THROW(
      parse_suite(nlohmann::json::parse(
                      R"({"worlds": [{"source": "maze", "planners": ["x"], "queries": {"random": 1}}],
                                                    "planners": [{"planner": "astar"}]})"),
                  "t"),
      InputError);
  EXPECT_THROW(parse_suite(nlohmann::json::parse(R"({"worlds": [{"source": "maze", "queries": {"random": 1}}],
                                                    "planners": [{"planner": "astar", "mode": "mission"}]})"),
                           "t"),
               InputError);  // missions need the optimizer
}

}  // namespace
}  // namespace sarbench::eval
