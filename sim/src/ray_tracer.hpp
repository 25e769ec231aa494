#pragma once
// The sensor's ray tracer (internal to sarbench::sim; tests include it).

#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "sarbench/sim/clearance.hpp"

namespace sarbench::sim::detail {

struct RayHit {
  double t;
  maps::Index3 voxel;
};

// The first occupied voxel of the TRUE world along p + t dir, t <= max_range: sphere tracing on the true
// world's distance field where it is far from obstacles (a step never passes an occupied voxel: every
// point within field - sqrt(3) res of the voxel centre is outside every occupied cube), and an incremental
// voxel walk (Amanatides & Woo 1987) near them, back to sphere steps once the walk is clear again.
//
// Each step waits on the one before it (the voxel it lands in decides how far the next one goes), so one
// ray at a time leaves the core idle most of the time. RayTracer advances a group of rays a step each in
// turn, whose independent chains overlap; every ray's arithmetic is the same as alone.
class RayTracer {
 public:
  RayTracer(const maps::GridGeometry& g, const Clearance& field, const maps::Vec3& p, double max_range)
      : field_(field),
        size_(g.size),
        res_(g.resolution),
        diag_(std::sqrt(3.0) * g.resolution),
        max_range_(max_range),
        o_((p - g.origin) / g.resolution) {}

  /// Traces dirs[0..n) (n <= kGroup) into hits.
  static constexpr int kGroup = 16;  // 4, 8, 16 and 32 measured the same within noise
  void trace(const maps::Vec3* dirs, int n, std::optional<RayHit>* hits) const {
    std::array<Ray, kGroup> rays;
    for (int k = 0; k < n; ++k) rays[k].d = dirs[k] / res_;  // in voxel units
    int active = n;
    while (active > 0)
      for (int k = 0; k < n; ++k) {
        Ray& r = rays[k];
        if (r.done) continue;
        if (r.walking ? walk_step(r) : sphere_step(r)) {
          r.done = true;
          hits[k] = r.hit;
          --active;
        }
      }
  }

 private:
  struct Ray {
    maps::Vec3 d;
    double t = 0.0;
    maps::Index3 i;
    bool walking = false, done = false;
    std::array<int, 3> step{};
    std::array<double, 3> t_max{}, t_delta{};
    std::optional<RayHit> hit;
  };

  // One sphere step, or the start of a voxel walk from here. True when the ray is finished.
  bool sphere_step(Ray& r) const {
    if (r.t > max_range_) return true;
    const maps::Vec3 q = o_ + r.d * r.t;
    maps::Index3& i = r.i;
    i = maps::Index3(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                     static_cast<int>(std::floor(q.z())));
    if ((i.array() < 0).any() || (i.array() >= size_.array()).any()) return true;
    const double lb = field_.lower_bound(i);
    if (lb == 0.0) {  // occupied
      r.hit = RayHit{r.t, i};
      return true;
    }
    const double safe = lb - diag_;
    if (safe > res_) {
      r.t += safe;
      return false;
    }
    // The voxel walk from q: t_max[k] is the t at which the ray leaves voxel i through a face normal to k.
    for (int k = 0; k < 3; ++k) {
      if (r.d[k] > 1e-12) {
        r.step[k] = 1;
        r.t_delta[k] = 1.0 / r.d[k];
        r.t_max[k] = r.t + (i[k] + 1 - q[k]) / r.d[k];
      } else if (r.d[k] < -1e-12) {
        r.step[k] = -1;
        r.t_delta[k] = -1.0 / r.d[k];
        r.t_max[k] = r.t + (i[k] - q[k]) / r.d[k];
      } else {
        r.step[k] = 0;
        r.t_max[k] = r.t_delta[k] = std::numeric_limits<double>::infinity();
      }
    }
    r.walking = true;
    return false;
  }

  // One voxel of the walk. True when the ray is finished.
  bool walk_step(Ray& r) const {
    const int k =
        r.t_max[0] < r.t_max[1] ? (r.t_max[0] < r.t_max[2] ? 0 : 2) : (r.t_max[1] < r.t_max[2] ? 1 : 2);
    r.t = r.t_max[k];
    if (r.t > max_range_) return true;
    maps::Index3& i = r.i;
    i[k] += r.step[k];
    if (i[k] < 0 || i[k] >= size_[k]) return true;
    r.t_max[k] += r.t_delta[k];
    const double lb = field_.lower_bound(i);
    if (lb == 0.0) {
      r.hit = RayHit{r.t, i};
      return true;
    }
    if (lb - diag_ > 2 * res_) r.walking = false;  // clear of obstacles again: sphere steps
    return false;
  }

  const Clearance& field_;
  maps::Index3 size_;
  double res_, diag_, max_range_;
  maps::Vec3 o_;
};

}  // namespace sarbench::sim::detail
