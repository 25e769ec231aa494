#pragma once
// Kinodynamic A* after Fast-Planner (Zhou et al., RA-L 2019; ego-planner-reference.md section 3): a
// hybrid-state search over (position, velocity) with piecewise-constant acceleration primitives, the
// closed-form optimal boundary-value (OBVP) heuristic, and a one-shot polynomial connection to the goal.

#include <memory>

#include "sarbench/planners/planner.hpp"

namespace sarbench::planners {

/// Every parameter of the reference, with its default, plus sarbench's additions (marked).
struct KinodynamicOptions {
  double max_tau_s = 0.6;       ///< primitive duration
  double init_max_tau_s = 0.8;  ///< first expansion: keep the start acceleration, durations up to this
  int init_durations = 20;      ///< first expansion: number of durations (reference: time_res_init = 1/20)
  double max_vel_mps = 3.0;
  double max_acc_mps2 = 2.0;
  int acc_steps = 2;  ///< inputs per axis = 2 * acc_steps + 1 (reference: 5, i.e. u in {-a, -a/2, 0, a/2, a})
  double w_time = 10.0;         ///< rho: cost g += (|u|^2 + rho) * tau
  double lambda_heu = 5.0;      ///< heuristic weight (the reference's; makes the search greedy, not optimal)
  double tie_breaker = 1.0001;  ///< the reference multiplies the OBVP cost by 1 + tie_breaker (2.0001)
  /// Stop with a partial path once this far from the start. The reference uses 7 m (a local planner);
  /// sarbench defaults to 0 = no horizon so that a query is answered or fails. (sarbench default)
  double horizon_m = 0.0;
  double goal_tolerance_m = 1.0;  ///< try the one-shot connection from nodes within this box of the goal
  double resolution_m = 0.0;      ///< node voxel size; 0 = the map's resolution (reference: 0.1 m)
  int check_num = 5;              ///< collision samples per primitive (reference)
  /// Also check the chords between samples spaced at most half a voxel apart with the exact voxel
  /// traversal, so no primitive clips an obstacle between samples. (sarbench addition, default on)
  bool dense_check = true;
  int max_nodes = 100000;  ///< node pool (reference allocate_num)
  /// Enforce max_vel/max_acc on the one-shot segment; when the OBVP time T violates them, T x 1.25, 1.5,
  /// 2 and 3 are tried too. The reference computes the limits but does not enforce them and tries T
  /// only; false reproduces that. (sarbench default: true)
  bool enforce_shot_limits = true;
  int shot_checks = 10;       ///< samples of the one-shot segment (reference: 10)
  double sample_dt_s = 0.01;  ///< spacing of the returned trajectory samples
};

class KinodynamicAStarPlanner : public Planner {
 public:
  KinodynamicAStarPlanner();
  ~KinodynamicAStarPlanner() override;
  const PlannerSpec& spec() const override { return spec_; }
  PlanResult solve(const PlanningProblem& problem, const Termination& termination) override;
  KinodynamicOptions& options() { return options_; }

 private:
  struct Impl;
  PlannerSpec spec_;
  KinodynamicOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// Positive real roots of rho T^4 + c3 T^2 + c2 T + c1 = 0 (exposed for tests).
std::vector<double> obvp_time_roots(double rho, double c3, double c2, double c1);
/// The reference's OBVP cost and optimal time between (p0, v0) and (p1, v1), before weighting.
double obvp_cost(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double rho, double max_vel,
                 double* optimal_time);

}  // namespace sarbench::planners
