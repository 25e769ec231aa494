// sarbench plot: figures from sarbench reports. The tidy data goes to DIR/data/*.json; the shipped
// matplotlib script (results/plots/sarbench_plots.py) draws it with Debian's /usr/bin/python3.
#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <vector>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/figures.hpp"
#include "sarbench/eval/provenance.hpp"
#include "sarbench/eval/report.hpp"

extern char** environ;

namespace sarbench::cli {
namespace {

namespace fs = std::filesystem;

struct PlotArgs {
  std::string kind;
  std::vector<std::string> reports;
  std::string output, formats = "pdf,png";
  bool data_only = false;
};

// Runs argv; with `quiet`, its stdout and stderr go to /dev/null. Returns the exit code (127: not run).
int run(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (quiet) {
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return 127;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// The plotting script ships beside the executable: PREFIX/share/sarbench/ when installed
// (PREFIX/bin/sarbench), BUILD/share/sarbench/ in a build tree (BUILD/sarbench). SARBENCH_PLOTS_SCRIPT
// overrides both.
std::vector<fs::path> plots_script_candidates() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path();
  return {dir / ".." / "share" / "sarbench" / "sarbench_plots.py",
          dir / "share" / "sarbench" / "sarbench_plots.py"};
}

std::string plots_script_places() {
  std::string out;
  for (const auto& c : plots_script_candidates())
    out += (out.empty() ? "" : ", ") + c.lexically_normal().string();
  return out.empty() ? "nowhere: /proc/self/exe is unreadable" : out;
}

std::string plots_script() {
  if (const std::string env = env_or("SARBENCH_PLOTS_SCRIPT", ""); !env.empty()) return env;
  for (const auto& c : plots_script_candidates())
    if (::access(c.c_str(), R_OK) == 0) return c.lexically_normal().string();
  return {};
}

void run_plot(const PlotArgs& a) {
  std::vector<std::string> kinds;
  if (a.kind == "all") {
    for (const auto& k : eval::figure_kinds()) kinds.push_back(k.name);
  } else {
    kinds.push_back(a.kind);
  }
  std::stringstream fs_list(a.formats);
  for (std::string f; std::getline(fs_list, f, ',');)
    if (f != "pdf" && f != "png" && f != "svg")
      throw UsageError("--format", "expected pdf, png or svg, got '" + f + "'");
  // Extract every figure's data first: a bad report fails before anything is written.
  std::vector<nlohmann::json> figures;
  std::vector<std::string> skipped;
  for (const std::string& path : a.reports) {
    const nlohmann::json report = eval::read_json_file(path);
    const std::string stem = fs::path(path).stem().string();
    std::size_t before = figures.size();
    for (const std::string& k : kinds) {
      if (a.kind == "all") {  // every kind that reads this report's kind
        bool fits = false;
        for (const auto& fk : eval::figure_kinds())
          fits = fits || (fk.name == k && report.value("kind", "") == fk.report_kind);
        if (!fits) continue;
      }
      if (a.kind != "all") {
        for (auto& f : eval::figure_data(k, report, stem, path)) figures.push_back(std::move(f));
        continue;
      }
      // `all` draws what this report allows and says what it skipped and why.
      try {
        for (auto& f : eval::figure_data(k, report, stem, path)) figures.push_back(std::move(f));
      } catch (const InputError& e) {
        skipped.push_back(e.what());
        spdlog::warn("skipped the {} figure: {}", k, e.what());
      }
    }
    if (figures.size() == before) {
      if (!skipped.empty()) throw InputError(path, "no figure can be drawn from it (" + skipped.back() + ")");
      throw InputError(path, "no figure reads a '" + report.value("kind", "?") + "' report");
    }
  }
  const fs::path data_dir = fs::path(a.output) / "data";
  fs::create_directories(data_dir);
  std::vector<std::string> data_files;
  for (const auto& f : figures) {
    const std::string p = (data_dir / (f["name"].get<std::string>() + ".json")).string();
    write_json(p, f);
    data_files.push_back(p);
  }
  if (a.data_only) {
    for (const auto& p : data_files) spdlog::info("wrote {}", p);
    return;
  }
  const std::string python = env_or("SARBENCH_PYTHON", "/usr/bin/python3");
  const std::string script = plots_script();
  if (::access(python.c_str(), X_OK) != 0)
    throw Failure{kExitFailed, python,
                  "no Python interpreter here: install python3 and python3-matplotlib (apt-get install "
                  "python3-matplotlib), "
                  "or set SARBENCH_PYTHON"};
  if (run({python, "-c", "import matplotlib"}, true) != 0)
    throw Failure{
        kExitFailed, python,
        "matplotlib is missing: install python3-matplotlib (apt-get install python3-matplotlib); the figure "
        "data is in " +
            data_dir.string()};
  if (script.empty())
    throw Failure{kExitFailed, "sarbench_plots.py",
                  "the plotting script is not next to this sarbench (looked in " + plots_script_places() +
                      "): reinstall, or set SARBENCH_PLOTS_SCRIPT"};
  if (::access(script.c_str(), R_OK) != 0)
    throw Failure{kExitFailed, script, "SARBENCH_PLOTS_SCRIPT names no readable file"};
  std::vector<std::string> cmd = {python, script, "--format", a.formats, "-o", a.output};
  cmd.insert(cmd.end(), data_files.begin(), data_files.end());
  const int rc = run(cmd, false);
  if (rc != 0)
    throw Failure{kExitFailed, script,
                  "the plotting script failed (exit " + std::to_string(rc) + ", message above)"};
}

}  // namespace

void register_plot_command(CLI::App& app) {
  auto a = std::make_shared<PlotArgs>();
  std::string kinds = "all (every figure the reports allow)";
  for (const auto& k : eval::figure_kinds())
    kinds += std::string("; ") + k.name + " (" + k.report_kind + " report): " + k.description;
  CLI::App* cmd =
      app.add_subcommand("plot", "Render figures from sarbench reports with matplotlib (/usr/bin/python3)");
  cmd->add_option("kind", a->kind, "Figure kind: " + kinds)->required();
  cmd->add_option("reports", a->reports, "Reports to draw from")->required();
  cmd->add_option("-o,--output", a->output, "Output folder (the figure data goes to OUT/data/)")->required();
  cmd->add_option("--format", a->formats, "Comma-separated formats: pdf, png, svg")->capture_default_str();
  cmd->add_flag("--data-only", a->data_only,
                "Write only the figure data (to plot or restyle later with the script)");
  cmd->callback([a] { run_plot(*a); });
}

}  // namespace sarbench::cli
