#include "sarbench/eval/export.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/eval/stats.hpp"
#include "sarbench/sim/mission.hpp"

namespace sarbench::eval {

namespace {

std::string fmt(const char* f, double x) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

double num(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::nan("");
}

// A metric of a summary entry: its median and bootstrap interval.
struct Stat {
  double median = std::nan(""), lo = std::nan(""), hi = std::nan("");
  std::int64_t n = 0;
};
Stat stat(const nlohmann::json& summary, const std::string& metric) {
  Stat s;
  if (!summary["metrics"].contains(metric)) return s;
  const auto& m = summary["metrics"][metric];
  s.median = num(m["median"]);
  s.lo = num(m["median_ci95"][0]);
  s.hi = num(m["median_ci95"][1]);
  s.n = m["n"].get<std::int64_t>();
  return s;
}

std::string with_ci(const Stat& s, double scale, const char* f) {
  if (!std::isfinite(s.median)) return "-";
  return fmt(f, s.median * scale) + " [" + fmt(f, s.lo * scale) + ", " + fmt(f, s.hi * scale) + "]";
}

std::string provenance_line(const nlohmann::json& p) {
  std::string argv;
  for (const auto& a : p.value("argv", nlohmann::json::array()))
    argv += (argv.empty() ? "" : " ") + a.get<std::string>();
  std::ostringstream os;
  os << "Produced by `" << argv << "` with sarbench " << p.value("sarbench_version", "?") << " (git "
     << p.value("git_commit", "?") << ", " << p.value("build_type", "?") << ", " << p.value("compiler", "?")
     << ") on " << p.value("host", "?") << " (" << p.value("cpu_model", "?") << ", " << p.value("cores", 0)
     << " cores), " << p.value("date", "?") << ".";
  return os.str();
}

// Whether a measured mission time and speed reproduce the paper's row, both within 15 %.
std::string reproduced(const PaperRow* paper, double time_s, double speed_mps) {
  if (!paper) return "-";
  if (!std::isfinite(time_s) || !std::isfinite(speed_mps)) return "no runs";
  const double dt = time_s / paper->time_s - 1.0, dv = speed_mps / paper->speed_mps - 1.0;
  const bool ok = std::abs(dt) <= 0.15 && std::abs(dv) <= 0.15;
  return std::string(ok ? "yes" : "no") + " (time " + fmt("%+.0f", 100 * dt) + " %, speed " +
         fmt("%+.0f", 100 * dv) + " %)";
}

// The missions' settings, from the suite's mission block in any schema's form (InputError if it is not one).
std::string mission_line(const nlohmann::json& block) {
  const sim::MissionOptions m = sim::mission_options_from_json(block, "suite.mission");
  std::ostringstream os;
  os << "Missions (docs/missions.md): sensor " << to_string(m.sensor.preset) << " (" << m.sensor.ray_step_deg
     << " degree rays), map update " << to_string(m.map_update) << ", tracking " << to_string(m.tracking)
     << ", guide " << to_string(m.guide) << ", compute latency " << to_string(m.latency.mode);
  if (m.latency.mode == sim::LatencyMode::kWork && m.latency.profile.is_object())
    os << " with the work profile \"" << m.latency.profile.value("name", "?") << "\"";
  os << ".";
  return os.str();
}

std::string world_title(const std::string& w) {
  return w == "*" ? "all worlds pooled" : "world `" + w + "`";
}

void sqlite_check(int rc, sqlite3* db, const std::string& path) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW)
    throw InputError(path, std::string("SQLite: ") + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc)));
}

// OMPL's ompl::base::PlannerStatus values, which Planner Arena labels through the enums table;
// sarbench's other statuses get values from 100 on.
const std::map<std::string, int>& ompl_status_values() {
  static const std::map<std::string, int> m = {{"unknown", 0}, {"start_invalid", 1}, {"goal_invalid", 2},
                                               {"timeout", 4}, {"approximate", 5},   {"solved", 6},
                                               {"success", 6}, {"crash", 7}};
  return m;
}

}  // namespace

const PaperRow* paper_table2_row(const std::string& planner) {
  static const PaperRow rows[] = {
      {"bidirectional A*", 1.5, 2.0}, {"kinodynamic A*", 2.3, 1.34}, {"Dijkstra", 9.0, 0.34}};
  if (planner == "bidir_astar") return &rows[0];
  if (planner == "kino_astar") return &rows[1];
  if (planner == "dijkstra") return &rows[2];
  return nullptr;
}

namespace {

// Whether summary entry s is of a mission configuration.
bool of_mission(const std::map<std::string, bool>& is_mission, const nlohmann::json& s) {
  const auto it = is_mission.find(s["config"].get<std::string>());
  return it != is_mission.end() && it->second;
}

void columns_legend(std::ostream& os) {
  os << "## What the columns measure\n\n"
     << "| column | here | in the paper |\n|---|---|---|\n"
     << "| front-end search | wall time of the front end's search from start to goal (ms) | the claim \"up "
        "to 50 % less "
        "search time\" for bidirectional A* |\n"
     << "| planning | front end + EGO optimizer (rebound, refinement), verification excluded (ms) | not "
        "reported "
        "separately |\n"
     << "| duration | flight time of the optimized B-spline, rest to rest (s) | - |\n"
     << "| speed | trajectory length / duration (m/s) | the \"speed\" column (m/s) |\n"
     << "| mission | planning (the vehicle waits for the first plan) + duration (s) | the \"time\" column "
        "(s), "
        "read as a ~3 m mission (time x speed = 3.0-3.1 m in every row) |\n"
     << "| kinematic | planning + length / v_max (s): the paper's 1.5 s for bidirectional A* equals L / "
        "v_max | - |\n"
     << "| paper | the paper's Table II: time (s) / speed (m/s) | |\n\n";
}

// The plan configurations' row per summary entry of world w.
void plan_table(std::ostream& os, const nlohmann::json& report, const std::string& w,
                const std::map<std::string, bool>& is_mission) {
  os << "| configuration | success | front-end search (ms) | planning (ms) | duration (s) | speed (m/s) | "
        "mission (s) "
        "| kinematic (s) | paper time / speed |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : report["summary"]) {
    if (s["world"] != w || of_mission(is_mission, s)) continue;
    const auto ci = s["success_ci95"];
    const PaperRow* paper = paper_table2_row(s["planner"].get<std::string>());
    os << "| " << s["config"].get<std::string>() << (s["optimizer"].is_null() ? "" : " + EGO") << " | "
       << fmt("%.3f", num(s["success_rate"])) << " [" << fmt("%.3f", num(ci[0])) << ", "
       << fmt("%.3f", num(ci[1])) << "] (" << s["successes"].get<std::int64_t>() << "/"
       << s["runs"].get<std::int64_t>() << ") | " << with_ci(stat(s, "front_end_time_s"), 1e3, "%.3g")
       << " | " << with_ci(stat(s, "plan_time_s"), 1e3, "%.3g") << " | "
       << with_ci(stat(s, "duration_s"), 1, "%.3g") << " | " << with_ci(stat(s, "mean_speed_mps"), 1, "%.3g")
       << " | " << with_ci(stat(s, "mission_time_s"), 1, "%.3g") << " | "
       << with_ci(stat(s, "kinematic_mission_time_s"), 1, "%.3g") << " | "
       << (paper ? fmt("%.3g", paper->time_s) + " s / " + fmt("%.3g", paper->speed_mps) + " m/s"
                 : std::string("-"))
       << " |\n";
  }
}

// The mission configurations' row per summary entry of world w.
void mission_table(std::ostream& os, const nlohmann::json& report, const std::string& w,
                   const std::map<std::string, bool>& is_mission) {
  os << "Closed-loop missions on `" << w
     << "` (simulated: the vehicle starts knowing nothing, senses, replans; "
     << "mission = simulated time from the start, hovering while the first plan is computed included; "
        "speed = "
     << "distance flown / mission time; planning = modelled compute time over all replans):\n\n"
     << "| configuration | reached | mission (s) | speed (m/s) | hover before moving (s) | planning (s) | "
        "replans | paper time / speed | paper row reproduced (time and speed within 15 %) |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : report["summary"]) {
    if (s["world"] != w || !of_mission(is_mission, s)) continue;
    const auto ci = s["success_ci95"];
    const PaperRow* paper = paper_table2_row(s["planner"].get<std::string>());
    os << "| " << s["config"].get<std::string>() << " | " << fmt("%.3f", num(s["success_rate"])) << " ["
       << fmt("%.3f", num(ci[0])) << ", " << fmt("%.3f", num(ci[1])) << "] ("
       << s["successes"].get<std::int64_t>() << "/" << s["runs"].get<std::int64_t>() << ") | "
       << with_ci(stat(s, "mission_duration_s"), 1, "%.3g") << " | "
       << with_ci(stat(s, "average_speed_mps"), 1, "%.3g") << " | "
       << with_ci(stat(s, "hover_before_motion_s"), 1, "%.3g") << " | "
       << with_ci(stat(s, "modelled_planning_s"), 1, "%.3g") << " | "
       << with_ci(stat(s, "replans"), 1, "%.3g") << " | "
       << (paper ? fmt("%.3g", paper->time_s) + " s / " + fmt("%.3g", paper->speed_mps) + " m/s"
                 : std::string("-"))
       << " | "
       << (std::abs(stat(s, "straight_distance_m").median - 3.0) <= 0.5
               ? reproduced(paper, stat(s, "mission_duration_s").median, stat(s, "average_speed_mps").median)
               : std::string(paper ? "- (not a ~3 m mission)" : "-"))
       << " |\n";
  }
}

// The paper's central claim, as measured: the per-query bidir_astar / astar ratios.
void bidir_ratio_table(std::ostream& os, const nlohmann::json& report) {
  const auto& suite = report["suite"];
  std::map<std::string, std::string> planner_of;
  for (const auto& c : suite["planners"])
    planner_of[c["label"].get<std::string>()] = c["planner"].get<std::string>();
  bool header = false;
  for (const auto& r : report["ratios"]) {
    if (planner_of[r["numerator"].get<std::string>()] != "bidir_astar" ||
        planner_of[r["denominator"].get<std::string>()] != "astar")
      continue;
    if (!header) {
      os << "## Bidirectional A* / A*, per query\n\n"
         << "The paper claims up to 50 % less search time (a ratio down to 0.5) with paths still optimal. "
            "Median of "
            "the per-query ratios over the queries both solved, with its bootstrap 95 % interval, and the "
            "geometric "
            "mean.\n\n| world | metric | pairs | median [95 % CI] | geometric mean | p5 | p95 "
            "|\n|---|---|---|---|---|---|---|\n";
      header = true;
    }
    os << "| " << r["world"].get<std::string>() << " | " << r["metric"].get<std::string>() << " | "
       << r["pairs"].get<std::size_t>() << " | " << fmt("%.3f", num(r["median"])) << " ["
       << fmt("%.3f", num(r["median_ci95"][0])) << ", " << fmt("%.3f", num(r["median_ci95"][1])) << "] | "
       << fmt("%.3f", num(r["geometric_mean"])) << " | " << fmt("%.3f", num(r["p5"])) << " | "
       << fmt("%.3f", num(r["p95"])) << " |\n";
  }
}

}  // namespace

std::string table2_markdown(const nlohmann::json& report) {
  std::ostringstream os;
  const auto& suite = report["suite"];
  os << "# Table II of the seed paper, reproduced (suite `" << suite["name"].get<std::string>() << "`)\n\n";
  os << provenance_line(report["provenance"]) << "\n\n";
  os << "Runs: " << report["matrix"]["runs_present"].get<std::size_t>() << " of "
     << report["matrix"]["runs_total"].get<std::size_t>() << " (" << suite["trials"].get<int>()
     << " trial(s) per query, time limit " << suite["time_limit_s"].get<double>() << " s per run, seed "
     << suite["seed"].get<std::uint64_t>()
     << "). Medians over the successful runs with seeded bootstrap 95 % "
     << "intervals in brackets; success rate with its Wilson 95 % interval.\n\n";
  bool has_missions = false;
  for (const auto& c : suite["planners"]) has_missions = has_missions || c.value("mode", "plan") == "mission";
  if (has_missions && suite.contains("mission")) os << mission_line(suite["mission"]) << "\n\n";
  columns_legend(os);
  std::set<std::string> worlds_seen;
  std::vector<std::string> order;
  for (const auto& s : report["summary"]) {
    const std::string w = s["world"].get<std::string>();
    if (worlds_seen.insert(w).second) order.push_back(w);
  }
  std::map<std::string, bool> is_mission;
  for (const auto& c : suite["planners"])
    is_mission[c["label"].get<std::string>()] = c.value("mode", "plan") == "mission";
  for (const std::string& w : order) {
    os << "## " << world_title(w) << "\n\n";
    plan_table(os, report, w, is_mission);
    os << "\n";
    bool any_mission = false;
    for (const auto& s : report["summary"])
      any_mission = any_mission || (s["world"] == w && of_mission(is_mission, s));
    if (!any_mission) continue;
    mission_table(os, report, w, is_mission);
    os << "\n";
  }
  bidir_ratio_table(os, report);
  return os.str();
}

std::string table2_csv(const nlohmann::json& report) {
  std::ostringstream os;
  os.precision(17);
  os << "world,config,planner,optimizer,runs,successes,success_rate,success_ci95_low,success_ci95_high,"
        "front_end_time_s,plan_time_s,duration_s,mean_speed_mps,mission_time_s,kinematic_mission_time_s,"
        "simulated_mission_s,simulated_speed_mps,paper_time_s,paper_speed_mps\n";
  const auto cell = [&](double x) {
    if (std::isfinite(x)) os << x;
  };
  for (const auto& s : report["summary"]) {
    os << s["world"].get<std::string>() << "," << s["config"].get<std::string>() << ","
       << s["planner"].get<std::string>() << ","
       << (s["optimizer"].is_null() ? "" : s["optimizer"].get<std::string>()) << ","
       << s["runs"].get<std::int64_t>() << "," << s["successes"].get<std::int64_t>() << ",";
    cell(num(s["success_rate"]));
    os << ",";
    cell(num(s["success_ci95"][0]));
    os << ",";
    cell(num(s["success_ci95"][1]));
    for (const char* m : {"front_end_time_s", "plan_time_s", "duration_s", "mean_speed_mps", "mission_time_s",
                          "kinematic_mission_time_s", "mission_duration_s", "average_speed_mps"}) {
      os << ",";
      cell(stat(s, m).median);
    }
    const PaperRow* paper = paper_table2_row(s["planner"].get<std::string>());
    os << ",";
    if (paper) os << paper->time_s;
    os << ",";
    if (paper) os << paper->speed_mps;
    os << "\n";
  }
  return os.str();
}

namespace {

// A database being written to a temporary file that becomes `path` once committed (removed otherwise).
class ArenaDb {
 public:
  explicit ArenaDb(const std::string& path) : path_(path), tmp_(path + ".tmp." + std::to_string(::getpid())) {
    std::filesystem::remove(tmp_);
    if (const int rc = sqlite3_open(tmp_.c_str(), &db_); rc != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      std::filesystem::remove(tmp_);
      throw InputError(path_, "SQLite: " + why);
    }
  }
  ~ArenaDb() {
    if (db_) sqlite3_close(db_);
    if (!committed_) std::filesystem::remove(tmp_);
  }
  ArenaDb(const ArenaDb&) = delete;
  ArenaDb& operator=(const ArenaDb&) = delete;

  void check(int rc) const { sqlite_check(rc, db_, path_); }
  void exec(const std::string& sql) const {
    check(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr));
  }
  sqlite3_int64 last_id() const { return sqlite3_last_insert_rowid(db_); }

  // A prepared statement: bind by 1-based position, step() runs it and clears the bindings.
  class Statement {
   public:
    Statement(const ArenaDb& db, const std::string& sql) : db_(db) {
      db_.check(sqlite3_prepare_v2(db_.db_, sql.c_str(), -1, &st_, nullptr));
    }
    ~Statement() { sqlite3_finalize(st_); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    void text(int k, const std::string& v) { sqlite3_bind_text(st_, k, v.c_str(), -1, SQLITE_TRANSIENT); }
    void real(int k, double v) { sqlite3_bind_double(st_, k, v); }
    void integer(int k, sqlite3_int64 v) { sqlite3_bind_int64(st_, k, v); }
    void null(int k) { sqlite3_bind_null(st_, k); }
    void step() {
      db_.check(sqlite3_step(st_));
      sqlite3_reset(st_);
      sqlite3_clear_bindings(st_);
    }

   private:
    const ArenaDb& db_;
    sqlite3_stmt* st_ = nullptr;
  };

  // Commits, closes and renames the file to `path`.
  void commit() {
    exec("COMMIT");
    sqlite_check(sqlite3_close(db_), nullptr, path_);
    db_ = nullptr;
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw InputError(path_, "cannot write: " + ec.message());
    committed_ = true;
  }

 private:
  std::string path_, tmp_;
  sqlite3* db_ = nullptr;
  bool committed_ = false;
};

// Run attributes, as ompl_benchmark_statistics.py adds them from a log's property list (spaces become
// underscores).
const std::vector<std::pair<std::string, std::string>>& arena_run_columns() {
  static const std::vector<std::pair<std::string, std::string>> columns = {
      {"time", "REAL"},
      {"solved", "BOOLEAN"},
      {"status", "ENUM"},
      {"approximate_solution", "BOOLEAN"},
      {"correct_solution", "BOOLEAN"},
      {"solution_length", "REAL"},
      {"graph_states", "INTEGER"},
      {"memory", "REAL"},
      {"query", "INTEGER"},
      {"trial", "INTEGER"},
      {"seed", "TEXT"},
      {"cost", "REAL"},
      {"expansions", "INTEGER"},
      {"front_end_time", "REAL"},
      {"plan_time", "REAL"},
      {"trajectory_duration", "REAL"},
      {"mean_speed", "REAL"},
      {"optimizer_iterations", "INTEGER"}};
  return columns;
}

// The tables exactly as ompl_benchmark_statistics.py (OMPL 1.5) creates them, and the run columns.
void create_arena_tables(const ArenaDb& db) {
  db.exec(
      "CREATE TABLE IF NOT EXISTS experiments (id INTEGER PRIMARY KEY ON CONFLICT REPLACE AUTOINCREMENT, "
      "name VARCHAR(512), "
      "totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname "
      "VARCHAR(1024), "
      "cpuinfo TEXT, date DATETIME, seed INTEGER, setup TEXT)");
  db.exec(
      "CREATE TABLE IF NOT EXISTS plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) "
      "NOT NULL, settings TEXT)");
  db.exec(
      "CREATE TABLE IF NOT EXISTS enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY "
      "(name, value))");
  db.exec(
      "CREATE TABLE IF NOT EXISTS runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, "
      "plannerid INTEGER, "
      "FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE, "
      "FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE)");
  db.exec(
      "CREATE TABLE IF NOT EXISTS progress (runid INTEGER, time REAL, PRIMARY KEY (runid, time), "
      "FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE)");
  for (const auto& [name, type] : arena_run_columns())
    db.exec("ALTER TABLE runs ADD \"" + name + "\" " + type);
}

// The status enum: OMPL's values where they exist, then sarbench's other statuses in sorted order.
std::map<std::string, int> write_status_enum(const ArenaDb& db, const nlohmann::json& report) {
  std::set<std::string> statuses;
  for (const auto& r : report["runs"]) statuses.insert(r["status"].get<std::string>());
  std::map<std::string, int> status_value = ompl_status_values();
  int next = 100;
  for (const std::string& s : statuses)
    if (!status_value.count(s)) status_value[s] = next++;
  ArenaDb::Statement st(db, "INSERT INTO enums (name, value, description) VALUES ('status', ?, ?)");
  std::set<int> values_written;
  for (const auto& [name, value] : status_value) {
    if (!values_written.insert(value).second) continue;  // solved and success share OMPL's exact solution
    st.integer(1, value);
    st.text(2, name);
    st.step();
  }
  return status_value;
}

// One plannerConfigs row per configuration (its settings as JSON); the ids by label.
std::map<std::string, sqlite3_int64> write_planner_configs(const ArenaDb& db, const nlohmann::json& suite) {
  std::map<std::string, sqlite3_int64> planner_id;
  ArenaDb::Statement st(db, "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)");
  for (const auto& c : suite["planners"]) {
    const std::string name = c["label"].get<std::string>();
    st.text(1, name);
    st.text(2, c.dump());
    st.step();
    planner_id[name] = db.last_id();
  }
  return planner_id;
}

// One experiments row per world (suite/world, its total time and run count, the provenance); the ids by
// world.
std::map<std::string, sqlite3_int64> write_experiments(const ArenaDb& db, const nlohmann::json& report) {
  const auto& prov = report["provenance"];
  const auto& suite = report["suite"];
  std::map<std::string, sqlite3_int64> experiment_id;
  ArenaDb::Statement st(
      db,
      "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, "
      "hostname, cpuinfo, date, seed, setup) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const auto& w : suite["worlds"]) {
    const std::string world = w["name"].get<std::string>();
    double total = 0;
    std::int64_t count = 0;
    for (const auto& r : report["runs"])
      if (r["world"] == world) total += r["metrics"].value("time_s", 0.0), ++count;
    const auto nconf = static_cast<std::int64_t>(suite["planners"].size());
    st.text(1, suite["name"].get<std::string>() + "/" + world);
    st.real(2, total);
    st.real(3, suite["time_limit_s"].get<double>());
    st.real(4, w["memory_budget_mib"].get<double>());
    st.integer(5, nconf ? count / nconf : 0);
    st.text(6,
            "sarbench " + prov.value("sarbench_version", "?") + " (" + prov.value("git_commit", "?") + ")");
    st.text(7, prov.value("host", ""));
    st.text(8, prov.value("cpu_model", ""));
    st.text(9, prov.value("date", ""));
    // OMPL's schema types the suite seed INTEGER (signed 64 bits): a larger one is left NULL rather than
    // stored with its top bit cleared. Every run's own seed is exact (text).
    if (const std::uint64_t seed = suite["seed"].get<std::uint64_t>();
        seed <= static_cast<std::uint64_t>(std::numeric_limits<sqlite3_int64>::max()))
      st.integer(10, static_cast<sqlite3_int64>(seed));
    else
      st.null(10);
    st.text(11, w.dump());
    st.step();
    experiment_id[world] = db.last_id();
  }
  return experiment_id;
}

// One runs row per run, in arena_run_columns() order; a metric a run lacks stays NULL.
void write_runs(const ArenaDb& db, const nlohmann::json& report,
                const std::map<std::string, int>& status_value,
                const std::map<std::string, sqlite3_int64>& planner_id,
                const std::map<std::string, sqlite3_int64>& experiment_id) {
  std::string sql = "INSERT INTO runs (experimentid, plannerid";
  std::string marks = "?, ?";
  for (const auto& c : arena_run_columns()) sql += ", \"" + c.first + "\"", marks += ", ?";
  sql += ") VALUES (" + marks + ")";
  ArenaDb::Statement st(db, sql);
  const auto id_of = [](const std::map<std::string, sqlite3_int64>& ids, const nlohmann::json& key) {
    const auto it = ids.find(key.get<std::string>());
    return it == ids.end() ? sqlite3_int64{0} : it->second;
  };
  for (const auto& r : report["runs"]) {
    const auto& m = r["metrics"];
    const bool ok = r["success"].get<bool>();
    int k = 1;
    const auto real = [&](const char* key) {
      if (m.contains(key)) st.real(k, m[key].get<double>());
      ++k;
    };
    const auto integer = [&](const char* key) {
      if (m.contains(key)) st.integer(k, m[key].get<sqlite3_int64>());
      ++k;
    };
    const std::string status = r["status"].get<std::string>();
    st.integer(k++, id_of(experiment_id, r["world"]));
    st.integer(k++, id_of(planner_id, r["config"]));
    real("time_s");
    st.integer(k++, ok ? 1 : 0);
    st.integer(k++, status_value.at(status));
    st.integer(k++, status == "approximate" ? 1 : 0);
    st.integer(k++, ok ? 1 : 0);  // verified: collision-free (and feasible with the optimizer)
    real(m.contains("trajectory_length_m") ? "trajectory_length_m" : "length_m");
    integer("generated");
    if (m.contains("peak_memory_bytes")) st.real(k, m["peak_memory_bytes"].get<double>() / (1024.0 * 1024.0));
    ++k;
    st.integer(k++, r["query"].get<sqlite3_int64>());
    st.integer(k++, r["trial"].get<sqlite3_int64>());
    // Seeds are 64-bit unsigned: stored as text (as OMPL's logs hold them), exact for every value.
    st.text(k++, std::to_string(r["seed"].get<std::uint64_t>()));
    real("cost");
    integer("expansions");
    real("front_end_time_s");
    real("plan_time_s");
    real("duration_s");
    real("mean_speed_mps");
    integer("iterations");
    st.step();
  }
}

}  // namespace

void export_plannerarena(const nlohmann::json& report, const std::string& path) {
  ArenaDb db(path);
  db.exec("PRAGMA foreign_keys = ON");
  db.exec("BEGIN TRANSACTION");
  create_arena_tables(db);
  const std::map<std::string, int> status_value = write_status_enum(db, report);
  const auto planner_id = write_planner_configs(db, report["suite"]);
  const auto experiment_id = write_experiments(db, report);
  write_runs(db, report, status_value, planner_id, experiment_id);
  db.commit();
}

nlohmann::json export_gbench(const nlohmann::json& report) {
  const auto& prov = report["provenance"];
  nlohmann::json context = {
      {"date", prov.value("date", "")},
      {"host_name", prov.value("host", "")},
      {"executable", "sarbench"},
      {"num_cpus", prov.value("cores", 0)},
      {"mhz_per_cpu", 0},
      {"cpu_scaling_enabled", false},
      {"caches", nlohmann::json::array()},
      {"load_avg", nlohmann::json::array()},
      {"library_build_type", prov.value("build_type", "") == "Debug" ? "debug" : "release"},
      {"sarbench_version", prov.value("sarbench_version", "")},
      {"git_commit", prov.value("git_commit", "")},
      {"suite", report["suite"]["name"]},
      {"suite_fingerprint", report.value("suite_fingerprint", "")}};
  nlohmann::json benchmarks = nlohmann::json::array();
  int family = 0;
  for (const auto& w : report["suite"]["worlds"]) {
    for (const auto& c : report["suite"]["planners"]) {
      const std::string world = w["name"].get<std::string>(), label = c["label"].get<std::string>();
      const std::string name = world + "/" + label;
      std::vector<const nlohmann::json*> runs;
      for (const auto& r : report["runs"])
        if (r["world"] == world && r["config"] == label) runs.push_back(&r);
      if (runs.empty()) continue;
      const auto reps = static_cast<std::int64_t>(runs.size());
      for (std::size_t i = 0; i < runs.size(); ++i) {
        const auto& r = *runs[i];
        const double ms = 1e3 * r["metrics"].value("time_s", 0.0);
        nlohmann::json b = {{"name", name},
                            {"family_index", family},
                            {"per_family_instance_index", 0},
                            {"run_name", name},
                            {"run_type", "iteration"},
                            {"repetitions", reps},
                            {"repetition_index", i},
                            {"threads", 1},
                            {"iterations", 1},
                            {"real_time", ms},
                            {"cpu_time", ms},
                            {"time_unit", "ms"},
                            {"success", r["success"].get<bool>() ? 1 : 0}};
        if (r["metrics"].contains("expansions")) b["expansions"] = r["metrics"]["expansions"];
        benchmarks.push_back(b);
      }
      for (const auto& s : report["summary"]) {
        if (s["world"] != world || s["config"] != label) continue;
        std::vector<double> times;
        for (const auto* r : runs) times.push_back(1e3 * (*r)["metrics"].value("time_s", 0.0));
        double mean = 0;
        for (const double t : times) mean += t;
        mean /= static_cast<double>(times.size());
        for (const auto& [agg, value] :
             {std::pair<std::string, double>{"median", quantile(times, 0.5)}, {"mean", mean}}) {
          benchmarks.push_back({{"name", name + "_" + agg},
                                {"family_index", family},
                                {"per_family_instance_index", 0},
                                {"run_name", name},
                                {"run_type", "aggregate"},
                                {"repetitions", reps},
                                {"threads", 1},
                                {"aggregate_name", agg},
                                {"aggregate_unit", "time"},
                                {"iterations", reps},
                                {"real_time", value},
                                {"cpu_time", value},
                                {"time_unit", "ms"},
                                {"success_rate", s["success_rate"]}});
        }
      }
      ++family;
    }
  }
  return {{"context", context}, {"benchmarks", benchmarks}};
}

std::string compare_markdown(const nlohmann::json& a, const nlohmann::json& b, const std::string& name_a,
                             const std::string& name_b) {
  std::ostringstream os;
  os << "# " << name_a << " (A) vs " << name_b << " (B)\n\n";
  if (a.value("suite_fingerprint", "") != b.value("suite_fingerprint", ""))
    os << "The two reports come from different suites (fingerprints " << a.value("suite_fingerprint", "?")
       << " and " << b.value("suite_fingerprint", "?") << "): compare with care.\n\n";
  os << "Medians over successful runs; B/A is the ratio of the medians.\n\n"
     << "| world | configuration | success A | success B | time A (ms) | time B (ms) | B/A time | cost A | "
        "cost B | "
        "expansions A | expansions B |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::pair<std::string, std::string>> keys;
  std::map<std::pair<std::string, std::string>, std::pair<const nlohmann::json*, const nlohmann::json*>> rows;
  for (int side = 0; side < 2; ++side)
    for (const auto& s : (side ? b : a)["summary"]) {
      const auto k = std::make_pair(s["world"].get<std::string>(), s["config"].get<std::string>());
      if (!rows.count(k)) keys.push_back(k);
      (side ? rows[k].second : rows[k].first) = &s;
    }
  for (const auto& k : keys) {
    const auto [sa, sb] = rows[k];
    const auto median = [](const nlohmann::json* s, const char* m) {
      return s ? stat(*s, m).median : std::nan("");
    };
    const double ta = median(sa, "time_s"), tb = median(sb, "time_s");
    os << "| " << k.first << " | " << k.second << " | "
       << (sa ? fmt("%.3f", num((*sa)["success_rate"])) : "-") << " | "
       << (sb ? fmt("%.3f", num((*sb)["success_rate"])) : "-") << " | " << fmt("%.4g", 1e3 * ta) << " | "
       << fmt("%.4g", 1e3 * tb) << " | " << fmt("%.3f", tb / ta) << " | " << fmt("%.6g", median(sa, "cost"))
       << " | " << fmt("%.6g", median(sb, "cost")) << " | " << fmt("%.6g", median(sa, "expansions")) << " | "
       << fmt("%.6g", median(sb, "expansions")) << " |\n";
  }
  return os.str();
}

}  // namespace sarbench::eval
