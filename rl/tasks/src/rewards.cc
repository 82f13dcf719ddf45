// The reward table (rl/tasks/rewards.h). Each per-second function returns the weight times
// the term's value, in that order of operations: the task multiplies by its step, and the
// sums of the shipped policies' training runs stay the same to the last bit.
#include "rl/tasks/rewards.h"

#include <algorithm>
#include <cmath>

namespace rl {
namespace {

using Phase = RewardPhase;

// a track-stand's and backing up's own kernel widths where set (0 = the usual one)
double Width(bool applies, double own, double usual) { return applies && own > 0.0 ? own : usual; }

double SpeedTracking(const RewardInputs& in, double w) {
  const RewardConfig& c = in.weights;
  const double sv =
      in.tracking.speed_error / Width(in.backward, c.backward_speed_sigma,
                             Width(in.track_stand, c.track_stand_speed_sigma, c.speed_tracking_sigma));
  return w * std::exp(-sv * sv);
}

double YawRateTracking(const RewardInputs& in, double w) {
  const RewardConfig& c = in.weights;
  const double sw = in.tracking.yaw_rate_error /
                    Width(in.track_stand, c.track_stand_yaw_rate_sigma, c.yaw_rate_tracking_sigma);
  return w * std::exp(-sw * sw);
}

double PostureTracking(const RewardInputs& in, double w) {
  const double s = in.weights.posture_tracking_sigma;
  const double d0 = in.tracking.posture_error[0], d1 = in.tracking.posture_error[1];
  return w * std::exp(-(d0 * d0 + d1 * d1) / (s * s));
}

double ActionSmoothness(const RewardInputs& in, double w) {
  double smooth = 0.0;
  for (std::size_t i = 0; i < in.action.size(); ++i) {
    const double d = static_cast<double>(in.action[i] - in.last_action[i]);
    smooth += d * d;
  }
  return w * smooth;
}

double ForkVelocity(const RewardInputs& in, double w) {
  const Bicycle* bike = in.robot.bicycle();
  const double steer = bike ? bike->SteeringRate() : 0.0;
  return w * steer * steer;
}

double ContactForce(const RewardInputs& in, double w) {
  const double over = std::max(in.robot.MaxContactForce() - in.weights.contact_force_threshold, 0.0);
  return w * over * over;
}

double JointLimits(const RewardInputs& in, double w) { return w * in.robot.JointLimitViolations(); }

double SpeedLimit(const RewardInputs& in, double w) {
  const RewardConfig& c = in.weights;
  const double threshold = in.stunt_mode
                               ? std::min(c.speed_limit_threshold, c.stunt_speed_limit_threshold)
                               : c.speed_limit_threshold;
  const double over = std::max(in.base.linear_velocity.head<2>().norm() - threshold, 0.0);
  return w * over * over;
}

double ForkTargetLimit(const RewardInputs& in, double w) {
  const Bicycle* bike = in.robot.bicycle();
  const double excess = bike ? bike->SteeringTargetExcess(in.targets) : 0.0;
  return w * excess * excess;
}

double SpeedError(const RewardInputs& in, double w) { return w * std::abs(in.tracking.speed_error); }

double YawRateError(const RewardInputs& in, double w) { return w * std::abs(in.tracking.yaw_rate_error); }

double PostureError(const RewardInputs& in, double w) {
  const double d0 = in.tracking.posture_error[0], d1 = in.tracking.posture_error[1];
  return w * std::sqrt(d0 * d0 + d1 * d1);
}

}  // namespace

const std::array<RewardTermSpec, kNumRewardTerms>& RewardTerms() {
  using C = RewardConfig;
  static const std::array<RewardTermSpec, kNumRewardTerms> table = {{
      {"line", &C::line, 0.0, 1e6, "1/m", "guideline tracking: -(change of distance to the goal)", Phase::kEvent, nullptr},
      {"key_orientation", &C::key_orientation, 0.0, 1e6, "-", "position-based key orientation: exp(-theta) on reaching its waypoint", Phase::kEvent, nullptr},
      {"sequence_orientation", &C::sequence_orientation, 0.0, 1e6, "1/rad", "sequence-based key orientation: -(change of theta)", Phase::kEvent, nullptr},
      {"stunt_success", &C::stunt_success, -1e6, 1e6, "-", "once per finished stunt", Phase::kEvent, nullptr},
      {"reference_tracking", nullptr, 0.0, 0.0, "1/s", "the baseline's exp(-|x - r(t)|^2 / sigma^2), weighted by wasabi.tracking", Phase::kEvent, nullptr},
      {"speed_tracking", &C::speed_tracking, 0.0, 1e6, "1/s", "exp(-|v - v_cmd|^2 / sigma^2)", Phase::kDriving, SpeedTracking},
      {"yaw_rate_tracking", &C::yaw_rate_tracking, 0.0, 1e6, "1/s", "exp(-|w - w_cmd|^2 / sigma^2)", Phase::kDriving, YawRateTracking},
      {"posture_tracking", &C::posture_tracking, 0.0, 1e6, "1/s", "exp(-|rho - rho_cmd|^2 / sigma^2)", Phase::kDriving, PostureTracking},
      {"action_smoothness", &C::action_smoothness, -1e6, 0.0, "1/s", "|a_t - a_(t-1)|^2", Phase::kEveryStep, ActionSmoothness},
      {"fork_velocity", &C::fork_velocity, -1e6, 0.0, "s/rad^2", "fork rate squared", Phase::kEveryStep, ForkVelocity},
      {"contact_force", &C::contact_force, -1e6, 0.0, "1/(N^2 s)", "max(F - threshold, 0)^2", Phase::kEveryStep, ContactForce},
      {"joint_limits", &C::joint_limits, -1e6, 0.0, "1/s", "per joint outside its limits", Phase::kEveryStep, JointLimits},
      {"speed_limit", &C::speed_limit, -1e6, 0.0, "s/m^2", "max(v - threshold, 0)^2", Phase::kEveryStep, SpeedLimit},
      {"termination", &C::termination, -1e6, 0.0, "-", "once on a failure termination", Phase::kEvent, nullptr},
      {"fork_target_limit", &C::fork_target_limit, -1e6, 0.0, "1/(rad^2 s)", "fork target beyond the fork's stops, squared excess", Phase::kEveryStep, ForkTargetLimit},
      {"speed_error", &C::speed_error, -1e6, 0.0, "1/m", "times |v - v_cmd| in driving mode: a pull toward the speed command at any distance (ours; 0 = off)", Phase::kDriving, SpeedError},
      {"yaw_rate_error", &C::yaw_rate_error, -1e6, 0.0, "s/rad", "times |w - w_cmd| in driving mode: a pull toward the yaw-rate command at any distance (ours; 0 = off)", Phase::kDriving, YawRateError},
      {"posture_error", &C::posture_error, -1e6, 0.0, "1/(rad s)", "times |rho - rho_cmd| in driving mode: a pull toward the posture command at any distance (ours; 0 = off)", Phase::kDriving, PostureError},
  }};
  return table;
}

const std::vector<std::string>& RewardTermNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const RewardTermSpec& t : RewardTerms()) out.emplace_back(t.name);
    return out;
  }();
  return names;
}

void AddRewardTerms(RewardPhase phase, const RewardInputs& in, double dt,
                    std::array<double, kNumRewardTerms>& terms) {
  const auto& table = RewardTerms();
  for (std::size_t k = 0; k < table.size(); ++k)
    if (table[k].phase == phase) terms[k] = table[k].rate(in, in.weights.*table[k].weight) * dt;
}

}  // namespace rl
