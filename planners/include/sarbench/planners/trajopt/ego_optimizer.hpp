#pragma once
// EGO-Planner's ESDF-free gradient-based optimizer (Zhou et al., RA-L 2021; the seed paper, section IV)
// with the collision-resolving search replaceable: bidirectional A* (the seed paper, default), A* (EGO) or
// any registered grid front end. Specification: ego-planner-reference.md section 1.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sarbench/maps/collision_map.hpp"
#include "sarbench/planners/params.hpp"
#include "sarbench/planners/planner.hpp"
#include "sarbench/planners/registry.hpp"
#include "sarbench/planners/termination.hpp"
#include "sarbench/planners/trajopt/bspline.hpp"
#include "sarbench/planners/trajopt/costs.hpp"
#include "sarbench/planners/trajopt/verifier.hpp"

namespace sarbench::planners::trajopt {

/// L-BFGS's strong-Wolfe line search: Nocedal and Wright's (LBFGSpp's default) or More and Thuente's (the
/// reference's LBFGS-Lite).
enum class LineSearch { kNocedalWright, kMoreThuente };
inline constexpr Choices<LineSearch, 2> kLineSearches{
    {{{LineSearch::kNocedalWright, "nocedal_wright"}, {LineSearch::kMoreThuente, "more_thuente"}}}};

/// Every bound and weight of the optimizer (defaults: the reference's, except where marked).
struct EgoOptions {
  double ctrl_pt_dist_m = 0.4;  ///< control-point spacing
  double max_vel = 2.0;         ///< m/s
  double max_acc = 3.0;         ///< m/s^2
  double max_jerk = 4.0;        ///< m/s^3 (read but unused by the reference; used by the paper's terms)
  /// Smoothness weight; 0 = automatic: 1.0 with the reference's jerk sum (the reference value), 1e-3 with
  /// the paper's eq. 3, whose dt^-4 and dt^-6 factors (dt ~ 0.24 s) make it ~1000 times larger.
  double lambda_smooth = 0.0;
  double lambda_collision = 0.5;     ///< reference value
  double lambda_feasibility = 0.01;  ///< sarbench default, tuned on the forest world (reference: 0.1)
  double lambda_fitness = 1.0;       ///< reference value
  double clearance_m = 0.6;          ///< s_f of eq. 5; sarbench default, tuned (reference: 0.5)
  SmoothnessModel smoothness = SmoothnessModel::kPaper;     ///< paper (default) or reference
  FeasibilityModel feasibility = FeasibilityModel::kPaper;  ///< paper (default) or reference
  double feasibility_lambda = 1.0;                          ///< eq. 8's lambda
  bool time_ratio_jerk = true;  ///< eq. 11 with the jerk term (paper, default); false: the reference
  int lbfgs_memory = 16;
  LineSearch line_search = LineSearch::kNocedalWright;
  int max_iterations = 200;  ///< per L-BFGS run
  /// L-BFGS runs preconditioned by P = (smoothness Hessian on the free control points) + precondition x I,
  /// i.e. in the variables L^T x with L L^T = P (sarbench addition, default 1; 0 = plain L-BFGS, the
  /// reference). The cost, the pairs and the convergence test are unchanged; only the path to the optimum is.
  double precondition = 1.0;
  double gtol_rebound = 0.01, gtol_refine = 0.001;  ///< ||g|| / max(1, ||x||), tested at every evaluation
  int max_rebounds = 20;
  int max_restarts = 10;  ///< collision restarts, l_c doubled each time (reference: 3)
  int max_refine_retries =
      6;  ///< refined curve collides: retry with l_f doubled (the reference never retries)
  /// When every retry collides and the plan is rest-to-rest, keep the collision-free curve with its knot
  /// span stretched by the time ratio (same geometry, limits met). (sarbench addition, default on)
  bool stretch_fallback = true;
  /// When a plan from EGO's polynomial initialisation fails in the optimizer, plan once more from the
  /// segment search's path from start to goal (sarbench addition, default on; the reference reports the
  /// failure and its FSM retries with a randomised polynomial at the next replan).
  bool path_fallback = true;
  std::int64_t max_evaluations = 20000;  ///< cost evaluations over the whole plan
  double rebound_check_fraction =
      1.0;                     ///< share of control points checked for new obstacles (reference: 2/3)
  double smooth_enough = 0.1;  ///< rebound checks start when the reference jerk cost / (N - 6) is below this
  double refine_tolerance = 0.05;  ///< refine only when a limit is exceeded by more than this share
  double fitness_a2 = 25.0, fitness_b2 = 1.0;
  double feasibility_tolerance = 0.05;  ///< verification: sampled |v|, |a| per axis within (1 + this) x limit
  /// Curves fitted to a front end's path or trajectory, and the refined curve, meet the boundary states
  /// exactly (UniformBspline::fit_clamped; a path is timed from the start speed to the end speed). EGO's
  /// polynomial initialisation keeps its least-squares fit, whose samples agree with the boundary states
  /// (its ends land within millimetres). false: EGO's least-squares fit everywhere, whose ends missed a
  /// front end's path by 0.10-0.13 m. (sarbench addition, default on)
  bool clamped_fit = true;
  /// Verification: the trajectory's first and last positions within this of the start and goal, m.
  double endpoint_tolerance_m = 0.01;
  /// The planner that resolves colliding segments: an optimal grid search of the registry
  /// (PlannerRegistry::segment_searches()).
  std::string segment_search = "bidir_astar";
  double segment_snap_m = 0.5;  ///< blocked segment endpoints snap to free voxels within this radius

  /// Whether every option is within the range its parameter declares (as Ceres's
  /// Solver::Options::IsValid): false with "ego.<name>: <why>" in *error for the first that is not.
  /// Options set through EgoOptimizer::params() are checked as they are set; an embedding program that
  /// sets options() directly checks them here (optimize() does not, per replan).
  /// The segment search must be one of `registry`'s segment searches (optimal grid searches).
  bool validate(std::string* error = nullptr, const PlannerRegistry& registry = default_registry()) const;
};

enum class EgoStatus {
  kSuccess,
  kFrontEndFailed,       ///< the initial path could not be found
  kEndpointInCollision,  ///< start or goal blocked
  kOptimizerFailed,      ///< rebounds, restarts or a segment search exhausted
  kCollidesAfterRefinement,
  kInfeasible,  ///< collision-free but beyond the limits after refinement
  kTimeout,
};
const char* to_string(EgoStatus s);

struct EgoProblem {
  const maps::CollisionMap* map = nullptr;
  Vec3 start = Vec3::Zero(), goal = Vec3::Zero();
  Vec3 start_vel = Vec3::Zero(), start_acc = Vec3::Zero(), goal_vel = Vec3::Zero(), goal_acc = Vec3::Zero();
  /// Initial path from a front end (metric waypoints); empty: EGO's polynomial initialisation.
  std::vector<Vec3> guide;
  /// Time-parameterised guide (kinodynamic front end): used instead of `guide`, boundary states included.
  std::vector<StateSample> guide_trajectory;
};

struct EgoStats {
  double init_s = 0, rebound_s = 0, refine_s = 0, total_s = 0;
  int iterations = 0;  ///< L-BFGS iterations over all runs
  std::int64_t evaluations = 0;
  int rebounds = 0, restarts = 0, refine_retries = 0;
  bool refined = false;
  bool stretch_fallback = false;  ///< the refinement collided and the safe curve was time-stretched instead
  bool path_fallback = false;     ///< the polynomial initialisation failed; this result is the path's
  int segment_searches = 0;
  double segment_search_s = 0;
  std::int64_t segment_expansions = 0;
  double final_smoothness = 0, final_collision = 0, final_feasibility = 0, final_fitness = 0;
  int control_points = 0;
};

struct EgoResult {
  EgoStatus status = EgoStatus::kOptimizerFailed;
  std::string message;
  UniformBspline trajectory;
  EgoStats stats;
  bool ok() const { return status == EgoStatus::kSuccess; }
};

/// Sees one segment search of the optimizer: its problem and its result.
using SegmentObserver = std::function<void(const PlanningProblem& problem, const PlanResult& result)>;

class EgoOptimizer {
 public:
  /// Segment searches come from `registry` (which must outlive the optimizer).
  explicit EgoOptimizer(const PlannerRegistry& registry = default_registry());
  ~EgoOptimizer();
  EgoOptimizer(const EgoOptimizer&) = delete;  // the ParamSet's setters point into this object
  EgoOptimizer& operator=(const EgoOptimizer&) = delete;
  EgoOptions& options() { return options_; }
  const EgoOptions& options() const { return options_; }
  /// Where its segment searches come from.
  const PlannerRegistry& registry() const;
  ParamSet& params() { return params_; }
  const ParamSet& params() const { return params_; }
  EgoResult optimize(const EgoProblem& problem, const Termination& termination);
  /// The planner that resolves colliding segments (options().segment_search), created on first use: set its
  /// parameters here (e.g. apply_setting(ego.segment_search_planner(), "bidir_astar.alternation=lower_f")).
  /// Choosing another segment search replaces it with a default-configured one.
  Planner& segment_search_planner();
  /// Called after every segment search with the problem it solved (endpoints, snap radius) and its result:
  /// how `sarbench analyze bidir --segments-of` records the optimizer's own searches. Empty: none.
  void set_segment_observer(SegmentObserver observer);

 private:
  struct Impl;
  EgoResult attempt(const EgoProblem& problem, const Termination& termination, const EgoOptions& o);
  EgoOptions options_;
  ParamSet params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sarbench::planners::trajopt
