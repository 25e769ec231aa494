// Every cost term against central finite differences at random points (fixed seed), including points
// on both sides of the piecewise penalties' boundaries. Contract: gradient overwritten, not accumulated.
#include "sarbench/planners/trajopt/costs.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "sarbench/core/rng.hpp"

namespace sarbench::planners::trajopt {
namespace {

using CostFn = std::function<double(const ControlPoints&, ControlPoints*)>;

void check_gradient(const CostFn& f, const ControlPoints& q, double tol) {
  ControlPoints g = ControlPoints::Constant(q.rows(), 3, 123.0);  // garbage: must be overwritten
  const double v = f(q, &g);
  EXPECT_DOUBLE_EQ(v, f(q, nullptr));
  const double h = 1e-6;
  for (int i = 0; i < q.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      ControlPoints a = q, b = q;
      a(i, k) += h;
      b(i, k) -= h;
      const double fd = (f(a, nullptr) - f(b, nullptr)) / (2 * h);
      // Truncation tolerance plus the rounding error of the difference quotient (eps |f| / h).
      const double allowed = tol * (1 + std::abs(fd)) + 10 * 2.2e-16 * std::abs(v) / h;
      ASSERT_NEAR(g(i, k), fd, allowed) << "row " << i << " axis " << k;
    }
}

ControlPoints random_points(Rng& rng, int n, double scale) {
  ControlPoints q(n, 3);
  for (int i = 0; i < n; ++i)
    q.row(i) = scale * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).transpose();
  return q;
}

TEST(Costs, SmoothnessGradients) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const ControlPoints q = random_points(rng, 10, 2.0);
    for (const auto model : {SmoothnessModel::kPaper, SmoothnessModel::kReference})
      check_gradient(
          [&](const ControlPoints& x, ControlPoints* g) { return smoothness_cost(x, 0.3, model, g); }, q,
          1e-6);
  }
}

TEST(Costs, CollisionGradientsOnAllThreePieces) {
  Rng rng(12);
  const double sf = 0.5;
  for (int trial = 0; trial < 50; ++trial) {
    const ControlPoints q = random_points(rng, 8, 1.0);
    std::vector<std::vector<PvPair>> pairs(8);
    for (int i = 0; i < 8; ++i) {
      const Vec3 v = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
      // d = (Q - p).v spread over c <= 0, 0 < c <= sf and c > sf.
      const double d = rng.uniform(-1.0, 1.0);
      pairs[i].push_back({q.row(i).transpose() - d * v, v});
    }
    check_gradient([&](const ControlPoints& x, ControlPoints* g) { return collision_cost(x, pairs, sf, g); },
                   q, 1e-5);
  }
}

TEST(Costs, PenaltiesAreContinuousAtTheirBoundaries) {
  double d0, d1;
  const double lim = 2.0;
  for (const double edge : {lim, 2 * lim}) {  // start of the cubic and of the quadratic piece
    const double a = feasibility_penalty(edge - 1e-9, lim, 1.0, &d0),
                 b = feasibility_penalty(edge + 1e-9, lim, 1.0, &d1);
    EXPECT_NEAR(a, b, 1e-7);
    EXPECT_NEAR(d0, d1, 1e-6);
  }
  std::vector<std::vector<PvPair>> pairs{{{Vec3::Zero(), Vec3::UnitX()}}};
  ControlPoints q(1, 3);
  for (const double d : {0.5, 0.0}) {  // c = 0 and c = s_f
    q.row(0) = Vec3(d - 1e-9, 0, 0).transpose();
    const double a = collision_cost(q, pairs, 0.5, nullptr);
    q.row(0) = Vec3(d + 1e-9, 0, 0).transpose();
    EXPECT_NEAR(a, collision_cost(q, pairs, 0.5, nullptr), 1e-7);
  }
}

TEST(Costs, FeasibilityGradientsAcrossTheLimits) {
  Rng rng(13);
  const FeasibilityLimits lim{2.0, 3.0, 4.0, 1.0};
  for (int trial = 0; trial < 30; ++trial) {
    const ControlPoints q = random_points(rng, 9, 0.2 + 0.1 * trial);  // from inside the limits to far beyond
    for (const auto model : {FeasibilityModel::kPaper, FeasibilityModel::kReference})
      check_gradient(
          [&](const ControlPoints& x, ControlPoints* g) { return feasibility_cost(x, 0.25, lim, model, g); },
          q, 1e-5);
  }
}

TEST(Costs, FitnessGradients) {
  Rng rng(14);
  for (int trial = 0; trial < 20; ++trial) {
    const ControlPoints q = random_points(rng, 10, 2.0);
    std::vector<Vec3> ref, tan;
    for (int j = 0; j < 8; ++j) {
      ref.emplace_back(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
      tan.push_back(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized());
    }
    check_gradient(
        [&](const ControlPoints& x, ControlPoints* g) { return fitness_cost(x, ref, tan, 25.0, 1.0, g); }, q,
        1e-6);
  }
}

}  // namespace
}  // namespace sarbench::planners::trajopt
