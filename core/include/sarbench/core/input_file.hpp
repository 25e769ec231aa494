#pragma once
// Reading input files safely: only regular files are read. A folder, a device such as /dev/zero (or a
// symlink to one), a FIFO or a socket would otherwise be read without end or fail with a misleading parse
// error; they are refused up front with an InputError naming the path.

#include <fstream>
#include <string>
#include <string_view>

namespace sarbench {

/// Throws InputError at `path` unless it names an existing regular file (symlinks followed). `kind` names
/// what was expected in the message ("suite file", "world file").
void require_regular_file(const std::string& path, const std::string& kind = "file");

/// require_regular_file, then the file opened for binary reading (InputError if it cannot be opened).
std::ifstream open_input_file(const std::string& path, const std::string& kind = "file");

/// The whole content of a checked regular file.
std::string read_input_file(const std::string& path, const std::string& kind = "file");

/// The deepest nesting of [] and {} in JSON text (brackets inside strings not counted). Readers refuse
/// documents nested deeper than they need before parsing: copying or destroying a JSON value a million
/// levels deep overflows the stack.
std::size_t json_nesting_depth(std::string_view text);

/// The nesting every JSON file sarbench reads stays far within.
inline constexpr std::size_t kMaxJsonDepth = 256;

/// Throws InputError at `where` when `text` is nested deeper than kMaxJsonDepth.
void check_json_depth(const std::string& where, std::string_view text);

}  // namespace sarbench
