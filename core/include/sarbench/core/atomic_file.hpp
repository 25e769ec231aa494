#pragma once
// Output files are written to a temporary file in the target's folder and renamed into place, so a
// failure never leaves a partial file behind. Missing parent folders are created (`-o out/run.json`), and
// removed again (while empty) when the write fails.

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace sarbench {

/// Creates the missing folders above `path`; returns the topmost one it created (empty when none). Throws
/// InputError naming `path` when it cannot, or when a parent exists and is not a folder.
std::string create_parent_folders(const std::string& path);

/// Checks, before any work is done, that `path` could be written: it is not a folder, and the nearest of its
/// ancestors that exists is a folder this process may write in. Commands writing several outputs check them
/// all first, so that a bad second path never follows a first output already written. "-" (stdout) passes.
/// Throws InputError naming `path`.
void check_output_path(const std::string& path);
/// The same for an output folder (`--draw DIR`): it is a folder, or could be made, and may be written in.
void check_output_folder(const std::string& path);

/// Writes `content` to `path` atomically. Throws InputError naming `path` when it cannot.
void write_file_atomic(const std::string& path, std::string_view content);

/// Calls `writer` with a stream on a temporary file, then renames it to `path`. If `writer` throws,
/// the temporary file is removed and the exception propagates; `path` is untouched.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& writer);

/// Same, for writers that need a file name (libraries that open files themselves). The temporary
/// name keeps the extension of `path`.
void write_file_atomic_via_path(const std::string& path,
                                const std::function<void(const std::string&)>& writer);

}  // namespace sarbench
