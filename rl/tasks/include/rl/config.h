// Configuration of the LineRides task: episode and modes, driving commands, reward
// weights, domain randomization, action scaling. Defaults follow the paper's tables
// (docs/training.md says what each does); configs/train.yaml ships the same values.
#pragma once

#include <array>
#include <string>

#include "common/fields.h"

namespace rl {

/// A uniform range [min, max].
struct Range {
  double min = 0.0;
  double max = 0.0;
};

/// A switchable uniform randomization.
struct RandomRange {
  bool enabled = true;
  double min = 1.0;
  double max = 1.0;
};

struct EpisodeConfig {
  double length_s = 20.0;           ///< episode length [s]
  Range switch_s{2.0, 5.0};         ///< driving time before a stunt is triggered, t_switch [s]
  double stunt_timeout_s = 8.0;     ///< a stunt not finished by then fails [s]
  Range initial_speed{0.0, 1.5};    ///< forward speed at reset [m/s]
  /// With automatic commands, the robot starts at its first speed command instead of a speed
  /// from initial_speed: backing up and track-stands are practised from the start, not only
  /// after a risky change of direction (ours; false = initial_speed).
  bool start_at_command = false;
  double fall_roll = 1.2;           ///< |roll| beyond this in driving mode is a fall [rad]
  /// A finished stunt counts (and earns rewards.stunt_success) only once the robot has not
  /// fallen for this long after the last waypoint; 0 = at the last waypoint (ours) [s].
  double settle_s = 0.0;
  /// A stunt is triggered (in training and by umv eval) only while the speed command and the
  /// base's forward speed are both at least this; -10 = whenever t_switch has passed (ours) [m/s].
  double trigger_min_speed = -10.0;
  /// ... and while the yaw-rate command and the base's yaw rate are both within +-this: a
  /// stunt starts from riding straight (ours; 10 = any) [rad/s].
  double trigger_max_yaw_rate = 10.0;
  /// ... and while the forward speed is within this of the speed command: the robot follows
  /// its command when the stunt comes, so following it pays (ours; 10 = any) [m/s].
  double trigger_speed_tolerance = 10.0;
  /// With automatic commands, a stunt that is due (t_switch passed, or RequestStunt) first
  /// gets an approach command: a speed from this range and yaw rate 0, held until the stunt
  /// starts (ours; {0, 0} = none, the commands run on as sampled) [m/s].
  Range approach_speed{0.0, 0.0};
  /// A stunt that is due starts after waiting this long for the gate above, open or not: the
  /// policy cannot put it off by riding outside the gate (ours; 0 = it waits for the gate) [s].
  double trigger_max_wait_s = 0.0;
};

/// Driving commands: value ranges and resampling intervals (paper table).
struct CommandConfig {
  Range speed{-1.0, 2.0};           ///< v_drive [m/s]; 0 asks for a track-stand
  Range speed_interval{2.0, 15.0};  ///< [s]
  Range yaw_rate{-1.5, 1.5};        ///< omega_drive [rad/s]
  Range yaw_rate_interval{3.0, 8.0};///< [s]
  Range posture{0.06, 1.0};         ///< rho_drive, each of the two entries [rad]
  Range posture_interval{3.0, 10.0};///< [s]
  /// Share of speed resamplings that command a track-stand: speed 0 and, while it lasts, yaw
  /// rate 0 (a bicycle cannot turn on the spot); ours, 0 = the paper's uniform speeds [-].
  double standing_share = 0.0;
  /// Share of the other speed resamplings drawn from [speed.min, 0) (backing up), the rest
  /// from [0, speed.max]; ours, 0 = the whole range at once, as the paper [-].
  double backward_share = 0.0;
  /// Largest |yaw-rate command| while the speed command backs up (the drawn one is clipped
  /// to it); ours, 0 = the yaw_rate range whatever the speed [rad/s].
  double backward_yaw_rate = 0.0;
};

/// Reward weights. Per-step terms are multiplied by the policy step (as IsaacLab does);
/// the line term (a distance difference) and the key-orientation terms are not.
struct RewardConfig {
  double line = 10.0;                 ///< times -(|x_t - p_goal| - |x_{t-1} - p_goal|) [1/m]
  double key_orientation = 5.0;       ///< times exp(-theta), once on reaching the waypoint
  double sequence_orientation = 1.0;  ///< times -(theta_t - theta_{t-1}) [1/rad]
  double stunt_success = 10.0;         ///< once per finished stunt (not in the paper)
  double speed_tracking = 3.0;        ///< times exp(-|v - v_cmd|^2 / sigma^2), per second
  double speed_tracking_sigma = 1.0;  ///< [m/s] that sigma (the paper's kernel: 1; ours)
  /// [m/s] that sigma while the command is a track-stand (speed and yaw rate 0); 0: the
  /// same as speed_tracking_sigma (ours)
  double track_stand_speed_sigma = 0.0;
  /// [m/s] that sigma while the speed command is backward (below 0); 0: the same as
  /// speed_tracking_sigma (ours)
  double backward_speed_sigma = 0.0;
  /// times |v - v_cmd|, per second, in driving mode (ours; <= 0, 0 = off): a pull toward the
  /// command at any distance, where the narrowed kernel is flat [1/m]
  double speed_error = 0.0;
  double yaw_rate_tracking = 3.0;     ///< times exp(-|w - w_cmd|^2 / sigma^2), per second
  double yaw_rate_tracking_sigma = 1.0;  ///< [rad/s] that sigma (the paper's kernel: 1; ours)
  /// [rad/s] that sigma while the command is a track-stand; 0: the same as
  /// yaw_rate_tracking_sigma (ours)
  double track_stand_yaw_rate_sigma = 0.0;
  /// times |w - w_cmd|, per second, in driving mode (ours; <= 0, 0 = off) [s/rad]
  double yaw_rate_error = 0.0;
  double posture_tracking = 3.0;      ///< times exp(-|rho - rho_cmd|^2 / sigma^2), per second
  double posture_tracking_sigma = 1.0;  ///< [rad] that sigma (the paper's kernel: 1; ours)
  /// times |rho - rho_cmd| (both joints), per second, in driving mode (ours; <= 0, 0 = off)
  double posture_error = 0.0;
  double action_smoothness = -1e-4;   ///< times |a_t - a_{t-1}|^2, per second
  double fork_velocity = -1e-3;       ///< times qd_fork^2, per second
  double contact_force = -1e-6;       ///< times max(F - threshold, 0)^2, per second
  double contact_force_threshold = 350.0;  ///< [N]
  double joint_limits = -1.0;         ///< per violating joint, per second
  double speed_limit = -3.0;          ///< times max(v - threshold, 0)^2, per second
  double speed_limit_threshold = 2.0; ///< [m/s]
  double stunt_speed_limit_threshold = 100.0;  ///< [m/s] in stunt mode the penalty starts at the
                                               ///< lower of this and speed_limit_threshold (ours)
  double termination = 0.0;           ///< once on a failure termination (not in the paper)
  double fork_target_limit = 0.0;     ///< times the squared excess of the fork target beyond
                                      ///< the fork's stops, per second (not in the paper)
};

/// What an action delay counts (YAML: policy, physics).
enum class DelayUnit {
  kPolicy,   ///< policy steps: 0 or 20 ms
  kPhysics,  ///< physics steps: 0 or 5 ms (IsaacLab's DelayedPDActuator)
};

/// Domain randomization (paper table), each row switchable.
struct RandomizationConfig {
  RandomRange mass{true, 0.9, 1.1};             ///< added mass, ratio
  RandomRange friction{true, 0.7, 1.5};         ///< friction coefficient scale
  RandomRange motor_strength{true, 0.85, 1.05}; ///< ratio
  RandomRange gains{true, 0.85, 1.15};          ///< actuator gain scale
  bool action_delay = true;                     ///< delay U{0, 1} steps of action_delay_unit
  /// policy steps (the default) or physics steps (IsaacLab's DelayedPDActuator counts
  /// those; the paper's table says "steps")
  DelayUnit action_delay_unit = DelayUnit::kPolicy;
  bool observation_noise = true;
  /// Share of episodes without observation noise (ours; 0: every episode has it). A policy
  /// that only ever saw noise can come to need it: one circled at 0.4 m/s when told to
  /// stand still without noise, and stood with it (docs/training.md, "Driving commands").
  double noise_free_share = 0.0;
  double noise_joint_pos = 0.001;   ///< N(0, s) [rad]
  double noise_joint_vel = 0.1;     ///< N(0, s) [rad/s]
  double noise_ang_vel = 0.1;       ///< U[-s, s] [rad/s]
  double noise_gravity = 0.015;     ///< U[-s, s] [-]
  bool kicks = true;
  double kick_speed = 0.1;          ///< base velocity disturbance U[-s, s] per axis [m/s]
  Range kick_interval{5.0, 10.0};   ///< [s]
};

/// Maps the policy's action a (about unit scale) to robot targets: offset + scale * a.
struct ActionConfig {
  double clip = 3.0;                            ///< |a| is clipped to this first [-]
  std::array<double, 4> scale{1.0, 0.5, 0.5, 10.0};  ///< upper, lower, fork [rad], rear [rad/s]
  /// In driving mode a zero action follows the command by itself: the targets start from
  /// Robot::CommandTargets (the boing at the posture command, the rear wheel at the speed
  /// command) instead of the resting pose; ours, off by default (the paper's mapping).
  bool command_feedforward = false;
};

/// What the actor observes beyond the paper's 25 numbers (rl/tasks/lineride.h, Obs).
struct ObservationConfig {
  /// sin and cos of the base's heading in the trigger frame (0, 0 in driving mode); ours,
  /// off by default: the paper's actor sees its position in that frame but not its heading.
  bool heading = false;
};

/// A curriculum: the level starts at height_start and grows by height_step each time the
/// stunts of the last `window` triggers succeeded often enough, and with demote_below steps
/// back when they failed too often. At a level the guideline's heights are scaled by it, the
/// margin and key-orientation thresholds are widened by up to margin_start and
/// threshold_start, and the stunt is cut to length_start of its waypoints at the start
/// (StuntAtLevel in rl/tasks/lineride.h).
struct CurriculumConfig {
  double height_start = 0.4;  ///< level (height scale) at the start; 1 = no curriculum [-]
  double margin_start = 1.0;  ///< margin factor at the start, 1 at level 1 [-]
  double threshold_start = 1.0;  ///< key-orientation threshold factor at the start [-]
  double length_start = 1.0;  ///< fraction of the waypoints kept at the start, 1 at level 1 [-]
  /// Backward (nose-up) torque on the base while a sequence-based key orientation is being
  /// tracked, at the start; none at level 1 (ours: "training wheels" for the Backflip) [N m].
  double assist_torque_start = 0.0;
  /// The assist only while no wheel touches the ground (ours): the push-off is the policy's
  /// own, the assist only adds rotation in flight.
  bool assist_in_flight_only = false;
  double height_step = 0.1;   ///< added at each promotion [-]
  double promote_at = 0.8;    ///< success rate over a window that promotes [-]
  /// A window whose success rate is below this steps the level back by height_step, down to
  /// height_min (ours; 0 = never): a level the policy cannot do yet is left for an easier one
  /// instead of being trained on without success until the policy learns to avoid the stunt.
  double demote_below = 0.0;
  /// The lowest level a demotion reaches (ours; 0 = height_start): below height_start the
  /// curriculum starts lower by itself when a stunt's first level is already out of reach.
  double height_min = 0.0;
  int window = 200;           ///< triggered stunts per window [-]
  /// 0: promote on the training window's success, measured under the exploration noise.
  /// N > 0 (ours): every eval_every iterations run N episodes of umv eval's protocol (the mean
  /// action, 3 stunts each, at the current level) and promote on their success instead.
  int eval_episodes = 0;
  int eval_every = 50;        ///< iterations between those evaluations [-]
};

/// The WASABI-style baseline's side of the task (rl/wasabi.h; docs/training.md, "The
/// WASABI-style baseline"): the stunt's waypoints become a time-indexed reference, one every interval_s
/// after the trigger; stunt mode rewards tracking it and ends a training episode when the
/// base is farther than the stunt's margin from it.
struct BaselineTaskConfig {
  double interval_s = 0.1;       ///< time between consecutive reference waypoints [s]
  double tracking = 10.0;        ///< times exp(-|x - r(t)|^2 / sigma^2), per second
  double tracking_sigma = 0.15;  ///< [m]
  double hold_s = 0.5;           ///< the reference waits at its last point this long [s]
};

/// The method a policy is trained with (YAML: lineride, wasabi).
enum class TaskMethod {
  kLineRide,  ///< the paper's line-guided task
  kWasabi,    ///< the time-indexed WASABI-style baseline
};
/// Their names in configuration files and reports, in the enumerators' order.
inline constexpr std::array<const char*, 2> kTaskMethodNames = {"lineride", "wasabi"};

struct TaskConfig {
  TaskMethod method = TaskMethod::kLineRide;
  BaselineTaskConfig wasabi;
  EpisodeConfig episode;
  CommandConfig commands;
  RewardConfig rewards;
  RandomizationConfig randomization;
  ActionConfig actions;
  ObservationConfig observations;
  CurriculumConfig curriculum;
};

/// Every field of `c`, in file order, bound to its member, keys under `prefix` (the
/// config files keep the task under "task.", beside the trainer's sections).
common::Fields TaskFields(TaskConfig& c, const std::string& prefix = "task.");
/// Parses a config file's text (its `task:` section); throws ConfigError naming `origin`.
TaskConfig ParseTaskConfig(const std::string& yaml_text, const std::string& origin);
/// The YAML text of a config, as a `task:` section.
std::string FormatTaskConfig(const TaskConfig& c);
/// `task` with the keys of `path`'s `task:` section over it (umv eval --task-override: the
/// same policy under other conditions). Keys that change the policy's inputs
/// (task.method, task.observations) are refused; throws ConfigError naming the file.
TaskConfig OverrideTask(TaskConfig task, const std::string& path);
/// True for the WASABI-style baseline (method wasabi).
inline bool IsBaseline(const TaskConfig& c) { return c.method == TaskMethod::kWasabi; }
/// Checks ranges and relations (min <= max); throws ConfigError naming `origin`.
void ValidateTaskConfig(const TaskConfig& c, const std::string& origin);

}  // namespace rl
