#include "sarbench/sim/tracking.hpp"

#include <algorithm>
#include <cmath>

namespace sarbench::sim {

using maps::Vec3;

namespace {

double seconds(std::int64_t us) {
  return static_cast<double>(us) * 1e-6;
}

}  // namespace

KinematicState Reference::at(std::int64_t t_us) const {
  KinematicState s;
  if (brake) {
    const Brake& b = *brake;
    const double v = b.v0.norm(), stop = v / b.decel, t = std::clamp(seconds(t_us - b.t0_us), 0.0, stop);
    const Vec3 u = v > 1e-9 ? Vec3(b.v0 / v) : Vec3::Zero();
    s.p = b.p0 + u * (v * t - 0.5 * b.decel * t * t);
    if (seconds(t_us - b.t0_us) < stop) {
      s.v = u * (v - b.decel * t);
      s.a = -u * b.decel;
    }
    return s;
  }
  if (!traj) {
    s.p = hover;
    return s;
  }
  const double T = traj->duration();
  const double t = std::clamp(seconds(t_us - t0_us), 0.0, T);
  s.p = traj->position(t);
  if (seconds(t_us - t0_us) < T) {  // past the end the vehicle holds the end position
    s.v = traj->velocity(t);
    s.a = traj->acceleration(t);
    s.j = traj->jerk(t);
  }
  return s;
}

KinematicState PdTracker::step(const KinematicState& ref, double dt, bool first) {
  const Vec3 a_cmd = ref.a + kp_ * (ref.p - vehicle_.p) + kv_ * (ref.v - vehicle_.v);
  if (!first) {
    vehicle_.a += (a_cmd - vehicle_.a) * std::min(1.0, dt / lag_s_);
    vehicle_.v += vehicle_.a * dt;
    vehicle_.p += vehicle_.v * dt;
  }
  max_error_ = std::max(max_error_, (ref.p - vehicle_.p).norm());
  KinematicState s = ref;
  s.p = vehicle_.p;
  s.v = vehicle_.v;
  s.a = vehicle_.a;
  return s;
}

}  // namespace sarbench::sim
