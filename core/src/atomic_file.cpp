#include "sarbench/core/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "sarbench/core/error.hpp"

namespace sarbench {
namespace {

std::string temporary_name(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string name =
      "." + p.stem().string() + ".tmp." + std::to_string(::getpid()) + p.extension().string();
  return (dir / name).string();
}

void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = std::filesystem::is_directory(path) ? "it is a folder" : ec.message();
    std::error_code ignored;  // the cleanup's own result must not replace the rename's error
    std::filesystem::remove(tmp, ignored);
    throw InputError(path, "cannot move the output into place: " + why);
  }
}

}  // namespace

std::string create_parent_folders(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return {};
  std::error_code ec;
  if (fs::is_directory(parent, ec)) return {};
  fs::path top = parent;  // the topmost missing ancestor
  while (top.has_parent_path() && top.parent_path() != top && !fs::exists(top.parent_path(), ec))
    top = top.parent_path();
  if (!fs::create_directories(parent, ec) && !fs::is_directory(parent))
    throw InputError(path, "cannot create the folder " + parent.string() + ": " +
                               (ec ? ec.message() : std::string("a file of that name is in the way")));
  return top.string();
}

namespace {

// `dir` (which need not exist yet) could be made and written in: its nearest existing ancestor, or itself,
// is a folder this process may write in.
void check_folder_writable(const std::string& path, std::filesystem::path dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) dir = ".";
  while (!fs::exists(dir, ec) && dir.has_parent_path() && dir.parent_path() != dir) dir = dir.parent_path();
  if (!fs::is_directory(dir, ec))
    throw InputError(path, "cannot be written: " + dir.string() + " is not a folder");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(path, "cannot be written: no permission to write in " + dir.string());
}

}  // namespace

void check_output_path(const std::string& path) {
  if (path == "-") return;
  if (path.empty()) throw InputError("output", "the path is empty");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a folder, not an output file");
  check_folder_writable(path, std::filesystem::path(path).parent_path());
}

void check_output_folder(const std::string& path) {
  if (path.empty()) throw InputError("output", "the folder is empty");
  check_folder_writable(path, path);
}

void write_file_atomic(const std::string& path, std::string_view content) {
  write_file_atomic(path, [&](std::ostream& os) {
    os.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& writer) {
  write_file_atomic_via_path(path, [&](const std::string& tmp) {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw InputError(path, std::string("cannot open for writing: ") + std::strerror(errno));
    writer(os);
    os.flush();
    if (!os) throw InputError(path, "write failed (disk full?)");
  });
}

void write_file_atomic_via_path(const std::string& path,
                                const std::function<void(const std::string&)>& writer) {
  const std::string created = create_parent_folders(path);
  const auto undo = [&] {  // remove the folders this call made, deepest first, while they are empty
    if (created.empty()) return;
    std::error_code ec;
    for (std::filesystem::path d = std::filesystem::path(path).parent_path();; d = d.parent_path()) {
      if (!std::filesystem::remove(d, ec) || d == created) break;
    }
  };
  const std::string tmp = temporary_name(path);
  try {
    writer(tmp);
    if (!std::filesystem::exists(tmp)) throw InputError(path, "the writer produced no file");
    commit(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    undo();
    throw;
  }
}

}  // namespace sarbench
