#include "sarbench/eval/provenance.hpp"

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <thread>

#include "sarbench/eval/version.hpp"

namespace sarbench::eval {

HostInfo host_info() {
  HostInfo h;
  char name[256] = {0};
  if (::gethostname(name, sizeof(name) - 1) == 0) h.hostname = name;
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) h.cpu_model = line.substr(colon + 2);
      break;
    }
  }
  h.cores = std::thread::hardware_concurrency();
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof(set), &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) h.cpu_affinity.push_back(c);
  return h;
}

std::string utc_now_iso8601() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::int64_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::int64_t>(u.ru_maxrss) * 1024;
}

nlohmann::json provenance(const std::vector<std::string>& argv) {
  const HostInfo h = host_info();
  return {{"sarbench_version", version()},
          {"git_commit", git_commit()},
          {"build_type", build_type()},
          {"compiler", compiler()},
          {"compiler_flags", compiler_flags()},
          {"host", h.hostname},
          {"cpu_model", h.cpu_model},
          {"cores", h.cores},
          {"cpu_affinity", h.cpu_affinity},
          {"date", utc_now_iso8601()},
          {"argv", argv}};
}

std::string dump_report(const nlohmann::json& report) {
  // nlohmann::json writes doubles in the shortest form that reads back to the same value, and NaN/Inf
  // as null.
  return report.dump(2) + "\n";
}

}  // namespace sarbench::eval
