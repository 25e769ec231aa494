#include "sarbench/planners/trajopt/bspline.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include "sarbench/core/rng.hpp"

namespace sarbench::planners::trajopt {
namespace {

UniformBspline random_spline(std::uint64_t seed, int n) {
  Rng rng(seed);
  ControlPoints q(n, 3);
  for (int i = 0; i < n; ++i)
    q.row(i) = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0, 2)).transpose();
  return UniformBspline(q, 0.3);
}

TEST(UniformBspline, DerivativesMatchFiniteDifferencesOfItself) {
  const UniformBspline b = random_spline(1, 12);
  const double h = 1e-5;
  for (double t = 0.01; t < b.duration() - 0.01; t += 0.037)
    for (int k = 0; k < 3; ++k) {
      const Vec3 fd = (b.derivative(t + h, k) - b.derivative(t - h, k)) / (2 * h);
      EXPECT_NEAR((fd - b.derivative(t, k + 1)).norm(), 0.0, 1e-5 * (1 + fd.norm()))
          << "t " << t << " k " << k;
    }
}

TEST(UniformBspline, DerivativeControlPointsBoundTheCurve) {
  const UniformBspline b = random_spline(2, 15);
  const double vmax = b.derivative_points(1).cwiseAbs().maxCoeff(),
               amax = b.derivative_points(2).cwiseAbs().maxCoeff();
  for (double t = 0; t <= b.duration(); t += 0.01) {
    EXPECT_LE(b.velocity(t).cwiseAbs().maxCoeff(), vmax + 1e-9);  // convex hull property
    EXPECT_LE(b.acceleration(t).cwiseAbs().maxCoeff(), amax + 1e-9);
  }
}

TEST(UniformBspline, FitReproducesSamplesAndBoundaryStates) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 12; ++i) pts.emplace_back(0.4 * i, 0.1 * i * i / 10.0, 1.0);
  const Vec3 v0(1.5, 0, 0), a0(0, 0.2, 0), v1(1.6, 0.5, 0), a1(0, 0, 0);
  const UniformBspline b = UniformBspline::fit(pts, 0.25, v0, a0, v1, a1);
  EXPECT_EQ(b.size(), 14);
  EXPECT_NEAR(b.duration(), 11 * 0.25, 1e-12);
  EXPECT_LT((b.position(0) - pts.front()).norm(), 0.05);
  EXPECT_LT((b.position(b.duration()) - pts.back()).norm(), 0.05);
  EXPECT_LT((b.velocity(0) - v0).norm(), 0.2);
  EXPECT_LT((b.velocity(b.duration()) - v1).norm(), 0.2);
}

// K samples of a wavy 3-D curve and boundary states for the fits, checked against dense QR solves below.
std::vector<Vec3> wavy_samples(int K) {
  std::vector<Vec3> pts;
  for (int i = 0; i < K; ++i)
    pts.emplace_back(0.4 * i + 0.05 * std::sin(i), 2 * std::cos(0.3 * i), 1 + 0.1 * i);
  return pts;
}
constexpr double dt = 0.24;
const Vec3 v0(1.5, 0, 0), a0(0, 0.2, 0), v1(1.6, 0.5, 0), a1(0.1, 0, -0.3);

// The banded normal-equation solve against a QR solve of the dense least-squares system it stands for.
TEST(UniformBspline, FitMatchesAQrLeastSquaresSolve) {
  for (const int K : {7, 12, 40}) {
    const std::vector<Vec3> pts = wavy_samples(K);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K + 4, K + 2), b(K + 4, 3);
    for (int i = 0; i < K; ++i) {
      A.row(i).segment<3>(i) << 1.0 / 6, 4.0 / 6, 1.0 / 6;
      b.row(i) = pts[i].transpose();
    }
    A.row(K).segment<3>(0) << -1 / (2 * dt), 0, 1 / (2 * dt);
    A.row(K + 1).segment<3>(K - 1) << -1 / (2 * dt), 0, 1 / (2 * dt);
    A.row(K + 2).segment<3>(0) << 1 / (dt * dt), -2 / (dt * dt), 1 / (dt * dt);
    A.row(K + 3).segment<3>(K - 1) << 1 / (dt * dt), -2 / (dt * dt), 1 / (dt * dt);
    b.row(K) = v0.transpose();
    b.row(K + 1) = v1.transpose();
    b.row(K + 2) = a0.transpose();
    b.row(K + 3) = a1.transpose();
    const Eigen::MatrixXd want = A.colPivHouseholderQr().solve(b);
    const UniformBspline got = UniformBspline::fit(pts, dt, v0, a0, v1, a1);
    EXPECT_LT((got.control_points() - want).cwiseAbs().maxCoeff(), 1e-11) << "K = " << K;
  }
}

// The clamped fit meets the boundary states exactly and is the least-squares fit of the other samples with
// the six boundary control points held (a dense QR solve of that reduced system).
TEST(UniformBspline, ClampedFitMeetsBoundaryStatesAndMatchesAConstrainedQrSolve) {
  for (const int K : {7, 12, 40}) {
    const std::vector<Vec3> pts = wavy_samples(K);
    const UniformBspline got = UniformBspline::fit_clamped(pts, dt, v0, a0, v1, a1);
    const double T = got.duration();
    EXPECT_LT((got.position(0) - pts.front()).norm(), 1e-12);
    EXPECT_LT((got.velocity(0) - v0).norm(), 1e-12);
    EXPECT_LT((got.acceleration(0) - a0).norm(), 1e-11);
    EXPECT_LT((got.position(T) - pts.back()).norm(), 1e-12);
    EXPECT_LT((got.velocity(T) - v1).norm(), 1e-11);
    EXPECT_LT((got.acceleration(T) - a1).norm(), 1e-10);
    const int n = K + 2, m = n - 6;
    const ControlPoints& q = got.control_points();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K - 2, m), b(K - 2, 3);
    for (int i = 1; i + 1 < K; ++i) {
      b.row(i - 1) = pts[i].transpose();
      const double w[3] = {1.0 / 6, 4.0 / 6, 1.0 / 6};
      for (int a = 0; a < 3; ++a) {
        const int c = i + a;
        if (c >= 3 && c <= n - 4)
          A(i - 1, c - 3) = w[a];
        else
          b.row(i - 1) -= w[a] * q.row(c);
      }
    }
    const Eigen::MatrixXd want = A.colPivHouseholderQr().solve(b);
    EXPECT_LT((q.middleRows(3, m) - want).cwiseAbs().maxCoeff(), 1e-11) << "K = " << K;
  }
}

TEST(QuinticSegment, MeetsBoundaryConditions) {
  const QuinticSegment q(Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 0, 0), Vec3(5, 2, 1), Vec3(0, 0, 0),
                         Vec3(0, 0, 0), 4.0);
  EXPECT_LT((q.derivative(0, 0) - Vec3(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((q.derivative(0, 1) - Vec3(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((q.derivative(4, 0) - Vec3(5, 2, 1)).norm(), 1e-9);
  EXPECT_LT(q.derivative(4, 1).norm(), 1e-9);
  EXPECT_LT(q.derivative(4, 2).norm(), 1e-9);
  EXPECT_NEAR(ego_initial_time(7.5, 2, 3), (7.5 - 4.0 / 3) / 2 + 4.0 / 3, 1e-12);
}

}  // namespace
}  // namespace sarbench::planners::trajopt
