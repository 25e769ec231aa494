#pragma once
// Private helper of the datasets library: the label files of a folder.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sarbench/core/error.hpp"

namespace sarbench::datasets::detail {

/// The regular files of `dir` with extension `ext` (".txt"), sorted by path. Throws InputError with
/// `what` when `dir` is not a folder.
inline std::vector<std::string> files_with_extension(const std::string& dir, const std::string& ext,
                                                     const std::string& what) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw InputError(dir, what);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ext) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

/// Calls `fn(line_stream, line_number)` for every line of `path` with something on it (1-based numbers).
template <class Fn>
void for_each_line(const std::string& path, Fn&& fn) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open for reading");
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ss(line);
    fn(ss, n);
  }
}

}  // namespace sarbench::datasets::detail
