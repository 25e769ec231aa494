#include "sarbench/sim/sensor.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <optional>
#include <vector>

#include "check_range.hpp"
#include "ray_tracer.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/planners/params.hpp"

namespace sarbench::sim {

using detail::RayHit;
using detail::RayTracer;
using maps::Index3;
using maps::Vec3;

namespace {

constexpr double kDeg = M_PI / 180.0;

// The sensor's axes at p looking along yaw (level: the vehicle does not pitch or roll its camera).
struct Pose {
  Vec3 p, forward, left, up;
  Pose(const Vec3& p_, double yaw)
      : p(p_),
        forward(std::cos(yaw), std::sin(yaw), 0.0),
        left(-std::sin(yaw), std::cos(yaw), 0.0),
        up(0, 0, 1) {}
};

// A pinhole depth camera (a D435i-like sensor): square pixels of `ray_step_deg` at the image centre, the
// image spanning the field of view.
struct DepthCamera {
  int width = 0, height = 0;
  double f = 0, cx = 0, cy = 0;
  explicit DepthCamera(const SensorModel& s) {
    f = 1.0 / std::tan(s.ray_step_deg * kDeg);
    width = 2 * static_cast<int>(std::floor(std::tan(0.5 * s.hfov_deg * kDeg) * f)) + 1;
    height = 2 * static_cast<int>(std::floor(std::tan(0.5 * s.vfov_deg * kDeg) * f)) + 1;
    cx = 0.5 * (width - 1);
    cy = 0.5 * (height - 1);
  }
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
  /// The unit ray through pixel (u, v).
  Vec3 ray(const Pose& pose, int u, int v) const {
    return (pose.forward + pose.left * ((cx - u) / f) + pose.up * ((v - cy) / f)).normalized();
  }
};

// The reference simulators' sensor: every voxel of the sensed region (a cone or the half space in front,
// within range and height), seen through walls.
void sense_region(const maps::VoxelGrid& truth, VehicleMap& map, const Pose& pose, const SensorModel& s) {
  const maps::GridGeometry& g = truth.geometry();
  const Vec3& p = pose.p;
  const Vec3 r = Vec3::Constant(s.max_range_m);
  const Index3 lo = g.index_of(p - Vec3(r.x(), r.y(), std::min(r.z(), s.max_dz_m))).cwiseMax(Index3::Zero());
  const Index3 hi =
      g.index_of(p + Vec3(r.x(), r.y(), std::min(r.z(), s.max_dz_m))).cwiseMin(g.size - Index3::Ones());
  const double cos_half = std::cos(0.5 * s.hfov_deg * kDeg);
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Index3 i(x, y, z);
        const Vec3 d = g.center(i) - p;
        const double n = d.norm();
        if (n > s.max_range_m || n < s.min_range_m || std::abs(d.z()) > s.max_dz_m) continue;
        if (s.half_space ? d.dot(pose.forward) < 0 : d.dot(pose.forward) < cos_half * n) continue;
        map.mark(i, truth.occupied(i));
      }
}

// A depth image: each pixel's measured depth (noise included; range + a voxel where nothing was hit) and
// the bounding box of the frustum.
struct DepthImage {
  DepthCamera cam;
  std::vector<double> depth;
  Vec3 lo, hi;
};

// Traces one ray per pixel and marks each ray's hit voxel occupied (in pixel order). Range noise is drawn in
// pixel order before the rays, whatever the threads.
DepthImage depth_image(const maps::VoxelGrid& truth, const Clearance& field, VehicleMap& map,
                       const Pose& pose, const SensorModel& s, Rng& rng) {
  const maps::GridGeometry& g = truth.geometry();
  const Vec3& p = pose.p;
  DepthImage img{DepthCamera(s), {}, p, p};
  const DepthCamera& cam = img.cam;
  const double R = s.max_range_m, res = g.resolution;
  img.depth.resize(cam.pixels());
  std::vector<double> noise(cam.pixels(), 0.0);
  std::vector<std::optional<RayHit>> hits(cam.pixels());
  if (s.range_noise_m > 0)
    for (double& n : noise) n = s.range_noise_m * rng.normal();
  // The rays are independent: rows in parallel, each pixel written by one task, so the image does not
  // depend on the thread count. The map is then updated in pixel order, as one thread would.
  const RayTracer tracer(g, field, p, R);
  tbb::parallel_for(tbb::blocked_range<int>(0, cam.height), [&](const tbb::blocked_range<int>& rows) {
    std::array<Vec3, RayTracer::kGroup> dirs;
    for (int v = rows.begin(); v != rows.end(); ++v)
      for (int u0 = 0; u0 < cam.width; u0 += RayTracer::kGroup) {
        const int n = std::min(RayTracer::kGroup, cam.width - u0);
        for (int k = 0; k < n; ++k) dirs[k] = cam.ray(pose, u0 + k, v);
        tracer.trace(dirs.data(), n, &hits[static_cast<std::size_t>(v) * cam.width + u0]);
      }
  });
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * cam.width + u;
      const std::optional<RayHit>& hit = hits[k];
      double& d = img.depth[k];
      d = R + res;  // nothing within range: free up to the range
      if (hit) {
        d = hit->t + noise[k];
        if (hit->t >= s.min_range_m) {
          const Index3 i = noise[k] == 0.0
                               ? hit->voxel
                               : g.index_of(p + cam.ray(pose, u, v) * (hit->t + 0.5 * res + noise[k]));
          if (g.in_bounds(i)) map.mark(i, true);
        }
      }
      if ((u == 0 || u == cam.width - 1 || u == cam.width / 2) &&
          (v == 0 || v == cam.height - 1 || v == cam.height / 2)) {
        const Vec3 far = p + cam.ray(pose, u, v) * R;
        img.lo = img.lo.cwiseMin(far);
        img.hi = img.hi.cwiseMax(far);
      }
    }
  return img;
}

// Every voxel of the frustum whose centre lies in front of its pixel's depth (by half a voxel) is marked
// free, and occupied voxels of the true world at their pixel's depth occupied (the surface the pixel
// measured: fills the gaps between rays). Free marking never clears an occupied voxel of the true world.
void fuse_frustum(const maps::VoxelGrid& truth, VehicleMap& map, const Pose& pose, const DepthImage& img,
                  const SensorModel& s) {
  const maps::GridGeometry& g = truth.geometry();
  const Vec3& p = pose.p;
  const DepthCamera& cam = img.cam;
  const double R = s.max_range_m, res = g.resolution;
  const Index3 a = g.index_of(img.lo - Vec3::Constant(res)).cwiseMax(Index3::Zero());
  const Index3 b = g.index_of(img.hi + Vec3::Constant(res)).cwiseMin(g.size - Index3::Ones());
  const double r2max = R * R, r2min = s.min_range_m * s.min_range_m;
  // What the frustum says of each voxel, decided slice by slice in parallel (each voxel reads only its own
  // state, which no other voxel's decision changes), then applied in z, y, x order as one thread would.
  struct Mark {
    Index3 i;
    bool occupied;
  };
  std::vector<std::vector<Mark>> slices(static_cast<std::size_t>(std::max(0, b.z() - a.z() + 1)));
  const maps::BitGrid& true_occ = truth.occupied_bits();
  const maps::BitGrid& known = map.grid().known_bits();
  const maps::BitGrid& seen_occ = map.grid().occupied_bits();
  const bool skip_known_free = !map.log_odds();
  tbb::parallel_for(a.z(), b.z() + 1, [&](int z) {
    std::vector<Mark>& out = slices[static_cast<std::size_t>(z - a.z())];
    for (int y = a.y(); y <= b.y(); ++y) {
      const std::uint64_t *to = true_occ.row(y, z), *kn = known.row(y, z), *so = seen_occ.row(y, z);
      for (int w = a.x() >> 6; w <= b.x() >> 6; ++w) {
        // The voxels of this word to look at: occupied in the true world, or not known free yet (most of
        // the frustum is known free after the first frames), within [a.x, b.x].
        std::uint64_t todo = skip_known_free ? (to[w] | ~(kn[w] & ~so[w])) : ~std::uint64_t{0};
        if (w == a.x() >> 6) todo &= ~std::uint64_t{0} << (a.x() & 63);
        if (w == b.x() >> 6 && (b.x() & 63) != 63) todo &= (std::uint64_t{1} << ((b.x() & 63) + 1)) - 1;
        for (; todo != 0; todo &= todo - 1) {
          const int x = w * 64 + std::countr_zero(todo);
          const Index3 i(x, y, z);
          const bool occupied = (to[w] >> (x & 63)) & 1U;
          const Vec3 d = g.center(i) - p;
          const double xc = d.dot(pose.forward);
          if (xc <= 1e-9) continue;
          const double r2 = d.squaredNorm();
          if (r2 > r2max || r2 < r2min) continue;
          const double uf = cam.cx - cam.f * d.dot(pose.left) / xc, vf = cam.cy + cam.f * d.z() / xc;
          if (!(uf > -0.5 && vf > -0.5 && uf < cam.width - 0.5 && vf < cam.height - 0.5)) continue;
          const long u = std::lround(uf), v = std::lround(vf);  // inside the image: the test above
          const double dp = img.depth[static_cast<std::size_t>(v) * cam.width + u];
          if (occupied) {  // the surface its pixel measured (fills the gaps between rays)
            if (std::abs(std::sqrt(r2) - dp) <= res) out.push_back({i, true});
          } else if (dp - 0.5 * res > 0 && r2 < (dp - 0.5 * res) * (dp - 0.5 * res)) {
            out.push_back({i, false});
          }
        }
      }
    }
  });
  for (const auto& slice : slices)
    for (const Mark& m : slice) {
      if (m.occupied)
        map.mark(m.i, true);
      else
        map.mark_free(m.i);
    }
}

}  // namespace

SensorModel sensor_preset(SensorPreset p) {
  SensorModel s;
  s.preset = p;
  switch (p) {
    case SensorPreset::kD435i:
      break;
    case SensorPreset::kEgo:
      s.hfov_deg = s.vfov_deg = 120.0;
      s.min_range_m = 0.0;
      s.occlusion = false;
      s.max_dz_m = 2.89;
      break;
    case SensorPreset::kFastPlanner:
      s.hfov_deg = s.vfov_deg = 180.0;
      s.min_range_m = 0.0;
      s.occlusion = false;
      s.half_space = true;
      s.max_dz_m = 1.34;
      break;
  }
  return s;
}

std::int64_t depth_image_pixels(const SensorModel& s) {
  if (!s.occlusion) return 0;
  const DepthCamera cam(s);
  return static_cast<std::int64_t>(cam.width) * cam.height;
}

void validate_sensor(const SensorModel& s) {
  const auto range = detail::check_range;
  // A depth camera's image plane spans tan(fov / 2): it must stay below 90 degrees each side.
  range("sensor.hfov_deg", s.hfov_deg, 1e-3, s.occlusion ? 170 : 360);
  range("sensor.vfov_deg", s.vfov_deg, 1e-3, s.occlusion ? 170 : 180);
  range("sensor.min_range_m", s.min_range_m, 0, 1e6);
  range("sensor.max_range_m", s.max_range_m, std::max(1e-3, s.min_range_m), 1e6);
  range("sensor.ray_step_deg", s.ray_step_deg, 1e-3, 90);
  range("sensor.max_dz_m", s.max_dz_m, 0, 1e300);
  range("sensor.range_noise_m", s.range_noise_m, 0, 100);
  range("sensor.drop_probability", s.drop_probability, 0, 1);
  // Settings that would have no effect are refused rather than recorded as if they had run.
  if (s.occlusion && (s.half_space || s.max_dz_m < 1e9))
    throw UsageError(s.half_space ? "sensor.half_space" : "sensor.max_dz_m",
                     "applies to sensors without occlusion only (the depth camera sees its frustum)");
  if (!s.occlusion && s.range_noise_m > 0)
    throw UsageError("sensor.range_noise_m", "applies to the depth camera (occlusion) only");
  if (const std::int64_t pixels = depth_image_pixels(s); pixels > kMaxDepthPixels)
    throw UsageError("sensor.ray_step_deg", "a depth image of " + std::to_string(pixels) + " pixels at " +
                                                planners::format_double(s.ray_step_deg) +
                                                " degrees is over the limit of " +
                                                std::to_string(kMaxDepthPixels) + ": use a larger ray step");
}

maps::VoxelGrid sense_frame(const maps::VoxelGrid& truth, const Vec3& p, double yaw, const SensorModel& s,
                            std::uint64_t seed, MapUpdate map_update, int frames) {
  VehicleMap map(truth.geometry(), 1e300, map_update);
  Rng rng(seed);
  const Clearance field(truth);
  for (int f = 0; f < frames; ++f) sense(truth, field, map, p, yaw, s, rng);
  return map.grid();
}

void sense(const maps::VoxelGrid& truth, const Clearance& field, VehicleMap& map, const Vec3& p, double yaw,
           const SensorModel& s, Rng& rng) {
  map.begin_frame();
  const Pose pose(p, yaw);
  if (!s.occlusion) {
    sense_region(truth, map, pose, s);
    return;
  }
  const DepthImage img = depth_image(truth, field, map, pose, s, rng);
  fuse_frustum(truth, map, pose, img, s);
}

}  // namespace sarbench::sim
