// The LineRides task's reward terms as one table: a row per term (its name in logs, its
// weight's configuration key, when it is computed and, for per-second terms, its function).
// A new per-second term is a row in rl/tasks/src/rewards.cc, its function there and its
// weight in RewardConfig (rl/config.h); docs/training.md ("Reward terms") says what each
// term is for.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "rl/config.h"
#include "rl/robot.h"

namespace rl {

/// The reward terms in table order: the order of the logs and of the step's sum.
enum RewardTerm : int {
  kLineTerm,
  kKeyOrientationTerm,
  kSequenceTerm,
  kStuntSuccessTerm,
  kReferenceTrackingTerm,  ///< the baseline's time-indexed tracking (0 for LineRides)
  kSpeedTrackingTerm,
  kYawRateTrackingTerm,
  kPostureTrackingTerm,
  kActionSmoothnessTerm,
  kForkVelocityTerm,
  kContactForceTerm,
  kJointLimitsTerm,
  kSpeedLimitTerm,
  kTerminationTerm,
  kForkTargetLimitTerm,  ///< the fork target beyond the fork's stops (not in the paper)
  kSpeedErrorTerm,       ///< |v - v_cmd| in driving mode (not in the paper)
  kYawRateErrorTerm,     ///< |w - w_cmd| in driving mode (not in the paper)
  kPostureErrorTerm,     ///< |rho - rho_cmd| in driving mode (not in the paper)
  kNumRewardTerms,
};

/// Command tracking of one driving-mode step: measured minus commanded.
struct DrivingTracking {
  double speed_error = 0.0;     ///< forward speed [m/s]
  double yaw_rate_error = 0.0;  ///< [rad/s]
  std::array<double, 2> posture_error{};  ///< upper-body, lower-body [rad]
};

/// What the per-second terms of one step read.
struct RewardInputs {
  const RewardConfig& weights;  ///< the weights and the kernels' widths and thresholds
  const Robot& robot;
  const BaseState& base;
  std::span<const float> action{}, last_action{};  ///< this step's and the last (clipped)
  std::span<const double> targets{};           ///< this step's actuator targets
  bool stunt_mode = false;
  // driving mode: the tracking errors, and which commands have kernels of their own
  DrivingTracking tracking{};
  bool track_stand = false, backward = false;
};

/// When a term is computed.
enum class RewardPhase {
  kEvent,      ///< where its event happens: the stunt's progress and success, the
               ///< baseline's tracking, a termination (not per second)
  kEveryStep,  ///< every step, in both modes, per second
  kDriving,    ///< every driving-mode step, per second
};

/// One row of the table.
struct RewardTermSpec {
  const char* name;              ///< in logs and reports, and the weight's key under rewards.
  double RewardConfig::*weight;  ///< nullptr: weighted elsewhere (the baseline: wasabi.tracking)
  double lo, hi;                 ///< the weight's bounds
  const char* unit;              ///< the weight's unit
  const char* doc;               ///< what it multiplies
  RewardPhase phase;
  /// Per-second terms: the weight times the term's value, per second (the task multiplies
  /// by its step); nullptr for events.
  double (*rate)(const RewardInputs& in, double weight);
};

/// The table, in RewardTerm order.
const std::array<RewardTermSpec, kNumRewardTerms>& RewardTerms();
/// Names of the reward terms in RewardTerm order ("line", "key_orientation", ...).
const std::vector<std::string>& RewardTermNames();

/// The weighted per-second terms of `phase` into `terms`, times `dt` [s]; the others are
/// left as they are.
void AddRewardTerms(RewardPhase phase, const RewardInputs& in, double dt,
                    std::array<double, kNumRewardTerms>& terms);

}  // namespace rl
