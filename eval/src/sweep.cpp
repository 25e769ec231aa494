#include "sarbench/eval/sweep.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>

#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"

namespace sarbench::eval {

namespace {

constexpr int kJournalVersion = 1;

// Appends whole lines to a journal; each line goes out in one write(2), so a killed process leaves at
// most one partial line.
class JournalWriter {
 public:
  JournalWriter(const std::string& path, std::size_t keep_bytes, bool truncate) : path_(path) {
    create_parent_folders(path);
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | (truncate ? O_TRUNC : 0), 0644);
    if (fd_ < 0) throw InputError(path, std::string("cannot open the journal: ") + std::strerror(errno));
    if (!truncate && ::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0)
      throw InputError(path,
                       std::string("cannot truncate the journal's partial line: ") + std::strerror(errno));
    if (::lseek(fd_, 0, SEEK_END) < 0)
      throw InputError(path, std::string("cannot seek: ") + std::strerror(errno));
  }
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  ~JournalWriter() {
    if (fd_ >= 0) ::close(fd_);
  }
  void write_line(const nlohmann::json& j) {
    std::string line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    line += '\n';
    const char* p = line.data();
    std::size_t left = line.size();
    while (left > 0) {
      const ssize_t w = ::write(fd_, p, left);
      if (w < 0) {
        if (errno == EINTR) continue;
        throw InputError(path_, std::string("cannot write the journal: ") + std::strerror(errno));
      }
      p += w;
      left -= static_cast<std::size_t>(w);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace

Shard parse_shard(const std::string& text, const std::string& option) {
  const auto slash = text.find('/');
  Shard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    s.index = std::stoi(text.substr(0, slash), &a);
    s.count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw UsageError(option, "expected i/N (shard i of N, 0 <= i < N), got '" + text + "'");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw UsageError(option, "expected i/N with 0 <= i < N, got '" + text + "'");
  return s;
}

std::vector<std::size_t> world_offsets(const Suite& suite, std::size_t* total) {
  std::vector<std::size_t> offsets;
  std::size_t n = 0;
  for (std::size_t w = 0; w < suite.worlds.size(); ++w) {
    offsets.push_back(n);
    n += count_queries(suite.worlds[w]) * suite.configs_of(w).size() * static_cast<std::size_t>(suite.trials);
  }
  if (total) *total = n;
  return offsets;
}

Journal read_journal(const std::string& path) {
  const std::string text = read_input_file(path, "journal");
  Journal j;
  std::size_t pos = 0;
  long line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    ++line_no;
    if (nl == std::string::npos) {  // a line cut short by a killed process
      j.partial_tail = true;
      break;
    }
    const std::string line = text.substr(pos, nl - pos);
    check_json_depth(at_line(path, line_no), line);
    nlohmann::json l = nlohmann::json::parse(line, nullptr, false);
    if (l.is_discarded() || !l.is_object() || !l.contains("type"))
      throw InputError(at_line(path, line_no), "expected a journal line (a JSON object with a type)");
    const std::string type = l["type"].is_string() ? l["type"].get<std::string>() : "";
    if (line_no == 1) {
      if (type != "header") throw InputError(at_line(path, 1), "expected the journal header");
      if (l.value("journal_version", 0) != kJournalVersion)
        throw InputError(at_line(path, 1),
                         "unsupported journal_version (expected " + std::to_string(kJournalVersion) + ")");
      j.header = l;
    } else if (type == "world") {
      if (!j.worlds.contains(l.value("name", ""))) j.worlds[l.value("name", "")] = l["info"];
    } else if (type == "run") {
      if (!l.contains("record") || !l["record"].contains("run"))
        throw InputError(at_line(path, line_no), "expected a run record");
      j.runs.push_back(std::move(l["record"]));
    } else {
      throw InputError(at_line(path, line_no), "unknown journal line type '" + type + "'");
    }
    pos = nl + 1;
    j.valid_bytes = pos;
  }
  if (j.header.is_null()) throw InputError(path, "empty journal (no header line)");
  return j;
}

namespace {

// One sweep over a suite's shard: the journal, the progress, the worlds in load order, their runs.
class Sweep {
 public:
  Sweep(const Suite& suite, const SweepOptions& o)
      : suite_(suite), o_(o), nt_(static_cast<std::size_t>(suite.trials)) {
    offsets_ = world_offsets(suite, &out_.runs_total);
    for (std::size_t i = 0; i < out_.runs_total; ++i) out_.runs_in_shard += in_shard(i);
    // Per world, whether each of its configurations flies missions (run `local` uses (local / nt) % nc).
    mission_of_.resize(suite.worlds.size());
    for (std::size_t wi = 0; wi < suite.worlds.size(); ++wi)
      for (const int c : suite.configs_of(wi))
        mission_of_[wi].push_back(suite.configs[static_cast<std::size_t>(c)].mission());
  }

  SweepResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    if (!o_.journal_path.empty()) open_journal();
    progress_.total = out_.runs_in_shard;
    progress_.resumed = out_.resumed;
    progress_.done = done_.size();
    progress_.missions_left = missions_left();
    std::vector<std::string> load_keys;
    for (const WorldSpec& w : suite_.worlds) load_keys.push_back(w.load_key());
    std::unique_ptr<LoadedSuiteWorld> held;
    std::size_t held_key = 0;  // the load_keys entry `held` was loaded for
    for (const std::size_t wi : load_order(load_keys)) {
      if (o_.stop && o_.stop->load()) break;
      const std::vector<RunKey> keys = keys_of(wi);
      if (keys.empty()) continue;
      progress_.world = suite_.worlds[wi].name;
      if (o_.progress) o_.progress(progress_);
      if (!held || load_keys[held_key] != load_keys[wi]) {
        held.reset();
        held = std::make_unique<LoadedSuiteWorld>(load_suite_world(suite_.worlds[wi]));
        held_key = wi;
        ++out_.worlds_loaded;
      }
      run_entry(wi, *held, keys);
    }
    out_.interrupted = done_.size() < out_.runs_in_shard;
    for (auto& [idx, rec] : done_) out_.runs.push_back(std::move(rec));
    out_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(out_);
  }

 private:
  bool in_shard(std::size_t index) const {
    return index % static_cast<std::size_t>(o_.shard.count) == static_cast<std::size_t>(o_.shard.index) &&
           (o_.only_runs.empty() || std::binary_search(o_.only_runs.begin(), o_.only_runs.end(), index));
  }
  std::size_t count_of(std::size_t wi) const {
    return (wi + 1 < offsets_.size() ? offsets_[wi + 1] : out_.runs_total) - offsets_[wi];
  }
  bool is_mission(std::size_t wi, std::size_t local) const {
    return mission_of_[wi][(local / nt_) % mission_of_[wi].size()];
  }
  void journal_line(const nlohmann::json& line) {
    if (journal_) journal_->write_line(line);
  }

  // Resume from the journal (it must belong to this suite and shard), or start it.
  void open_journal() {
    const std::string fingerprint = suite_fingerprint(suite_);
    const bool exists = ::access(o_.journal_path.c_str(), F_OK) == 0;
    if (o_.resume && exists) {
      Journal j = read_journal(o_.journal_path);
      if (j.header.value("suite_fingerprint", "") != fingerprint)
        throw InputError(o_.journal_path, "the journal belongs to another suite (fingerprint " +
                                              j.header.value("suite_fingerprint", "?") + ", this suite " +
                                              fingerprint + ")");
      const nlohmann::json shard = {o_.shard.index, o_.shard.count};
      if (j.header["shard"] != shard)
        throw InputError(o_.journal_path, "the journal belongs to shard " + j.header["shard"].dump() +
                                              ", not " + shard.dump());
      out_.worlds = j.worlds;
      for (auto& r : j.runs) {
        const std::size_t idx = r["run"].get<std::size_t>();
        if (idx < out_.runs_total && in_shard(idx)) done_.emplace(idx, std::move(r));
      }
      out_.resumed = done_.size();
      journal_ = std::make_unique<JournalWriter>(o_.journal_path, j.valid_bytes, false);
      return;
    }
    if (exists && !o_.resume)
      throw UsageError("--journal", o_.journal_path + " exists: continue it with --resume, or remove it");
    journal_ = std::make_unique<JournalWriter>(o_.journal_path, 0, true);
    journal_line({{"type", "header"},
                  {"journal_version", kJournalVersion},
                  {"suite_fingerprint", fingerprint},
                  {"shard", {o_.shard.index, o_.shard.count}},
                  {"runs_total", out_.runs_total},
                  {"suite", suite_json(suite_)}});
  }

  // The shard's missions still to fly.
  std::size_t missions_left() const {
    std::size_t n = 0;
    for (std::size_t wi = 0; wi < suite_.worlds.size(); ++wi) {
      if (mission_of_[wi].empty()) continue;
      for (std::size_t local = 0; local < count_of(wi); ++local) {
        const std::size_t index = offsets_[wi] + local;
        if (in_shard(index) && !done_.count(index) && is_mission(wi, local)) ++n;
      }
    }
    return n;
  }

  // Entries that load the same world the same way (WorldSpec::load_key) run one after another, in the
  // order of their key's first entry, and share one load; one loaded world is held at a time. The order
  // changes only the journal's line order: records and reports are by run index.
  std::vector<std::size_t> load_order(const std::vector<std::string>& load_keys) const {
    std::map<std::string, std::size_t> first;
    std::vector<std::size_t> group(load_keys.size()), order(load_keys.size());
    for (std::size_t wi = 0; wi < load_keys.size(); ++wi)
      group[wi] = first.emplace(load_keys[wi], wi).first->second;
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return group[a] < group[b]; });
    return order;
  }

  // World entry wi's runs of this shard not done yet, from the offsets.
  std::vector<RunKey> keys_of(std::size_t wi) const {
    const std::vector<int> world_configs = suite_.configs_of(wi);
    const std::size_t nc = world_configs.size();
    std::vector<RunKey> keys;
    for (std::size_t local = 0; local < count_of(wi); ++local) {
      const std::size_t index = offsets_[wi] + local;
      if (!in_shard(index) || done_.count(index)) continue;
      RunKey k;
      k.index = index;
      k.query = static_cast<int>(local / (nc * nt_));
      k.config = world_configs[(local / nt_) % nc];
      k.trial = static_cast<int>(local % nt_);
      keys.push_back(k);
    }
    return keys;
  }

  // Runs `keys` on world entry wi (loaded as `world`; the query file is read once more only to make the
  // queries), journalling each record as it finishes.
  void run_entry(std::size_t wi, const LoadedSuiteWorld& world, const std::vector<RunKey>& keys) {
    const WorldSpec& spec = suite_.worlds[wi];
    const std::vector<int> world_configs = suite_.configs_of(wi);
    const std::size_t nc = world_configs.size(), count = count_of(wi);
    if (!out_.worlds.contains(spec.name)) {
      nlohmann::json info = world.info;
      info["name"] = spec.name;
      journal_line({{"type", "world"}, {"name", spec.name}, {"info", info}});
      out_.worlds[spec.name] = std::move(info);
    }
    const std::vector<Query> queries = make_queries(spec, *world.map, suite_.seed);
    if (queries.size() * nc * nt_ != count)
      throw InputError(spec.name, "made " + std::to_string(queries.size()) + " queries, expected " +
                                      std::to_string(count / (nc * nt_)));
    WorldRuns wr;
    wr.world = spec.name;
    wr.map = world.map.get();
    wr.raw_occupied = &world.world.grid.occupied_bits();
    wr.queries = &queries;
    wr.configs = &suite_.configs;
    wr.options = suite_.run;
    wr.suite_seed = suite_.seed;
    maps::VoxelGrid truth;
    if (std::any_of(world_configs.begin(), world_configs.end(),
                    [&](int c) { return suite_.configs[static_cast<std::size_t>(c)].mission(); })) {
      truth = world.world.grid;
      if (!truth.all_known()) truth.mark_all_known();
      wr.truth = &truth;
    }
    wr.mission = &suite_.mission;
    wr.inflate_m = spec.inflate_m;
    run_world(
        wr, keys, o_.jobs, [&](nlohmann::json&& rec) { finished(wi, std::move(rec)); }, o_.stop);
  }

  void finished(std::size_t wi, nlohmann::json&& rec) {
    journal_line({{"type", "run"}, {"record", rec}});
    const std::size_t idx = rec["run"].get<std::size_t>();
    progress_.finished_mission = is_mission(wi, idx - offsets_[wi]);
    if (progress_.finished_mission && progress_.missions_left > 0) --progress_.missions_left;
    done_.emplace(idx, std::move(rec));
    ++progress_.done;
    if (o_.progress) o_.progress(progress_);
    progress_.finished_mission = false;
  }

  const Suite& suite_;
  const SweepOptions& o_;
  const std::size_t nt_;
  SweepResult out_;
  std::vector<std::size_t> offsets_;
  std::vector<std::vector<bool>> mission_of_;
  std::map<std::size_t, nlohmann::json> done_;
  std::unique_ptr<JournalWriter> journal_;
  SweepProgress progress_;
};

}  // namespace

SweepResult run_sweep(const Suite& suite, const SweepOptions& o) {
  return Sweep(suite, o).run();
}

}  // namespace sarbench::eval
