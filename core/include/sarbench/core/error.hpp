#pragma once
// Errors at I/O and configuration boundaries. Expected outcomes of algorithms are statuses, not exceptions.

#include <stdexcept>
#include <string>

namespace sarbench {

/// Unreadable or invalid input: a file, a line in it, or a field. `where()` names the place
/// (for example "maps/forest.bt" or "queries.csv:12"), `what()` says what was expected.
/// The CLI maps it to exit code 3 and prints "sarbench: error: <where>: <what>".
class InputError : public std::runtime_error {
 public:
  InputError(std::string where, const std::string& what)
      : std::runtime_error(what), where_(std::move(where)) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

/// A bad option or parameter value (exit code 2). `where()` names the option or parameter.
class UsageError : public std::runtime_error {
 public:
  UsageError(std::string where, const std::string& what)
      : std::runtime_error(what), where_(std::move(where)) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

/// "file:line" helper for messages.
std::string at_line(const std::string& file, long line);

}  // namespace sarbench
