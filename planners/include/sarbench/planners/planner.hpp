#pragma once
// One interface for every front end (style lessons 3-6): solve(problem, termination) returns a result
// with a named status and counters; capabilities are data; parameters are a ParamSet.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sarbench/maps/collision_map.hpp"
#include "sarbench/planners/params.hpp"
#include "sarbench/planners/termination.hpp"

namespace sarbench::planners {

using maps::Index3;
using maps::Vec3;

enum class PlanStatus {
  kSolved,           ///< a valid path was found
  kNoPath,           ///< the search space was exhausted: start and goal are not connected
  kStartInvalid,     ///< start outside the map or blocked (and not snapped)
  kGoalInvalid,      ///< goal outside the map or blocked (and not snapped)
  kTimeout,          ///< the deadline passed first
  kBudgetExhausted,  ///< the expansion budget ran out first
  kApproximate,      ///< only an approximate solution (never counted as a success)
  kError,            ///< the planner failed for another reason (message says why)
};
const char* to_string(PlanStatus s);

struct PlanningProblem {
  const maps::CollisionMap* map = nullptr;
  Vec3 start = Vec3::Zero();           ///< metres
  Vec3 goal = Vec3::Zero();            ///< metres
  Vec3 start_velocity = Vec3::Zero();  ///< m/s (kinodynamic planners)
  Vec3 goal_velocity = Vec3::Zero();
  Vec3 start_acceleration = Vec3::Zero();
  /// Move a blocked start or goal to the nearest free voxel centre within this radius (metres, 0 = off),
  /// as EGO does; the result says when it happened.
  double snap_radius_m = 0.0;
  /// Seed for randomised planners.
  std::uint64_t seed = 1;
};

struct SearchCounters {
  std::int64_t expansions = 0;
  std::int64_t generated = 0;          ///< nodes pushed on an open list
  std::int64_t reexpansions = 0;       ///< expansions of a node already expanded (weighted A* only)
  std::int64_t peak_open = 0;          ///< largest open-list size (sum of both lists when bidirectional)
  std::int64_t peak_memory_bytes = 0;  ///< node storage and open lists of the search
  std::int64_t iterations = 0;         ///< sampling planners: termination checks (OMPL: one per iteration)
};

/// Time-parameterised samples (kinodynamic planners).
struct StateSample {
  double t = 0.0;
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
};

struct PlanResult {
  PlanStatus status = PlanStatus::kError;
  std::string message;
  std::vector<Vec3> waypoints;  ///< metric path, start to goal
  std::vector<Index3> voxels;   ///< voxel path (grid planners)
  double cost = 0.0;            ///< the planner's own objective (metres for grid searches)
  double length_m = 0.0;        ///< Euclidean length of the waypoint polyline
  SearchCounters counters;
  double wall_seconds = 0.0;
  bool start_snapped = false, goal_snapped = false;
  Vec3 start_used = Vec3::Zero(), goal_used = Vec3::Zero();
  std::vector<StateSample> trajectory;  ///< kinodynamic planners: samples of the trajectory
  double trajectory_duration_s = 0.0;
  double raw_length_m = 0.0;      ///< sampling planners: length before simplification
  double simplify_seconds = 0.0;  ///< sampling planners: time spent simplifying

  bool solved() const { return status == PlanStatus::kSolved; }
};

/// Capabilities as data (style lesson 3), listed by `sarbench planners`.
struct PlannerSpec {
  std::string name;
  std::string description;
  bool optimal = false;  ///< returns an optimal path under its cost model (with default parameters)
  bool grid = false;     ///< searches the voxel grid's 26-neighbourhood (can be EGO's segment search)
  bool bidirectional = false;
  bool kinodynamic = false;
  bool anytime = false;
  bool sampling = false;
};

class Planner {
 public:
  Planner() = default;
  // Not copyable (as OMPL's planners): the ParamSet's setters point into this object.
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;
  virtual ~Planner() = default;
  virtual const PlannerSpec& spec() const = 0;
  ParamSet& params() { return params_; }
  const ParamSet& params() const { return params_; }
  /// Plans from problem.start to problem.goal. Expected outcomes are statuses; throws only for bugs.
  virtual PlanResult solve(const PlanningProblem& problem, const Termination& termination) = 0;
  /// Whether the current parameter values keep the planner optimal (weighted A* is not).
  virtual bool optimal_with_current_params() const { return spec().optimal; }
  /// Whether solve() forks a child process (OMPL's isolation). After a fork the caller's pages are
  /// copy-on-write, so its next writes fault: benchmarks run such planners after the others.
  virtual bool forks_per_run() const { return false; }

 protected:
  ParamSet params_;
};

/// Length of a polyline.
double polyline_length(const std::vector<Vec3>& pts);

/// Checks start and goal: in bounds and free, or snapped to the nearest free voxel centre within
/// problem.snap_radius_m. Fills result.start_used/goal_used and the snapped flags; on failure sets the
/// status and message and returns false.
bool resolve_endpoints(const PlanningProblem& problem, PlanResult& result);

/// Nearest free voxel to p within radius_m (Euclidean between centres; ties broken by z, y, x order).
std::optional<Index3> nearest_free_voxel(const maps::CollisionMap& map, const Vec3& p, double radius_m);

}  // namespace sarbench::planners
