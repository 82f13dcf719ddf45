// The LineRides task: one policy with a driving mode (joystick commands) and a stunt mode
// (follow the guideline when triggered), on any rl::Robot. Observation, action, rewards,
// terminations, modes and domain randomization: docs/training.md ("The task").
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "rl/config.h"
#include "rl/env.h"
#include "rl/guideline.h"
#include "rl/random.h"
#include "rl/robot.h"
#include "rl/tasks/stunt_tracker.h"
#include "rl/wasabi.h"
#include "rl/tasks/rewards.h"

namespace rl {

/// Where each part of the actor's observation lies: the paper's parts in the paper's order,
/// sized by the robot (Robot::num_joint_positions() and the rest), then the optional ones.
/// The only place the layout lives; for the UMV it is the paper's 25 numbers (kUmvObs).
struct ObsLayout {
  int num_joint_positions = 0, num_joint_velocities = 0, num_actions = 0, num_posture = 0;
  int joint_pos = 0;     ///< the observed joint positions [rad] (UMV: upper-body, lower-body, fork)
  int joint_vel = 0;     ///< the joint velocities [rad/s] (UMV: the same and the rear wheel)
  int ang_vel = 0;       ///< 3: base angular velocity, base frame [rad/s]
  int gravity = 0;       ///< 3: unit gravity direction, base frame
  int last_action = 0;   ///< the previous (clipped) policy action
  int mode = 0;          ///< 1: c, 0 driving, 1 stunt
  int speed_cmd = 0;     ///< 1: v_drive [m/s], 0 in stunt mode
  int yaw_rate_cmd = 0;  ///< 1: omega_drive [rad/s], 0 in stunt mode
  int posture_cmd = 0;   ///< rho_drive [rad], 0 in stunt mode
  int stunt_pos = 0;     ///< 3: x_stunt, trigger frame [m], 0 in driving mode
  int paper_size = 0;    ///< the paper's observation ends here
  /// 2, ours, with task.observations.heading: sin and cos of the base's heading in the
  /// trigger frame, 0 and 0 in driving mode; -1 without.
  int heading = -1;
  static constexpr int kHeadingSize = 2;
  /// 1, the WASABI-style baseline's (LineRides policies never see it): time since the
  /// trigger over the reference's duration, 0 in driving mode, the last number; -1 without.
  int phase = -1;
  int size = 0;      ///< the observation's size
  int capacity = 0;  ///< its size with the heading and the phase (the task's storage)

  static constexpr ObsLayout Of(int positions, int velocities, int actions, int posture,
                                bool with_heading, bool baseline) {
    ObsLayout l;
    l.num_joint_positions = positions;
    l.num_joint_velocities = velocities;
    l.num_actions = actions;
    l.num_posture = posture;
    int i = 0;
    l.joint_pos = i, i += positions;
    l.joint_vel = i, i += velocities;
    l.ang_vel = i, i += 3;
    l.gravity = i, i += 3;
    l.last_action = i, i += actions;
    l.mode = i++;
    l.speed_cmd = i++;
    l.yaw_rate_cmd = i++;
    l.posture_cmd = i, i += posture;
    l.stunt_pos = i, i += 3;
    l.paper_size = i;
    l.capacity = i + kHeadingSize + 1;
    if (with_heading) l.heading = i, i += kHeadingSize;
    if (baseline) l.phase = i++;
    l.size = i;
    return l;
  }
  /// The same robot's layout with or without the optional parts.
  constexpr ObsLayout With(bool with_heading, bool baseline) const {
    return Of(num_joint_positions, num_joint_velocities, num_actions, num_posture, with_heading,
              baseline);
  }
  static ObsLayout Of(const Robot& robot, bool with_heading, bool baseline) {
    return Of(robot.num_joint_positions(), robot.num_joint_velocities(), robot.num_actions(),
              robot.num_posture(), with_heading, baseline);
  }
};
/// The UMV's (3 observed joint positions, 4 velocities, 4 actions, 2 posture entries).
inline constexpr ObsLayout kUmvObs = ObsLayout::Of(3, 4, 4, 2, false, false);
static_assert(kUmvObs.size == 25 && kUmvObs.With(true, true).size == kUmvObs.capacity &&
              kUmvObs.With(true, true).phase == 27);

/// The critic's extra, privileged observation (the actor never sees it).
struct PrivilegedObs {
  static constexpr int kLinVel = 0;       ///< 3: base linear velocity, base frame [m/s]
  static constexpr int kHeight = 3;       ///< 1: base height above ground [m]
  static constexpr int kGoal = 4;         ///< 3: p_goal - x_stunt, trigger frame [m]
                                          ///< (the baseline: r(t) - x_stunt)
  static constexpr int kTraveled = 7;     ///< 1: d_t [m]
  static constexpr int kBudget = 8;       ///< 1: d_goal - d_t [m]
  static constexpr int kSequenceTheta = 9;///< 1: theta to the sequence target [rad]
  static constexpr int kFriction = 10;    ///< 1: friction scale of the episode
  static constexpr int kMass = 11;        ///< 1: mass scale
  static constexpr int kMotor = 12;       ///< 1: motor strength
  static constexpr int kDelay = 13;       ///< 1: action delay [steps of its unit]
  static constexpr int kAirborne = 14;    ///< 1: 1 when no wheel touches the ground
  static constexpr int kSize = 15;
};

/// The left-right mirror of the LineRides observation and action (y -> -y): the fork's
/// angle, rate and action, the base's roll and yaw rates, gravity's y, the yaw-rate command,
/// x_stunt's y and the heading's sine change sign; the boing joints and the rear wheel turn
/// about y and keep theirs. For a robot whose third joint and action steer (the UMV's order).
MirrorSymmetry LineRidesMirror(const ObsLayout& layout);

enum class Mode { kDriving = 0, kStunt = 1 };

/// A driving command: forward speed, yaw rate and boing posture.
struct DrivingCommand {
  double speed = 0.0;                  ///< [m/s]
  double yaw_rate = 0.0;               ///< [rad/s]
  std::array<double, 2> posture{0.5, 0.5};  ///< upper-body, lower-body [rad]
};

/// Something that happened to a stunt, for evaluation and the DDS service.
struct StuntEvent {
  enum class Type { kTriggered, kWaypointReached, kKeyOrientationMet, kSucceeded, kFailed };
  Type type = Type::kTriggered;
  double time = 0.0;          ///< episode time [s]
  int attempt = 0;            ///< 0-based count of stunts in the episode
  int waypoint = -1;          ///< kWaypointReached: how many are reached now; kFailed: which
  int key = -1;               ///< key orientation index for kKeyOrientationMet / kFailed
  double theta = 0.0;         ///< orientation error of the key orientation [rad]
  StuntFailure failure = StuntFailure::kNone;
  StuntMetrics metrics;       ///< kSucceeded and kFailed
};

/// The stunt at curriculum level `level` in [c.height_start, 1]: heights times level
/// (ScaleStuntHeight), the margin and the key-orientation thresholds widened by
/// c.margin_start and c.threshold_start at the curriculum's start, linearly back to the
/// stunt file's values at level 1 (thresholds capped at 180 degrees), and only the first
/// ceil(c.length_start x n) of its n waypoints at the start, linearly back to all of them:
/// the key orientations on the waypoints cut off go, and a sequence goes with the
/// position-based key that closes it.
StuntSpec StuntAtLevel(const StuntSpec& stunt, const CurriculumConfig& c, double level);
/// What is left of the curriculum at `level`: 1 at c.height_start, 0 at level 1 (and always 0
/// without a height curriculum).
double CurriculumLeft(const CurriculumConfig& c, double level);

/// How the task is run.
struct LineRideOptions {
  bool auto_trigger = true;   ///< training: stunts start after t_switch; else TriggerStunt()
  bool auto_commands = true;  ///< sample driving commands; else SetCommand()
  bool time_limit = true;     ///< episodes end after episode.length_s
  bool randomize = true;      ///< domain randomization (each row also switchable in config)
  bool record_events = false; ///< keep StuntEvents for events()
};

/// The LineRides task on one robot: rl::Env for the trainer, with a deployment interface
/// (TriggerStunt, SetCommand) for evaluation and the DDS service.
class LineRideEnv final : public Env {
 public:
  LineRideEnv(std::unique_ptr<Robot> robot, std::shared_ptr<const StuntSpec> stunt,
              const TaskConfig& config, const LineRideOptions& options = {});

  int num_obs() const override {
    return layout_.size;
  }
  /// Where each part of the observation lies (the robot's layout, this task's options).
  const ObsLayout& obs_layout() const { return layout_; }
  int num_style() const override { return baseline_ ? StyleState::kTransition : 0; }
  bool StyleTransition(std::span<float> out) const override;
  int num_privileged() const override { return PrivilegedObs::kSize; }
  int num_actions() const override { return robot_->num_actions(); }
  const std::vector<std::string>& term_names() const override { return RewardTermNames(); }
  void Reset(std::uint64_t seed) override;
  EnvStep Step(std::span<const float> action) override;
  void Observe(std::span<float> obs, std::span<float> privileged) const override;
  const EpisodeStats& episode() const override { return stats_; }
  void SaveState(BinaryWriter& out) const override;
  void LoadState(BinaryReader& in) override;
  /// Curriculum: the stunt at `level` (StuntAtLevel) from the next trigger on.
  void SetDifficulty(double level) override;
  /// options.auto_trigger from now on (the runner's driving phase and driving-only share).
  void SetStuntsEnabled(bool on) override { options_.auto_trigger = on; }
  /// The left-right mirror of the driving mode (LineRidesMirror), gated by the mode flag.
  std::optional<MirrorSymmetry> Mirror() const override;
  /// The mode flag: 0 driving, 1 stunt.
  int ModeEntry() const override { return layout_.mode; }

  /// Starts the stunt now (deployment). False, and nothing changes, in stunt mode.
  bool TriggerStunt();
  /// Whether the trigger gate lets a stunt start now: the speed command and the base's forward
  /// speed are both at least episode.trigger_min_speed, the yaw-rate command and the yaw rate
  /// within episode.trigger_max_yaw_rate, the speed within episode.trigger_speed_tolerance of
  /// its command. Requested stunts wait for it; TriggerStunt (deployment) does not ask.
  bool TriggerReady() const;
  /// Asks for a stunt (training at t_switch, umv eval): with automatic commands and an
  /// episode.approach_speed, the approach command comes now; the stunt starts at the first
  /// step the gate allows. False, and nothing changes, unless driving with none requested.
  bool RequestStunt();
  bool stunt_requested() const { return stunt_requested_; }
  /// Sets the driving command (deployment; used when options.auto_commands is false).
  void SetCommand(const DrivingCommand& command);
  /// Turns actions.command_feedforward on or off (deployment: the driving policy's mapping;
  /// it matters in driving mode only).
  void SetCommandFeedforward(bool on) { config_.actions.command_feedforward = on; }
  /// Switches to another stunt for the next trigger (deployment with one policy per stunt).
  /// False, and nothing changes, in stunt mode.
  bool SetStunt(std::shared_ptr<const StuntSpec> stunt);

  Mode mode() const { return mode_; }
  double time() const { return time_; }
  /// When the next stunt is triggered (options.auto_trigger) [s].
  double next_switch() const { return next_switch_; }
  const DrivingCommand& command() const { return command_; }
  const StuntTracker& tracker() const { return tracker_; }
  const StuntSpec& stunt() const { return *stunt_; }
  /// The stunt as the current curriculum level has it (stunt() at level 1).
  const StuntSpec& active_stunt() const { return tracker_.spec(); }
  const TaskConfig& config() const { return config_; }
  const PhysicsRandomization& randomization() const { return randomization_; }
  /// Raw reward terms of the last step, weighted, in RewardTerm order.
  const std::array<double, kNumRewardTerms>& last_terms() const { return terms_; }
  const std::vector<StuntEvent>& events() const { return events_; }
  /// The time-indexed reference of the baseline (task.method wasabi), else null.
  const TimeIndexedReference* reference() const { return reference_.get(); }
  /// Forgets the events read so far (a long deployment keeps no history).
  void ClearEvents() { events_.clear(); }
  /// Command tracking of the last step (zero after a stunt-mode step).
  const DrivingTracking& last_tracking() const { return tracking_; }
  Robot& robot() { return *robot_; }
  const Robot& robot() const { return *robot_; }
  /// The trigger frame of the current (or last) stunt: the base position and heading when
  /// it was triggered (world frame).
  const Vec3& trigger_position() const { return trigger_position_; }
  double trigger_yaw() const { return trigger_yaw_; }
  /// x_stunt and the trigger-frame orientation of the current base state.
  Vec3 StuntPosition() const;
  Quat StuntOrientation() const;

 private:
  void SampleCommands(bool all);
  // TriggerReady with the base's forward speed and yaw rate already measured (the step has them)
  bool TriggerAllowed(double forward_speed, double yaw_rate) const;
  void StartStunt();
  void ApplyLevel(double level);
  void EndStunt(bool success, StuntFailure failure, int waypoint, int key, double theta);
  // the result of the attempt (stats, event) without leaving stunt mode, and the way back
  void RecordStuntEnd(bool success, StuntFailure failure, int waypoint, int key, double theta);
  void RecordResult(bool success, StuntFailure failure, int waypoint, int key, double theta,
                    const StuntMetrics& metrics);
  // the last waypoint was reached: a success now, or once episode.settle_s passed without a fall
  void FinishStunt();
  void ResolveSettling(bool fell);
  void ReturnToDriving();
  void RecordProgress(const StuntStep& s);
  /// One policy step of the active attempt's tracker: the rear wheel's slip, then the pose.
  StuntStep TrackStunt(const BaseState& b);
  void StepBaselineStunt(const BaseState& b, EnvStep& out);
  // Step's phases: the action as targets, the terms of both modes, each mode's step
  std::array<float, 4> ApplyAction(std::span<const float> action, std::array<double, 4>& targets);
  void DrivingStep(const BaseState& b, EnvStep& out);
  void StuntModeStep(const BaseState& b, EnvStep& out);
  void ComputeObservation(const BaseState& b);
  Vec3 StuntPositionOf(const BaseState& b) const;
  Quat StuntOrientationOf(const BaseState& b) const;

  std::unique_ptr<Robot> robot_;
  std::shared_ptr<const StuntSpec> stunt_;
  std::shared_ptr<const StuntSpec> active_stunt_;  // stunt_ at the applied level
  bool baseline_ = false;                          // task.method wasabi
  std::unique_ptr<TimeIndexedReference> reference_;  // of active_stunt_, baseline only
  double level_ = 1.0, pending_level_ = 1.0;      // curriculum level applied, to apply
  double assist_torque_ = 0.0;                    // [N m] at level_ (curriculum.assist_torque_start)
  TaskConfig config_;
  LineRideOptions options_;
  double dt_;
  int max_steps_;
  StuntTracker tracker_;
  Rng rng_;

  // episode state
  PhysicsRandomization randomization_;
  bool observation_noise_ = false;  ///< this episode's observations are noisy
  Mode mode_ = Mode::kDriving;
  double time_ = 0.0;
  int steps_ = 0;
  DrivingCommand command_;
  bool standing_ = false;  // the speed command is a track-stand (commands.standing_share)
  bool stunt_requested_ = false;  // RequestStunt: the stunt starts once the gate allows
  double request_time_ = 0.0;      // when it was requested (trigger_max_wait_s)
  double next_speed_ = 0.0, next_yaw_rate_ = 0.0, next_posture_ = 0.0;  // resample times [s]
  double next_switch_ = 0.0, next_kick_ = 0.0;
  double trigger_time_ = 0.0;
  Vec3 trigger_position_ = Vec3::Zero();
  double trigger_yaw_ = 0.0;
  int attempts_ = 0;
  bool result_recorded_ = false;  // baseline: the attempt's result is in, the reference still runs
  bool style_valid_ = false;      // baseline: style_ holds the last step's transition
  bool settling_ = false;         // a finished stunt waits for episode.settle_s
  double settle_until_ = 0.0;     // [s]
  StuntMetrics settle_metrics_;   // its metrics at the last waypoint
  std::array<float, StyleState::kTransition> style_{};
  std::array<double, 4> default_targets_{};
  std::array<float, 4> last_action_{};
  std::array<double, kNumRewardTerms> terms_{};
  DrivingTracking tracking_;
  EpisodeStats stats_;
  std::vector<StuntEvent> events_;
  ObsLayout layout_;             // the robot's, with this configuration's optional parts
  std::vector<float> obs_;       // layout_.capacity entries, the observation first
  std::vector<double> joint_positions_, joint_velocities_;  // the robot's, read each step
  std::array<float, PrivilegedObs::kSize> privileged_{};
};

}  // namespace rl
