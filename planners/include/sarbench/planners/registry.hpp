#pragma once
// The planner registry, filled by explicit calls (style lesson 3): no static self-registration. The
// built-in planners are in default_registry(); an embedding program (or a test) copies builtin_registry(),
// adds its own planners, and hands that registry to whatever creates planners (eval::parse_suite,
// eval::PlannerConfig, the EGO optimizer's segment search).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sarbench/planners/planner.hpp"

namespace sarbench::planners {

class PlannerRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Planner>()>;

  /// Adds a planner; throws UsageError if the name is taken or the factory's planner has another name.
  void add(const std::string& name, Factory factory);
  /// Creates a planner by name; throws UsageError listing the known names for an unknown one.
  std::unique_ptr<Planner> create(const std::string& name) const;
  bool has(const std::string& name) const;
  std::vector<std::string> names() const;
  /// The capabilities of a registered planner (with its default parameters).
  const PlannerSpec& spec(const std::string& name) const;
  /// Planners that can resolve EGO's colliding segments: optimal grid searches.
  std::vector<std::string> segment_searches() const;

 private:
  struct Entry {
    std::string name;
    Factory factory;
    PlannerSpec spec;
  };
  const Entry& entry(const std::string& name) const;  ///< throws UsageError for an unknown name
  std::vector<Entry> entries_;
};

/// Registers astar, dijkstra, bidir_astar and kino_astar.
void register_builtin_planners(PlannerRegistry& registry);

/// A new registry with every built-in planner, to extend.
PlannerRegistry builtin_registry();

/// The registry of the built-in planners (what the sarbench command uses).
const PlannerRegistry& default_registry();

/// Applies "name.param=value" settings to `planner`; the prefix must be the planner's name.
/// Throws UsageError for a malformed setting, another planner's prefix (ignored: returns false), or
/// an unknown parameter name.
bool apply_setting(Planner& planner, const std::string& setting);

}  // namespace sarbench::planners
