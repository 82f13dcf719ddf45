// LineRideEnv's small helpers, shared by its two files (lineride.cc: the environment, its
// commands, step and observation; lineride_stunt.cc: a stunt's trigger, tracking and end).
#pragma once

#include <cmath>

#include "rl/tasks/lineride.h"

namespace rl::lineride_detail {

inline double HeadingYaw(const Quat& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

// the base's velocity along its heading [m/s]
inline double ForwardSpeed(const BaseState& b) {
  const double yaw = HeadingYaw(b.orientation);
  return b.linear_velocity.dot(Vec3(std::cos(yaw), std::sin(yaw), 0.0));
}

inline double RollOf(const Quat& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(2, 1), R(2, 2));
}

inline double Sample(Rng& rng, const Range& r) { return rng.Uniform(r.min, r.max); }

inline double SampleScale(Rng& rng, const RandomRange& r, bool randomize) {
  return randomize && r.enabled ? rng.Uniform(r.min, r.max) : 1.0;
}

}  // namespace rl::lineride_detail
