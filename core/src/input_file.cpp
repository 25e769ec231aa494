#include "sarbench/core/input_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iterator>

#include "sarbench/core/error.hpp"

namespace sarbench {

void require_regular_file(const std::string& path, const std::string& kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symlinks; a broken one is not_found
  if (st.type() == fs::file_type::not_found) throw InputError(path, "no such " + kind);
  if (ec) throw InputError(path, "cannot read the " + kind + ": " + ec.message());
  if (st.type() == fs::file_type::directory) throw InputError(path, "is a folder, expected a " + kind);
  if (st.type() != fs::file_type::regular)
    throw InputError(path, "is not a regular file (a device, pipe or socket), expected a " + kind);
}

std::ifstream open_input_file(const std::string& path, const std::string& kind) {
  require_regular_file(path, kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the " + kind + " for reading: " + std::strerror(errno));
  return in;
}

std::string read_input_file(const std::string& path, const std::string& kind) {
  std::ifstream in = open_input_file(path, kind);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "read error in the " + kind);
  return text;
}

std::size_t json_nesting_depth(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

void check_json_depth(const std::string& where, std::string_view text) {
  if (json_nesting_depth(text) > kMaxJsonDepth)
    throw InputError(where, "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
}

}  // namespace sarbench
