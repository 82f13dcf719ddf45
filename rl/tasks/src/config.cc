#include "rl/config.h"

#include "rl/tasks/rewards.h"

namespace rl {
namespace {

using common::Field;
using common::Fields;

void AddRange(Fields& f, const std::string& key, Range& r, double lo, double hi,
              const std::string& unit, const std::string& doc) {
  f.push_back({key + ".min", &r.min, lo, hi, unit, doc + ", lower end"});
  f.push_back({key + ".max", &r.max, lo, hi, unit, doc + ", upper end"});
}

void AddRandom(Fields& f, const std::string& key, RandomRange& r, double lo, double hi,
               const std::string& doc) {
  f.push_back({key + ".enabled", &r.enabled, 0, 0, "-", doc + ": randomize"});
  f.push_back({key + ".min", &r.min, lo, hi, "-", doc + ", lower end"});
  f.push_back({key + ".max", &r.max, lo, hi, "-", doc + ", upper end"});
}

// the episode, its stunt trigger and its ends
void EpisodeFields(Fields& f, TaskConfig& c, const std::string& prefix) {
  const std::string e = prefix + "episode.";
  f.push_back({e + "length_s", &c.episode.length_s, 0.1, 3600.0, "s", "episode length"});
  AddRange(f, e + "switch_s", c.episode.switch_s, 0.0, 600.0, "s",
           "driving time before a stunt is triggered (t_switch)");
  f.push_back({e + "stunt_timeout_s", &c.episode.stunt_timeout_s, 0.1, 600.0, "s",
               "a stunt not finished by then fails"});
  AddRange(f, e + "initial_speed", c.episode.initial_speed, -5.0, 5.0, "m/s",
           "forward speed at reset");
  f.push_back({e + "start_at_command", &c.episode.start_at_command, 0, 0, "-",
               "the robot starts at its first speed command instead of initial_speed (ours)"});
  f.push_back({e + "fall_roll", &c.episode.fall_roll, 0.1, 3.2, "rad",
               "|roll| beyond this in driving mode is a fall"});
  f.push_back({e + "settle_s", &c.episode.settle_s, 0.0, 60.0, "s",
               "a finished stunt counts once the robot has not fallen this long after it (ours)"});
  f.push_back({e + "trigger_min_speed", &c.episode.trigger_min_speed, -10.0, 10.0, "m/s",
               "a stunt is triggered only while the speed command and the forward speed are at least this (ours; -10 = any time)"});
  f.push_back({e + "trigger_max_yaw_rate", &c.episode.trigger_max_yaw_rate, 0.0, 10.0, "rad/s",
               "... and while the yaw-rate command and the yaw rate are within +-this (ours; 10 = any)"});
  f.push_back({e + "trigger_speed_tolerance", &c.episode.trigger_speed_tolerance, 0.0, 10.0, "m/s",
               "... and while the forward speed is within this of the speed command (ours; 10 = any)"});
  AddRange(f, e + "approach_speed", c.episode.approach_speed, 0.0, 10.0, "m/s",
           "speed command (yaw rate 0) given when a stunt is due, until it starts (ours; 0 to 0 = none)");
  f.push_back({e + "trigger_max_wait_s", &c.episode.trigger_max_wait_s, 0.0, 1e3, "s",
               "a due stunt starts after waiting this long for that gate, open or not (ours; 0 = it waits)"});
}

// the driving commands
void CommandFields(Fields& f, TaskConfig& c, const std::string& prefix) {
  const std::string k = prefix + "commands.";
  AddRange(f, k + "speed", c.commands.speed, -10.0, 10.0, "m/s", "forward speed command");
  AddRange(f, k + "speed_interval", c.commands.speed_interval, 0.02, 600.0, "s",
           "speed command resampling interval");
  AddRange(f, k + "yaw_rate", c.commands.yaw_rate, -10.0, 10.0, "rad/s", "yaw rate command");
  AddRange(f, k + "yaw_rate_interval", c.commands.yaw_rate_interval, 0.02, 600.0, "s",
           "yaw rate command resampling interval");
  AddRange(f, k + "posture", c.commands.posture, -3.2, 3.2, "rad",
           "boing posture command (each joint)");
  AddRange(f, k + "posture_interval", c.commands.posture_interval, 0.02, 600.0, "s",
           "posture command resampling interval");
  f.push_back({k + "standing_share", &c.commands.standing_share, 0.0, 1.0, "-",
               "share of speed commands that ask for a track-stand (speed and yaw rate 0; ours)"});
  f.push_back({k + "backward_share", &c.commands.backward_share, 0.0, 1.0, "-",
               "share of the other speed commands that back up, from speed.min to 0 (ours; 0 = the whole range at once)"});
  f.push_back({k + "backward_yaw_rate", &c.commands.backward_yaw_rate, 0.0, 10.0, "rad/s",
               "largest |yaw-rate command| while the speed command backs up (ours; 0 = the yaw_rate range)"});
}

// the reward weights and their kernel widths
void RewardFields(Fields& f, TaskConfig& c, const std::string& prefix) {
  const std::string r = prefix + "rewards.";
  auto& w = c.rewards;
  // the weights, from the reward table (rl/tasks/rewards.h)
  for (const RewardTermSpec& t : RewardTerms())
    if (t.weight != nullptr) f.push_back({r + t.name, &(w.*t.weight), t.lo, t.hi, t.unit, t.doc});
  // the kernels' widths and the penalties' thresholds
  f.push_back({r + "speed_tracking_sigma", &w.speed_tracking_sigma, 0.01, 100.0, "m/s", "speed_tracking's sigma: 1 is the paper's kernel; lower pays less for standing when told to back up (ours)"});
  f.push_back({r + "track_stand_speed_sigma", &w.track_stand_speed_sigma, 0.0, 100.0, "m/s", "speed_tracking's sigma while the command is a track-stand (speed and yaw rate 0); 0 = speed_tracking_sigma (ours)"});
  f.push_back({r + "backward_speed_sigma", &w.backward_speed_sigma, 0.0, 100.0, "m/s", "speed_tracking's sigma while the speed command is backward (below 0); 0 = speed_tracking_sigma (ours)"});
  f.push_back({r + "yaw_rate_tracking_sigma", &w.yaw_rate_tracking_sigma, 0.01, 100.0, "rad/s", "yaw_rate_tracking's sigma: 1 is the paper's kernel (ours)"});
  f.push_back({r + "track_stand_yaw_rate_sigma", &w.track_stand_yaw_rate_sigma, 0.0, 100.0, "rad/s", "yaw_rate_tracking's sigma while the command is a track-stand; 0 = yaw_rate_tracking_sigma (ours)"});
  f.push_back({r + "posture_tracking_sigma", &w.posture_tracking_sigma, 0.01, 100.0, "rad", "posture_tracking's sigma: 1 is the paper's kernel (ours)"});
  f.push_back({r + "contact_force_threshold", &w.contact_force_threshold, 0.0, 1e6, "N", "contact force penalty starts here"});
  f.push_back({r + "speed_limit_threshold", &w.speed_limit_threshold, 0.0, 100.0, "m/s", "speed penalty starts here"});
  f.push_back({r + "stunt_speed_limit_threshold", &w.stunt_speed_limit_threshold, 0.0, 100.0, "m/s", "in stunt mode the penalty starts at the lower threshold (ours)"});
}

// domain randomization
void RandomizationFields(Fields& f, TaskConfig& c, const std::string& prefix) {
  const std::string d = prefix + "randomization.";
  auto& dr = c.randomization;
  AddRandom(f, d + "mass", dr.mass, 0.1, 10.0, "added mass ratio");
  AddRandom(f, d + "friction", dr.friction, 0.0, 10.0, "friction coefficient scale");
  AddRandom(f, d + "motor_strength", dr.motor_strength, 0.0, 10.0, "motor strength ratio");
  AddRandom(f, d + "gains", dr.gains, 0.01, 10.0, "actuator gain scale");
  f.push_back({d + "action_delay", &dr.action_delay, 0, 0, "-", "action delay U{0, 1} steps"});
  f.push_back({d + "action_delay_unit", common::BindEnum(&dr.action_delay_unit, {"policy", "physics"}), 0, 0, "-", "policy (0 or 20 ms) or physics (0 or 5 ms) steps"});
  f.push_back({d + "observation_noise", &dr.observation_noise, 0, 0, "-", "add observation noise"});
  f.push_back({d + "noise_free_share", &dr.noise_free_share, 0.0, 1.0, "-", "share of episodes without observation noise (ours; 0 = every episode has it)"});
  f.push_back({d + "noise_joint_pos", &dr.noise_joint_pos, 0.0, 10.0, "rad", "joint position noise N(0, s)"});
  f.push_back({d + "noise_joint_vel", &dr.noise_joint_vel, 0.0, 100.0, "rad/s", "joint velocity noise N(0, s)"});
  f.push_back({d + "noise_ang_vel", &dr.noise_ang_vel, 0.0, 100.0, "rad/s", "angular velocity noise U[-s, s]"});
  f.push_back({d + "noise_gravity", &dr.noise_gravity, 0.0, 1.0, "-", "projected gravity noise U[-s, s]"});
  f.push_back({d + "kicks", &dr.kicks, 0, 0, "-", "push the base now and then"});
  f.push_back({d + "kick_speed", &dr.kick_speed, 0.0, 10.0, "m/s", "push U[-s, s] per horizontal axis"});
  AddRange(f, d + "kick_interval", dr.kick_interval, 0.02, 600.0, "s", "time between pushes");
}

// the action mapping and the observation
void ActionFields(Fields& f, TaskConfig& c, const std::string& prefix) {
  const std::string a = prefix + "actions.";
  f.push_back({a + "clip", &c.actions.clip, 0.1, 100.0, "-", "policy actions are clipped to +-clip"});
  f.push_back({a + "scale_upper_body", &c.actions.scale[0], 0.0, 10.0, "rad", "upper-body target = nominal + scale * a"});
  f.push_back({a + "scale_lower_body", &c.actions.scale[1], 0.0, 10.0, "rad", "lower-body target = nominal + scale * a"});
  f.push_back({a + "scale_fork", &c.actions.scale[2], 0.0, 10.0, "rad", "fork target = scale * a"});
  f.push_back({a + "scale_rear_wheel", &c.actions.scale[3], 0.0, 1000.0, "rad/s", "rear wheel rate target = scale * a"});
  f.push_back({a + "command_feedforward", &c.actions.command_feedforward, 0, 0, "-", "driving mode: targets start from the command (boing posture, rear wheel at the speed) instead of the nominal (ours)"});

  f.push_back({prefix + "observations.heading", &c.observations.heading, 0, 0, "-",
               "actor also sees sin, cos of its heading in the trigger frame (ours)"});
}

// the curriculum
void CurriculumFields(Fields& f, TaskConfig& c, const std::string& prefix) {
  const std::string h = prefix + "curriculum.";
  auto& cu = c.curriculum;
  f.push_back({h + "height_start", &cu.height_start, 0.05, 1.0, "-", "guideline height scale at the start, 1 = no curriculum"});
  f.push_back({h + "margin_start", &cu.margin_start, 1.0, 10.0, "-", "margin factor at the start, back to 1 at the end"});
  f.push_back({h + "threshold_start", &cu.threshold_start, 1.0, 10.0, "-", "key-orientation threshold factor at the start"});
  f.push_back({h + "length_start", &cu.length_start, 0.01, 1.0, "-", "fraction of the waypoints kept at the start, all at the end"});
  f.push_back({h + "assist_torque_start", &cu.assist_torque_start, 0.0, 1e4, "N m", "nose-up torque on the base during a sequence at the start, none at the end (ours)"});
  f.push_back({h + "assist_in_flight_only", &cu.assist_in_flight_only, 0, 0, "-", "the assist only while no wheel touches the ground (ours)"});
  f.push_back({h + "height_step", &cu.height_step, 0.001, 1.0, "-", "height scale added at each promotion"});
  f.push_back({h + "promote_at", &cu.promote_at, 0.0, 1.0, "-", "success rate over a window that promotes"});
  f.push_back({h + "demote_below", &cu.demote_below, 0.0, 1.0, "-", "success rate over a window below which the level steps back (ours; 0 = never)"});
  f.push_back({h + "height_min", &cu.height_min, 0.0, 1.0, "-", "lowest level a demotion reaches, below height_start if set (ours; 0 = height_start)"});
  f.push_back({h + "window", &cu.window, 1, 1000000, "-", "triggered stunts per window"});
  f.push_back({h + "eval_episodes", &cu.eval_episodes, 0, 100000, "-", "0: promote on training success; N: on N evaluation episodes (the mean action, ours)"});
  f.push_back({h + "eval_every", &cu.eval_every, 1, 1000000, "-", "iterations between those evaluations"});
}

}  // namespace

Fields TaskFields(TaskConfig& c, const std::string& prefix) {
  Fields f;
  f.push_back({prefix + "method", common::BindEnum(&c.method, {kTaskMethodNames.begin(), kTaskMethodNames.end()}), 0, 0, "-", "lineride, or wasabi for the time-indexed baseline"});
  const std::string b = prefix + "wasabi.";
  f.push_back({b + "interval_s", &c.wasabi.interval_s, 0.005, 10.0, "s", "baseline: time between reference waypoints"});
  f.push_back({b + "tracking", &c.wasabi.tracking, 0.0, 1e6, "1/s", "baseline: exp(-|x - r(t)|^2 / sigma^2)"});
  f.push_back({b + "tracking_sigma", &c.wasabi.tracking_sigma, 0.001, 10.0, "m", "baseline: tracking reward width"});
  f.push_back({b + "hold_s", &c.wasabi.hold_s, 0.0, 60.0, "s", "baseline: the reference waits at its end this long"});
  EpisodeFields(f, c, prefix);
  CommandFields(f, c, prefix);
  RewardFields(f, c, prefix);
  RandomizationFields(f, c, prefix);
  ActionFields(f, c, prefix);
  CurriculumFields(f, c, prefix);
  return f;
}

void ValidateTaskConfig(const TaskConfig& config, const std::string& origin) {
  TaskConfig c = config;
  const Fields fields = TaskFields(c);
  common::CheckFieldRanges(fields, origin);
  // every range's lower end must not exceed its upper end
  for (std::size_t i = 0; i + 1 < fields.size(); ++i) {
    const Field& lo = fields[i];
    const Field& hi = fields[i + 1];
    if (lo.key.size() > 4 && lo.key.ends_with(".min") && hi.key.ends_with(".max") &&
        lo.key.substr(0, lo.key.size() - 4) == hi.key.substr(0, hi.key.size() - 4)) {
      const double a = *std::get<double*>(lo.value), b = *std::get<double*>(hi.value);
      if (a > b)
        throw common::ConfigError(origin + ": " + lo.key + " (" + common::FormatNumber(a) +
                                  ") must not exceed " + hi.key + " (" + common::FormatNumber(b) +
                                  ")");
    }
  }
}

TaskConfig OverrideTask(TaskConfig task, const std::string& path) {
  const TaskConfig before = task;
  common::ParseFields(common::ReadFile(path, "the task override", "a YAML file with a task: section",
                                        common::kTextFileLimit),
                      TaskFields(task), path, "configs/train.yaml");
  ValidateTaskConfig(task, path);
  if (task.method != before.method || task.observations.heading != before.observations.heading)
    throw common::ConfigError(path + ": task.method and task.observations set the policy's "
                              "inputs; leave them out of an override");
  return task;
}

TaskConfig ParseTaskConfig(const std::string& yaml_text, const std::string& origin) {
  TaskConfig c;
  common::ParseFields(yaml_text, TaskFields(c), origin, "configs/train.yaml");
  ValidateTaskConfig(c, origin);
  return c;
}

std::string FormatTaskConfig(const TaskConfig& config) {
  TaskConfig c = config;
  return common::FormatFields(TaskFields(c),
                              "# LineRides task configuration. Units in the comments; keys left "
                              "out keep their defaults.\n");
}

}  // namespace rl
