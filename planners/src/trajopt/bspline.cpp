#include "sarbench/planners/trajopt/bspline.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "banded_cholesky.hpp"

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

UniformBspline UniformBspline::fit(const std::vector<Vec3>& samples, double dt, const Vec3& v0,
                                   const Vec3& a0, const Vec3& v1, const Vec3& a1) {
  // Every row of the least-squares system A x = b has its three weights on consecutive control points, so
  // the normal equations A^T A x = A^T b are pentadiagonal: they are assembled row by row (no dense A) and
  // solved by a banded Cholesky factorisation. A is well conditioned (the collocation rows alone give
  // eigenvalues of A^T A in [1/9, 1]), and the solution agrees with a QR solve of A x = b within 1e-11
  // (test). The column-pivoting QR of the dense (K + 4) x (K + 2) matrix had been most of EGO's
  // initialisation (results/measurements/ego.md).
  const int K = static_cast<int>(samples.size());
  const int n = K + 2;
  detail::BandedCholesky N(n, 2);
  ControlPoints x = ControlPoints::Zero(n, 3);  // A^T b, then the solution
  auto add_row = [&](int c, double w0, double w1, double w2, const Vec3& rhs) {
    const double w[3] = {w0, w1, w2};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j <= i; ++j) N.add(c + i, c + j, w[i] * w[j]);
      x.row(c + i) += w[i] * rhs.transpose();
    }
  };
  for (int i = 0; i < K; ++i) add_row(i, 1.0 / 6, 4.0 / 6, 1.0 / 6, samples[i]);
  const double hv = 1 / (2 * dt), ha = 1 / (dt * dt);
  add_row(0, -hv, 0, hv, v0);
  add_row(K - 1, -hv, 0, hv, v1);
  add_row(0, ha, -2 * ha, ha, a0);
  add_row(K - 1, ha, -2 * ha, ha, a1);
  N.factor();  // positive definite: the collocation rows alone make it so
  N.solve(x, x);
  return UniformBspline(std::move(x), dt);
}

UniformBspline UniformBspline::fit_clamped(const std::vector<Vec3>& samples, double dt, const Vec3& v0,
                                           const Vec3& a0, const Vec3& v1, const Vec3& a1) {
  // The first three control points are fixed by (p, v, a) at t = 0, the last three by those at the end:
  //   p = (q0 + 4 q1 + q2) / 6, v = (q2 - q0) / (2 dt), a = (q0 - 2 q1 + q2) / dt^2
  // give q1 = p - a dt^2 / 6, q0 = p + a dt^2 / 3 - v dt, q2 = p + a dt^2 / 3 + v dt. The interior
  // control points are the least-squares fit of the other samples with those six held fixed, so the curve
  // starts and ends exactly at the boundary states. Same band structure as fit().
  const int K = static_cast<int>(samples.size());
  const int n = K + 2;
  ControlPoints x = ControlPoints::Zero(n, 3);
  auto clamp_end = [&](int first, const Vec3& p, const Vec3& v, const Vec3& a) {
    const double d2 = dt * dt;
    x.row(first + 1) = (p - a * d2 / 6).transpose();
    x.row(first) = (p + a * d2 / 3 - v * dt).transpose();
    x.row(first + 2) = (p + a * d2 / 3 + v * dt).transpose();
  };
  clamp_end(0, samples.front(), v0, a0);
  clamp_end(n - 3, samples.back(), v1, a1);
  const int m = n - 6;  // free control points 3 .. n - 4
  if (m <= 0) return UniformBspline(std::move(x), dt);
  detail::BandedCholesky N(m, 2);
  ControlPoints rhs = ControlPoints::Zero(m, 3);
  for (int i = 1; i + 1 < K; ++i) {  // sample i weighs control points i, i + 1, i + 2
    const double w[3] = {1.0 / 6, 4.0 / 6, 1.0 / 6};
    Eigen::RowVector3d r = samples[i].transpose();
    for (int a = 0; a < 3; ++a) {
      const int c = i + a;
      if (c < 3 || c > n - 4) r -= w[a] * x.row(c);
    }
    for (int a = 0; a < 3; ++a) {
      const int c = i + a - 3;
      if (c < 0 || c >= m) continue;
      for (int b = 0; b <= a; ++b) {
        const int d = i + b - 3;
        if (d >= 0) N.add(c, d, w[a] * w[b]);
      }
      rhs.row(c) += w[a] * r;
    }
  }
  N.factor();  // positive definite: free control point c has weight 4/6 in sample c - 1's row
  N.solve(rhs, rhs);
  x.middleRows(3, m) = rhs;
  return UniformBspline(std::move(x), dt);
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
  // Horner's scheme over the k-th derivative's coefficients i (i - 1) ... (i - k + 1) c_i (no pow()).
  auto coefficient = [&](int i) {
    double f = 1;
    for (int j = 0; j < k; ++j) f *= (i - j);
    return Vec3(f * c_.row(i).transpose());
  };
  Vec3 out = coefficient(5);
  for (int i = 4; i >= k; --i) out = out * t + coefficient(i);
  return out;
}

double ego_initial_time(double d, double v, double a) {
  if (v * v / a > d) return std::sqrt(d / a);
  return (d - v * v / a) / v + 2 * v / a;
}

}  // namespace sarbench::planners::trajopt
