#include "sarbench/planners/registry.hpp"

#include <algorithm>

#include "sarbench/core/error.hpp"
#include "sarbench/core/suggest.hpp"
#include "sarbench/planners/grid_search.hpp"
#include "sarbench/planners/kinodynamic_astar.hpp"
#include "sarbench/planners/ompl_planner.hpp"

namespace sarbench::planners {

void PlannerRegistry::add(const std::string& name, Factory factory) {
  if (has(name)) throw UsageError(name, "a planner of this name is registered already");
  // One instance tells the planner's capabilities (for segment searches, listings and reports).
  const std::unique_ptr<Planner> probe = factory();
  if (!probe || probe->spec().name != name)
    throw UsageError(name, "the factory's planner is named '" + (probe ? probe->spec().name : "") +
                               "' (a registered planner carries its registry name)");
  entries_.push_back({name, std::move(factory), probe->spec()});
}

bool PlannerRegistry::has(const std::string& name) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.name == name; });
}

const PlannerRegistry::Entry& PlannerRegistry::entry(const std::string& name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return e;
  std::string known;
  for (const Entry& e : entries_) known += (known.empty() ? "" : ", ") + e.name;
  throw UsageError(name, "unknown planner" + did_you_mean(name, names()) + "; known: " + known);
}

std::unique_ptr<Planner> PlannerRegistry::create(const std::string& name) const {
  return entry(name).factory();
}

const PlannerSpec& PlannerRegistry::spec(const std::string& name) const {
  return entry(name).spec;
}

std::vector<std::string> PlannerRegistry::names() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_) out.push_back(e.name);
  return out;
}

std::vector<std::string> PlannerRegistry::segment_searches() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_)
    if (e.spec.grid && e.spec.optimal) out.push_back(e.name);
  return out;
}

void register_builtin_planners(PlannerRegistry& registry) {
  registry.add("astar", [] { return std::make_unique<AStarPlanner>(true); });
  registry.add("dijkstra", [] { return std::make_unique<AStarPlanner>(false); });
  registry.add("bidir_astar", [] { return std::make_unique<BidirectionalAStarPlanner>(); });
  registry.add("mm", [] { return std::make_unique<MmPlanner>(); });
  registry.add("nbs", [] { return std::make_unique<NbsPlanner>(); });
  registry.add("dibbs", [] { return std::make_unique<DibbsPlanner>(); });
  registry.add("kino_astar", [] { return std::make_unique<KinodynamicAStarPlanner>(); });
  register_ompl_planners(registry);
}

PlannerRegistry builtin_registry() {
  PlannerRegistry r;
  register_builtin_planners(r);
  return r;
}

const PlannerRegistry& default_registry() {
  static const PlannerRegistry registry = builtin_registry();
  return registry;
}

bool apply_setting(Planner& planner, const std::string& setting) {
  const auto eq = setting.find('=');
  const auto dot = setting.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw UsageError("--param " + setting, "expected planner.parameter=value, e.g. astar.weight=1.5");
  // The planner name may itself contain a dot-free prefix such as "ompl:RRTstar".
  const std::string prefix = setting.substr(0, dot);
  if (prefix != planner.spec().name) return false;
  planner.params().set(setting.substr(dot + 1, eq - dot - 1), setting.substr(eq + 1), "--param " + setting);
  return true;
}

}  // namespace sarbench::planners
