#include "rl/tasks/lineride.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "lineride_detail.h"

namespace rl {

using namespace lineride_detail;  // NOLINT: this file's own helpers

double CurriculumLeft(const CurriculumConfig& c, double level) {
  return c.height_start < 1.0 ? std::clamp((1.0 - level) / (1.0 - c.height_start), 0.0, 1.0) : 0.0;
}

StuntSpec StuntAtLevel(const StuntSpec& stunt, const CurriculumConfig& c, double level) {
  StuntSpec out = ScaleStuntHeight(stunt, level);
  const double left = CurriculumLeft(c, level);
  out.margin *= 1.0 + (c.margin_start - 1.0) * left;
  const std::size_t n = out.waypoints.size();
  const auto keep = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::ceil(static_cast<double>(n) * (1.0 - (1.0 - c.length_start) * left) - 1e-9)),
      1, n);
  if (keep < n) {
    out.waypoints.resize(keep);
    std::vector<KeyOrientation> keys;
    for (const KeyOrientation& k : out.key_orientations) {
      if (k.kind == KeyOrientationKind::kPosition && k.waypoint >= static_cast<int>(keep)) break;
      keys.push_back(k);
    }
    while (!keys.empty() && keys.back().kind == KeyOrientationKind::kSequence) keys.pop_back();
    out.key_orientations = std::move(keys);
  }
  for (KeyOrientation& k : out.key_orientations)
    k.threshold = std::min(std::numbers::pi, k.threshold * (1.0 + (c.threshold_start - 1.0) * left));
  return out;
}

MirrorSymmetry LineRidesMirror(const ObsLayout& l) {
  MirrorSymmetry m;
  m.obs_sign.assign(static_cast<std::size_t>(l.size), 1.0f);
  for (int i : {l.joint_pos + 2, l.joint_vel + 2, l.ang_vel + 0, l.ang_vel + 2, l.gravity + 1,
                l.last_action + 2, l.yaw_rate_cmd, l.stunt_pos + 1})
    m.obs_sign[static_cast<std::size_t>(i)] = -1.0f;
  if (l.heading >= 0) m.obs_sign[static_cast<std::size_t>(l.heading)] = -1.0f;
  m.action_sign.assign(static_cast<std::size_t>(l.num_actions), 1.0f);
  m.action_sign[2] = -1.0f;
  m.gate = l.mode;
  return m;
}

std::optional<MirrorSymmetry> LineRideEnv::Mirror() const {
  return LineRidesMirror(layout_);
}

LineRideEnv::LineRideEnv(std::unique_ptr<Robot> robot, std::shared_ptr<const StuntSpec> stunt,
                         const TaskConfig& config, const LineRideOptions& options)
    : robot_(std::move(robot)),
      stunt_(std::move(stunt)),
      active_stunt_(stunt_),
      baseline_(IsBaseline(config)),
      config_(config),
      options_(options),
      dt_(robot_->policy_dt()),
      max_steps_(static_cast<int>(std::lround(config.episode.length_s / robot_->policy_dt()))),
      tracker_(*stunt_),
      layout_(ObsLayout::Of(*robot_, config.observations.heading, baseline_)),
      obs_(static_cast<std::size_t>(layout_.capacity), 0.0f),
      joint_positions_(static_cast<std::size_t>(robot_->num_joint_positions())),
      joint_velocities_(static_cast<std::size_t>(robot_->num_joint_velocities())) {
  // the observation takes the robot's sizes; the action mapping (task.actions' four scales)
  // and the driving command's posture (two entries) are the UMV's
  if (robot_->num_actions() != 4 || robot_->num_posture() != 2 ||
      robot_->num_joint_positions() < 3 || robot_->num_joint_velocities() < 3)
    throw std::invalid_argument(
        "LineRideEnv: the task maps 4 actions (task.actions.scale_*) and a 2-entry posture "
        "command, and mirrors the third joint (the steering); this robot has " +
        std::to_string(robot_->num_actions()) + " actions, " +
        std::to_string(robot_->num_posture()) + " posture entries and " +
        std::to_string(robot_->num_joint_positions()) + " observed joint positions and " +
        std::to_string(robot_->num_joint_velocities()) + " velocities");
  ValidateTaskConfig(config_, "task configuration");
  robot_->DefaultTargets(default_targets_);
  ApplyLevel(1.0);  // the stunt as the file has it (and the baseline's reference of it)
  Reset(1);
}

void LineRideEnv::SampleCommands(bool all) {
  const auto& c = config_.commands;
  if (all || time_ >= next_speed_) {
    // one draw decides a track-stand, with no draw at all when there are none (the paper's
    // stream of commands stays as it was)
    standing_ = c.standing_share > 0.0 && rng_.Uniform(0.0, 1.0) < c.standing_share;
    if (standing_) {
      command_.speed = 0.0;
    } else if (c.backward_share > 0.0 && c.speed.min < 0.0 && c.speed.max > 0.0) {
      const bool backward = rng_.Uniform(0.0, 1.0) < c.backward_share;
      command_.speed = backward ? rng_.Uniform(c.speed.min, 0.0) : rng_.Uniform(0.0, c.speed.max);
    } else {
      command_.speed = Sample(rng_, c.speed);
    }
    next_speed_ = time_ + Sample(rng_, c.speed_interval);
  }
  if (all || time_ >= next_yaw_rate_) {
    command_.yaw_rate = Sample(rng_, c.yaw_rate);
    next_yaw_rate_ = time_ + Sample(rng_, c.yaw_rate_interval);
  }
  if (standing_) command_.yaw_rate = 0.0;
  const double backward_turn = c.backward_yaw_rate;
  if (backward_turn > 0.0 && command_.speed < 0.0)
    command_.yaw_rate = std::clamp(command_.yaw_rate, -backward_turn, backward_turn);
  if (all || time_ >= next_posture_) {
    command_.posture = {Sample(rng_, c.posture), Sample(rng_, c.posture)};
    next_posture_ = time_ + Sample(rng_, c.posture_interval);
  }
}

void LineRideEnv::Reset(std::uint64_t seed) {
  rng_.Seed(seed);
  const auto& dr = config_.randomization;
  const bool rand = options_.randomize;
  // the episode's physics and start
  randomization_.mass_scale = SampleScale(rng_, dr.mass, rand);
  randomization_.friction_scale = SampleScale(rng_, dr.friction, rand);
  randomization_.motor_strength = SampleScale(rng_, dr.motor_strength, rand);
  randomization_.gain_scale = SampleScale(rng_, dr.gains, rand);
  const int delay = rand && dr.action_delay ? rng_.UniformInt(0, 1) : 0;
  const bool physics_delay = dr.action_delay_unit == DelayUnit::kPhysics;
  randomization_.action_delay_steps = physics_delay ? 0 : delay;
  randomization_.action_delay_physics_steps = physics_delay ? delay : 0;
  // (drawn only when some episodes go without noise: the other runs keep their streams)
  observation_noise_ = rand && dr.observation_noise &&
                       !(dr.noise_free_share > 0.0 && rng_.Uniform(0.0, 1.0) < dr.noise_free_share);
  RobotStart start;
  start.yaw = rng_.Uniform(-std::numbers::pi, std::numbers::pi);
  start.speed = Sample(rng_, config_.episode.initial_speed);

  // modes, commands and timers
  time_ = 0.0;
  steps_ = 0;
  mode_ = Mode::kDriving;
  tracker_.Abort();
  attempts_ = 0;
  result_recorded_ = false;
  settling_ = false;
  style_valid_ = false;
  standing_ = false;
  stunt_requested_ = false;
  if (options_.auto_commands) SampleCommands(true);
  // the robot is placed once its first commands are known (they read nothing of it)
  if (options_.auto_commands && config_.episode.start_at_command) start.speed = command_.speed;
  robot_->Reset(start, randomization_);
  next_switch_ = Sample(rng_, config_.episode.switch_s);
  next_kick_ = Sample(rng_, dr.kick_interval);
  last_action_.fill(0.0f);
  terms_.fill(0.0);
  stats_ = EpisodeStats{};
  stats_.term_sums.assign(kNumRewardTerms, 0.0);
  events_.clear();
  ComputeObservation(robot_->base());
}

void LineRideEnv::SetCommand(const DrivingCommand& command) { command_ = command; }


// The policy action, checked and clipped, as the robot's targets: the paper's mapping from
// the nominal pose, or in driving mode with command_feedforward from the command; then the
// assist curriculum's nose-up torque (about the base's -y axis) while a sequence is tracked
// (and, with assist_in_flight_only, no wheel was on the ground after the last step).
std::array<float, 4> LineRideEnv::ApplyAction(std::span<const float> action,
                                              std::array<double, 4>& targets) {
  if (action.size() != 4)
    throw std::invalid_argument("LineRideEnv::Step: expected 4 action entries, got " +
                                std::to_string(action.size()));
  std::array<float, 4> a{};
  targets = default_targets_;
  if (config_.actions.command_feedforward && mode_ == Mode::kDriving)
    robot_->CommandTargets(command_.speed, command_.posture, targets);
  const float clip = static_cast<float>(config_.actions.clip);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(action[i]))
      throw std::invalid_argument("LineRideEnv::Step: non-finite action " + std::to_string(i));
    a[i] = std::clamp(action[i], -clip, clip);
    targets[i] += config_.actions.scale[i] * static_cast<double>(a[i]);
  }
  if (assist_torque_ > 0.0 && mode_ == Mode::kStunt && !baseline_ && tracker_.in_sequence() &&
      (!config_.curriculum.assist_in_flight_only || robot_->Airborne()))
    robot_->SetBaseTorque(-assist_torque_ * (robot_->base().orientation * Vec3::UnitY()));
  else
    robot_->SetBaseTorque(Vec3::Zero());
  return a;
}

// driving mode: command tracking (per second), falls, and the trigger
void LineRideEnv::DrivingStep(const BaseState& b, EnvStep& out) {
  const double speed = ForwardSpeed(b);
  const double yaw_rate = b.angular_velocity.z();
  std::array<double, 2> posture{};
  robot_->ReadPosture(posture);
  const double dv = speed - command_.speed;
  const double dw = yaw_rate - command_.yaw_rate;
  const double dp0 = posture[0] - command_.posture[0], dp1 = posture[1] - command_.posture[1];
  tracking_ = DrivingTracking{dv, dw, {dp0, dp1}};
  RewardInputs in{config_.rewards, *robot_, b};
  in.tracking = tracking_;
  in.track_stand = command_.speed == 0.0 && command_.yaw_rate == 0.0;
  in.backward = command_.speed < 0.0;
  AddRewardTerms(RewardPhase::kDriving, in, dt_, terms_);
  ++stats_.driving_steps;
  stats_.speed_error_sum += std::abs(dv);
  stats_.yaw_rate_error_sum += std::abs(dw);
  if (robot_->BodyOnGround() || std::abs(RollOf(b.orientation)) > config_.episode.fall_roll) {
    ++stats_.falls;
    if (settling_) ResolveSettling(true);
    out.terminated = true;
  } else if (settling_ && time_ >= settle_until_ - 0.5 * dt_) {  // (sums of dt drift)
    ResolveSettling(false);
  } else {
    if (options_.auto_trigger && time_ >= next_switch_) RequestStunt();
    const double wait = config_.episode.trigger_max_wait_s;
    if (stunt_requested_ && (TriggerAllowed(speed, yaw_rate) ||
                             (wait > 0.0 && time_ - request_time_ >= wait - 0.5 * dt_)))
      StartStunt();
  }
}

EnvStep LineRideEnv::Step(std::span<const float> action) {
  const auto& dr = config_.randomization;
  EnvStep out;
  terms_.fill(0.0);
  tracking_ = DrivingTracking{};
  style_valid_ = false;

  std::array<double, 4> targets{};
  const std::array<float, 4> a = ApplyAction(action, targets);
  const bool healthy = robot_->Step(targets);
  time_ += dt_;
  ++steps_;

  BaseState b;  // after the pushes: what rewards and the observation see
  if (!healthy) {
    // a blow-up ends the episode; the robot is reset by the next Reset
    if (mode_ == Mode::kStunt) EndStunt(false, StuntFailure::kBlowUp, -1, -1, 0.0);
    out.terminated = true;
  } else {
    if (options_.randomize && dr.kicks && time_ >= next_kick_) {
      robot_->Kick(Vec3(rng_.Uniform(-dr.kick_speed, dr.kick_speed),
                        rng_.Uniform(-dr.kick_speed, dr.kick_speed), 0.0));
      next_kick_ = time_ + Sample(rng_, dr.kick_interval);
    }
    b = robot_->base();
    RewardInputs in{config_.rewards, *robot_, b, a, last_action_, targets};
    in.stunt_mode = mode_ == Mode::kStunt;
    AddRewardTerms(RewardPhase::kEveryStep, in, dt_, terms_);
    if (options_.auto_commands) SampleCommands(false);
    if (mode_ == Mode::kDriving) DrivingStep(b, out);
    else if (baseline_) StepBaselineStunt(b, out);
    else StuntModeStep(b, out);
  }

  // the episode's end, and the reward: the sum of the terms
  if (!out.terminated && options_.time_limit && steps_ >= max_steps_) {
    out.time_out = true;
    if (mode_ == Mode::kStunt) EndStunt(false, StuntFailure::kEpisodeEnd, tracker_.goal(), -1, 0.0);
  }
  if (out.terminated) terms_[kTerminationTerm] = config_.rewards.termination;
  double reward = 0.0;
  for (int k = 0; k < kNumRewardTerms; ++k) {
    reward += terms_[static_cast<std::size_t>(k)];
    stats_.term_sums[static_cast<std::size_t>(k)] += terms_[static_cast<std::size_t>(k)];
  }
  out.reward = static_cast<float>(reward);
  stats_.total_return += reward;
  stats_.length = steps_;
  stats_.time_out = out.time_out;
  last_action_ = a;
  if (healthy) ComputeObservation(b);
  return out;
}

void LineRideEnv::ComputeObservation(const BaseState& b) {
  const auto& dr = config_.randomization;
  const bool noise = observation_noise_;
  const Eigen::Matrix3d R = b.orientation.toRotationMatrix();
  std::vector<double>& q = joint_positions_;
  std::vector<double>& qd = joint_velocities_;
  robot_->ReadJoints(q, qd);
  const ObsLayout& l = layout_;
  const Vec3 ang_vel = R.transpose() * b.angular_velocity;
  const Vec3 gravity = R.transpose() * Vec3(0, 0, -1);

  // proprioception with the paper's observation noise
  auto put = [&](int i, double v) { obs_[static_cast<std::size_t>(i)] = static_cast<float>(v); };
  for (int i = 0; i < l.num_joint_positions; ++i)
    put(l.joint_pos + i, q[static_cast<std::size_t>(i)] + (noise ? rng_.Normal(dr.noise_joint_pos) : 0.0));
  for (int i = 0; i < l.num_joint_velocities; ++i)
    put(l.joint_vel + i, qd[static_cast<std::size_t>(i)] + (noise ? rng_.Normal(dr.noise_joint_vel) : 0.0));
  for (int i = 0; i < 3; ++i)
    put(l.ang_vel + i,
        ang_vel[i] + (noise ? rng_.Uniform(-dr.noise_ang_vel, dr.noise_ang_vel) : 0.0));
  for (int i = 0; i < 3; ++i)
    put(l.gravity + i,
        gravity[i] + (noise ? rng_.Uniform(-dr.noise_gravity, dr.noise_gravity) : 0.0));
  for (int i = 0; i < l.num_actions; ++i)
    obs_[static_cast<std::size_t>(l.last_action + i)] = last_action_[static_cast<std::size_t>(i)];

  // mode, commands (masked in stunt mode) and x_stunt (zero in driving mode)
  const bool stunt = mode_ == Mode::kStunt;
  put(l.mode, stunt ? 1.0 : 0.0);
  put(l.speed_cmd, stunt ? 0.0 : command_.speed);
  put(l.yaw_rate_cmd, stunt ? 0.0 : command_.yaw_rate);
  put(l.posture_cmd, stunt ? 0.0 : command_.posture[0]);
  put(l.posture_cmd + 1, stunt ? 0.0 : command_.posture[1]);
  const Vec3 x = stunt ? StuntPositionOf(b) : Vec3::Zero();
  for (int i = 0; i < 3; ++i) put(l.stunt_pos + i, x[i]);
  if (l.heading >= 0) {
    const double yaw = stunt ? HeadingYaw(StuntOrientationOf(b)) : 0.0;
    put(l.heading, stunt ? std::sin(yaw) : 0.0);
    put(l.heading + 1, stunt ? std::cos(yaw) : 0.0);
  }
  if (l.phase >= 0)
    put(l.phase, stunt ? (time_ - trigger_time_) / reference_->duration() : 0.0);

  // privileged state for the critic
  auto priv = [&](int i, double v) {
    privileged_[static_cast<std::size_t>(i)] = static_cast<float>(v);
  };
  const Vec3 lin_vel = R.transpose() * b.linear_velocity;
  for (int i = 0; i < 3; ++i) priv(PrivilegedObs::kLinVel + i, lin_vel[i]);
  priv(PrivilegedObs::kHeight, b.position.z());
  const Vec3 goal = !stunt     ? Vec3::Zero()
                    : baseline_ ? Vec3(reference_->Target(time_ - trigger_time_) - x)
                                : Vec3(active_stunt_->waypoints[static_cast<std::size_t>(tracker_.goal())].p - x);
  for (int i = 0; i < 3; ++i) priv(PrivilegedObs::kGoal + i, goal[i]);
  priv(PrivilegedObs::kTraveled, stunt ? tracker_.traveled() : 0.0);
  priv(PrivilegedObs::kBudget, stunt ? tracker_.distance_budget() : 0.0);
  priv(PrivilegedObs::kSequenceTheta, stunt ? tracker_.sequence_theta() : 0.0);
  priv(PrivilegedObs::kFriction, randomization_.friction_scale);
  priv(PrivilegedObs::kMass, randomization_.mass_scale);
  priv(PrivilegedObs::kMotor, randomization_.motor_strength);
  priv(PrivilegedObs::kDelay,
       randomization_.action_delay_steps + randomization_.action_delay_physics_steps);
  priv(PrivilegedObs::kAirborne, robot_->Airborne() ? 1.0 : 0.0);
}

// the structs below are written as their bytes: none has padding
static_assert(sizeof(PhysicsRandomization) == 4 * sizeof(double) + 2 * sizeof(int));
static_assert(sizeof(DrivingCommand) == 4 * sizeof(double));

void LineRideEnv::SaveState(BinaryWriter& out) const {
  robot_->SaveState(out);
  out.Put(level_);
  out.Put(pending_level_);
  tracker_.SaveState(out);
  out.Put(rng_.state());
  out.Put(randomization_);
  out.Put(observation_noise_);
  out.Put(mode_);
  out.Put(time_);
  out.Put(steps_);
  out.Put(command_);
  out.Put(standing_);
  out.Put(stunt_requested_);
  for (double t : {next_speed_, next_yaw_rate_, next_posture_, next_switch_, next_kick_,
                   trigger_time_, trigger_yaw_, request_time_})
    out.Put(t);
  out.PutArray(trigger_position_.data(), 3);
  out.Put(attempts_);
  out.Put(result_recorded_);
  out.Put(settling_);
  out.Put(settle_until_);
  PutMetrics(out, settle_metrics_);
  out.Put(style_valid_);
  out.Put(style_);
  out.Put(last_action_);
  out.Put(terms_);
  out.Put(stats_.total_return);
  out.Put(stats_.length);
  out.PutVector(stats_.term_sums);
  for (int v : {stats_.stunts_triggered, stats_.stunts_succeeded, stats_.falls,
                stats_.driving_steps})
    out.Put(v);
  out.Put(stats_.time_out);
  out.Put(stats_.speed_error_sum);
  out.Put(stats_.yaw_rate_error_sum);
  out.PutArray(obs_.data(), obs_.size());
  out.Put(privileged_);
}

void LineRideEnv::LoadState(BinaryReader& in) {
  robot_->LoadState(in);
  const double scale = in.Get<double>();
  pending_level_ = in.Get<double>();
  if (!(scale > 0.0 && scale <= 1.0 && pending_level_ > 0.0 && pending_level_ <= 1.0))
    throw std::invalid_argument("LineRideEnv::LoadState: bad curriculum height scale");
  tracker_.Abort();
  if (scale != level_) ApplyLevel(scale);
  tracker_.LoadState(in);
  rng_.set_state(in.Get<std::array<std::uint64_t, 4>>());
  randomization_ = in.Get<PhysicsRandomization>();
  observation_noise_ = in.Get<bool>();
  mode_ = in.Get<Mode>();
  time_ = in.Get<double>();
  steps_ = in.Get<int>();
  command_ = in.Get<DrivingCommand>();
  standing_ = in.Get<bool>();
  stunt_requested_ = in.Get<bool>();
  for (double* t : {&next_speed_, &next_yaw_rate_, &next_posture_, &next_switch_, &next_kick_,
                    &trigger_time_, &trigger_yaw_, &request_time_})
    *t = in.Get<double>();
  in.GetArray(trigger_position_.data(), 3);
  attempts_ = in.Get<int>();
  result_recorded_ = in.Get<bool>();
  settling_ = in.Get<bool>();
  settle_until_ = in.Get<double>();
  settle_metrics_ = GetMetrics(in);
  style_valid_ = in.Get<bool>();
  style_ = in.Get<std::array<float, StyleState::kTransition>>();
  last_action_ = in.Get<std::array<float, 4>>();
  terms_ = in.Get<std::array<double, kNumRewardTerms>>();
  stats_.total_return = in.Get<double>();
  stats_.length = in.Get<int>();
  stats_.term_sums = in.GetVector<double>();
  if (stats_.term_sums.size() != static_cast<std::size_t>(kNumRewardTerms))
    throw std::invalid_argument("LineRideEnv::LoadState: the state has " +
                                std::to_string(stats_.term_sums.size()) + " reward terms, not " +
                                std::to_string(kNumRewardTerms));
  for (int* v : {&stats_.stunts_triggered, &stats_.stunts_succeeded, &stats_.falls,
                 &stats_.driving_steps})
    *v = in.Get<int>();
  stats_.time_out = in.Get<bool>();
  stats_.speed_error_sum = in.Get<double>();
  stats_.yaw_rate_error_sum = in.Get<double>();
  in.GetArray(obs_.data(), obs_.size());
  privileged_ = in.Get<std::array<float, PrivilegedObs::kSize>>();
  events_.clear();
}

void LineRideEnv::Observe(std::span<float> obs, std::span<float> privileged) const {
  std::copy_n(obs_.begin(), num_obs(), obs.begin());
  std::copy(privileged_.begin(), privileged_.end(), privileged.begin());
}

}  // namespace rl
