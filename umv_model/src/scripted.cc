#include "umv_model/scripted.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace umv {

std::array<double, 2> HopScript::Targets(double t, const UmvParams& p) const {
  if (t < crouch_time) return {crouch_upper, crouch_lower};
  if (t < crouch_time + extend_time) return {extend_upper, extend_lower};
  if (t < duration()) return {tuck_upper, tuck_lower};
  return {p.actuators.upper_body.nominal, p.actuators.lower_body.nominal};
}

Action BalanceController::Act(const UmvSim& sim) const {
  const Sensors s = sim.ReadSensors();
  const Vec3 rpy = sim.BaseRollPitchYaw();
  // roll rate about the base x axis (small-angle)
  const double roll_rate = s.base_angular_velocity.x();
  double yaw_error = target_yaw - rpy.z();
  yaw_error = std::remainder(yaw_error, 2.0 * std::numbers::pi);
  const auto& fork = sim.params().actuators.fork;
  const double steer = std::clamp(-(k_roll * rpy.x() + k_roll_rate * roll_rate) + k_yaw * yaw_error,
                                  fork.lower_limit, fork.upper_limit);
  Action a = sim.NominalAction(speed / sim.params().geometry.wheel_radius);
  a[kFork] = steer;
  return a;
}

RollHolder::RollHolder(UmvSim& sim)
    : sim_(sim), motor_(sim.world().AddAngularMotor(sim.bodies().frame)) {
  const engine::BodyId frame = sim.bodies().frame;
  const engine::JointId motor = motor_;
  sim_.SetRig([frame, motor](engine::World& w) {
    const engine::Mat3 R = w.rotation(frame);
    Vec3 heading = R.col(0);
    heading.z() = 0.0;
    if (heading.norm() > 1e-6) {
      const double roll = std::asin(std::clamp(R.col(1).z(), -1.0, 1.0));
      w.SetAngularMotor(motor, heading, -roll / 0.02, 5000.0);
    }
  });
}

RollHolder::~RollHolder() {
  sim_.SetRig({});
  sim_.world().DisableAngularMotor(motor_);  // the motor stays in the world, without force
}

}  // namespace umv
