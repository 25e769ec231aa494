#pragma once
// The provenance block every sarbench report carries (style lesson 10): what produced it, where, when,
// and with which arguments.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sarbench::eval {

struct HostInfo {
  std::string hostname;
  std::string cpu_model;
  unsigned cores = 0;
  std::vector<int> cpu_affinity;  ///< the CPUs this process may run on (a pinned benchmark shows one)
};
HostInfo host_info();

/// ISO 8601 UTC timestamp of now.
std::string utc_now_iso8601();

/// Peak resident set size of this process so far, in bytes.
std::int64_t peak_rss_bytes();

/// {"sarbench_version", "git_commit", "build_type", "compiler", "compiler_flags", "host", "cpu_model",
///  "cores", "cpu_affinity", "date", "argv"}.
nlohmann::json provenance(const std::vector<std::string>& argv);

/// The JSON text of a report: pretty-printed, doubles at full precision (shortest round-trip form),
/// NaN and infinities as null.
std::string dump_report(const nlohmann::json& report);

}  // namespace sarbench::eval
