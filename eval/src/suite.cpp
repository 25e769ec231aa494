#include "sarbench/eval/suite.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/maps/generators.hpp"

namespace sarbench::eval {

namespace {

// The seed paper's Table II on generated worlds (results/measurements/table2.md). Kept in the binary so that
// `sarbench bench` with no suite reproduces it anywhere; `sarbench bench --print-suite` prints it.
constexpr const char* kTable2Suite =
    R"json(// sarbench built-in suite "table2": the seed paper's Table II on generated forests.
// Every front end into the EGO optimizer (the paper's pipeline), on seeded forest worlds:
//  - forest-local: EGO's local replanning queries (a free start at 1 m height, the goal 7.5 m away, the
//    planning horizon of EGO-Planner), one plan each;
//  - forest-3m: random queries between free points 2.5 to 3.5 m apart (the ~3 m mission Table II implies:
//    time x speed = 3.0-3.1 m in every row), one plan each;
//  - forest-3m-missions: 40 closed-loop missions of 3 m at 1 m height (unknown world, depth camera,
//    replanning, modelled compute latency: the vehicle waits for its plans);
//  - forest-crossing: 36 m crossings of the forest at 1 m height flown as missions (EGO's classic experiment).
// The depth camera casts a ray every 1 degree here (the mission command's default is 0.5) to keep this job
// about three minutes long.
// Every run is bounded by work, not by the clock, so every column but the timings is the same on an idle and
// on a loaded machine: the OMPL front ends stop after a budget of motion checks, state checks and
// iterations (each reached within about 2 s here); the optimizer after 20,000 cost evaluations; the
// 60 s time limit is only a safety net.
{
  "name": "table2",
  "description": "Seed paper Table II: bidirectional A*, kinodynamic A*, Dijkstra (plus A*, OMPL RRT* and BIT*) into the EGO optimizer on seeded forests, as single plans and as closed-loop missions",
  "seed": 1,
  "trials": 1,
  "time_limit_s": 60,
  "worlds": [
    {"name": "forest-local", "source": "forest:seed=1", "inflate_m": 0.099,
     "planners": ["bidir_astar", "kino_astar", "dijkstra", "astar", "ompl_rrtstar", "ompl_bitstar"],
     "queries": {"local": 100, "length_m": 7.5, "height_m": 1.0}},
    {"name": "forest-3m", "source": "forest:seed=2", "inflate_m": 0.099,
     "planners": ["bidir_astar", "kino_astar", "dijkstra", "astar", "ompl_rrtstar", "ompl_bitstar"],
     "queries": {"random": 100, "min_distance_m": 2.5, "max_distance_m": 3.5}},
    {"name": "forest-3m-missions", "source": "forest:seed=2", "inflate_m": 0.099,
     "planners": ["bidir_astar mission", "kino_astar mission", "dijkstra mission", "astar mission"],
     "queries": {"local": 40, "length_m": 3.0, "height_m": 1.0}},
    {"name": "forest-crossing", "source": "forest:seed=1", "inflate_m": 0.099,
     "planners": ["bidir_astar mission", "kino_astar mission", "dijkstra mission", "astar mission"],
     "queries": {"local": 5, "length_m": 36, "height_m": 1.0}}
  ],
  "planners": [
    {"label": "bidir_astar", "planner": "bidir_astar", "optimizer": "ego"},
    {"label": "kino_astar", "planner": "kino_astar", "optimizer": "ego"},
    {"label": "dijkstra", "planner": "dijkstra", "optimizer": "ego"},
    {"label": "astar", "planner": "astar", "optimizer": "ego"},
    {"label": "ompl_rrtstar", "planner": "ompl:RRTstar", "optimizer": "ego", "expansion_budget": 2000000,
     "params": {"max_iterations": 200000, "max_states": 200000}},
    {"label": "ompl_bitstar", "planner": "ompl:BITstar", "optimizer": "ego", "expansion_budget": 1000000,
     "params": {"max_iterations": 200000, "max_states": 50000}},
    {"label": "bidir_astar mission", "planner": "bidir_astar", "optimizer": "ego", "mode": "mission"},
    {"label": "kino_astar mission", "planner": "kino_astar", "optimizer": "ego", "mode": "mission"},
    {"label": "dijkstra mission", "planner": "dijkstra", "optimizer": "ego", "mode": "mission"},
    {"label": "astar mission", "planner": "astar", "optimizer": "ego", "mode": "mission"}
  ],
  "mission": {"sensor": {"preset": "d435i", "ray_step_deg": 1.0}, "latency": "work", "guide": "line"},
  "ratios": [
    {"numerator": "bidir_astar", "denominator": "astar", "metric": "front_end_time_s"},
    {"numerator": "bidir_astar", "denominator": "astar", "metric": "expansions"},
    {"numerator": "bidir_astar", "denominator": "astar", "metric": "plan_time_s"},
    {"numerator": "bidir_astar mission", "denominator": "astar mission", "metric": "mission_duration_s"},
    {"numerator": "bidir_astar mission", "denominator": "astar mission", "metric": "modelled_planning_s"}
  ]
}
)json";

std::string fmt_number(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

// A strict view of one JSON object: every key must be read, types are checked, errors name the field.
class Fields {
 public:
  Fields(const nlohmann::json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) throw InputError(where_, "expected an object");
  }
  ~Fields() = default;
  Fields(const Fields&) = delete;
  Fields& operator=(const Fields&) = delete;

  bool has(const std::string& k) const { return j_.contains(k) && !j_.at(k).is_null(); }
  std::string path(const std::string& k) const { return where_ + "." + k; }

  const nlohmann::json& raw(const std::string& k) {
    used_.insert(k);
    return j_.at(k);
  }
  std::string str(const std::string& k, const std::string& def) {
    if (!has(k)) return used(k), def;
    const auto& v = raw(k);
    if (!v.is_string()) throw InputError(path(k), "expected a string");
    return v.get<std::string>();
  }
  double num(const std::string& k, double def) {
    if (!has(k)) return used(k), def;
    const auto& v = raw(k);
    if (!v.is_number()) throw InputError(path(k), "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) throw InputError(path(k), "expected a finite number");
    return x;
  }
  std::int64_t integer(const std::string& k, std::int64_t def) {
    if (!has(k)) return used(k), def;
    const auto& v = raw(k);
    if (!v.is_number_integer()) throw InputError(path(k), "expected an integer");
    return v.get<std::int64_t>();
  }
  bool boolean(const std::string& k, bool def) {
    if (!has(k)) return used(k), def;
    const auto& v = raw(k);
    if (!v.is_boolean()) throw InputError(path(k), "expected true or false");
    return v.get<bool>();
  }
  /// Fails on keys that were never read.
  void done() const {
    for (const auto& [k, v] : j_.items())
      if (!used_.count(k)) throw InputError(path(k), "unknown key");
  }

 private:
  void used(const std::string& k) { used_.insert(k); }
  const nlohmann::json& j_;
  std::string where_;
  std::set<std::string> used_;
};

std::string expand_env(const std::string& s, const std::string& where) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '$' && i + 1 < s.size() && s[i + 1] == '{') {
      const auto end = s.find('}', i);
      if (end == std::string::npos) throw InputError(where, "unterminated ${ in '" + s + "'");
      const std::string var = s.substr(i + 2, end - i - 2);
      const char* v = std::getenv(var.c_str());
      if (!v) throw InputError(where, "environment variable " + var + " is not set");
      out += v;
      i = end;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string resolve_path(const std::string& p, const std::string& base_dir) {
  if (p.empty() || base_dir.empty() || std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

std::string setting_value(const nlohmann::json& v, const std::string& where) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (v.is_number()) return fmt_number(v.get<double>());
  throw InputError(where, "expected a string, number or boolean");
}

QuerySpec parse_queries(const nlohmann::json& j, const std::string& where, const std::string& base_dir) {
  Fields f(j, where);
  QuerySpec q;
  const int kinds = f.has("file") + f.has("random") + f.has("local");
  if (kinds != 1) throw InputError(where, "expected exactly one of file, random or local");
  if (f.has("file")) {
    q.kind = QuerySpec::Kind::kFile;
    q.file = resolve_path(expand_env(f.str("file", ""), f.path("file")), base_dir);
    q.map_id = static_cast<int>(f.integer("map_id", -1));
  } else if (f.has("random")) {
    q.kind = QuerySpec::Kind::kRandom;
    q.count = static_cast<int>(f.integer("random", 10));
    q.min_distance_m = f.num("min_distance_m", 0.0);
    q.max_distance_m = f.num("max_distance_m", 1e300);
    if (q.max_distance_m < q.min_distance_m)
      throw InputError(f.path("max_distance_m"), "expected >= min_distance_m");
  } else {
    q.kind = QuerySpec::Kind::kLocal;
    q.count = static_cast<int>(f.integer("local", 10));
    q.length_m = f.num("length_m", 7.5);
    q.height_m = f.num("height_m", 1.0);
    if (q.length_m <= 0) throw InputError(f.path("length_m"), "expected a positive length");
  }
  if (q.kind != QuerySpec::Kind::kFile && q.count < 1)
    throw InputError(where + (q.kind == QuerySpec::Kind::kRandom ? ".random" : ".local"),
                     "expected a positive count");
  if (f.has("seed")) {
    const std::int64_t s = f.integer("seed", 0);
    if (s < 0) throw InputError(f.path("seed"), "expected a non-negative integer");
    q.seed = static_cast<std::uint64_t>(s);
  } else {
    f.integer("seed", 0);
  }
  q.stride = static_cast<int>(f.integer("stride", 1));
  if (q.stride < 1) throw InputError(f.path("stride"), "expected a positive integer");
  q.sample = static_cast<int>(f.integer("sample", -1));
  if (q.sample < -1) throw InputError(f.path("sample"), "expected -1 (all) or a count >= 0");
  q.max = static_cast<int>(f.integer("max", -1));
  f.done();
  return q;
}

PlannerConfig parse_config(const nlohmann::json& j, const std::string& where,
                           const planners::PlannerRegistry& registry) {
  Fields f(j, where);
  PlannerConfig c;
  c.registry = &registry;
  c.name = f.str("planner", "");
  if (c.name.empty()) throw InputError(f.path("planner"), "expected a planner name (see sarbench planners)");
  c.label = f.str("label", c.name);
  const auto choice = [&](const char* key, const auto& choices, auto def) {
    return choices.template parse<InputError>(f.str(key, choices.name(def)), f.path(key));
  };
  c.optimizer = choice("optimizer", kOptimizerKinds, OptimizerKind::kNone);
  c.init = choice("init", kEgoInits, EgoInit::kFrontEnd);
  c.segment_search = f.str("segment_search", "");
  c.mode = choice("mode", kRunModes, RunMode::kPlan);
  c.expansion_budget = f.integer("expansion_budget", -1);
  if (c.expansion_budget < -1)
    throw InputError(f.path("expansion_budget"), "expected -1 (the suite's) or >= 0");
  if (f.has("params")) {
    const auto& p = f.raw("params");
    if (!p.is_object()) throw InputError(f.path("params"), "expected an object of parameter values");
    for (const auto& [k, v] : p.items())
      c.settings.push_back(c.name + "." + k + "=" + setting_value(v, f.path("params") + "." + k));
  } else {
    f.str("params", "");
  }
  if (f.has("ego")) {
    const auto& p = f.raw("ego");
    if (!p.is_object()) throw InputError(f.path("ego"), "expected an object of optimizer parameter values");
    for (const auto& [k, v] : p.items())
      c.ego_settings.push_back("ego." + k + "=" + setting_value(v, f.path("ego") + "." + k));
  } else {
    f.str("ego", "");
  }
  f.done();
  try {
    validate_config(c);
  } catch (const UsageError& e) {
    throw InputError(where, e.where() + ": " + e.what());
  }
  return c;
}

}  // namespace

nlohmann::json queries_json(const QuerySpec& q, std::uint64_t suite_seed) {
  nlohmann::json j;
  switch (q.kind) {
    case QuerySpec::Kind::kFile:
      j = {{"file", q.file}, {"map_id", q.map_id}};
      break;
    case QuerySpec::Kind::kRandom:
      j = {{"random", q.count}, {"min_distance_m", q.min_distance_m}, {"seed", q.seed.value_or(suite_seed)}};
      if (q.max_distance_m < 1e300) j["max_distance_m"] = q.max_distance_m;
      break;
    case QuerySpec::Kind::kLocal:
      j = {{"local", q.count},
           {"length_m", q.length_m},
           {"height_m", q.height_m},
           {"seed", q.seed.value_or(suite_seed)}};
      break;
  }
  j["stride"] = q.stride;
  if (q.sample >= 0) {
    j["sample"] = q.sample;
    j["seed"] = q.seed.value_or(suite_seed);
  }
  j["max"] = q.max;
  return j;
}

namespace {

std::size_t apply_stride(std::size_t n, const QuerySpec& q) {
  std::size_t k = (n + static_cast<std::size_t>(q.stride) - 1) / static_cast<std::size_t>(q.stride);
  if (q.sample >= 0) k = std::min(k, static_cast<std::size_t>(q.sample));
  if (q.max >= 0) k = std::min(k, static_cast<std::size_t>(q.max));
  return k;
}

// k of the queries chosen uniformly (a partial Fisher-Yates shuffle of their indices: one Rng::below draw
// per chosen query, from the first position on), returned in their original order.
std::vector<Query> sample_in_order(std::vector<Query> all, std::size_t k, std::uint64_t seed) {
  if (k >= all.size()) return all;
  std::vector<std::size_t> idx(all.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  Rng rng(mix_seed(seed, fnv1a("query sample")));
  for (std::size_t i = 0; i < k; ++i) std::swap(idx[i], idx[i + rng.below(idx.size() - i)]);
  idx.resize(k);
  std::sort(idx.begin(), idx.end());
  std::vector<Query> out;
  out.reserve(k);
  for (const std::size_t i : idx) out.push_back(std::move(all[i]));
  return out;
}

}  // namespace

nlohmann::json json_scalar(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  return j.is_number() ? j : nlohmann::json(text);
}

maps::LoadOptions WorldSpec::load_options() const {
  maps::LoadOptions l;
  l.resolution_m = resolution_m;
  l.pcd_margin_m = margin_m;
  l.memory_budget_bytes = static_cast<std::size_t>(memory_budget_mib * 1024.0 * 1024.0);
  l.extra_planes = maps::CollisionMap::construction_planes(inflation(), unknown_policy());
  return l;
}

std::string WorldSpec::load_key() const {
  return nlohmann::json({source, resolution_m ? nlohmann::json(*resolution_m) : nlohmann::json(nullptr),
                         margin_m, memory_budget_mib, inflate_m, kernel, unknown})
      .dump();
}

maps::InflationOptions WorldSpec::inflation() const {
  maps::InflationOptions i;
  i.radius_m = inflate_m;
  const auto k = maps::inflation_kernel_from_string(kernel);
  if (!k) throw UsageError("--kernel", "expected cube or sphere, got '" + kernel + "'");
  i.kernel = *k;
  return i;
}

maps::UnknownPolicy WorldSpec::unknown_policy() const {
  const auto p = maps::unknown_policy_from_string(unknown);
  if (!p) throw UsageError("--unknown", "expected free or occupied, got '" + unknown + "'");
  return *p;
}

namespace {

// The suite's name, seed, trials and the settings of every run.
void parse_run_settings(Fields& f, Suite& s) {
  s.name = f.str("name", "custom");
  s.description = f.str("description", "");
  const std::int64_t seed = f.integer("seed", 1);
  if (seed < 0) throw InputError(f.path("seed"), "expected a non-negative integer");
  s.seed = static_cast<std::uint64_t>(seed);
  s.trials = static_cast<int>(f.integer("trials", 1));
  if (s.trials < 1) throw InputError(f.path("trials"), "expected a positive integer");
  s.run.time_limit_s = f.num("time_limit_s", 10.0);
  if (s.run.time_limit_s <= 0)
    throw InputError(f.path("time_limit_s"), "expected a positive number of seconds");
  s.run.expansion_budget = f.integer("expansion_budget", -1);
  s.run.snap_radius_m = f.num("snap_radius_m", 0.0);
  s.run.optimal_tolerance = f.num("optimal_tolerance", 1e-9);
  s.run.save_paths = f.boolean("save_paths", false);
  s.run.save_trajectories = f.boolean("save_trajectories", false);
}

// worlds[i] at `wp`: its source, loading options, planners and queries (else the suite's).
WorldSpec parse_world(const nlohmann::json& j, const std::string& wp, const std::string& base_dir,
                      const std::optional<QuerySpec>& default_queries, std::set<std::string>& names) {
  Fields wf(j, wp);
  WorldSpec w;
  w.source = expand_env(wf.str("source", ""), wf.path("source"));
  if (w.source.empty()) throw InputError(wf.path("source"), "expected a world file or generator spec");
  if (!maps::is_generator_spec(w.source)) w.source = resolve_path(w.source, base_dir);
  w.name = wf.str("name", std::filesystem::path(w.source).filename().string());
  if (!names.insert(w.name).second)
    throw InputError(wf.path("name"), "duplicate world name '" + w.name + "'");
  if (wf.has("resolution_m")) {
    w.resolution_m = wf.num("resolution_m", 0.0);
    if (*w.resolution_m <= 0) throw InputError(wf.path("resolution_m"), "expected a positive voxel size");
  } else {
    wf.num("resolution_m", 0.0);
  }
  w.margin_m = wf.num("margin_m", 0.5);
  w.inflate_m = wf.num("inflate_m", 0.0);
  if (w.inflate_m < 0) throw InputError(wf.path("inflate_m"), "expected a non-negative radius");
  w.kernel = wf.str("kernel", "cube");
  w.unknown = wf.str("unknown", "free");
  w.memory_budget_mib = wf.num("memory_budget_mib", 4096);
  if (!maps::inflation_kernel_from_string(w.kernel))
    throw InputError(wf.path("kernel"), "expected cube or sphere");
  if (!maps::unknown_policy_from_string(w.unknown))
    throw InputError(wf.path("unknown"), "expected free or occupied");
  if (wf.has("planners")) {
    const auto& pl = wf.raw("planners");
    if (!pl.is_array()) throw InputError(wf.path("planners"), "expected an array of planner labels");
    for (const auto& l : pl) {
      if (!l.is_string()) throw InputError(wf.path("planners"), "expected an array of planner labels");
      w.planners.push_back(l.get<std::string>());
    }
  } else {
    wf.str("planners", "");
  }
  if (wf.has("queries"))
    w.queries = parse_queries(wf.raw("queries"), wf.path("queries"), base_dir);
  else if (default_queries)
    w.queries = *default_queries, wf.str("queries", "");
  else
    throw InputError(wf.path("queries"), "expected the world's queries (or suite-level queries)");
  wf.done();
  return w;
}

std::vector<WorldSpec> parse_worlds(Fields& f, const std::string& base_dir) {
  std::optional<QuerySpec> default_queries;
  if (f.has("queries"))
    default_queries = parse_queries(f.raw("queries"), f.path("queries"), base_dir);
  else
    f.str("queries", "");
  if (!f.has("worlds") || !f.raw("worlds").is_array() || f.raw("worlds").empty())
    throw InputError(f.path("worlds"), "expected a non-empty array of worlds");
  std::vector<WorldSpec> out;
  std::set<std::string> names;
  const auto& worlds = f.raw("worlds");
  for (std::size_t i = 0; i < worlds.size(); ++i) {
    out.push_back(parse_world(worlds[i], f.path("worlds") + "[" + std::to_string(i) + "]", base_dir,
                              default_queries, names));
  }
  return out;
}

// The planner configurations, with unique labels; every world's planners must name one.
std::vector<PlannerConfig> parse_configs(Fields& f, const std::vector<WorldSpec>& worlds,
                                         const planners::PlannerRegistry& registry) {
  if (!f.has("planners") || !f.raw("planners").is_array() || f.raw("planners").empty())
    throw InputError(f.path("planners"), "expected a non-empty array of planner configurations");
  std::vector<PlannerConfig> out;
  std::set<std::string> labels;
  const auto& configs = f.raw("planners");
  for (std::size_t i = 0; i < configs.size(); ++i) {
    const std::string cp = f.path("planners") + "[" + std::to_string(i) + "]";
    PlannerConfig c = parse_config(configs[i], cp, registry);
    if (!labels.insert(c.label).second) throw InputError(cp + ".label", "duplicate label '" + c.label + "'");
    out.push_back(c);
  }
  for (std::size_t i = 0; i < worlds.size(); ++i)
    for (const std::string& l : worlds[i].planners)
      if (!labels.count(l))
        throw InputError(f.path("worlds") + "[" + std::to_string(i) + "].planners",
                         "names no planner label: '" + l + "'");
  return out;
}

// The mission block: every mission option but the per-run ones; a work profile file relative to base_dir.
sim::MissionOptions parse_mission_block(Fields& f, const std::string& base_dir) {
  if (!f.has("mission")) {
    f.str("mission", "");
    return {};
  }
  const nlohmann::json& mj = f.raw("mission");
  // Set per run, not per suite: the run's seed, the world's inflation; bench keeps no traces.
  if (mj.is_object())
    for (const char* k : {"seed", "inflate_m", "trace"})
      if (mj.contains(k))
        throw InputError(f.path("mission") + "." + k,
                         "set per run (the run's seed, the world's inflate_m; bench records no traces)");
  const auto load_profile = [&](const std::string& file, const std::string& field) {
    const std::string path = resolve_path(expand_env(file, field), base_dir);
    nlohmann::json profile = read_json_file(path);
    sim::check_work_profile(profile, path);
    return profile;
  };
  return sim::mission_options_from_json(mj, f.path("mission"), {}, load_profile);
}

std::vector<RatioSpec> parse_ratios(Fields& f, const std::vector<PlannerConfig>& configs) {
  if (!f.has("ratios")) {
    f.str("ratios", "");
    return {};
  }
  std::set<std::string> labels;
  for (const PlannerConfig& c : configs) labels.insert(c.label);
  const auto& rs = f.raw("ratios");
  if (!rs.is_array()) throw InputError(f.path("ratios"), "expected an array");
  std::vector<RatioSpec> out;
  for (std::size_t i = 0; i < rs.size(); ++i) {
    Fields rf(rs[i], f.path("ratios") + "[" + std::to_string(i) + "]");
    RatioSpec r{rf.str("numerator", ""), rf.str("denominator", ""), rf.str("metric", "time_s")};
    for (const std::string* l : {&r.numerator, &r.denominator})
      if (!labels.count(*l))
        throw InputError(rf.path(l == &r.numerator ? "numerator" : "denominator"),
                         "names no planner label: '" + *l + "'");
    rf.done();
    out.push_back(r);
  }
  return out;
}

}  // namespace

Suite parse_suite(const nlohmann::json& j, const std::string& where, const std::string& base_dir,
                  const planners::PlannerRegistry& registry) {
  Fields f(j, where);
  Suite s;
  parse_run_settings(f, s);
  s.worlds = parse_worlds(f, base_dir);
  s.configs = parse_configs(f, s.worlds, registry);
  s.mission = parse_mission_block(f, base_dir);
  s.ratios = parse_ratios(f, s.configs);
  f.done();
  return s;
}

Suite load_suite_file(const std::string& path, const planners::PlannerRegistry& registry) {
  const std::string text = read_input_file(path, "suite file");
  check_json_depth(path, text);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the offset of the error: report the line.
    const std::size_t upto = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(upto), '\n');
    throw InputError(
        at_line(path, line),
        "invalid JSON (" + std::string(e.what()).substr(std::string(e.what()).rfind(':') + 2) + ")");
  } catch (const nlohmann::json::exception& e) {  // out_of_range 406: a number beyond double, e.g. 1e999
    const std::string what = e.what();
    throw InputError(path, "invalid JSON (" + what.substr(what.find(']') + 2) + ")");
  }
  return parse_suite(j, path, std::filesystem::path(path).parent_path().string(), registry);
}

std::vector<std::string> builtin_suite_names() {
  return {"table2"};
}

std::string builtin_suite_text(const std::string& name) {
  if (name == "table2") return kTable2Suite;
  throw UsageError("suite", "unknown built-in suite '" + name + "' (built in: table2)");
}

Suite builtin_suite(const std::string& name) {
  return parse_suite(nlohmann::json::parse(builtin_suite_text(name), nullptr, true, true), "builtin:" + name);
}

Suite select_configs(Suite s, const std::vector<std::string>& labels, const std::string& where) {
  if (labels.empty()) throw UsageError(where, "expected at least one configuration label");
  std::string have;
  for (const PlannerConfig& c : s.configs) have += (have.empty() ? "" : ", ") + c.label;
  const auto kept = [&](const std::string& label) {
    return std::find(labels.begin(), labels.end(), label) != labels.end();
  };
  for (const std::string& l : labels)
    if (std::none_of(s.configs.begin(), s.configs.end(),
                     [&](const PlannerConfig& c) { return c.label == l; }))
      throw UsageError(where,
                       "'" + l + "' is not a configuration of suite '" + s.name + "' (it has: " + have + ")");
  std::erase_if(s.configs, [&](const PlannerConfig& c) { return !kept(c.label); });
  std::erase_if(s.worlds, [&](WorldSpec& w) {
    if (w.planners.empty()) return false;
    std::erase_if(w.planners, [&](const std::string& l) { return !kept(l); });
    return w.planners.empty();
  });
  std::erase_if(s.ratios, [&](const RatioSpec& r) { return !kept(r.numerator) || !kept(r.denominator); });
  if (s.worlds.empty())
    throw UsageError(where, "no world of suite '" + s.name + "' runs these configurations");
  return s;
}

namespace {

// The suite's mission options: every option but those each run sets (docs/suites.md).
nlohmann::json mission_json(const sim::MissionOptions& m) {
  nlohmann::json j = sim::to_json(m);
  for (const char* k : {"seed", "inflate_m", "trace"}) j.erase(k);
  return j;
}

nlohmann::json ratios_json(const std::vector<RatioSpec>& ratios) {
  nlohmann::json out = nlohmann::json::array();
  for (const RatioSpec& r : ratios)
    out.push_back({{"numerator", r.numerator}, {"denominator", r.denominator}, {"metric", r.metric}});
  return out;
}

// name, description, seed, trials and the run options, with `worlds`, `planners` and the shared blocks.
nlohmann::json suite_fields(const Suite& s, nlohmann::json worlds, nlohmann::json configs) {
  return {{"name", s.name},
          {"description", s.description},
          {"seed", s.seed},
          {"trials", s.trials},
          {"time_limit_s", s.run.time_limit_s},
          {"expansion_budget", s.run.expansion_budget},
          {"snap_radius_m", s.run.snap_radius_m},
          {"optimal_tolerance", s.run.optimal_tolerance},
          {"save_paths", s.run.save_paths},
          {"save_trajectories", s.run.save_trajectories},
          {"worlds", std::move(worlds)},
          {"planners", std::move(configs)},
          {"ratios", ratios_json(s.ratios)},
          {"mission", mission_json(s.mission)}};
}

}  // namespace

nlohmann::json suite_input_json(const Suite& s) {
  nlohmann::json worlds = nlohmann::json::array();
  for (const WorldSpec& w : s.worlds) {
    nlohmann::json j = {{"name", w.name},
                        {"source", w.source},
                        {"margin_m", w.margin_m},
                        {"inflate_m", w.inflate_m},
                        {"kernel", w.kernel},
                        {"unknown", w.unknown},
                        {"memory_budget_mib", w.memory_budget_mib},
                        {"queries", queries_json(w.queries, s.seed)}};
    if (w.resolution_m) j["resolution_m"] = *w.resolution_m;
    if (!w.planners.empty()) j["planners"] = w.planners;
    worlds.push_back(j);
  }
  // "prefix.name=value" settings as the suite's {name: value} objects.
  const auto settings_object = [](const std::vector<std::string>& settings) {
    nlohmann::json o = nlohmann::json::object();
    for (const std::string& t : settings) {
      const auto eq = t.find('='), dot = t.rfind('.', eq);
      o[t.substr(dot + 1, eq - dot - 1)] = t.substr(eq + 1);
    }
    return o;
  };
  nlohmann::json configs = nlohmann::json::array();
  for (const PlannerConfig& c : s.configs) {
    nlohmann::json j = {{"label", c.label},
                        {"planner", c.name},
                        {"optimizer", to_string(c.optimizer)},
                        {"init", to_string(c.init)},
                        {"mode", to_string(c.mode)},
                        {"params", settings_object(c.settings)},
                        {"ego", settings_object(c.ego_settings)}};
    if (!c.segment_search.empty()) j["segment_search"] = c.segment_search;
    if (c.expansion_budget >= 0) j["expansion_budget"] = c.expansion_budget;
    configs.push_back(j);
  }
  return suite_fields(s, worlds, configs);
}

nlohmann::json suite_json(const Suite& s) {
  nlohmann::json worlds = nlohmann::json::array();
  for (const WorldSpec& w : s.worlds) {
    worlds.push_back(
        {{"name", w.name},
         {"source", w.source},
         {"resolution_m", w.resolution_m ? nlohmann::json(*w.resolution_m) : nlohmann::json(nullptr)},
         {"margin_m", w.margin_m},
         {"inflate_m", w.inflate_m},
         {"kernel", w.kernel},
         {"unknown", w.unknown},
         {"memory_budget_mib", w.memory_budget_mib},
         {"planners", w.planners},
         {"queries", queries_json(w.queries, s.seed)}});
  }
  nlohmann::json configs = nlohmann::json::array();
  for (const PlannerConfig& c : s.configs) configs.push_back(config_json(c));
  nlohmann::json j = suite_fields(s, worlds, configs);
  j["input"] = suite_input_json(s);
  return j;
}

std::vector<int> Suite::configs_of(std::size_t w) const {
  std::vector<int> out;
  for (std::size_t c = 0; c < configs.size(); ++c) {
    const auto& f = worlds[w].planners;
    if (f.empty() || std::find(f.begin(), f.end(), configs[c].label) != f.end())
      out.push_back(static_cast<int>(c));
  }
  return out;
}

std::string suite_fingerprint(const Suite& s) {
  const std::string text = suite_json(s).dump();
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

nlohmann::json world_json(const maps::LoadedWorld& w, const maps::CollisionMap* map, double inflate_m,
                          const std::string& kernel, const std::string& unknown) {
  const maps::GridGeometry& g = w.grid.geometry();
  const maps::VoxelCounts c = w.grid.counts();
  const maps::Vec3 ext = g.extent();
  nlohmann::json j = {
      {"source", w.report.source},
      {"format", maps::to_string(w.report.format)},
      {"resolution_m", g.resolution},
      {"origin_m", {g.origin.x(), g.origin.y(), g.origin.z()}},
      {"size_voxels", {g.size.x(), g.size.y(), g.size.z()}},
      {"size_m", {ext.x(), ext.y(), ext.z()}},
      {"voxels",
       {{"total", g.num_voxels()}, {"free", c.free}, {"occupied", c.occupied}, {"unknown", c.unknown}}},
      {"unknown_policy", unknown},
      {"load_seconds", w.report.load_seconds},
      {"memory_bytes", {{"grid", w.grid.memory_bytes()}, {"collision_map", map ? map->memory_bytes() : 0}}},
      {"warnings", maps::planning_warnings(
                       w, maps::unknown_policy_from_string(unknown).value_or(maps::UnknownPolicy::kFree))},
  };
  if (map) {
    j["inflation"] = {{"requested_m", inflate_m},
                      {"kernel", kernel},
                      {"voxels", map->inflation_voxels()},
                      {"effective_m", map->effective_inflation_m()},
                      {"blocked_voxels", map->blocked_count()}};
  }
  if (!w.report.parameters.empty()) {
    nlohmann::json p = nlohmann::json::object();
    for (const auto& [k, v] : w.report.parameters) p[k] = json_scalar(v);
    j["generator"] = p;
  }
  if (w.report.format == maps::WorldFormat::kPcd || w.report.format == maps::WorldFormat::kPly)
    j["points"] = {{"read", w.report.points_read}, {"dropped_nonfinite", w.report.points_dropped_nonfinite}};
  if (w.report.format == maps::WorldFormat::kOctomapBinary ||
      w.report.format == maps::WorldFormat::kOctomapFull)
    j["tree"] = {{"resolution_m", w.report.tree_resolution_m},
                 {"nodes", w.report.tree_nodes},
                 {"leaves", w.report.tree_leaves}};
  return j;
}

LoadedSuiteWorld load_suite_world(const WorldSpec& spec) {
  LoadedSuiteWorld out;
  out.world = maps::load_world(spec.source, spec.load_options());
  out.map = std::make_unique<maps::CollisionMap>(out.world.grid, spec.inflation(), spec.unknown_policy());
  out.info = world_json(out.world, out.map.get(), spec.inflate_m, spec.kernel, spec.unknown);
  out.info["name"] = spec.name;
  return out;
}

std::vector<Query> make_queries(const WorldSpec& spec, const maps::CollisionMap& map,
                                std::uint64_t suite_seed) {
  const QuerySpec& q = spec.queries;
  const std::uint64_t seed = q.seed.value_or(suite_seed);
  std::vector<Query> all;
  switch (q.kind) {
    case QuerySpec::Kind::kFile:
      all = load_queries(q.file, map.geometry(), q.map_id);
      break;
    case QuerySpec::Kind::kRandom:
      all = random_queries(map, q.count, seed, q.min_distance_m, q.max_distance_m);
      break;
    case QuerySpec::Kind::kLocal:
      all = random_local_queries(map, q.count, seed, q.length_m, q.height_m);
      break;
  }
  std::vector<Query> picked;
  for (std::size_t i = 0; i < all.size(); i += static_cast<std::size_t>(q.stride)) picked.push_back(all[i]);
  if (q.sample >= 0) picked = sample_in_order(std::move(picked), static_cast<std::size_t>(q.sample), seed);
  if (q.max >= 0 && picked.size() > static_cast<std::size_t>(q.max))
    picked.resize(static_cast<std::size_t>(q.max));
  return picked;
}

std::size_t count_queries(const WorldSpec& spec) {
  const QuerySpec& q = spec.queries;
  if (q.kind != QuerySpec::Kind::kFile) return apply_stride(static_cast<std::size_t>(q.count), q);
  return apply_stride(load_queries(q.file, maps::GridGeometry{}, q.map_id).size(), q);
}

}  // namespace sarbench::eval
