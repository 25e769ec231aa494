#include "sarbench/planners/trajopt/costs.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace sarbench::planners::trajopt {
namespace {

void zero_like(const ControlPoints& q, ControlPoints* grad) {
  if (grad) grad->setZero(q.rows(), 3);
}

}  // namespace

double smoothness_cost(const ControlPoints& q, double dt, SmoothnessModel model, ControlPoints* grad) {
  zero_like(q, grad);
  const int n = static_cast<int>(q.rows());
  double f = 0;
  if (model == SmoothnessModel::kReference) {
    for (int i = 0; i + 3 < n; ++i) {
      const Vec3 j = (q.row(i + 3) - 3 * q.row(i + 2) + 3 * q.row(i + 1) - q.row(i)).transpose();
      f += j.squaredNorm();
      if (grad) {
        const Vec3 g = 2 * j;
        grad->row(i + 3) += g.transpose();
        grad->row(i + 2) -= 3 * g.transpose();
        grad->row(i + 1) += 3 * g.transpose();
        grad->row(i) -= g.transpose();
      }
    }
    return f;
  }
  const double s2 = 1 / (dt * dt), s3 = s2 / dt;
  for (int i = 0; i + 2 < n; ++i) {
    const Vec3 a = (q.row(i + 2) - 2 * q.row(i + 1) + q.row(i)).transpose() * s2;
    f += a.squaredNorm();
    if (grad) {
      const Vec3 g = 2 * a * s2;
      grad->row(i + 2) += g.transpose();
      grad->row(i + 1) -= 2 * g.transpose();
      grad->row(i) += g.transpose();
    }
  }
  for (int i = 0; i + 3 < n; ++i) {
    const Vec3 j = (q.row(i + 3) - 3 * q.row(i + 2) + 3 * q.row(i + 1) - q.row(i)).transpose() * s3;
    f += j.squaredNorm();
    if (grad) {
      const Vec3 g = 2 * j * s3;
      grad->row(i + 3) += g.transpose();
      grad->row(i + 2) -= 3 * g.transpose();
      grad->row(i + 1) += 3 * g.transpose();
      grad->row(i) -= g.transpose();
    }
  }
  return f;
}

double collision_cost(const ControlPoints& q, const std::vector<std::vector<PvPair>>& pairs, double sf,
                      ControlPoints* grad) {
  zero_like(q, grad);
  double f = 0;
  const int n = std::min<int>(static_cast<int>(q.rows()), static_cast<int>(pairs.size()));
  for (int i = 0; i < n; ++i)
    for (const PvPair& pv : pairs[i]) {
      const double d = (q.row(i).transpose() - pv.p).dot(pv.v);
      const double c = sf - d;
      if (c <= 0) continue;
      double dc;  // d penalty / d c
      if (c <= sf) {
        f += c * c * c;
        dc = 3 * c * c;
      } else {
        f += 3 * sf * c * c - 3 * sf * sf * c + sf * sf * sf;
        dc = 6 * sf * c - 3 * sf * sf;
      }
      if (grad) grad->row(i) -= dc * pv.v.transpose();  // dc/dQ = -v
    }
  return f;
}

double feasibility_penalty(double c, double limit, double lambda, double* d) {
  const double x = std::abs(c) - lambda * limit;
  const double x0 = limit;
  if (x <= 0) {
    *d = 0;
    return 0;
  }
  const double sgn = c > 0 ? 1.0 : -1.0;
  if (x <= x0) {
    *d = sgn * 3 * x * x;
    return x * x * x;
  }
  *d = sgn * (6 * x0 * x - 3 * x0 * x0);
  return 3 * x0 * x * x - 3 * x0 * x0 * x + x0 * x0 * x0;
}

double feasibility_cost(const ControlPoints& q, double dt, const FeasibilityLimits& lim,
                        FeasibilityModel model, ControlPoints* grad) {
  zero_like(q, grad);
  const int n = static_cast<int>(q.rows());
  double f = 0;
  if (model == FeasibilityModel::kReference) {
    const double inv2 = 1 / (dt * dt);
    for (int i = 0; i + 1 < n; ++i)
      for (int k = 0; k < 3; ++k) {
        const double v = (q(i + 1, k) - q(i, k)) / dt;
        const double e = v > lim.max_vel ? v - lim.max_vel : v < -lim.max_vel ? v + lim.max_vel : 0.0;
        if (e == 0) continue;
        f += e * e * inv2;
        if (grad) {
          (*grad)(i + 1, k) += 2 * e * inv2 / dt;
          (*grad)(i, k) -= 2 * e * inv2 / dt;
        }
      }
    for (int i = 0; i + 2 < n; ++i)
      for (int k = 0; k < 3; ++k) {
        const double a = (q(i + 2, k) - 2 * q(i + 1, k) + q(i, k)) * inv2;
        const double e = a > lim.max_acc ? a - lim.max_acc : a < -lim.max_acc ? a + lim.max_acc : 0.0;
        if (e == 0) continue;
        f += e * e;
        if (grad) {
          (*grad)(i + 2, k) += 2 * e * inv2;
          (*grad)(i + 1, k) -= 4 * e * inv2;
          (*grad)(i, k) += 2 * e * inv2;
        }
      }
    return f;
  }
  double d;
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k < 3; ++k) {
      f += feasibility_penalty((q(i + 1, k) - q(i, k)) / dt, lim.max_vel, lim.lambda, &d);
      if (grad && d != 0) {
        (*grad)(i + 1, k) += d / dt;
        (*grad)(i, k) -= d / dt;
      }
    }
  const double s2 = 1 / (dt * dt), s3 = s2 / dt;
  for (int i = 0; i + 2 < n; ++i)
    for (int k = 0; k < 3; ++k) {
      f += feasibility_penalty((q(i + 2, k) - 2 * q(i + 1, k) + q(i, k)) * s2, lim.max_acc, lim.lambda, &d);
      if (grad && d != 0) {
        (*grad)(i + 2, k) += d * s2;
        (*grad)(i + 1, k) -= 2 * d * s2;
        (*grad)(i, k) += d * s2;
      }
    }
  for (int i = 0; i + 3 < n; ++i)
    for (int k = 0; k < 3; ++k) {
      f += feasibility_penalty((q(i + 3, k) - 3 * q(i + 2, k) + 3 * q(i + 1, k) - q(i, k)) * s3, lim.max_jerk,
                               lim.lambda, &d);
      if (grad && d != 0) {
        (*grad)(i + 3, k) += d * s3;
        (*grad)(i + 2, k) -= 3 * d * s3;
        (*grad)(i + 1, k) += 3 * d * s3;
        (*grad)(i, k) -= d * s3;
      }
    }
  return f;
}

double fitness_cost(const ControlPoints& q, const std::vector<Vec3>& ref, const std::vector<Vec3>& tan,
                    double a2, double b2, ControlPoints* grad) {
  zero_like(q, grad);
  double f = 0;
  const int n = std::min<int>(static_cast<int>(q.rows()) - 2, static_cast<int>(ref.size()));
  for (int j = 0; j < n; ++j) {
    const Vec3 p = ((q.row(j) + 4 * q.row(j + 1) + q.row(j + 2)) / 6).transpose();
    const Vec3 x = p - ref[j];
    const Vec3& t = tan[j];
    const double ax = x.dot(t);
    const Vec3 cr = x.cross(t);
    f += ax * ax / a2 + cr.squaredNorm() / b2;
    if (grad) {
      // d/dx of (x.t)^2/a2 = 2 (x.t) t / a2; of ||x x t||^2/b2 = 2 (x - (x.t) t) / b2 for unit t.
      const Vec3 g = 2 * ax * t / a2 + 2 * (x - ax * t) / b2;
      grad->row(j) += g.transpose() / 6;
      grad->row(j + 1) += 4 * g.transpose() / 6;
      grad->row(j + 2) += g.transpose() / 6;
    }
  }
  return f;
}

}  // namespace sarbench::planners::trajopt
