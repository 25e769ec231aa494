#pragma once
// The planner registry, filled by one explicit call (style lesson 3): no static self-registration.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sarbench/planners/planner.hpp"

namespace sarbench::planners {

class PlannerRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Planner>()>;

  void add(const std::string& name, Factory factory);
  /// Creates a planner by name; throws UsageError listing the known names for an unknown one.
  std::unique_ptr<Planner> create(const std::string& name) const;
  bool has(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::vector<std::pair<std::string, Factory>> entries_;
};

/// Registers astar, dijkstra, bidir_astar and kino_astar.
void register_builtin_planners(PlannerRegistry& registry);

/// A registry with every built-in planner.
const PlannerRegistry& default_registry();

/// Applies "name.param=value" settings to `planner`; the prefix must be the planner's name.
/// Throws UsageError for a malformed setting, another planner's prefix (ignored: returns false), or
/// an unknown parameter name.
bool apply_setting(Planner& planner, const std::string& setting);

}  // namespace sarbench::planners
