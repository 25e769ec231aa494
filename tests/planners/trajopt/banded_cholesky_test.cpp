#include "planners/src/trajopt/banded_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "sarbench/core/rng.hpp"

namespace sarbench::planners::trajopt::detail {
namespace {

// Factor, solves and product against Eigen's dense Cholesky on random positive definite band matrices,
// three right-hand sides at once (as the optimizer uses them), bandwidths 1 to 4, in place and not.
TEST(BandedCholesky, MatchesDenseCholesky) {
  Rng rng(3);
  for (const int b : {1, 2, 3, 4})
    for (const int n : {1, 5, 23, 60}) {
      BandedCholesky band(n, b);
      Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
      for (int r = 0; r < n; ++r)
        for (int c = std::max(0, r - b); c <= r; ++c) {
          const double v = r == c ? 2.0 * b + 1.0 + rng.uniform() : rng.uniform(-1, 1);
          band.add(r, c, v);
          P(r, c) += v;
          if (r != c) P(c, r) += v;
        }
      ASSERT_TRUE(band.factor());
      const Eigen::MatrixXd L = P.llt().matrixL();
      for (int r = 0; r < n; ++r)
        for (int c = std::max(0, r - b); c <= r; ++c) ASSERT_NEAR(band.l(r, c), L(r, c), 1e-12);
      Eigen::Matrix<double, Eigen::Dynamic, 3> x(n, 3), out(n, 3);
      for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) x(i, k) = rng.uniform(-1, 1);
      band.solve_lower(x, out);
      EXPECT_LT((out - L.triangularView<Eigen::Lower>().solve(x)).norm(), 1e-12);
      band.solve_upper(x, out);
      EXPECT_LT((out - L.transpose().triangularView<Eigen::Upper>().solve(x)).norm(), 1e-12);
      band.multiply_upper(x, out);
      EXPECT_LT((out - L.transpose() * x).norm(), 1e-12);
      out = x;
      band.solve(out, out);  // in place
      EXPECT_LT((P * out - x).norm(), 1e-10);
    }
}

TEST(BandedCholesky, RejectsAnIndefiniteMatrix) {
  BandedCholesky band(3, 1);
  band.add(0, 0, 1);
  band.add(1, 0, 2);  // [[1, 2], [2, 1]] has eigenvalue -1
  band.add(1, 1, 1);
  band.add(2, 2, 1);
  EXPECT_FALSE(band.factor());
}

}  // namespace
}  // namespace sarbench::planners::trajopt::detail
