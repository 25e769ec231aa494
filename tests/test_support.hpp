#pragma once
// Helpers shared by the test suites: the shared-data folder and temporary files.

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace sarbench::test {

/// The shared data folder: $SARBENCH_DATA, else the SARBENCH_DATA_DIR cache variable; relative paths are
/// tried against the working folder and the source tree. Empty when absent.
inline std::string data_dir() {
  namespace fs = std::filesystem;
  std::string d;
  if (const char* env = std::getenv("SARBENCH_DATA"); env && *env)
    d = env;
  else
    d = SARBENCH_DATA_DIR;
  if (d.empty()) return {};
  if (fs::path(d).is_relative() && !fs::exists(d)) d = (fs::path(SARBENCH_SOURCE_DIR) / d).string();
  return fs::is_directory(d) ? d : std::string();
}

#define SARBENCH_REQUIRE_DATA(var)                      \
  const std::string var = ::sarbench::test::data_dir(); \
  if (var.empty()) GTEST_SKIP() << "SARBENCH_DATA is not set (or not a folder): shared-data test skipped"

/// A fresh temporary folder, removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sarbench-test-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (std::filesystem::path(path_) / name).string(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace sarbench::test
