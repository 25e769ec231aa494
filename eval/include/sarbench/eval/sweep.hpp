#pragma once
// A sweep runs a suite's run matrix: worlds x queries x configurations x trials, in that order (the run
// index). A shard i/N runs the runs with index % N == i. Finished runs stream to a journal (JSON Lines)
// as they complete, so an interrupted sweep resumes without repeating or losing a run.
//
// Journal lines (each one JSON object and a newline, written with one write(2) call):
//   {"type": "header", "journal_version": 1, "suite_fingerprint": ..., "shard": [i, N], "runs_total": ...,
//    "suite": {...}}
//   {"type": "world", "name": ..., "info": {...}}     when a world has been loaded
//   {"type": "run", "record": {...}}                  one per finished run
// A process killed mid-write leaves at most one partial last line; resuming drops it.

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/eval/suite.hpp"

namespace sarbench::eval {

struct Shard {
  int index = 0;
  int count = 1;
};

/// Parses "i/N" (0 <= i < N); throws UsageError naming `option`.
Shard parse_shard(const std::string& text, const std::string& option);

struct SweepProgress {
  std::size_t done = 0;     ///< runs of this shard finished (resumed ones included)
  std::size_t total = 0;    ///< runs of this shard
  std::size_t resumed = 0;  ///< taken from the journal
  std::string world;        ///< the world being run
  /// Closed-loop mission runs of this shard not yet finished: they cost far more than plans, so an ETA
  /// from the plans' rate alone is minutes short (the Table II suite flies its missions last).
  std::size_t missions_left = 0;
  bool finished_mission = false;  ///< the run that just finished was a mission (false: a plan, or none)
};

struct SweepOptions {
  int jobs = 1;
  Shard shard;
  std::string journal_path;  ///< empty: no journal
  bool resume = false;       ///< continue the journal (it must belong to the same suite and shard)
  std::function<void(const SweepProgress&)> progress;
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT): no new runs start
  std::vector<std::size_t> only_runs;  ///< run only these run indices (sorted; empty: every run of the shard)
};

struct SweepResult {
  nlohmann::json worlds = nlohmann::json::object();  ///< name -> world info
  std::vector<nlohmann::json> runs;                  ///< this shard's finished runs, by run index
  std::size_t runs_total = 0;                        ///< the whole matrix
  std::size_t runs_in_shard = 0;
  std::size_t resumed = 0;
  std::size_t worlds_loaded = 0;  ///< loads done: entries with one load_key share one
  bool interrupted = false;
  double wall_seconds = 0;
};

/// Number of runs in the whole matrix and each world's first run index.
std::vector<std::size_t> world_offsets(const Suite& suite, std::size_t* total);

SweepResult run_sweep(const Suite& suite, const SweepOptions& options);

/// A journal's contents: the header, the world infos and the complete run lines (a partial last line is
/// ignored and reported in `partial_tail`). Throws InputError naming the file and line.
struct Journal {
  nlohmann::json header;
  nlohmann::json worlds = nlohmann::json::object();
  std::vector<nlohmann::json> runs;
  std::size_t valid_bytes = 0;  ///< length of the complete lines
  bool partial_tail = false;
};
Journal read_journal(const std::string& path);

}  // namespace sarbench::eval
