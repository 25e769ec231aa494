#include "sarbench/planners/trajopt/verifier.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sarbench/maps/distance_field.hpp"
#include "sarbench/maps/raycast.hpp"
#include "sarbench/planners/trajopt/ego_optimizer.hpp"

namespace sarbench::planners::trajopt {

using maps::Index3;

VerificationLimits verification_limits(const EgoOptions& o) {
  return {o.max_vel, o.max_acc, o.feasibility_tolerance, o.endpoint_tolerance_m};
}

double first_collision(const UniformBspline& b, const maps::CollisionMap& map, double dt) {
  const double T = b.duration();
  Vec3 prev = b.position(0);
  for (double t = dt; t < T + dt; t += dt) {
    const double tt = std::min(t, T);
    const Vec3 p = b.position(tt);
    if (!maps::segment_free(map, prev, p)) return tt;
    prev = p;
  }
  return -1;
}

double first_blocked_sample(const UniformBspline& b, const maps::CollisionMap& map, double from_s,
                            double step_s) {
  const double T = b.duration();
  for (double t = from_s; t <= T; t += step_s)
    if (map.blocked_at(b.position(t))) return t;
  return -1;
}

bool hull_within_limits(const UniformBspline& b, const VerificationLimits& l) {
  const double tol = 1 + l.feasibility_tolerance;
  return b.derivative_points(1).cwiseAbs().maxCoeff() <= l.max_vel * tol &&
         b.derivative_points(2).cwiseAbs().maxCoeff() <= l.max_acc * tol;
}

TrajectoryMetrics evaluate_trajectory(const UniformBspline& b, const maps::CollisionMap& map,
                                      const maps::BitGrid& raw, const VerificationLimits& o, double dt_s,
                                      const std::optional<Vec3>& start, const std::optional<Vec3>& goal) {
  TrajectoryMetrics m;
  const double T = b.duration();
  m.duration_s = T;
  const maps::GridGeometry& g = map.geometry();
  std::vector<double> ts;
  for (double t = 0; t < T; t += dt_s) ts.push_back(t);
  ts.push_back(T);
  std::vector<Vec3> ps;
  for (const double t : ts) ps.push_back(b.position(t));
  m.min_clearance_m = 1.0;  // clearances above 1 m are reported as 1 m
  Index3 last_voxel = Index3::Constant(-1);
  m.collision_free_full = m.collision_free_two_thirds = true;
  double jerk2 = 0;
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const Vec3 v = b.velocity(ts[i]), a = b.acceleration(ts[i]), j = b.jerk(ts[i]);
    m.max_speed = std::max(m.max_speed, v.norm());
    m.max_acc = std::max(m.max_acc, a.norm());
    m.max_jerk = std::max(m.max_jerk, j.norm());
    m.max_vel_axis = m.max_vel_axis.cwiseMax(v.cwiseAbs());
    m.max_acc_axis = m.max_acc_axis.cwiseMax(a.cwiseAbs());
    m.max_jerk_axis = m.max_jerk_axis.cwiseMax(j.cwiseAbs());
    if (i > 0) {
      const double h = ts[i] - ts[i - 1];
      jerk2 += j.squaredNorm() * h;
      m.length_m += (ps[i] - ps[i - 1]).norm();
      if (!maps::segment_free(map, ps[i - 1], ps[i])) {
        if (m.collision_free_full) m.first_collision_s = ts[i];
        m.collision_free_full = false;
        if (ts[i] <= 2.0 * T / 3.0) m.collision_free_two_thirds = false;
      }
    }
    // Each new voxel is searched only within the clearance found so far: the same minimum as a distance
    // field over the trajectory's box, without building one per trajectory (results/measurements/ego.md).
    if (const Index3 voxel = g.index_of(ps[i]); voxel != last_voxel && g.in_bounds(voxel)) {
      m.min_clearance_m = maps::nearest_occupied_distance(g, raw, voxel, m.min_clearance_m);
      last_voxel = voxel;
    }
  }
  m.integrated_squared_jerk = jerk2;
  m.mean_speed_mps = T > 0 ? m.length_m / T : 0;
  const double tol = 1 + o.feasibility_tolerance;
  m.feasible = m.max_vel_axis.maxCoeff() <= o.max_vel * tol && m.max_acc_axis.maxCoeff() <= o.max_acc * tol;
  if (start) m.start_offset_m = (b.position(0) - *start).norm();
  if (goal) m.goal_offset_m = (b.position(T) - *goal).norm();
  m.endpoints_exact = m.start_offset_m <= o.endpoint_tolerance_m && m.goal_offset_m <= o.endpoint_tolerance_m;
  return m;
}

TrajectoryMetrics evaluate_trajectory(const UniformBspline& b, const maps::CollisionMap& map,
                                      const maps::BitGrid& raw, const EgoOptions& o, double dt_s,
                                      const std::optional<Vec3>& start, const std::optional<Vec3>& goal) {
  return evaluate_trajectory(b, map, raw, verification_limits(o), dt_s, start, goal);
}

DenseCheck check_dense(const UniformBspline& b, const maps::CollisionMap& map, const maps::BitGrid& raw,
                       const VerificationLimits& l, double step_m, const Vec3& start, const Vec3& goal) {
  DenseCheck c;
  const maps::GridGeometry& g = map.geometry();
  // Samples no more than step_m apart: the derivative control points bound the speed.
  const double vbound = std::max(b.derivative_points(1).rowwise().norm().maxCoeff(), 1e-9);
  const double T = b.duration();
  const auto n = static_cast<std::size_t>(std::ceil(T * vbound / step_m)) + 1;
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = T * static_cast<double>(k) / static_cast<double>(n);
    const Vec3 p = b.position(t);
    const maps::Index3 v = g.index_of(p);
    if (map.blocked(v) && c.free_inflated) {
      c.free_inflated = false;
      c.first_hit_inflated_s = t;
    }
    if ((!g.in_bounds(v) || raw.get(v)) && c.free_raw) {
      c.free_raw = false;
      c.first_hit_raw_s = t;
    }
    c.max_vel_axis = c.max_vel_axis.cwiseMax(b.velocity(t).cwiseAbs());
    c.max_acc_axis = c.max_acc_axis.cwiseMax(b.acceleration(t).cwiseAbs());
  }
  c.samples = n + 1;
  const double tol = 1 + l.feasibility_tolerance;
  c.within_limits =
      c.max_vel_axis.maxCoeff() <= l.max_vel * tol && c.max_acc_axis.maxCoeff() <= l.max_acc * tol;
  c.start_offset_m = (b.position(0) - start).norm();
  c.goal_offset_m = (b.position(T) - goal).norm();
  c.endpoints_ok = c.start_offset_m <= l.endpoint_tolerance_m && c.goal_offset_m <= l.endpoint_tolerance_m;
  return c;
}

}  // namespace sarbench::planners::trajopt
