#pragma once
// OMPL 1.5 geometric planners as sarbench front ends, on exactly the same worlds, inflation and collision
// rules as the grid searches: a state is valid when its voxel is free in the CollisionMap, and a motion is
// valid when every voxel the segment touches is free (the exact traversal of maps/raycast.hpp, so no
// planner slips through a one-voxel wall or hoop the way a fixed-resolution check can).
//
// Each run is planned in a forked child process that seeds OMPL's RNG from the run's seed before any RNG
// exists (OMPL 1.5 has one process-wide seed and no per-instance reseeding of a planner's samplers), so a
// run is reproducible whatever the thread count or order, and a crashing planner is a recorded error.

#include <memory>
#include <string>
#include <vector>

#include "sarbench/core/choices.hpp"
#include "sarbench/planners/planner.hpp"

namespace sarbench::planners {

/// The OMPL planners sarbench registers, as "ompl:<Name>".
const std::vector<std::string>& ompl_planner_names();

class PlannerRegistry;
/// Registers every planner of ompl_planner_names() as "ompl:<Name>".
void register_ompl_planners(PlannerRegistry& registry);

/// first_solution: optimizing planners stop at their first exact solution (cost threshold infinity);
/// anytime: run the whole time budget and report the final cost.
enum class OmplMode { kFirstSolution, kAnytime };
inline constexpr Choices<OmplMode, 2> kOmplModes{
    {{{OmplMode::kFirstSolution, "first_solution"}, {OmplMode::kAnytime, "anytime"}}}};

struct OmplOptions {
  OmplMode mode = OmplMode::kFirstSolution;
  bool simplify = false;  ///< OMPL's path simplification (raw and simplified length are reported)
  bool isolate = true;    ///< plan in a forked child (seeding, crash isolation)
  /// Stop (budget_exhausted) after this many termination checks, which OMPL's planners make once per
  /// iteration (-1: none): a work bound for planners whose time is not in motion checks (BIT*).
  std::int64_t max_iterations = -1;
  /// Stop (budget_exhausted) after this many state validity checks (-1: none): a work bound for planners
  /// whose time goes into sampling and its nearest-neighbour queries.
  std::int64_t max_states = -1;
};

class OmplPlanner : public Planner {
 public:
  explicit OmplPlanner(const std::string& ompl_name);
  ~OmplPlanner() override;
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& problem, const Termination& termination) override;
  bool optimal_with_current_params() const override { return false; }
  bool forks_per_run() const override;

 private:
  PlanResult solve_here(const PlanningProblem& problem, const Termination& termination);
  std::string ompl_name_;
  PlannerSpec spec_;
  OmplOptions options_;
  /// The planner's own OMPL parameters (ParamSet), set by name and applied at solve time.
  std::vector<std::pair<std::string, std::string>> ompl_params_;
};

}  // namespace sarbench::planners
