#pragma once
// Uniform cubic B-spline (degree 3) as used by EGO-Planner (ego-planner-reference.md section 1): knots
// u_i = (i - 3) dt, the curve spans [0, (N - 3) dt] for N control points.

#include <Eigen/Core>
#include <vector>

namespace sarbench::planners::trajopt {

using Vec3 = Eigen::Vector3d;
/// Control points as rows (N x 3).
using ControlPoints = Eigen::Matrix<double, Eigen::Dynamic, 3>;

class UniformBspline {
 public:
  UniformBspline() = default;
  UniformBspline(ControlPoints ctrl, double dt);

  const ControlPoints& control_points() const { return ctrl_; }
  ControlPoints& control_points() { return ctrl_; }
  int size() const { return static_cast<int>(ctrl_.rows()); }
  double dt() const { return dt_; }
  void set_dt(double dt) { dt_ = dt; }
  double duration() const { return (size() - 3) * dt_; }

  /// Derivative k (0 position, 1 velocity, 2 acceleration, 3 jerk) at time t in [0, duration()] (clamped).
  Vec3 derivative(double t, int k) const;
  Vec3 position(double t) const { return derivative(t, 0); }
  Vec3 velocity(double t) const { return derivative(t, 1); }
  Vec3 acceleration(double t) const { return derivative(t, 2); }
  Vec3 jerk(double t) const { return derivative(t, 3); }

  /// Derivative control points (paper eq. 1): V_i = (Q_{i+1} - Q_i)/dt (N-1 rows), A_i = (V_{i+1} - V_i)/dt
  /// (N-2), J_i = (A_{i+1} - A_i)/dt (N-3).
  ControlPoints derivative_points(int k) const;

  /// Least-squares fit (EGO's parameterizeToBspline): K points sampled every dt from t = 0, plus start and
  /// end velocity and acceleration; K + 2 control points. Rows: (1, 4, 1)/6 for positions, (-1, 0, 1)/(2 dt)
  /// for velocities, (1, -2, 1)/dt^2 for accelerations.
  static UniformBspline fit(const std::vector<Vec3>& samples, double dt, const Vec3& v0, const Vec3& a0,
                            const Vec3& v1, const Vec3& a1);
  /// The same fit with the boundary states met exactly: the curve starts at samples.front() with (v0, a0)
  /// and ends at samples.back() with (v1, a1); the interior control points are the least-squares fit of
  /// the other samples. At least 4 samples.
  static UniformBspline fit_clamped(const std::vector<Vec3>& samples, double dt, const Vec3& v0,
                                    const Vec3& a0, const Vec3& v1, const Vec3& a1);

 private:
  ControlPoints ctrl_;
  double dt_ = 1.0;
};

/// Quintic (minimum-jerk) polynomial from (p0, v0, a0) to (p1, v1, a1) over T seconds, per axis: EGO's
/// initial trajectory for local replanning.
class QuinticSegment {
 public:
  QuinticSegment(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1, const Vec3& v1,
                 const Vec3& a1, double T);
  double duration() const { return T_; }
  Vec3 derivative(double t, int k) const;

 private:
  Eigen::Matrix<double, 6, 3> c_;  // coefficients of t^0..t^5
  double T_;
};

/// EGO's time for the initial polynomial: a trapezoidal velocity profile's duration for distance d.
double ego_initial_time(double distance_m, double max_vel, double max_acc);

}  // namespace sarbench::planners::trajopt
