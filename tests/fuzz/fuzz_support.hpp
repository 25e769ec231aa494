#pragma once
// The fuzz contract shared by every target: a reader given any bytes returns a value or throws sarbench's
// InputError (or UsageError for a value out of range). Any other exception, a crash or a sanitizer report
// fails the target; libFuzzer's -rss_limit_mb and -timeout bound memory and time.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "sarbench/core/error.hpp"

namespace sarbench::fuzz {

/// A folder of this process's own, removed at exit. Its name has the same length in every process (the
/// pid in ten digits): readers put the path in their messages, and a path one character longer would change
/// the coverage libFuzzer sees, so that `scripts/fuzz ci` with a fixed seed would not repeat itself.
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    char name[32];
    std::snprintf(name, sizeof name, "sarbench-fuzz-%010d", static_cast<int>(::getpid()));
    return std::filesystem::temp_directory_path() / name;
  }();
  static const bool made = [] {
    std::filesystem::create_directories(dir);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    });
    return true;
  }();
  (void)made;
  return dir;
}

/// Writes the input to `name` inside the work folder (a sub-folder path such as "labels/a.txt" is made)
/// and returns its path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::filesystem::path p = work_dir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

/// Runs `read` under the contract.
template <class Read>
int run(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  } catch (const UsageError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz contract broken: an exception other than sarbench's input error: %s\n",
                 e.what());
    std::abort();
  }
  return 0;
}

}  // namespace sarbench::fuzz
