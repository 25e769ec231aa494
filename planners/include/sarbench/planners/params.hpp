#pragma once
// Name-addressable planner parameters (after OMPL's ParamSet): each has a documented default and a
// typed setter that validates its value. Unknown names are an error, never ignored (style lesson 4).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sarbench/core/choices.hpp"

namespace sarbench::planners {

struct ParamInfo {
  std::string name;
  std::string doc;  ///< meaning and unit
  std::string default_value;
  std::function<bool(const std::string&)> set;  ///< false for a bad value
  std::function<std::string()> get;
};

/// Setters hold pointers into the object that declared the parameters, so a ParamSet is neither copied nor
/// moved (a copy's set() would write into the original), and neither is its owner.
class ParamSet {
 public:
  ParamSet() = default;
  ParamSet(const ParamSet&) = delete;
  ParamSet& operator=(const ParamSet&) = delete;
  ParamSet(ParamSet&&) = delete;
  ParamSet& operator=(ParamSet&&) = delete;

  void declare_double(const std::string& name, double* field, const std::string& doc, double lo, double hi);
  void declare_int(const std::string& name, int* field, const std::string& doc, int lo, int hi);
  void declare_int64(const std::string& name, std::int64_t* field, const std::string& doc, std::int64_t lo,
                     std::int64_t hi);
  void declare_bool(const std::string& name, bool* field, const std::string& doc);
  void declare_choice(const std::string& name, std::string* field, const std::string& doc,
                      const std::vector<std::string>& choices);
  /// A text value stored in `field`, accepted when `accept` says so (`doc` says what is accepted).
  void declare_checked(const std::string& name, std::string* field, const std::string& doc,
                       std::function<bool(const std::string&)> accept);
  /// A typed choice: set by the names of `choices` (a table with static storage), stored as its value.
  template <class E, std::size_t N>
  void declare_choice(const std::string& name, E* field, const std::string& doc,
                      const Choices<E, N>& choices) {
    std::string list;
    for (const auto& e : choices.entries) list += (list.empty() ? "" : "|") + std::string(e.name);
    params_.push_back({name, doc + " (" + list + ")", choices.name(*field),
                       [field, &choices](const std::string& s) {
                         const auto v = choices.find(s);
                         if (!v) return false;
                         *field = *v;
                         return true;
                       },
                       [field, &choices] { return std::string(choices.name(*field)); }});
  }
  /// A free-form value checked by `on_set`, which receives every value and returns false to reject it
  /// (OMPL's own parameters are checked by OMPL).
  void declare_string(const std::string& name, const std::string& default_value, const std::string& doc,
                      std::function<bool(const std::string&)> on_set);

  /// Sets a parameter by name. Throws UsageError(where, ...) for an unknown name or a bad value.
  void set(const std::string& name, const std::string& value, const std::string& where);
  bool has(const std::string& name) const;
  const std::vector<ParamInfo>& all() const { return params_; }
  /// Current values, name -> text.
  std::map<std::string, std::string> values() const;

 private:
  std::vector<ParamInfo> params_;
};

/// Shortest text that reads back as the same double.
std::string format_double(double v);

}  // namespace sarbench::planners
