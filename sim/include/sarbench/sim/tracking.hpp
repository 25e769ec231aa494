#pragma once
// What the vehicle flies: the reference it is given (a trajectory, a braking stop or a hover point) and how
// the vehicle follows it (ideally, or as a point mass under a PD law).

#include <cstdint>
#include <optional>

#include "sarbench/core/choices.hpp"
#include "sarbench/maps/geometry.hpp"
#include "sarbench/planners/trajopt/bspline.hpp"

namespace sarbench::sim {

/// ideal (the vehicle is where its reference says) or pd (PdTracker).
enum class Tracking { kIdeal, kPd };
inline constexpr Choices<Tracking, 2> kTrackings{{{{Tracking::kIdeal, "ideal"}, {Tracking::kPd, "pd"}}}};
inline const char* to_string(Tracking t) {
  return kTrackings.name(t);
}

/// Position, velocity, acceleration and jerk.
struct KinematicState {
  maps::Vec3 p = maps::Vec3::Zero(), v = maps::Vec3::Zero(), a = maps::Vec3::Zero(), j = maps::Vec3::Zero();
};

/// A straight stop at constant deceleration from (p0, v0) at t0.
struct Brake {
  maps::Vec3 p0 = maps::Vec3::Zero(), v0 = maps::Vec3::Zero();
  std::int64_t t0_us = 0;
  double decel = 3.0;
};

/// The reference the vehicle follows: a trajectory started at t0, a braking stop, or hovering in place.
struct Reference {
  std::optional<planners::trajopt::UniformBspline> traj;
  std::optional<Brake> brake;
  std::int64_t t0_us = 0;                     ///< sim time of the trajectory's t = 0
  maps::Vec3 hover = maps::Vec3::Zero();      ///< position when there is no trajectory
  maps::Vec3 start_pos = maps::Vec3::Zero();  ///< where the trajectory started

  /// The reference state at sim time t_us: past its end a trajectory holds its end position at rest.
  KinematicState at(std::int64_t t_us) const;
};

/// A point mass under a PD law on the reference with a first-order acceleration lag (EGO's SO(3)
/// controller simplified: position gain 5.8, velocity gain 3.5, a 1/30 s lag by default).
class PdTracker {
 public:
  PdTracker(const maps::Vec3& start, double kp, double kv, double lag_s) : kp_(kp), kv_(kv), lag_s_(lag_s) {
    vehicle_.p = start;
  }
  /// Advances by dt towards `ref` (no motion on the first step) and returns the vehicle's state (with the
  /// reference's jerk).
  KinematicState step(const KinematicState& ref, double dt, bool first);
  /// The largest distance between the vehicle and its reference so far.
  double max_error() const { return max_error_; }

 private:
  double kp_, kv_, lag_s_;
  KinematicState vehicle_;
  double max_error_ = 0.0;
};

}  // namespace sarbench::sim
