#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace sarbench::planners::trajopt::detail {

/// Cholesky factor P = L L^T of a symmetric positive definite band matrix with `bandwidth` sub-diagonals,
/// in band storage: O(n b^2) to factor, O(n b) per solve or product, where a dense factor costs O(n^3) and
/// O(n^2). The B-spline fit (b = 2) and EGO's smoothness preconditioner (b = 3) are banded; with n of 20 to
/// 80 the dense triangular solves had 13 % of a local-replanning run's perf samples (400-pillar forest).
class BandedCholesky {
 public:
  BandedCholesky() = default;
  /// The zero n x n matrix with `bandwidth` sub-diagonals (to be filled through add() and then factor()).
  BandedCholesky(int n, int bandwidth)
      : n_(n), b_(bandwidth), band_(decltype(band_)::Zero(n, bandwidth + 1)) {}

  /// P(r, c) += v for |r - c| <= bandwidth (the lower entry stands for both).
  void add(int r, int c, double v) {
    if (r < c) std::swap(r, c);
    band_(r, r - c) += v;
  }

  /// Replaces P by L. False if P is not (numerically) positive definite.
  bool factor() {
    inv_diag_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      const int k0 = std::max(0, i - b_);
      for (int j = k0; j <= i; ++j) {
        double s = band_(i, i - j);
        for (int k = k0; k < j; ++k) s -= band_(i, i - k) * band_(j, j - k);
        if (j < i) {
          band_(i, i - j) = s * inv_diag_[j];
        } else {
          if (!(s > 0)) return false;
          band_(i, 0) = std::sqrt(s);
          inv_diag_[i] = 1 / band_(i, 0);
        }
      }
    }
    return true;
  }

  /// L(r, c) of the factor for r - c in [0, bandwidth].
  double l(int r, int c) const { return band_(r, r - c); }

  /// X = L^{-1} R, column by column (in place allowed). The columns are solved together: a back
  /// substitution is one long dependency chain per column, and three chains side by side keep the
  /// multipliers busy.
  template <class In, class Out>
  void solve_lower(const In& r, Out&& x) const {
    for (int i = 0; i < n_; ++i) {
      auto s = r.row(i).eval();
      for (int k = std::max(0, i - b_); k < i; ++k) s -= l(i, k) * x.row(k);
      x.row(i) = s * inv_diag_[i];
    }
  }
  /// X = L^{-T} R (in place allowed).
  template <class In, class Out>
  void solve_upper(const In& r, Out&& x) const {
    for (int i = n_ - 1; i >= 0; --i) {
      auto s = r.row(i).eval();
      for (int k = i + 1; k <= std::min(n_ - 1, i + b_); ++k) s -= l(k, i) * x.row(k);
      x.row(i) = s * inv_diag_[i];
    }
  }
  /// X = (L L^T)^{-1} R (in place allowed).
  template <class In, class Out>
  void solve(const In& r, Out&& x) const {
    solve_lower(r, x);
    solve_upper(x, x);
  }
  /// Y = L^T X (not in place).
  template <class In, class Out>
  void multiply_upper(const In& x, Out&& y) const {
    for (int i = 0; i < n_; ++i) {
      auto s = (l(i, i) * x.row(i)).eval();
      for (int k = i + 1; k <= std::min(n_ - 1, i + b_); ++k) s += l(k, i) * x.row(k);
      y.row(i) = s;
    }
  }

 private:
  int n_ = 0, b_ = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>
      band_;                  ///< band_(i, d) = P(i, i - d), then L(i, i - d)
  Eigen::VectorXd inv_diag_;  ///< 1 / L(i, i)
};

}  // namespace sarbench::planners::trajopt::detail
