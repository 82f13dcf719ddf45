#include "service/deployment.h"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "common/fields.h"
#include "rl/random.h"
#include "rl/robots/registry.h"
#include "rl/runner.h"
#include "umv_model/params.h"

namespace service {
namespace {

// one field of a driving command: finite and inside [lo, hi], else the reason it is refused
std::optional<std::string> CheckField(const char* name, double v, double lo, double hi,
                                      const char* unit) {
  if (!std::isfinite(v))
    return fmt::format("{} is {}: refused (the command in effect stays)", name, v);
  if (v < lo || v > hi)
    return fmt::format("{} {} {} is outside [{}, {}]: refused (the command in effect stays)", name,
                       v, unit, lo, hi);
  return std::nullopt;
}

}  // namespace

std::string Lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

StuntPolicy LoadStuntPolicy(const std::string& path) {
  namespace fs = std::filesystem;
  StuntPolicy p;
  p.path = path;
  p.policy = rl::LoadPolicy(path);
  p.task = rl::PolicyTask(p.policy, path);
  const int num_obs = rl::kUmvObs.With(p.task.observations.heading, false).size;
  if (p.policy.num_obs() != num_obs || p.policy.num_actions() != 4)
    throw common::ConfigError(fmt::format(
        "{}: the policy takes {} observations and gives {} actions; the LineRides UMV task "
        "needs {} and 4: use a policy trained by umv train",
        path, p.policy.num_obs(), p.policy.num_actions(), num_obs));
  const std::string file = p.policy.stunt_file;
  if (file.empty() || !fs::exists(file))
    throw common::ConfigError(
        fmt::format("{}: its stunt file '{}' does not exist: run umv serve from the repository "
                    "root (stunt files are named relative to it)",
                    path, p.policy.stunt_file));
  p.stunt = std::make_shared<const rl::StuntSpec>(rl::LoadStunt(file));
  p.stunt_file = file;
  p.key = Lowercase(fs::path(file).stem().string());
  return p;
}

Deployment::Deployment(std::vector<StuntPolicy> policies, const DeploymentConfig& config)
    : policies_(std::move(policies)), config_(config) {
  if (policies_.empty()) throw common::ConfigError("umv serve: give at least one --policy");
  rl::TaskConfig task = policies_.front().task;  // a copy: it gains the heading below
  limits_.speed_min(task.commands.speed.min);
  limits_.speed_max(task.commands.speed.max);
  limits_.yaw_rate_min(task.commands.yaw_rate.min);
  limits_.yaw_rate_max(task.commands.yaw_rate.max);
  limits_.rho_min(task.commands.posture.min);
  limits_.rho_max(task.commands.posture.max);
  for (std::size_t i = 1; i < policies_.size(); ++i) {
    const StuntPolicy& p = policies_[i];
    for (std::size_t j = 0; j < i; ++j)
      if (policies_[j].key == p.key ||
          Lowercase(policies_[j].stunt->name) == Lowercase(p.stunt->name))
        throw common::ConfigError(
            fmt::format("{} and {}: both are for stunt {}; give one "
                        "policy per stunt",
                        policies_[j].path, p.path, p.stunt->name));
    // one environment serves every policy: its action mapping must be the same (but for the
    // driving feed-forward, switched with the policy that drives), and it observes the
    // heading when any policy does (the others take the first 25 numbers)
    const rl::TaskConfig& t = p.task;
    if (t.actions.clip != task.actions.clip || t.actions.scale != task.actions.scale)
      throw common::ConfigError(fmt::format(
          "{}: task.actions differs from {}'s; one service runs policies trained with the "
          "same action mapping",
          p.path, policies_.front().path));
    task.observations.heading = task.observations.heading || t.observations.heading;
    // accepted commands: what every policy was trained on
    limits_.speed_min(std::max(limits_.speed_min(), t.commands.speed.min));
    limits_.speed_max(std::min(limits_.speed_max(), t.commands.speed.max));
    limits_.yaw_rate_min(std::max(limits_.yaw_rate_min(), t.commands.yaw_rate.min));
    limits_.yaw_rate_max(std::min(limits_.yaw_rate_max(), t.commands.yaw_rate.max));
    limits_.rho_min(std::max(limits_.rho_min(), t.commands.posture.min));
    limits_.rho_max(std::min(limits_.rho_max(), t.commands.posture.max));
  }

  // the task in deployment mode: commands and triggers from outside, no time limit
  rl::LineRideOptions options;
  options.auto_trigger = false;
  options.auto_commands = false;
  options.time_limit = false;
  options.randomize = config_.randomize;
  options.record_events = true;
  env_ = std::make_unique<rl::LineRideEnv>(
      rl::MakeRobot(umv::LoadParamsOrDefaults(config_.params_path)),
      policies_.front().stunt, task, options);
  dt_ = env_->robot().policy_dt();
  // start standing still with the boing at its middle posture
  const rl::DrivingCommand start;
  command_.speed(start.speed);
  command_.yaw_rate(start.yaw_rate);
  command_.rho_upper(start.posture[0]);
  command_.rho_lower(start.posture[1]);
  env_->SetCommand(start);
  const std::uint64_t seed = rl::DeriveSeed(config_.seed, 0);
  env_->Reset(seed);
  if (!config_.record.empty()) {
    std::string source = "umv serve";
    for (const StuntPolicy& p : policies_) source += " --policy " + p.path;
    recording_ = std::make_unique<rl::RecordingWriter>(config_.record, source, dt_,
                                                       env_->robot().BodyShapes(),
                                                       env_->robot().JointNames());
    recorder_.Begin(*env_, 0, seed);
  }
}

void Deployment::CloseRecording() {
  if (!recording_) return;
  if (recorder_.active()) recording_->Append(recorder_.Finish("service stopped"));
  recording_->Close();
  recording_.reset();
}

std::optional<std::string> Deployment::Drive(const linerides::DriveCommand& c) {
  std::optional<std::string> bad =
      CheckField("speed", c.speed(), limits_.speed_min(), limits_.speed_max(), "m/s");
  if (!bad)
    bad = CheckField("yaw_rate", c.yaw_rate(), limits_.yaw_rate_min(), limits_.yaw_rate_max(),
                     "rad/s");
  if (!bad)
    bad = CheckField("rho_upper", c.rho_upper(), limits_.rho_min(), limits_.rho_max(), "rad");
  if (!bad)
    bad = CheckField("rho_lower", c.rho_lower(), limits_.rho_min(), limits_.rho_max(), "rad");
  if (bad) {
    ++health_.drive_rejected();
    return bad;
  }
  command_ = c;
  env_->SetCommand(rl::DrivingCommand{c.speed(), c.yaw_rate(), {c.rho_upper(), c.rho_lower()}});
  ++health_.drive_accepted();
  return std::nullopt;
}

int Deployment::FindStunt(const std::string& name) const {
  const std::string key = Lowercase(name);
  for (std::size_t i = 0; i < policies_.size(); ++i)
    if (policies_[i].key == key || Lowercase(policies_[i].stunt->name) == key)
      return static_cast<int>(i);
  return -1;
}

std::vector<std::string> Deployment::stunt_names() const {
  std::vector<std::string> names;
  for (const StuntPolicy& p : policies_) names.push_back(p.stunt->name);
  return names;
}

std::optional<std::string> Deployment::Stunt(const linerides::StuntCommand& c) {
  std::optional<std::string> refused;
  const int index = FindStunt(c.stunt());
  if (c.request_id().empty()) {
    refused = "request_id is empty: give every stunt command a unique request id";
  } else if (index < 0) {
    std::string known;
    for (const StuntPolicy& p : policies_) known += (known.empty() ? "" : ", ") + p.key;
    refused = fmt::format("unknown stunt '{}': this service runs {}", c.stunt(), known);
  } else if (pending_) {
    refused = fmt::format("stunt {} (request {}) is still running: wait for its result",
                          pending_->stunt, pending_->command.request_id());
  }
  if (refused) {
    ++health_.stunts_rejected();
    return refused;
  }
  // switch to the stunt's policy while driving, then trigger
  if (index != active_) {
    const StuntPolicy& p = policies_[static_cast<std::size_t>(index)];
    env_->SetStunt(p.stunt);
    env_->SetCommandFeedforward(p.task.actions.command_feedforward);
    active_ = index;
  }
  env_->TriggerStunt();
  pending_ = PendingStunt{c, policies_[static_cast<std::size_t>(index)].stunt->name, sim_time_};
  ++health_.stunts_accepted();
  return std::nullopt;
}

linerides::StuntResult Deployment::MakeResult(const rl::StuntEvent* end,
                                              const std::string& reason) const {
  linerides::StuntResult r;
  r.client_id(pending_->command.client_id());
  r.request_id(pending_->command.request_id());
  r.stunt(pending_->stunt);
  r.success(end != nullptr && end->type == rl::StuntEvent::Type::kSucceeded);
  r.failure_reason(r.success()      ? std::string()
                   : end != nullptr ? std::string(rl::StuntFailureName(end->failure))
                                    : reason);
  r.trigger_time(pending_->trigger_time);
  r.end_time(sim_time_);
  r.waypoints_total(static_cast<int32_t>(env_->active_stunt().waypoints.size()));
  if (end != nullptr) {
    const rl::StuntMetrics& m = end->metrics;
    r.duration(m.duration);
    r.apex_height(m.apex_height);
    r.airborne_length(m.airborne_length);
    r.airborne_time(m.airborne_time);
    r.pitch_at_15cm_valid(m.pitch_at_15cm_valid);
    r.pitch_at_15cm_deg(m.pitch_at_15cm_deg);
    r.mean_distance(m.mean_distance);
    r.max_distance(m.max_distance);
    r.traveled(m.traveled);
    r.waypoints_reached(m.waypoints_reached);
    r.waypoints_total(m.waypoints_total);
  } else {
    r.duration(sim_time_ - pending_->trigger_time);
  }
  return r;
}

std::optional<linerides::StuntResult> Deployment::AbortStunt(const std::string& reason) {
  if (!pending_) return std::nullopt;
  linerides::StuntResult r = MakeResult(nullptr, reason);
  pending_.reset();
  return r;
}

void Deployment::ResetRobot(const std::string& reason) {
  ++health_.resets();
  const std::uint64_t seed = rl::DeriveSeed(config_.seed, health_.resets());
  if (recording_) recording_->Append(recorder_.Finish(reason));
  env_->Reset(seed);
  if (recording_) recorder_.Begin(*env_, static_cast<int>(health_.resets()), seed);
}

StepOutput Deployment::Step() {
  // the active policy on the current observation
  const std::span<const float> action =
      actor_.Act(policies_[static_cast<std::size_t>(active_)].policy, *env_, /*leading=*/true);
  StepOutput out;
  if (config_.push_at >= 0.0 && sim_time_ >= config_.push_at) {
    env_->robot().Kick(Eigen::Vector3d(0.0, config_.push_speed, config_.push_speed));
    out.pushed = config_.push_speed;
    config_.push_at = -1.0;  // once
  }
  const int falls_before = env_->episode().falls;
  rl::EnvStep s;
  bool bad_action = false;
  try {
    s = env_->Step(action);
  } catch (const std::invalid_argument&) {
    bad_action = true;  // a non-finite action: the state had already gone bad
    s.terminated = true;
  }
  sim_time_ += dt_;
  ++health_.steps();

  // the stunt's end: exactly one result per accepted stunt
  std::optional<rl::StuntEvent> end;
  for (const rl::StuntEvent& e : env_->events())
    if (e.type == rl::StuntEvent::Type::kSucceeded || e.type == rl::StuntEvent::Type::kFailed)
      end = e;
  if (recording_) recorder_.Step(*env_, env_->events());
  env_->ClearEvents();
  if (pending_ && (end || s.terminated)) {
    // no end event only when the env refused a non-finite action: a blow-up
    out.result = MakeResult(end ? &*end : nullptr, std::string(rl::StuntFailureName(rl::StuntFailure::kBlowUp)));
    pending_.reset();
  }

  // a termination resets the robot, and the status says why
  if (s.terminated) {
    std::string why;
    if (bad_action || (end && end->failure == rl::StuntFailure::kBlowUp)) {
      ++health_.blow_ups();
      why = bad_action ? "simulation blow-up (the policy's action was not finite)"
                       : "simulation blow-up during a stunt";
    } else if (env_->episode().falls > falls_before) {
      ++health_.falls();
      why = "the robot fell";
    } else if (end && end->type == rl::StuntEvent::Type::kFailed) {
      why = fmt::format("stunt failed ({}), which ends the episode",
                        rl::StuntFailureName(end->failure));
    } else {
      ++health_.blow_ups();
      why = "simulation blow-up";
    }
    ResetRobot(why);
    out.reset_reason = fmt::format("{}: robot reset (reset {})", why, health_.resets());
  }
  return out;
}

void Deployment::FillState(linerides::RobotState& st) const {
  const rl::BaseState b = env_->robot().base();
  st.step(health_.steps());
  st.sim_time(sim_time_);
  st.episode(static_cast<uint32_t>(health_.resets()));
  st.position({b.position.x(), b.position.y(), b.position.z()});
  st.orientation({b.orientation.w(), b.orientation.x(), b.orientation.y(), b.orientation.z()});
  st.linear_velocity({b.linear_velocity.x(), b.linear_velocity.y(), b.linear_velocity.z()});
  st.angular_velocity({b.angular_velocity.x(), b.angular_velocity.y(), b.angular_velocity.z()});
  std::array<double, 3> q{};
  std::array<double, 4> qd{};
  env_->robot().ReadJoints(q, qd);
  st.joint_positions(q);
  st.joint_velocities(qd);
  const bool stunt = env_->mode() == rl::Mode::kStunt;
  st.mode(stunt ? linerides::MODE_STUNT : linerides::MODE_DRIVING);
  st.active_stunt(policies_[static_cast<std::size_t>(active_)].stunt->name);
  st.active_request_id(pending_ ? pending_->command.request_id() : std::string());
  st.waypoint_index(stunt ? env_->tracker().goal() : -1);
  st.waypoint_total(static_cast<int32_t>(env_->active_stunt().waypoints.size()));
  st.traveled(stunt ? env_->tracker().traveled() : 0.0);
  st.command_speed(command_.speed());
  st.command_yaw_rate(command_.yaw_rate());
  st.command_rho_upper(command_.rho_upper());
  st.command_rho_lower(command_.rho_lower());
  st.command_client_id(command_.client_id());
  st.command_seq(command_.seq());
}

}  // namespace service
