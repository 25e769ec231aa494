#include "sarbench/eval/mission.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>

#include <array>
#include <bit>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps/distance_field.hpp"
#include "sarbench/maps/raycast.hpp"
#include "sarbench/planners/params.hpp"
#include "sarbench/planners/trajopt/bspline.hpp"

namespace sarbench::eval {

using maps::Index3;
using maps::Vec3;
using planners::trajopt::UniformBspline;
using Bspline = UniformBspline;

namespace {

constexpr double kDeg = M_PI / 180.0;

double seconds(std::int64_t us) {
  return static_cast<double>(us) * 1e-6;
}
std::int64_t micros(double s) {
  return static_cast<std::int64_t>(std::llround(s * 1e6));
}
nlohmann::json v3(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// The vehicle's map: what the sensor saw of the true world. Voxels above the virtual ceiling start (and
// stay) occupied. Update models: first_hit (one hit marks a voxel occupied, a ray through it frees it),
// ego (EGO's log-odds: hit 0.65, miss 0.35, clamp 0.12/0.90, occupied above 0.80) and octomap
// (OctoMap's defaults: 0.7/0.4, clamp 0.1192/0.971, occupied above 0.5).
class VehicleMap {
 public:
  VehicleMap(const maps::GridGeometry& g, double ceiling_m, const std::string& update = "first_hit")
      : grid_(g, maps::VoxelState::kUnknown) {
    ceiling_z_ = static_cast<int>(std::clamp(std::floor((ceiling_m - g.origin.z()) / g.resolution), 0.0,
                                             static_cast<double>(g.size.z())));
    for (int z = ceiling_z_; z < g.size.z(); ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x) grid_.set_state(Index3(x, y, z), maps::VoxelState::kOccupied);
    const auto logit = [](double p) { return std::log(p / (1.0 - p)); };
    if (update == "ego") {
      hit_ = logit(0.65), miss_ = logit(0.35), lo_ = logit(0.12), hi_ = logit(0.90), occ_ = logit(0.80);
    } else if (update == "octomap") {
      hit_ = logit(0.7), miss_ = logit(0.4), lo_ = logit(0.1192), hi_ = logit(0.971), occ_ = logit(0.5);
    } else if (update != "first_hit") {
      throw UsageError("map_update", "expected first_hit, ego or octomap, got '" + update + "'");
    }
    log_odds_ = update != "first_hit";
    if (log_odds_) {
      l_.assign(static_cast<std::size_t>(g.num_voxels()), 0.0f);
      stamp_.assign(static_cast<std::size_t>(g.num_voxels()), 0u);
    }
  }
  /// Log-odds models update a voxel at most once per frame (as EGO's raycasting does).
  void begin_frame() { ++frame_; }
  bool log_odds() const { return log_odds_; }
  void mark(const Index3& i, bool occupied) {
    if (i.z() >= ceiling_z_) return;
    bool occ = occupied;
    if (log_odds_) {
      const auto& g = grid_.geometry();
      const std::size_t k = (static_cast<std::size_t>(i.z()) * g.size.y() + i.y()) * g.size.x() + i.x();
      if (stamp_[k] == frame_) return;
      stamp_[k] = frame_;
      float& l = l_[k];
      l = static_cast<float>(std::clamp(l + (occupied ? hit_ : miss_), lo_, hi_));
      occ = l > occ_;
    }
    const maps::VoxelState s = occ ? maps::VoxelState::kOccupied : maps::VoxelState::kFree;
    if (grid_.state(i) == s) return;
    if (grid_.state(i) == maps::VoxelState::kUnknown) ++known_;
    grid_.set_state(i, s);
    dirty_ = true;
  }
  /// Seen and free (any update model).
  bool seen_free(const Index3& i) const { return grid_.known_bits().get(i) && !grid_.occupied_bits().get(i); }
  /// Fast path of mark(i, false) for the rays: most voxels a ray crosses are known free already.
  void mark_free(const Index3& i) {
    if (log_odds_ || !seen_free(i)) mark(i, false);
  }
  const maps::VoxelGrid& grid() const { return grid_; }
  bool dirty() const { return dirty_; }
  void clean() { dirty_ = false; }
  std::int64_t known() const { return known_; }

 private:
  maps::VoxelGrid grid_;
  int ceiling_z_ = 0;
  bool dirty_ = true;
  bool log_odds_ = false;
  double hit_ = 0, miss_ = 0, lo_ = 0, hi_ = 0, occ_ = 0;
  std::vector<float> l_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t frame_ = 1;
  std::int64_t known_ = 0;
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
};

struct RayHit {
  double t;
  Index3 voxel;
};

// The true world's distance to the nearest occupied voxel centre, as flat arrays: exact (float) for the
// clearance metrics, and one byte per voxel in eighths of a voxel, rounded down, for the ray tracer, which
// reads it about a million times per simulated second (a shorter distance is always safe for sphere
// tracing, and the byte array of a forest world stays in cache).
class Clearance {
 public:
  explicit Clearance(const maps::VoxelGrid& truth) : g_(truth.geometry()) {
    const maps::DistanceField f(g_, truth.occupied_bits(), Index3::Zero(), g_.size - Index3::Ones(), 2.0);
    d_.resize(static_cast<std::size_t>(g_.num_voxels()));
    q_.resize(d_.size());
    unit_ = g_.resolution / 8.0;
    for (int z = 0; z < g_.size.z(); ++z)
      for (int y = 0; y < g_.size.y(); ++y)
        for (int x = 0; x < g_.size.x(); ++x) {
          const std::size_t k = index(Index3(x, y, z));
          d_[k] = static_cast<float>(f.at(Index3(x, y, z)));
          q_[k] = static_cast<std::uint8_t>(std::clamp(std::floor(d_[k] / unit_), 0.0, 255.0));
          if ((q_[k] == 0) != truth.occupied(Index3(x, y, z)))  // the ray tracer reads occupancy here
            throw std::logic_error("clearance field: a zero lower bound must mean an occupied voxel");
        }
  }
  double at(const Index3& i) const { return d_[index(i)]; }
  /// A lower bound of at(i), at most an eighth of a voxel below it; 0 exactly for occupied voxels.
  double lower_bound(const Index3& i) const { return q_[index(i)] * unit_; }
  double at_point(const Vec3& p) const {
    const Index3 i = g_.index_of(p);
    return g_.in_bounds(i) ? at(i) : 0.0;
  }

 private:
  std::size_t index(const Index3& i) const {
    return (static_cast<std::size_t>(i.z()) * g_.size.y() + i.y()) * g_.size.x() + i.x();
  }
  maps::GridGeometry g_;
  double unit_ = 1.0;
  std::vector<float> d_;
  std::vector<std::uint8_t> q_;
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
  RayTracer(const maps::GridGeometry& g, const Clearance& field, const Vec3& p, double max_range)
      : field_(field),
        size_(g.size),
        res_(g.resolution),
        diag_(std::sqrt(3.0) * g.resolution),
        max_range_(max_range),
        o_((p - g.origin) / g.resolution) {}

  /// Traces dirs[0..n) (n <= kGroup) into hits.
  static constexpr int kGroup = 16;  // 4, 8, 16 and 32 measured the same within noise
  void trace(const Vec3* dirs, int n, std::optional<RayHit>* hits) const {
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
    Vec3 d;
    double t = 0.0;
    Index3 i;
    bool walking = false, done = false;
    std::array<int, 3> step{};
    std::array<double, 3> t_max{}, t_delta{};
    std::optional<RayHit> hit;
  };

  // One sphere step, or the start of a voxel walk from here. True when the ray is finished.
  bool sphere_step(Ray& r) const {
    if (r.t > max_range_) return true;
    const Vec3 q = o_ + r.d * r.t;
    Index3& i = r.i;
    i = Index3(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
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
    Index3& i = r.i;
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
  Index3 size_;
  double res_, diag_, max_range_;
  Vec3 o_;
};

// One sensor frame from position p looking along yaw. Occluding sensors: a depth image (one ray per
// pixel), then every voxel of the frustum whose centre lies in front of its pixel's depth (by half a
// voxel) is marked free, and each ray's hit voxel occupied; free marking never clears an occupied voxel
// of the true world (the camera would have seen its surface).
void sense(const maps::VoxelGrid& truth, const Clearance& field, VehicleMap& map, const Vec3& p, double yaw,
           const SensorModel& s, Rng& rng) {
  map.begin_frame();
  const maps::GridGeometry& g = truth.geometry();
  const Vec3 forward(std::cos(yaw), std::sin(yaw), 0.0), left(-std::sin(yaw), std::cos(yaw), 0.0),
      up(0, 0, 1);
  if (!s.occlusion) {  // the reference simulators: every voxel of the sensed region, seen through walls
    const Vec3 r = Vec3::Constant(s.max_range_m);
    const Index3 lo =
        g.index_of(p - Vec3(r.x(), r.y(), std::min(r.z(), s.max_dz_m))).cwiseMax(Index3::Zero());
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
          if (s.half_space ? d.dot(forward) < 0 : d.dot(forward) < cos_half * n) continue;
          map.mark(i, truth.occupied(i));
        }
    return;
  }
  const DepthCamera cam(s);
  const double R = s.max_range_m, res = g.resolution;
  const std::size_t pixels = static_cast<std::size_t>(cam.width) * cam.height;
  std::vector<double> depth(pixels), noise(pixels, 0.0);
  std::vector<std::optional<RayHit>> hits(pixels);
  if (s.range_noise_m > 0)  // drawn in pixel order, before the rays, whatever the threads
    for (double& n : noise) n = s.range_noise_m * rng.normal();
  const auto ray = [&](int u, int v) {
    return (forward + left * ((cam.cx - u) / cam.f) + up * ((v - cam.cy) / cam.f)).normalized();
  };
  // The rays are independent: rows in parallel, each pixel written by one task, so the image does not
  // depend on the thread count. The map is then updated in pixel order, as one thread would.
  const RayTracer tracer(g, field, p, R);
  tbb::parallel_for(tbb::blocked_range<int>(0, cam.height), [&](const tbb::blocked_range<int>& rows) {
    std::array<Vec3, RayTracer::kGroup> dirs;
    for (int v = rows.begin(); v != rows.end(); ++v)
      for (int u0 = 0; u0 < cam.width; u0 += RayTracer::kGroup) {
        const int n = std::min(RayTracer::kGroup, cam.width - u0);
        for (int k = 0; k < n; ++k) dirs[k] = ray(u0 + k, v);
        tracer.trace(dirs.data(), n, &hits[static_cast<std::size_t>(v) * cam.width + u0]);
      }
  });
  Vec3 lo = p, hi = p;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * cam.width + u;
      const std::optional<RayHit>& hit = hits[k];
      double& d = depth[k];
      d = R + res;  // nothing within range: free up to the range
      if (hit) {
        d = hit->t + noise[k];
        if (hit->t >= s.min_range_m) {
          const Index3 i =
              noise[k] == 0.0 ? hit->voxel : g.index_of(p + ray(u, v) * (hit->t + 0.5 * res + noise[k]));
          if (g.in_bounds(i)) map.mark(i, true);
        }
      }
      if ((u == 0 || u == cam.width - 1 || u == cam.width / 2) &&
          (v == 0 || v == cam.height - 1 || v == cam.height / 2)) {
        const Vec3 far = p + ray(u, v) * R;
        lo = lo.cwiseMin(far);
        hi = hi.cwiseMax(far);
      }
    }
  const Index3 a = g.index_of(lo - Vec3::Constant(res)).cwiseMax(Index3::Zero());
  const Index3 b = g.index_of(hi + Vec3::Constant(res)).cwiseMin(g.size - Index3::Ones());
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
          const double xc = d.dot(forward);
          if (xc <= 1e-9) continue;
          const double r2 = d.squaredNorm();
          if (r2 > r2max || r2 < r2min) continue;
          const double uf = cam.cx - cam.f * d.dot(left) / xc, vf = cam.cy + cam.f * d.z() / xc;
          if (!(uf > -0.5 && vf > -0.5 && uf < cam.width - 0.5 && vf < cam.height - 0.5)) continue;
          const long u = std::lround(uf), v = std::lround(vf);  // inside the image: the test above
          const double dp = depth[static_cast<std::size_t>(v) * cam.width + u];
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

struct Brake {  // a straight stop at constant deceleration from (p0, v0) at t0
  Vec3 p0 = Vec3::Zero(), v0 = Vec3::Zero();
  std::int64_t t0_us = 0;
  double decel = 3.0;
};

struct Active {
  std::optional<Bspline> traj;
  std::optional<Brake> brake;
  std::int64_t t0_us = 0;     // sim time of the trajectory's t = 0
  Vec3 hover = Vec3::Zero();  // position when there is no trajectory
  Vec3 start_pos = Vec3::Zero();
};

struct State {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero(), j = Vec3::Zero();
};

State state_at(const Active& act, std::int64_t t_us) {
  State s;
  if (act.brake) {
    const Brake& b = *act.brake;
    const double v = b.v0.norm(), stop = v / b.decel, t = std::clamp(seconds(t_us - b.t0_us), 0.0, stop);
    const Vec3 u = v > 1e-9 ? Vec3(b.v0 / v) : Vec3::Zero();
    s.p = b.p0 + u * (v * t - 0.5 * b.decel * t * t);
    if (seconds(t_us - b.t0_us) < stop) {
      s.v = u * (v - b.decel * t);
      s.a = -u * b.decel;
    }
    return s;
  }
  if (!act.traj) {
    s.p = act.hover;
    return s;
  }
  const double T = act.traj->duration();
  const double t = std::clamp(seconds(t_us - act.t0_us), 0.0, T);
  s.p = act.traj->position(t);
  if (seconds(t_us - act.t0_us) < T) {  // past the end the vehicle holds the end position
    s.v = act.traj->velocity(t);
    s.a = act.traj->acceleration(t);
    s.j = act.traj->jerk(t);
  }
  return s;
}

double profile_value(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

}  // namespace

SensorModel sensor_preset(const std::string& name) {
  SensorModel s;
  s.preset = name;
  if (name == "d435i") return s;
  if (name == "ego") {
    s.hfov_deg = s.vfov_deg = 120.0;
    s.min_range_m = 0.0;
    s.occlusion = false;
    s.cone = true;
    s.max_dz_m = 2.89;
    return s;
  }
  if (name == "fastplanner") {
    s.hfov_deg = s.vfov_deg = 180.0;
    s.min_range_m = 0.0;
    s.occlusion = false;
    s.half_space = true;
    s.max_dz_m = 1.34;
    return s;
  }
  throw UsageError("--sensor", "expected d435i, ego or fastplanner, got '" + name + "'");
}

maps::VoxelGrid sense_frame(const maps::VoxelGrid& truth, const Vec3& p, double yaw, const SensorModel& s,
                            std::uint64_t seed, const std::string& map_update, int frames) {
  VehicleMap map(truth.geometry(), 1e300, map_update);
  Rng rng(seed);
  const Clearance field(truth);
  for (int f = 0; f < frames; ++f) sense(truth, field, map, p, yaw, s, rng);
  return map.grid();
}

nlohmann::json default_work_profile() {
  // Least-squares fits of front-end search time on expansions and of optimizer time on evaluations and
  // segment-search expansions, over the successful runs of results/table2.json (2026-12-14).
  return {{"name",
           "vm-2026-12-14 (least squares over the plan runs of the first results/table2.json, as sarbench "
           "calibrate fits)"},
          {"front_end",
           {{"astar", {{"fixed_s", 5.58e-4}, {"per_expansion_s", 9.23e-7}}},
            {"bidir_astar", {{"fixed_s", 1.04e-3}, {"per_expansion_s", 9.69e-7}}},
            {"dijkstra", {{"fixed_s", 5.01e-3}, {"per_expansion_s", 3.09e-7}}},
            {"kino_astar", {{"fixed_s", 4.13e-3}, {"per_expansion_s", 3.43e-5}}},
            {"default", {{"fixed_s", 1.0e-3}, {"per_expansion_s", 1.0e-6}}}}},
          {"optimizer",
           {{"fixed_s", 5.25e-4}, {"per_evaluation_s", 3.06e-6}, {"per_segment_expansion_s", 3.2e-7}}}};
}

nlohmann::json calibrate_work_profile(const nlohmann::json& report, const std::string& where) {
  if (!report.contains("runs")) throw InputError(where, "expected a benchmark report with runs");
  std::map<std::string, std::vector<std::pair<double, double>>> fe;  // planner -> (expansions, seconds)
  std::vector<std::array<double, 4>> opt;  // 1, evaluations, segment expansions, seconds
  for (const auto& r : report["runs"]) {
    if (!r.value("success", false)) continue;
    const auto& m = r["metrics"];
    if (m.contains("front_end_time_s") && m.contains("expansions"))
      fe[r["planner"].get<std::string>()].emplace_back(m["expansions"].get<double>(),
                                                       m["front_end_time_s"].get<double>());
    if (m.contains("optimizer_time_s") && m.contains("evaluations"))
      opt.push_back({1.0, m["evaluations"].get<double>(), m.value("segment_expansions", 0.0),
                     m["optimizer_time_s"].get<double>()});
  }
  nlohmann::json front = nlohmann::json::object();
  for (const auto& [name, pts] : fe) {
    if (pts.size() < 3) continue;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [x, y] : pts) sx += x, sy += y, sxx += x * x, sxy += x * y;
    const double n = static_cast<double>(pts.size()), den = n * sxx - sx * sx;
    double slope = den > 0 ? (n * sxy - sx * sy) / den : 0.0;
    slope = std::max(0.0, slope);
    const double fixed = std::max(0.0, (sy - slope * sx) / n);
    front[name] = {{"fixed_s", fixed}, {"per_expansion_s", slope}, {"runs", pts.size()}};
  }
  if (front.empty()) throw InputError(where, "no front end with 3 or more successful runs to fit");
  front["default"] = front.begin().value();
  nlohmann::json optimizer = default_work_profile()["optimizer"];
  if (opt.size() >= 4) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const auto& r : opt) {
      const Eigen::Vector3d x(r[0], r[1], r[2]);
      a += x * x.transpose();
      b += x * r[3];
    }
    const Eigen::Vector3d c = a.ldlt().solve(b).cwiseMax(0.0);
    optimizer = {{"fixed_s", c[0]},
                 {"per_evaluation_s", c[1]},
                 {"per_segment_expansion_s", c[2]},
                 {"runs", opt.size()}};
  }
  const auto& prov = report.value("provenance", nlohmann::json::object());
  return {{"name", "calibrated from " + where + " (" + prov.value("host", "?") + ", " +
                       prov.value("cpu_model", "?") + ", " + prov.value("date", "?") + ")"},
          {"front_end", front},
          {"optimizer", optimizer}};
}

void check_work_profile(const nlohmann::json& profile, const std::string& where) {
  const auto fail = [&](const std::string& field, const std::string& what) {
    throw InputError(where + ": " + field, what + " (a work profile as sarbench calibrate writes it)");
  };
  const auto coefficients = [&](const nlohmann::json& block, const std::string& field,
                                std::initializer_list<const char*> keys) {
    if (!block.is_object()) fail(field, "expected an object");
    for (const char* k : keys) {
      const auto it = block.find(k);
      if (it == block.end()) fail(field + "." + k, "missing");
      if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < 0)
        fail(field + "." + k, "expected a non-negative number of seconds");
    }
  };
  if (!profile.is_object()) fail("(root)", "expected an object");
  const auto fe = profile.find("front_end");
  if (fe == profile.end() || !fe->is_object()) fail("front_end", "expected an object of front ends");
  if (!fe->contains("default")) fail("front_end.default", "missing (used for front ends not listed)");
  for (const auto& [name, block] : fe->items())
    coefficients(block, "front_end." + name, {"fixed_s", "per_expansion_s"});
  const auto op = profile.find("optimizer");
  if (op == profile.end()) fail("optimizer", "missing");
  coefficients(*op, "optimizer", {"fixed_s", "per_evaluation_s", "per_segment_expansion_s"});
}

void validate_mission_options(const MissionOptions& o) {
  const auto one_of = [](const char* field, const std::string& v,
                         std::initializer_list<const char*> allowed) {
    std::string list;
    for (const char* a : allowed) {
      if (v == a) return;
      list += std::string(list.empty() ? "" : ", ") + a;
    }
    throw UsageError(field, "expected one of " + list + ", got '" + v + "'");
  };
  one_of("latency", o.latency.mode, {"work", "wall", "zero", "budget"});
  one_of("guide", o.guide, {"line", "frontend"});
  one_of("map_update", o.map_update, {"first_hit", "ego", "octomap"});
  one_of("tracking", o.tracking, {"ideal", "pd"});
  one_of("emergency", o.emergency, {"instant", "brake"});
  const auto range = [](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))  // NaN fails too
      throw UsageError(field, "expected a value in [" + planners::format_double(lo) + ", " +
                                  planners::format_double(hi) + "], got " + planners::format_double(v));
  };
  if (o.step_us < 100 || o.step_us > 1000000)
    throw UsageError("step_us", "expected 100 to 1000000 microseconds, got " + std::to_string(o.step_us));
  range("sense_rate_hz", o.sense_rate_hz, 1e-3, 1e6);
  range("check_rate_hz", o.check_rate_hz, 1e-3, 1e6);
  range("trace_rate_hz", o.trace_rate_hz, 1e-3, 1e6);
  // Timers fire on the simulation steps whose time is a multiple of their period: a period that is not a
  // whole number of steps would silently never fire.
  for (const auto& [field, hz] : {std::pair<const char*, double>{"sense_rate_hz", o.sense_rate_hz},
                                  {"check_rate_hz", o.check_rate_hz},
                                  {"trace_rate_hz", o.trace_rate_hz}}) {
    const std::int64_t period = micros(1.0 / hz);
    if (period < o.step_us || period % o.step_us != 0)
      throw UsageError(field, "its period (" + std::to_string(period) +
                                  " us) must be a whole multiple of the simulation step (" +
                                  std::to_string(o.step_us) + " us)");
  }
  range("replan_distance_m", o.replan_distance_m, 1e-3, 1e6);
  range("no_replan_goal_m", o.no_replan_goal_m, 0, 1e6);
  range("horizon_m", o.horizon_m, 0.1, 1e6);
  range("target_speed_fraction", o.target_speed_fraction, 0, 1);
  range("emergency_time_s", o.emergency_time_s, 0, 1e6);
  range("ceiling_m", o.ceiling_m, -1e6, 1e6);
  range("inflate_m", o.inflate_m, 0, 100);
  range("goal_tolerance_m", o.goal_tolerance_m, 1e-3, 1e6);
  range("radius_m", o.radius_m, 0, 100);
  range("safety_distance_m", o.safety_distance_m, 0, 1e6);
  if (o.timeout_s != -1) range("timeout_s", o.timeout_s, 1e-3, 1e9);
  range("stuck_window_s", o.stuck_window_s, 1e-3, 1e9);
  range("stuck_progress_m", o.stuck_progress_m, 0, 1e6);
  range("plan_time_limit_s", o.plan_time_limit_s, 1e-6, 1e6);
  range("pd_kp", o.pd_kp, 0, 1e6);
  range("pd_kv", o.pd_kv, 0, 1e6);
  range("pd_lag_s", o.pd_lag_s, 0, 10);
  range("wall_factor", o.latency.wall_factor, 0, 1e6);
  range("budget_s", o.latency.budget_s, 0, 1e6);
  if (o.max_failed_plans < 1) throw UsageError("max_failed_plans", "expected at least 1");
  if (o.max_emergency_stops < 0) throw UsageError("max_emergency_stops", "expected at least 0");
  range("sensor.hfov_deg", o.sensor.hfov_deg, 1e-3, 360);
  range("sensor.vfov_deg", o.sensor.vfov_deg, 1e-3, 180);
  range("sensor.min_range_m", o.sensor.min_range_m, 0, 1e6);
  range("sensor.max_range_m", o.sensor.max_range_m, std::max(1e-3, o.sensor.min_range_m), 1e6);
  range("sensor.ray_step_deg", o.sensor.ray_step_deg, 1e-3, 90);
  range("sensor.range_noise_m", o.sensor.range_noise_m, 0, 100);
  range("sensor.drop_probability", o.sensor.drop_probability, 0, 1);
}

MissionResult run_mission(const maps::VoxelGrid& truth, const Vec3& start, const Vec3& goal,
                          planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                          const MissionOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  validate_mission_options(o);
  const maps::GridGeometry& g = truth.geometry();
  MissionResult out;
  Rng rng(o.seed);
  VehicleMap vmap(g, o.ceiling_m, o.map_update);
  State vehicle;  // the tracked vehicle (tracking pd)
  vehicle.p = start;
  double max_tracking_error = 0.0;
  const Clearance clearance(truth);
  const double vmax = ego.options().max_vel;
  const double distance0 = (goal - start).norm();
  const double timeout_s = o.timeout_s > 0 ? o.timeout_s : 10.0 + 5.0 * distance0 / vmax;
  const std::int64_t sense_us = micros(1.0 / o.sense_rate_hz), check_us = micros(1.0 / o.check_rate_hz),
                     trace_us = micros(1.0 / o.trace_rate_hz);
  maps::InflationOptions inflation;
  inflation.radius_m = o.inflate_m;
  const maps::UnknownPolicy unknown =
      o.unknown_free ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kOccupied;
  std::optional<maps::CollisionMap> plan_map;
  const auto planning_map = [&]() -> const maps::CollisionMap& {
    if (!plan_map || vmap.dirty()) {
      plan_map.emplace(vmap.grid(), inflation, unknown);
      vmap.clean();
    }
    return *plan_map;
  };
  const nlohmann::json& profile = o.latency.profile.is_null() ? default_work_profile() : o.latency.profile;
  const auto fe_profile = [&](const std::string& name) {
    const auto& f = profile["front_end"];
    return f.contains(name) ? f[name] : f["default"];
  };

  Active act;
  act.hover = start;
  struct Pending {
    Bspline traj;
    std::int64_t t0_us, ready_us;
  };
  std::optional<Pending> pending;
  double yaw = std::atan2(goal.y() - start.y(), goal.x() - start.x());
  double last_latency_s = 0.0, modelled_total = 0.0, wall_planning = 0.0, first_latency = -1.0,
         max_jump = 0.0;
  int replans = 0, failed = 0, emergencies = 0;
  double distance = 0.0, int_jerk = 0.0, int_acc = 0.0, min_clear = 1e9, sum_clear = 0.0, unsafe_s = 0.0;
  std::int64_t steps = 0, first_motion_us = -1;
  bool blocked_ahead = false;
  double blocked_in_s = 1e9;
  State prev = state_at(act, 0);
  nlohmann::json states = nlohmann::json::array(), events = nlohmann::json::array();
  double best_dist = distance0, window_best = distance0;
  std::int64_t window_start_us = 0;
  const double dt = seconds(o.step_us);
  const Vec3 line_u = distance0 > 0 ? Vec3((goal - start) / distance0) : Vec3::UnitX();

  int consecutive_failures = 0;
  // EGO's retries vary the problem; here a failed plan halves the horizon of the next one (down to 1 m).
  const auto horizon = [&] {
    return std::max(1.0, o.horizon_m * std::pow(0.5, std::min(consecutive_failures, 8)));
  };
  const auto local_target = [&](const Vec3& p) {
    const double h = horizon();
    if ((goal - p).norm() <= h) return goal;
    const double s0 = (p - start).dot(line_u);
    const Vec3 foot = start + s0 * line_u;
    const double dperp = (p - foot).norm();
    if (dperp >= h) return Vec3(p + (foot - p).normalized() * h);  // back towards the line
    const double s = std::min(distance0, s0 + std::sqrt(h * h - dperp * dperp));
    return Vec3(start + s * line_u);
  };

  // After a failed plan, a local target the vehicle has not seen free (often the unseen inside of an obstacle
  // on the line, which no plan can reach) moves to the nearest voxel seen free and not blocked within 1 m.
  const auto seen_target = [&](const Vec3& t, const maps::CollisionMap& map) {
    const Index3 c = g.index_of(t);
    if (!g.in_bounds(c) || (vmap.seen_free(c) && !map.blocked(c.x(), c.y(), c.z()))) return t;
    const int r = static_cast<int>(std::ceil(1.0 / g.resolution));
    double best = std::numeric_limits<double>::infinity();
    Vec3 moved = t;
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const Index3 i = c + Index3(dx, dy, dz);
          const double d2 = dx * dx + dy * dy + dz * dz;
          if (d2 >= best || d2 > r * r || !g.in_bounds(i) || !vmap.seen_free(i) ||
              map.blocked(i.x(), i.y(), i.z()))
            continue;
          best = d2;
          moved = g.center(i);
        }
    return moved;
  };

  // One replan from the state predicted at now + the last latency. Returns false when it failed.
  const auto replan = [&](std::int64_t now_us, const char* reason) {
    const std::int64_t t0_us = now_us + micros(last_latency_s);
    const State s0 = state_at(act, t0_us);
    const maps::CollisionMap& map = planning_map();
    Vec3 target = o.guide == "frontend" ? goal : local_target(s0.p);
    if (consecutive_failures > 0 && target != goal) target = seen_target(target, map);
    const auto wt = std::chrono::steady_clock::now();
    planners::trajopt::EgoProblem prob;
    prob.map = &map;
    prob.start = s0.p;
    prob.start_vel = s0.v;
    prob.start_acc = s0.a;
    std::int64_t expansions = 0;
    nlohmann::json path = nlohmann::json::array();
    std::string status = "ok";
    Vec3 end = target;
    // After a failed plan every other attempt uses EGO's own polynomial initialisation (EGO's retries).
    const bool use_front = front && consecutive_failures % 2 == 0;
    if (use_front) {
      planners::PlanningProblem pp;
      pp.map = &map;
      pp.start = s0.p;
      pp.goal = target;
      pp.start_velocity = s0.v;
      pp.start_acceleration = s0.a;
      pp.snap_radius_m = 1.0;
      pp.seed = mix_seed(o.seed, static_cast<std::uint64_t>(replans + failed));
      const planners::PlanResult fr =
          front->solve(pp, planners::Termination::after_seconds(o.plan_time_limit_s));
      expansions = fr.counters.expansions;
      if (!fr.solved()) {
        status = std::string("front_end_") + planners::to_string(fr.status);
      } else {
        std::vector<Vec3> wp = fr.waypoints;
        if (o.guide == "frontend") {  // cut the path at horizon_m of arc length
          std::vector<Vec3> cut = {wp.front()};
          double len = 0;
          const double h = horizon();
          for (std::size_t k = 1; k < wp.size() && len < h; ++k) {
            const double seg = (wp[k] - wp[k - 1]).norm();
            if (len + seg >= h) {
              cut.push_back(wp[k - 1] + (wp[k] - wp[k - 1]) * ((h - len) / seg));
              len = h;
            } else {
              cut.push_back(wp[k]);
              len += seg;
            }
          }
          wp = cut;
        }
        wp.front() = s0.p;
        end = wp.back();
        if (fr.goal_snapped && o.guide != "frontend") end = fr.goal_used;
        for (const auto& q : wp) path.push_back(v3(q));
        if (!fr.trajectory.empty() && o.guide != "frontend")
          prob.guide_trajectory = fr.trajectory;
        else
          prob.guide = wp;
      }
    }
    planners::trajopt::EgoResult er;
    if (status == "ok") {
      prob.goal = end;
      const bool final_leg = (end - goal).norm() < 1e-6;
      // EGO's local target: at rest at the goal, else moving on at v_max along the guide; after a failed
      // plan, at rest there too (an easier problem: from rest it is rest to rest, where a time stretch is
      // exact).
      if (!final_leg && consecutive_failures == 0) {
        const Vec3 before = prob.guide.size() >= 2 ? prob.guide[prob.guide.size() - 2] : s0.p;
        const Vec3 d = end - before;
        prob.goal_vel =
            d.norm() > 1e-9 ? Vec3(d.normalized() * vmax * o.target_speed_fraction) : Vec3::Zero();
      }
      er = ego.optimize(prob, planners::Termination::after_seconds(o.plan_time_limit_s));
      if (!er.ok()) {  // "optimizer_" + the EGO status, which may already say it ("optimizer_failed")
        const std::string why = planners::trajopt::to_string(er.status);
        status = why.rfind("optimizer_", 0) == 0 ? why : "optimizer_" + why;
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wt).count();
    double latency = 0.0;
    if (o.latency.mode == "work") {
      const auto& fp = use_front ? fe_profile(front->spec().name) : nlohmann::json::object();
      const auto& op = profile["optimizer"];
      latency = (use_front ? profile_value(fp, "fixed_s") +
                                 profile_value(fp, "per_expansion_s") * static_cast<double>(expansions)
                           : 0.0) +
                (status.rfind("front_end_", 0) == 0
                     ? 0.0
                     : profile_value(op, "fixed_s") +
                           profile_value(op, "per_evaluation_s") * static_cast<double>(er.stats.evaluations) +
                           profile_value(op, "per_segment_expansion_s") *
                               static_cast<double>(er.stats.segment_expansions));
    } else if (o.latency.mode == "wall") {
      latency = wall * o.latency.wall_factor;
    } else if (o.latency.mode == "budget") {
      latency = o.latency.budget_s;
    }
    modelled_total += latency;
    wall_planning += wall;
    if (first_latency < 0) first_latency = latency;
    last_latency_s = latency;
    const bool ok = status == "ok";
    if (o.trace) {
      nlohmann::json cps = nlohmann::json::array();
      if (ok)
        for (int k = 0; k < er.trajectory.size(); ++k)
          cps.push_back(v3(er.trajectory.control_points().row(k).transpose()));
      events.push_back({{"t_s", seconds(now_us)},
                        {"reason", reason},
                        {"status", status},
                        {"message", status == "ok" ? "" : er.message},
                        {"latency_s", latency},
                        {"start", v3(s0.p)},
                        {"target", v3(end)},
                        {"expansions", expansions},
                        {"evaluations", er.stats.evaluations},
                        {"front_end_path", path},
                        {"control_points", cps}});
    }
    if (!ok) {
      ++failed;
      ++consecutive_failures;
      return false;
    }
    consecutive_failures = 0;
    ++replans;
    pending = Pending{er.trajectory, t0_us, now_us + micros(latency)};
    return true;
  };

  std::string status;
  std::int64_t t_us = 0;
  std::int64_t last_replan_us = -1;
  for (;; t_us += o.step_us, ++steps) {
    // Switch to a finished plan once its computation has ended and its start time has come.
    if (pending && t_us >= std::max(pending->ready_us, pending->t0_us)) {
      const State before = state_at(act, t_us);
      act.traj = pending->traj;
      act.brake.reset();
      act.t0_us = pending->t0_us;
      act.start_pos = pending->traj.position(0);
      pending.reset();
      max_jump = std::max(max_jump, (state_at(act, t_us).p - before.p).norm());
    }
    const State ref = state_at(act, t_us);
    State s = ref;
    if (o.tracking == "pd") {  // a point mass under a PD law with a first-order acceleration lag
      const Vec3 a_cmd = ref.a + o.pd_kp * (ref.p - vehicle.p) + o.pd_kv * (ref.v - vehicle.v);
      if (steps > 0) {
        vehicle.a += (a_cmd - vehicle.a) * std::min(1.0, dt / o.pd_lag_s);
        vehicle.v += vehicle.a * dt;
        vehicle.p += vehicle.v * dt;
      }
      s.p = vehicle.p;
      s.v = vehicle.v;
      s.a = vehicle.a;
      max_tracking_error = std::max(max_tracking_error, (ref.p - vehicle.p).norm());
    }
    // Metrics of this step.
    if (steps > 0) {
      distance += (s.p - prev.p).norm();
      int_acc += s.a.squaredNorm() * dt;
      int_jerk += s.j.squaredNorm() * dt;
    }
    if (first_motion_us < 0 && s.v.norm() > 1e-3) first_motion_us = t_us;
    const double c = clearance.at_point(s.p);
    min_clear = std::min(min_clear, c);
    sum_clear += c;
    if (c < o.safety_distance_m) unsafe_s += dt;
    prev = s;
    if (s.v.head<2>().norm() > 0.1) yaw = std::atan2(s.v.y(), s.v.x());
    if (o.trace && t_us % trace_us == 0)
      states.push_back({{"t_s", seconds(t_us)}, {"p", v3(s.p)}, {"v", v3(s.v)}});
    // Termination.
    const double dgoal = (s.p - goal).norm();
    if (c < o.radius_m) {
      status = "collision";
      out.message = "within " + std::to_string(c) +
                    " m of an occupied voxel at t = " + std::to_string(seconds(t_us)) + " s";
      break;
    }
    if (dgoal <= o.goal_tolerance_m) {
      status = "reached";
      break;
    }
    if (seconds(t_us) > timeout_s) {
      status = "timeout";
      out.message = "not at the goal after " + std::to_string(timeout_s) + " s";
      break;
    }
    best_dist = std::min(best_dist, dgoal);
    if (t_us - window_start_us >= micros(o.stuck_window_s)) {
      if (window_best - best_dist < o.stuck_progress_m) {
        status = "stuck";
        out.message = "under " + std::to_string(o.stuck_progress_m) + " m of progress in " +
                      std::to_string(o.stuck_window_s) + " s";
        break;
      }
      window_best = best_dist;
      window_start_us = t_us;
    }
    if (failed >= o.max_failed_plans || emergencies >= o.max_emergency_stops) {
      status = "stuck";
      out.message =
          std::to_string(failed) + " failed plans, " + std::to_string(emergencies) + " emergency stops";
      break;
    }
    // Sensing and map fusion.
    if (t_us % sense_us == 0 && !(o.sensor.drop_probability > 0 && rng.uniform() < o.sensor.drop_probability))
      sense(truth, clearance, vmap, s.p, yaw, o.sensor, rng);
    // Collision check of the rest of the current trajectory on the vehicle's map.
    if (t_us % check_us == 0) {
      blocked_ahead = false;
      blocked_in_s = 1e9;
      if (act.traj) {
        const maps::CollisionMap& map = planning_map();
        const double T = act.traj->duration();
        for (double t = std::max(0.0, seconds(t_us - act.t0_us)); t <= T; t += 0.05)
          if (map.blocked_at(act.traj->position(t))) {
            blocked_ahead = true;
            blocked_in_s = t - seconds(t_us - act.t0_us);
            break;
          }
      }
    }
    // Replanning (one computation at a time).
    if (!pending && t_us % check_us == 0) {
      const char* reason = nullptr;
      if (!act.traj)
        reason = act.brake || emergencies > 0 ? "after_stop" : "start";
      else if (blocked_ahead)
        reason = "collision_ahead";
      else if ((s.p - act.start_pos).norm() >= o.replan_distance_m && dgoal > o.no_replan_goal_m &&
               (act.traj->position(act.traj->duration()) - goal).norm() > 1e-6)
        reason = "distance";
      else if (seconds(t_us - act.t0_us) >= act.traj->duration() &&
               (act.traj->position(act.traj->duration()) - goal).norm() > 1e-6)
        reason = "target_reached";  // a shortened plan ended short of the goal
      if (reason && last_replan_us != t_us) {
        last_replan_us = t_us;
        const bool ok = replan(t_us, reason);
        if (!ok && blocked_ahead && blocked_in_s < o.emergency_time_s) {  // EGO's emergency stop
          act.traj.reset();
          act.hover = ref.p;
          if (o.emergency == "brake")
            act.brake = Brake{ref.p, ref.v, t_us, ego.options().max_acc};
          else
            act.brake.reset();
          ++emergencies;
          if (o.trace)
            events.push_back({{"t_s", seconds(t_us)}, {"reason", "emergency_stop"}, {"status", "stopped"}});
        }
      }
    }
  }
  out.status = status;
  const double T = seconds(t_us);
  out.metrics = {{"mission_duration_s", T},
                 {"flight_duration_s", first_motion_us < 0 ? 0.0 : T - seconds(first_motion_us)},
                 {"hover_before_motion_s", first_motion_us < 0 ? T : seconds(first_motion_us)},
                 {"distance_m", distance},
                 {"straight_distance_m", distance0},
                 {"average_speed_mps", T > 0 ? distance / T : 0.0},
                 {"replans", replans},
                 {"failed_plans", failed},
                 {"emergency_stops", emergencies},
                 {"modelled_planning_s", modelled_total},
                 {"first_plan_latency_s", std::max(0.0, first_latency)},
                 {"wall_planning_seconds", wall_planning},
                 {"min_clearance_m", min_clear},
                 {"mean_clearance_m", steps ? sum_clear / static_cast<double>(steps + 1) : min_clear},
                 {"unsafe_fraction", T > 0 ? unsafe_s / T : 0.0},
                 {"integrated_squared_jerk", int_jerk},
                 {"integrated_squared_acc", int_acc},
                 {"max_switch_jump_m", max_jump},
                 {"max_tracking_error_m", max_tracking_error},
                 {"known_voxels", vmap.known()},
                 {"simulation_wall_seconds",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()}};
  if (o.trace) {
    nlohmann::json occ = nlohmann::json::array();
    const auto& vg = vmap.grid();
    const int ceiling_z =
        std::clamp(static_cast<int>(std::floor((o.ceiling_m - g.origin.z()) / g.resolution)), 0, g.size.z());
    for (int z = 0; z < ceiling_z; ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x)
          if (vg.occupied(Index3(x, y, z))) occ.push_back({x, y, z});
    out.trace = {{"states", states},
                 {"events", events},
                 {"sensed_occupied_voxels", occ},
                 {"geometry",
                  {{"origin", v3(g.origin)},
                   {"resolution", g.resolution},
                   {"size", {g.size.x(), g.size.y(), g.size.z()}}}}};
  }
  return out;
}

}  // namespace sarbench::eval
