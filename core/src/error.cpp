#include "sarbench/core/error.hpp"

namespace sarbench {

std::string at_line(const std::string& file, long line) {
  return file + ":" + std::to_string(line);
}

}  // namespace sarbench
