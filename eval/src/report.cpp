#include "sarbench/eval/report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "json_field.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/eval/stats.hpp"

namespace sarbench::eval {

namespace {

constexpr const char* kPooled = "*";

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

nlohmann::json interval(const std::pair<double, double>& p) {
  return {p.first, p.second};
}

nlohmann::json sample_json(const std::vector<double>& v, std::uint64_t seed) {
  const SampleSummary s = summarize_sample(v, seed);
  return {{"n", s.n},       {"median", s.median}, {"p5", s.p5},   {"p95", s.p95},
          {"mean", s.mean}, {"min", s.min},       {"max", s.max}, {"median_ci95", interval(s.median_ci95)}};
}

std::vector<std::string> world_names(const nlohmann::json& suite) {
  std::vector<std::string> out;
  for (const auto& w : suite["worlds"]) out.push_back(w["name"].get<std::string>());
  return out;
}

std::vector<std::string> config_labels(const nlohmann::json& suite) {
  std::vector<std::string> out;
  for (const auto& c : suite["planners"]) out.push_back(c["label"].get<std::string>());
  return out;
}

std::uint64_t stat_seed(const nlohmann::json& suite, const std::string& what) {
  return mix_seed(suite["seed"].get<std::uint64_t>(), fnv1a(what));
}

}  // namespace

bool is_timing_key(const std::string& k) {
  return k == "time_s" || k == "times_s" || ends_with(k, "_time_s") || ends_with(k, "seconds") ||
         ends_with(k, "per_second") || k == "peak_rss_bytes";
}

nlohmann::json summarize_runs(const nlohmann::json& suite, const std::vector<nlohmann::json>& runs) {
  const std::vector<std::string> worlds = world_names(suite), labels = config_labels(suite);
  std::vector<std::string> groups = worlds;
  if (worlds.size() > 1) groups.push_back(kPooled);
  nlohmann::json out = nlohmann::json::array();
  for (const std::string& world : groups) {
    for (std::size_t ci = 0; ci < labels.size(); ++ci) {
      const std::string& label = labels[ci];
      std::int64_t n = 0, ok = 0, with_ref = 0, matched = 0;
      std::map<std::string, std::int64_t> statuses;
      std::map<std::string, std::vector<double>> metrics;
      for (const auto& r : runs) {
        if (r["config"] != label || (world != kPooled && r["world"] != world)) continue;
        ++n;
        ++statuses[r["status"].get<std::string>()];
        if (r.contains("reference_cost")) {
          ++with_ref;
          matched += r.value("matches_reference", false);
        }
        if (!r["success"].get<bool>()) continue;
        ++ok;
        for (const auto& [k, v] : r["metrics"].items())
          if (v.is_number()) metrics[k].push_back(v.get<double>());
      }
      if (n == 0) continue;  // not run on this world
      nlohmann::json m = nlohmann::json::object();
      for (const auto& [k, v] : metrics)
        m[k] = sample_json(v, stat_seed(suite, world + "/" + label + "/" + k));
      const auto& cfg = suite["planners"][ci];
      nlohmann::json s = {
          {"world", world},
          {"config", label},
          {"planner", cfg["planner"]},
          {"optimizer", cfg["optimizer"].is_null() ? nlohmann::json(nullptr) : cfg["optimizer"]["name"]},
          {"runs", n},
          {"successes", ok},
          {"success_rate", n ? double(ok) / double(n) : 0.0},
          {"success_ci95", interval(wilson_interval(ok, n))},
          {"statuses", statuses},
          {"metrics", m}};
      if (with_ref) s["matched_reference"] = double(matched) / double(with_ref);
      out.push_back(s);
    }
  }
  return out;
}

nlohmann::json summarize_ratios(const nlohmann::json& suite, const std::vector<nlohmann::json>& runs) {
  const std::vector<std::string> worlds = world_names(suite), labels = config_labels(suite);
  std::vector<std::tuple<std::string, std::string, std::string>> specs;  // numerator, denominator, metric
  for (std::size_t i = 1; i < labels.size(); ++i)
    for (const char* m : {"time_s", "expansions"}) specs.emplace_back(labels[i], labels[0], m);
  for (const auto& r : suite["ratios"]) {
    auto t = std::make_tuple(r["numerator"].get<std::string>(), r["denominator"].get<std::string>(),
                             r["metric"].get<std::string>());
    if (std::find(specs.begin(), specs.end(), t) == specs.end()) specs.push_back(t);
  }
  // (world, query, trial) -> config -> record
  using Key = std::tuple<std::string, int, int>;
  std::map<Key, std::map<std::string, const nlohmann::json*>> by_key;
  for (const auto& r : runs)
    by_key[{r["world"].get<std::string>(), r["query"].get<int>(), r["trial"].get<int>()}]
          [r["config"].get<std::string>()] = &r;
  std::vector<std::string> groups = worlds;
  if (worlds.size() > 1) groups.push_back(kPooled);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [num, den, metric] : specs) {
    for (const std::string& world : groups) {
      std::vector<double> ratios;
      for (const auto& [key, cfgs] : by_key) {
        if (world != kPooled && std::get<0>(key) != world) continue;
        const auto a = cfgs.find(num), b = cfgs.find(den);
        if (a == cfgs.end() || b == cfgs.end()) continue;
        const nlohmann::json &ra = *a->second, &rb = *b->second;
        if (!ra["success"].get<bool>() || !rb["success"].get<bool>()) continue;
        if (!ra["metrics"].contains(metric) || !rb["metrics"].contains(metric)) continue;
        double x = ra["metrics"][metric].get<double>(), y = rb["metrics"][metric].get<double>();
        if (metric == "expansions") x = std::max(1.0, x), y = std::max(1.0, y);  // zero-expansion runs
        if (!(x > 0) || !(y > 0)) continue;
        ratios.push_back(x / y);
      }
      if (ratios.empty()) continue;
      const std::string what = world + "/" + num + "/" + den + "/" + metric;
      const SampleSummary s = summarize_sample(ratios, stat_seed(suite, what));
      out.push_back({{"world", world},
                     {"numerator", num},
                     {"denominator", den},
                     {"metric", metric},
                     {"pairs", s.n},
                     {"median", s.median},
                     {"geometric_mean", geometric_mean(ratios)},
                     {"p5", s.p5},
                     {"p95", s.p95},
                     {"median_ci95", interval(s.median_ci95)}});
    }
  }
  return out;
}

nlohmann::json build_report(ReportInputs in) {
  std::sort(in.runs.begin(), in.runs.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["run"].get<std::size_t>() < b["run"].get<std::size_t>();
  });
  nlohmann::json worlds = nlohmann::json::array();
  for (const auto& w : in.suite["worlds"]) {
    const std::string name = w["name"].get<std::string>();
    if (in.worlds.contains(name)) worlds.push_back(in.worlds[name]);
  }
  std::sort(in.shards.begin(), in.shards.end(),
            [](const Shard& a, const Shard& b) { return a.index < b.index; });
  nlohmann::json shards = nlohmann::json::array();
  for (const Shard& s : in.shards) shards.push_back({s.index, s.count});
  nlohmann::json report = {{"schema_version", kReportSchemaVersion},
                           {"kind", "benchmark"},
                           {"provenance", in.provenance},
                           {"suite", in.suite},
                           {"suite_fingerprint", in.fingerprint},
                           {"matrix",
                            {{"runs_total", in.runs_total},
                             {"runs_present", in.runs.size()},
                             {"complete", in.runs.size() == in.runs_total},
                             {"shards", shards}}},
                           {"worlds", worlds},
                           {"wall_seconds", in.wall_seconds}};
  report["summary"] = summarize_runs(in.suite, in.runs);
  report["ratios"] = summarize_ratios(in.suite, in.runs);
  report["runs"] = std::move(in.runs);
  return report;
}

nlohmann::json read_json_file(const std::string& path) {
  const std::string text = read_input_file(path);
  check_json_depth(path, text);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) throw InputError(path, "invalid JSON");
  return j;
}

namespace {

bool is_journal(const std::string& path) {
  std::ifstream probe = open_input_file(path, "report or journal");
  std::string first;
  std::getline(probe, first);
  const nlohmann::json head = nlohmann::json::parse(first, nullptr, false);
  return !head.is_discarded() && head.is_object() && head.value("type", "") == "header";
}

// The fields of the recorded suite that summaries, tables and exports read.
void check_suite_block(const detail::Field& s) {
  s["name"].string();
  s["seed"].count();
  s["trials"].count();
  s["time_limit_s"].number();
  for (const detail::Field& w : s["worlds"].elements()) w["name"].string();
  for (const detail::Field& c : s["planners"].elements()) {
    c["label"].string();
    c["planner"].string();
    if (!c["optimizer"].json().is_null()) c["optimizer"]["name"].string();
  }
  for (const detail::Field& r : s["ratios"].elements()) {
    r["numerator"].string();
    r["denominator"].string();
    r["metric"].string();
  }
}

void check_run(const detail::Field& r) {
  r["run"].count();
  r["world"].string();
  r["planner"].string();
  r["config"].string();
  r["query"].count();
  r["trial"].count();
  r["success"].boolean();
  r["status"].string();
  for (const auto& m : r["metrics"].object().json().items())
    if (!m.value().is_number() && !m.value().is_null())
      r["metrics"][m.key().c_str()].fail("expected a number (or null)");
}

// A pair [lo, hi] of numbers, or nulls where no interval exists.
void check_interval(const detail::Field& f) {
  const std::vector<detail::Field> e = f.elements();
  if (e.size() != 2) f.fail("expected [lo, hi]");
  for (const detail::Field& x : e)
    if (!x.json().is_null()) x.number();
}

void check_summary_entry(const detail::Field& s) {
  s["world"].string();
  s["config"].string();
  s["planner"].string();
  if (!s["optimizer"].json().is_null()) s["optimizer"].string();
  s["runs"].count();
  s["successes"].count();
  s["success_rate"].number();
  check_interval(s["success_ci95"]);
  s["statuses"].object();
  for (const auto& item : s["metrics"].object().json().items()) {
    const detail::Field metric = s["metrics"][item.key().c_str()];
    metric["n"].count();
    for (const char* k : {"median", "mean", "p5", "p95"})
      if (!metric[k].json().is_null()) metric[k].number();
    check_interval(metric["median_ci95"]);
  }
}

Shard check_shard(const detail::Field& s) {
  const std::vector<detail::Field> e = s.elements();
  if (e.size() != 2) s.fail("expected [index, count]");
  e[0].count();
  e[1].count();
  const Shard shard{e[0].json().get<int>(), e[1].json().get<int>()};
  if (shard.count < 1 || shard.index >= shard.count) s.fail("expected [index, count] with index < count");
  return shard;
}

void check_report(const nlohmann::json& r, const std::string& path) {
  if (!r.is_object() || !r.contains("kind") || r["kind"] != "benchmark")
    throw InputError(path, "expected a benchmark report (kind benchmark) or a journal");
  // Schemas 3 and 4 changed no key a reader of runs uses (3 added suite.input and endpoint offsets, 4 the
  // full mission options): schema 2 and 3 reports read as before.
  const int version = r.contains("schema_version") && r["schema_version"].is_number_integer()
                          ? r["schema_version"].get<int>()
                          : 0;
  if (version < 2 || version > kReportSchemaVersion)
    throw InputError(path, "schema_version " + r.value("schema_version", nlohmann::json(0)).dump() +
                               " (expected 2 to " + std::to_string(kReportSchemaVersion) + ")");
  for (const char* k : {"suite", "matrix", "worlds", "runs", "summary"})
    if (!r.contains(k)) throw InputError(path, std::string("not a complete benchmark report (no ") + k + ")");
  // Every field a reader of reports relies on, checked once here and named when missing or mistyped.
  const detail::Field root(r, path);
  check_suite_block(root["suite"]);
  root["matrix"]["runs_total"].count();
  if (root["matrix"].has("shards"))
    for (const detail::Field& s : root["matrix"]["shards"].elements()) check_shard(s);
  for (const detail::Field& w : root["worlds"].elements()) w["name"].string();
  for (const detail::Field& run : root["runs"].elements()) check_run(run);
  root["matrix"]["runs_present"].count();
  for (const detail::Field& e : root["summary"].elements()) check_summary_entry(e);
  if (root.has("ratios"))  // schema 2 reports may lack them
    for (const detail::Field& q : root["ratios"].elements()) {
      for (const char* k : {"world", "metric", "numerator", "denominator"}) q[k].string();
      q["pairs"].count();
      for (const char* k : {"median", "geometric_mean", "p5", "p95"})
        if (!q[k].json().is_null()) q[k].number();
      check_interval(q["median_ci95"]);
    }
  if (root.has("provenance")) {  // what tables and exports print from it
    const detail::Field p = root["provenance"].object();
    for (const char* k :
         {"sarbench_version", "git_commit", "build_type", "compiler", "host", "cpu_model", "date"})
      if (p.has(k)) p[k].string();
    if (p.has("cores")) p["cores"].count();
    if (p.has("argv"))
      for (const detail::Field& a : p["argv"].elements()) a.string();
  }
}

}  // namespace

nlohmann::json read_report(const std::string& path, const nlohmann::json& provenance) {
  if (is_journal(path)) {
    ReportInputs in = read_report_inputs(path);
    in.provenance = provenance;
    return build_report(std::move(in));
  }
  nlohmann::json r = read_json_file(path);
  check_report(r, path);
  // Written by older versions or by hand: no provenance, no shard list (one unsharded run).
  if (!r.contains("provenance")) r["provenance"] = nlohmann::json::object();
  if (!r["matrix"].contains("shards")) r["matrix"]["shards"] = nlohmann::json::array({{0, 1}});
  if (!r.contains("ratios")) r["ratios"] = nlohmann::json::array();
  return r;
}

ReportInputs read_report_inputs(const std::string& path) {
  ReportInputs in;
  if (is_journal(path)) {
    Journal j = read_journal(path);
    const detail::Field header(j.header, path, "header");
    check_suite_block(header["suite"]);
    header["runs_total"].count();
    in.shards.push_back(check_shard(header["shard"]));
    for (std::size_t i = 0; i < j.runs.size(); ++i)
      check_run(detail::Field(j.runs[i], path, "runs[" + std::to_string(i) + "]"));
    in.suite = j.header["suite"];
    in.fingerprint = j.header.value("suite_fingerprint", "");
    in.worlds = j.worlds;
    in.runs = std::move(j.runs);
    in.runs_total = j.header["runs_total"].get<std::size_t>();
    return in;
  }
  const nlohmann::json r = read_json_file(path);
  check_report(r, path);
  in.suite = r["suite"];
  in.fingerprint = r.value("suite_fingerprint", "");
  for (const auto& w : r["worlds"]) in.worlds[w["name"].get<std::string>()] = w;
  in.runs = r["runs"].get<std::vector<nlohmann::json>>();
  in.runs_total = r["matrix"]["runs_total"].get<std::size_t>();
  if (r["matrix"].contains("shards"))
    for (const auto& s : detail::Field(r["matrix"]["shards"], path, "matrix.shards").elements())
      in.shards.push_back(check_shard(s));
  else
    in.shards.push_back({0, 1});
  in.wall_seconds = r.value("wall_seconds", 0.0);
  return in;
}

ReportInputs merge_inputs(const std::vector<std::string>& paths, std::vector<std::string>* warnings) {
  if (paths.empty()) throw UsageError("report merge", "give at least one report or journal");
  ReportInputs out;
  std::map<std::size_t, nlohmann::json> runs;
  std::set<std::pair<int, int>> shards;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    ReportInputs in = read_report_inputs(paths[i]);
    if (i == 0) {
      out.suite = in.suite;
      out.fingerprint = in.fingerprint;
      out.runs_total = in.runs_total;
    } else if (in.fingerprint != out.fingerprint) {
      throw InputError(paths[i], "another suite (fingerprint " + in.fingerprint + ", " + paths[0] + " has " +
                                     out.fingerprint + ")");
    }
    for (auto& [name, info] : in.worlds.items())
      if (!out.worlds.contains(name)) out.worlds[name] = info;
    for (const Shard& s : in.shards) shards.insert({s.index, s.count});
    out.wall_seconds += in.wall_seconds;
    for (auto& r : in.runs) {
      const std::size_t idx = r["run"].get<std::size_t>();
      const auto it = runs.find(idx);
      if (it == runs.end()) {
        runs.emplace(idx, std::move(r));
        continue;
      }
      for (const char* k : {"world", "query", "config", "trial"})
        if (it->second[k] != r[k])
          throw InputError(paths[i],
                           "run " + std::to_string(idx) + " has another " + k + " than in an earlier input");
      if (warnings)
        warnings->push_back(paths[i] + ": run " + std::to_string(idx) + " is present twice; kept once");
    }
  }
  for (const auto& [i, n] : shards) out.shards.push_back({i, n});
  for (auto& [idx, r] : runs) out.runs.push_back(std::move(r));
  return out;
}

std::string missing_runs(const ReportInputs& in) {
  if (in.runs.size() >= in.runs_total) return "";
  std::string out = std::to_string(in.runs_total - in.runs.size()) + " of " + std::to_string(in.runs_total) +
                    " runs are missing";
  std::set<int> counts;
  for (const Shard& s : in.shards) counts.insert(s.count);
  if (counts.size() != 1 || *counts.begin() < 2) return out;
  // Shard i of N holds the runs with index % N == i.
  const std::size_t n = static_cast<std::size_t>(*counts.begin());
  std::vector<std::size_t> present(n, 0);
  for (const auto& r : in.runs) ++present[r["run"].get<std::size_t>() % n];
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t expected = i < in.runs_total ? (in.runs_total - i + n - 1) / n : 0;
    if (present[i] >= expected) continue;
    const std::string shard = "shard " + std::to_string(i) + "/" + std::to_string(n);
    parts.push_back(present[i] == 0
                        ? shard + " none"
                        : shard + " has " + std::to_string(present[i]) + " of " + std::to_string(expected));
  }
  constexpr std::size_t kListed = 6;
  out += ": ";
  for (std::size_t i = 0; i < std::min(parts.size(), kListed); ++i) out += (i ? ", " : "") + parts[i];
  if (parts.size() > kListed) out += " and " + std::to_string(parts.size() - kListed) + " more shards";
  return out;
}

nlohmann::json strip_timings(const nlohmann::json& j) {
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : j) {
      if (e.is_object() && e.contains("metric") && e["metric"].is_string() &&
          is_timing_key(e["metric"].get<std::string>()))
        continue;  // a ratio of timings
      out.push_back(strip_timings(e));
    }
    return out;
  }
  if (!j.is_object()) return j;
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : j.items()) {
    if (is_timing_key(k) || k == "provenance" || k == "shards") continue;
    out[k] = strip_timings(v);
  }
  return out;
}

ReportDifferences report_differences(const nlohmann::json& a, const nlohmann::json& b,
                                     std::size_t max_lines) {
  const nlohmann::json sa = strip_timings(a), sb = strip_timings(b);
  const nlohmann::json patch = nlohmann::json::diff(sa, sb);
  const auto shown = [](const nlohmann::json& v) {
    std::string t = v.dump();
    return t.size() > 80 ? t.substr(0, 77) + "..." : t;
  };
  ReportDifferences out;
  out.count = patch.size();
  for (const auto& op : patch) {
    if (out.first.size() >= max_lines) break;
    const std::string path = op["path"].get<std::string>();
    const std::string kind = op["op"].get<std::string>();
    if (kind == "replace") {
      const nlohmann::json::json_pointer p(path);
      out.first.push_back(path + ": " + shown(sa.at(p)) + " vs " + shown(op["value"]));
    } else {
      out.first.push_back(path + (kind == "add" ? ": only in b" : ": only in a"));
    }
  }
  return out;
}

}  // namespace sarbench::eval
