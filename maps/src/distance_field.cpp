#include "sarbench/maps/distance_field.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sarbench::maps {
namespace {

// 1-D squared distance transform of sampled function f (Felzenszwalb & Huttenlocher 2012, algorithm
// DT(f)): d[q] = min_p (q - p)^2 + f[p]. "No obstacle" is a large finite value (kFar) so that parabola
// intersections stay finite.
constexpr double kFar = 1e20;

void dt1d(const double* f, int n, double* d, int* v, double* z) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  auto meet = [&](int q, int p) {
    return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * q - 2.0 * p);
  };
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) {
      --k;
      s = meet(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

DistanceField::DistanceField(const GridGeometry& g, const BitGrid& occupied, const Index3& lo,
                             const Index3& hi, double max_distance_m)
    : g_(g), max_distance_m_(max_distance_m) {
  const Index3 zero = Index3::Zero(), top = g.size - Index3::Ones();
  rlo_ = lo.cwiseMax(zero);
  rhi_ = hi.cwiseMin(top);
  const int margin = static_cast<int>(std::ceil(max_distance_m / g.resolution)) + 1;
  lo_ = (rlo_ - Index3::Constant(margin)).cwiseMax(zero);
  hi_ = (rhi_ + Index3::Constant(margin)).cwiseMin(top);
  const Index3 n = (hi_ - lo_ + Index3::Ones()).cwiseMax(zero);
  const std::size_t total = static_cast<std::size_t>(n.x()) * n.y() * n.z();
  std::vector<double> buf(total);
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x)
        buf[(std::size_t(z) * n.y() + y) * n.x() + x] =
            occupied.get(lo_.x() + x, lo_.y() + y, lo_.z() + z) ? 0.0 : kFar;
  // Each pass transforms independent lines: in parallel, each line written by one task, so the field does
  // not depend on the thread count.
  auto pass = [&](int axis) {
    const int len = n[axis];
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    tbb::parallel_for(tbb::blocked_range<int>(0, n[a1]), [&](const tbb::blocked_range<int>& r) {
      std::vector<double> f(len), d(len), zz(len + 1);
      std::vector<int> v(len);
      for (int i = r.begin(); i != r.end(); ++i)
        for (int j = 0; j < n[a2]; ++j) {
          Index3 c;
          c[a1] = i;
          c[a2] = j;
          auto at = [&](int q) -> double& {
            c[axis] = q;
            return buf[(std::size_t(c.z()) * n.y() + c.y()) * n.x() + c.x()];
          };
          for (int q = 0; q < len; ++q) f[q] = at(q);
          dt1d(f.data(), len, d.data(), v.data(), zz.data());
          for (int q = 0; q < len; ++q) at(q) = d[q];
        }
    });
  };
  if (total > 0) {
    pass(0);
    pass(1);
    pass(2);
  }
  sq_.resize(total);
  const double cap = std::pow(max_distance_m / g.resolution, 2);
  for (std::size_t i = 0; i < total; ++i) sq_[i] = static_cast<float>(std::min(buf[i], cap));
}

bool DistanceField::in_region(const Index3& i) const {
  return (i.array() >= rlo_.array()).all() && (i.array() <= rhi_.array()).all();
}

double DistanceField::at(const Index3& i) const {
  if (!in_region(i)) return max_distance_m_;
  const Index3 n = hi_ - lo_ + Index3::Ones();
  const Index3 l = i - lo_;
  const double sq = sq_[(std::size_t(l.z()) * n.y() + l.y()) * n.x() + l.x()];
  return std::min(std::sqrt(sq) * g_.resolution, max_distance_m_);
}

double nearest_occupied_distance(const GridGeometry& g, const BitGrid& occupied, const Index3& v,
                                 double bound_m) {
  std::int64_t best = std::numeric_limits<std::int64_t>::max();  // squared distance in voxels
  const int r_max = static_cast<int>(std::ceil(bound_m / g.resolution));
  // Every voxel of shell r is at least r voxels away.
  for (int r = 0; r <= r_max && static_cast<std::int64_t>(r) * r < best; ++r)
    for_each_in_shell(v, r, [&](const Index3& q, int dx, int dy, int dz) {
      if (g.in_bounds(q) && occupied.get(q))
        best = std::min<std::int64_t>(best,
                                      std::int64_t(dx) * dx + std::int64_t(dy) * dy + std::int64_t(dz) * dz);
    });
  if (best == std::numeric_limits<std::int64_t>::max()) return bound_m;
  return std::min(std::sqrt(static_cast<double>(best)) * g.resolution, bound_m);
}

double nearest_occupied_distance_brute(const GridGeometry& g, const BitGrid& occupied, const Vec3& p,
                                       double max_distance_m) {
  const Index3 c = g.index_of(p);
  const int r = static_cast<int>(std::ceil(max_distance_m / g.resolution)) + 1;
  double best = max_distance_m;
  for (int z = c.z() - r; z <= c.z() + r; ++z)
    for (int y = c.y() - r; y <= c.y() + r; ++y)
      for (int x = c.x() - r; x <= c.x() + r; ++x) {
        const Index3 q(x, y, z);
        if (!g.in_bounds(q) || !occupied.get(q)) continue;
        best = std::min(best, (g.center(q) - p).norm());
      }
  return best;
}

}  // namespace sarbench::maps
