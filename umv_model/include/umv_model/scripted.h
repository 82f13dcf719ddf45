// Scripted (non-learned) controllers for demos, tests and benchmarks: an open-loop hop and
// a steer-into-the-lean balance controller. Policies come from rl/, not from here.
#pragma once

#include "umv_model/umv.h"

namespace umv {

/// Open-loop hop of the boing: crouch, extend fast, tuck, then return to nominal.
struct HopScript {
  double crouch_time = 0.40;    ///< hold the crouch from t = 0 [s]
  double extend_time = 0.12;    ///< then extend for this long [s]
  double tuck_time = 0.35;      ///< then tuck (pull the frame up) for this long [s]
  double crouch_lower = 0.05, crouch_upper = 0.10;  ///< joint targets [rad]
  double extend_lower = 1.25, extend_upper = 2.50;  ///< [rad]
  double tuck_lower = 0.05, tuck_upper = 0.10;      ///< [rad]

  /// Boing targets (upper-body, lower-body) at time t since the start [s].
  std::array<double, 2> Targets(double t, const UmvParams& p) const;
  double duration() const { return crouch_time + extend_time + tuck_time; }
};

/// Keeps a rolling bike upright by steering into the lean: fork = -(k_roll roll +
/// k_rate roll_rate) - k_heading yaw_error, holds a commanded speed with the rear wheel.
struct BalanceController {
  double k_roll = 4.0;      ///< [rad fork / rad roll]
  double k_roll_rate = 0.3; ///< [rad fork / (rad/s)]
  double k_yaw = 0.0;       ///< [rad fork / rad heading error]
  double target_yaw = 0.0;  ///< [rad]
  double speed = 1.5;       ///< [m/s]

  Action Act(const UmvSim& sim) const;
};

/// Holds the frame's roll at 0 with an angular motor about its ground-projected heading,
/// leaving pitch and yaw free, for as long as it lives (a UmvSim rig): the foundation
/// scenarios of umv sim and the model tests ride and hop without a balance controller so.
class RollHolder {
 public:
  explicit RollHolder(UmvSim& sim);
  ~RollHolder();
  RollHolder(const RollHolder&) = delete;
  RollHolder& operator=(const RollHolder&) = delete;

 private:
  UmvSim& sim_;
  engine::JointId motor_;
};

}  // namespace umv
