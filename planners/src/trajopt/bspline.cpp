#include "sarbench/planners/trajopt/bspline.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace sarbench::planners::trajopt {

UniformBspline::UniformBspline(ControlPoints ctrl, double dt) : ctrl_(std::move(ctrl)), dt_(dt) {}

Vec3 UniformBspline::derivative(double t, int k) const {
  const int n = size();
  const double T = duration();
  t = std::clamp(t, 0.0, T);
  int s = static_cast<int>(std::floor(t / dt_));
  s = std::clamp(s, 0, n - 4);
  const double u = t / dt_ - s;
  double b[4];
  switch (k) {
    case 0:
      b[0] = (1 - u) * (1 - u) * (1 - u) / 6;
      b[1] = (3 * u * u * u - 6 * u * u + 4) / 6;
      b[2] = (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6;
      b[3] = u * u * u / 6;
      break;
    case 1:
      b[0] = -(1 - u) * (1 - u) / 2;
      b[1] = (3 * u * u - 4 * u) / 2;
      b[2] = (-3 * u * u + 2 * u + 1) / 2;
      b[3] = u * u / 2;
      break;
    case 2:
      b[0] = 1 - u;
      b[1] = 3 * u - 2;
      b[2] = -3 * u + 1;
      b[3] = u;
      break;
    default:
      b[0] = -1;
      b[1] = 3;
      b[2] = -3;
      b[3] = 1;
      break;
  }
  Vec3 p = Vec3::Zero();
  for (int j = 0; j < 4; ++j) p += b[j] * ctrl_.row(s + j).transpose();
  // Position and velocity (every collision check samples positions) without pow(): the same values, as
  // pow(dt, 1) is exactly dt.
  if (k == 0) return p;
  if (k == 1) return p / dt_;
  return p / std::pow(dt_, k);
}

ControlPoints UniformBspline::derivative_points(int k) const {
  ControlPoints d = ctrl_;
  for (int i = 0; i < k; ++i) d = ((d.bottomRows(d.rows() - 1) - d.topRows(d.rows() - 1)) / dt_).eval();
  return d;
}

UniformBspline UniformBspline::fit(const std::vector<Vec3>& samples, double dt, const Vec3& v0, const Vec3& a0,
                                   const Vec3& v1, const Vec3& a1) {
  const int K = static_cast<int>(samples.size());
  const int n = K + 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K + 4, n);
  Eigen::MatrixXd b(K + 4, 3);
  for (int i = 0; i < K; ++i) {
    A(i, i) = 1.0 / 6;
    A(i, i + 1) = 4.0 / 6;
    A(i, i + 2) = 1.0 / 6;
    b.row(i) = samples[i].transpose();
  }
  A(K, 0) = -1 / (2 * dt);
  A(K, 2) = 1 / (2 * dt);
  b.row(K) = v0.transpose();
  A(K + 1, K - 1) = -1 / (2 * dt);
  A(K + 1, K + 1) = 1 / (2 * dt);
  b.row(K + 1) = v1.transpose();
  A(K + 2, 0) = 1 / (dt * dt);
  A(K + 2, 1) = -2 / (dt * dt);
  A(K + 2, 2) = 1 / (dt * dt);
  b.row(K + 2) = a0.transpose();
  A(K + 3, K - 1) = 1 / (dt * dt);
  A(K + 3, K) = -2 / (dt * dt);
  A(K + 3, K + 1) = 1 / (dt * dt);
  b.row(K + 3) = a1.transpose();
  const Eigen::MatrixXd x = A.colPivHouseholderQr().solve(b);
  return UniformBspline(x, dt);
}

QuinticSegment::QuinticSegment(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1, const Vec3& v1,
                               const Vec3& a1, double T)
    : T_(T) {
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  Eigen::Matrix3d M;
  M << T3, T4, T5, 3 * T2, 4 * T3, 5 * T4, 6 * T, 12 * T2, 20 * T3;
  const Eigen::Matrix3d Minv = M.inverse();
  for (int k = 0; k < 3; ++k) {
    const double c0 = p0[k], c1 = v0[k], c2 = a0[k] / 2;
    const Eigen::Vector3d rhs(p1[k] - (c0 + c1 * T + c2 * T2), v1[k] - (c1 + 2 * c2 * T), a1[k] - 2 * c2);
    const Eigen::Vector3d hi = Minv * rhs;
    c_.col(k) << c0, c1, c2, hi[0], hi[1], hi[2];
  }
}

Vec3 QuinticSegment::derivative(double t, int k) const {
  t = std::clamp(t, 0.0, T_);
  Vec3 out = Vec3::Zero();
  for (int i = k; i < 6; ++i) {
    double f = 1;
    for (int j = 0; j < k; ++j) f *= (i - j);
    out += f * std::pow(t, i - k) * c_.row(i).transpose();
  }
  return out;
}

double ego_initial_time(double d, double v, double a) {
  if (v * v / a > d) return std::sqrt(d / a);
  return (d - v * v / a) / v + 2 * v / a;
}

}  // namespace sarbench::planners::trajopt
