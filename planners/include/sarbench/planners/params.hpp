#pragma once
// Name-addressable planner parameters (after OMPL's ParamSet): each has a documented default and a
// typed setter that validates its value. Unknown names are an error, never ignored (style lesson 4).

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sarbench::planners {

struct ParamInfo {
  std::string name;
  std::string doc;  ///< meaning and unit
  std::string default_value;
  std::function<bool(const std::string&)> set;  ///< false for a bad value
  std::function<std::string()> get;
};

class ParamSet {
 public:
  void declare_double(const std::string& name, double* field, const std::string& doc, double lo, double hi);
  void declare_int(const std::string& name, int* field, const std::string& doc, int lo, int hi);
  void declare_bool(const std::string& name, bool* field, const std::string& doc);
  void declare_choice(const std::string& name, std::string* field, const std::string& doc,
                      const std::vector<std::string>& choices);
  /// A free-form value checked elsewhere (OMPL's own parameters are validated by OMPL at solve time);
  /// `on_set` receives every accepted value.
  void declare_string(const std::string& name, const std::string& default_value, const std::string& doc,
                      std::function<void(const std::string&)> on_set);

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
