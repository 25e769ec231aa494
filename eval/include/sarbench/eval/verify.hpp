#pragma once
// Re-checking stored trajectories (bench --save-trajectories) against the original world, independently of
// the optimizer's own verification: point samples every `step_m` of arc length tested against the inflated
// planning map and the raw occupancy, the per-axis velocity and acceleration at every sample against the
// run's limits, and the trajectory's ends against its start and goal.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/maps/geometry.hpp"
#include "sarbench/planners/trajopt/verifier.hpp"

namespace sarbench::eval {

struct VerifyOptions {
  double step_m = 0.005;  ///< arc length between samples (at most; 1/20 of a 0.1 m voxel)
};

struct TrajectoryCheck {
  std::size_t run = 0;
  std::string world, config, recorded_status;
  bool recorded_success = false;
  bool compared = false;  ///< the optimizer finished (its verification gave the recorded status)
  planners::trajopt::DenseCheck dense;  ///< the verifier's dense re-check
  bool verified_success = false;        ///< free of the inflated map, within limits, ends on start and goal
  bool agrees = true;                   ///< verified_success == recorded_success (compared runs)
};

struct VerifyResult {
  double step_m = 0;
  std::vector<TrajectoryCheck> checks;
  std::size_t compared = 0;  ///< checks whose recorded status is a verdict on the trajectory
  std::size_t disagreements = 0;
  std::size_t runs_without_trajectory = 0;
};

/// Re-checks every stored trajectory of a benchmark report (schema 3, with suite.input to load its worlds).
/// InputError naming `where` when the report stores no trajectory at all.
VerifyResult verify_report(const nlohmann::json& report, const std::string& where,
                           const VerifyOptions& o = {});

nlohmann::json verify_json(const VerifyResult& r);

}  // namespace sarbench::eval
