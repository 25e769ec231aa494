// What the vehicle flies: its reference (trajectory, braking stop, hover) and the PD tracker.
#include "sarbench/sim/tracking.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace sarbench::sim {
namespace {

using maps::Vec3;

TEST(Tracking, ABrakeStopsAtTheDistanceOfConstantDeceleration) {
  Reference r;
  r.brake = Brake{Vec3(1, 2, 1), Vec3(2, 0, 0), 1'000'000, 4.0};  // 2 m/s at 4 m/s^2: 0.5 s, 0.5 m
  const KinematicState mid = r.at(1'250'000);
  EXPECT_NEAR(mid.v.x(), 1.0, 1e-12);
  EXPECT_NEAR(mid.a.x(), -4.0, 1e-12);
  EXPECT_NEAR(mid.p.x(), 1.0 + 2 * 0.25 - 0.5 * 4 * 0.0625, 1e-12);
  const KinematicState end = r.at(3'000'000);
  EXPECT_NEAR(end.p.x(), 1.5, 1e-12);
  EXPECT_EQ(end.v, Vec3::Zero());
  EXPECT_EQ(end.a, Vec3::Zero());
}

TEST(Tracking, WithoutATrajectoryTheVehicleHovers) {
  Reference r;
  r.hover = Vec3(3, 4, 5);
  const KinematicState s = r.at(123456);
  EXPECT_EQ(s.p, Vec3(3, 4, 5));
  EXPECT_EQ(s.v, Vec3::Zero());
}

TEST(Tracking, PastItsEndATrajectoryHoldsItsEndAtRest) {
  planners::trajopt::ControlPoints cps(7, 3);
  for (int k = 0; k < 7; ++k) cps.row(k) << 0.5 * k, 0.0, 1.0;
  Reference r;
  r.traj = planners::trajopt::UniformBspline(cps, 0.25);
  r.t0_us = 2'000'000;
  const double T = r.traj->duration();
  const KinematicState inside = r.at(2'000'000 + static_cast<std::int64_t>(0.5e6 * T));
  EXPECT_GT(inside.v.norm(), 0.0);
  const KinematicState after = r.at(2'000'000 + static_cast<std::int64_t>(2e6 * T));
  EXPECT_NEAR((after.p - r.traj->position(T)).norm(), 0.0, 1e-12);
  EXPECT_EQ(after.v, Vec3::Zero());
  EXPECT_EQ(r.at(0).p, r.traj->position(0));  // before its start: its first point
}

TEST(Tracking, PdTrackerSettlesOnAStaticReference) {
  PdTracker pd(Vec3(0, 0, 1), 5.8, 3.5, 1.0 / 30.0);
  KinematicState ref;
  ref.p = Vec3(1, 0, 1);
  KinematicState s = pd.step(ref, 0.01, true);
  EXPECT_EQ(s.p, Vec3(0, 0, 1));  // no motion on the first step
  for (int k = 0; k < 1000; ++k) s = pd.step(ref, 0.01, false);
  EXPECT_NEAR((s.p - ref.p).norm(), 0.0, 1e-3);
  EXPECT_NEAR(pd.max_error(), 1.0, 1e-12);  // the initial offset
}

}  // namespace
}  // namespace sarbench::sim
