#include "rl/robots/umv_robot.h"

#include <algorithm>

namespace rl {

UmvRobot::UmvRobot(const umv::UmvParams& params) : sim_(params) {}

void UmvRobot::Reset(const RobotStart& start, const PhysicsRandomization& r) {
  umv::Randomization ur;
  ur.mass_scale = r.mass_scale;
  ur.friction_scale = r.friction_scale;
  ur.motor_strength = r.motor_strength;
  ur.gain_scale = r.gain_scale;
  ur.action_delay_steps = r.action_delay_steps;
  ur.action_delay_physics_steps = r.action_delay_physics_steps;
  sim_.SetRandomization(ur);
  umv::InitialState init;
  init.yaw = start.yaw;
  init.speed = start.speed;
  sim_.Reset(init);
  max_contact_force_ = 0.0;
  body_on_ground_ = false;
  base_torque_.setZero();
}

bool UmvRobot::Step(std::span<const double> targets) {
  umv::Action a{};
  std::copy_n(targets.begin(), a.size(), a.begin());
  sim_.SetAction(a);
  // physics steps of one policy step, with the contact and fall signals over all of them
  max_contact_force_ = 0.0;
  body_on_ground_ = false;
  const bool torque = !base_torque_.isZero(0.0);
  for (int i = 0; i < sim_.params().sim.decimation; ++i) {
    if (torque) sim_.world().AddTorque(sim_.bodies().frame, base_torque_);
    if (sim_.PhysicsStep() != engine::StepStatus::kOk) return false;
    max_contact_force_ = std::max(max_contact_force_, sim_.MaxWheelNormalForce());
    body_on_ground_ = body_on_ground_ || sim_.BodyTouchedGround();
  }
  return true;
}

void UmvRobot::Kick(const Eigen::Vector3d& delta) {
  // every body gets the same velocity change: a push of the whole robot
  auto& w = sim_.world();
  for (int i = 0; i < w.num_bodies(); ++i) {
    const engine::BodyId b{i};
    w.SetVelocity(b, w.linear_velocity(b) + delta, w.angular_velocity(b));
  }
}

void UmvRobot::SetBaseTorque(const Eigen::Vector3d& torque) { base_torque_ = torque; }

BaseState UmvRobot::base() const {
  const auto& w = sim_.world();
  const engine::BodyId frame = sim_.bodies().frame;
  BaseState s;
  s.position = w.position(frame);
  s.orientation = w.orientation(frame);
  s.linear_velocity = w.linear_velocity(frame);
  s.angular_velocity = w.angular_velocity(frame);
  return s;
}

void UmvRobot::ReadJoints(std::span<double> positions, std::span<double> velocities) const {
  for (int i = 0; i < umv::kNumPositionJoints; ++i)
    positions[static_cast<std::size_t>(i)] = sim_.JointPosition(static_cast<umv::Actuator>(i));
  for (int i = 0; i < umv::kNumActuators; ++i)
    velocities[static_cast<std::size_t>(i)] = sim_.JointVelocity(static_cast<umv::Actuator>(i));
}

void UmvRobot::ReadPosture(std::span<double> posture) const {
  posture[0] = sim_.JointPosition(umv::kUpperBody);
  posture[1] = sim_.JointPosition(umv::kLowerBody);
}

void UmvRobot::DefaultTargets(std::span<double> targets) const {
  const umv::Action a = sim_.NominalAction(0.0);
  std::copy(a.begin(), a.end(), targets.begin());
}

void UmvRobot::CommandTargets(double speed, std::span<const double, 2> posture,
                              std::span<double> targets) const {
  umv::Action a = sim_.NominalAction(speed / sim_.params().geometry.wheel_radius);
  a[umv::kUpperBody] = posture[0];
  a[umv::kLowerBody] = posture[1];
  std::copy(a.begin(), a.end(), targets.begin());
}

std::vector<BodyShape> UmvRobot::BodyShapes() const {
  std::vector<BodyShape> out;
  for (const umv::BodyShape& s : sim_.shapes())
    out.push_back({s.name, s.kind == umv::BodyShape::Kind::kWheel, s.size});
  return out;
}

void UmvRobot::ReadBodyPoses(std::span<BodyPose> poses) const {
  const auto& shapes = sim_.shapes();
  for (std::size_t i = 0; i < shapes.size(); ++i)
    poses[i] = {sim_.world().position(shapes[i].body), sim_.world().orientation(shapes[i].body)};
}

std::vector<std::string> UmvRobot::JointNames() const {
  return {"upper_body", "lower_body", "fork"};
}

int UmvRobot::JointLimitViolations() const {
  const auto& a = sim_.params().actuators;
  const std::array<const umv::PositionActuatorParams*, 3> joints = {&a.upper_body, &a.lower_body,
                                                                    &a.fork};
  int n = 0;
  for (int i = 0; i < umv::kNumPositionJoints; ++i) {
    const double q = sim_.JointPosition(static_cast<umv::Actuator>(i));
    const auto& p = *joints[static_cast<std::size_t>(i)];
    // the stops are soft by a hair: count only a real excursion
    if (q < p.lower_limit - 1e-3 || q > p.upper_limit + 1e-3) ++n;
  }
  return n;
}

double UmvRobot::SteeringTargetExcess(std::span<const double> targets) const {
  const auto& fork = sim_.params().actuators.fork;
  const double t = targets[umv::kFork];
  return std::abs(t - std::clamp(t, fork.lower_limit, fork.upper_limit));
}

bool UmvRobot::Airborne() const {
  return !sim_.front_wheel_state().in_contact && !sim_.rear_wheel_state().in_contact;
}

WheelSlip UmvRobot::DriveWheelSlip() const {
  const engine::WheelGroundState w = sim_.rear_wheel_state();
  const Eigen::Vector3d v = sim_.world().linear_velocity(sim_.bodies().rear_wheel);
  return {w.in_contact, v.dot(w.rolling_direction), w.slip_lateral};
}

// the structs below are written as their bytes: none has padding (a padding byte would be
// whatever the heap held, and two checkpoints of one state would differ)
static_assert(sizeof(umv::Randomization) == 4 * sizeof(double) + 2 * sizeof(int));
static_assert(sizeof(engine::BodyState) == 13 * sizeof(double));
static_assert(sizeof(umv::Action) == umv::kNumActuators * sizeof(double));

void UmvRobot::SaveState(BinaryWriter& out) const {
  out.Put(sim_.randomization());
  const umv::UmvState st = sim_.Snapshot();
  out.PutVector(st.world.bodies);
  out.Put(st.world.time);
  out.Put(st.world.steps);
  out.Put(st.pending);
  out.Put(st.applied);
  out.Put(st.hold);
  out.Put(max_contact_force_);
  out.Put(body_on_ground_);
}

void UmvRobot::LoadState(BinaryReader& in) {
  sim_.SetRandomization(in.Get<umv::Randomization>());
  umv::UmvState st;
  st.world.bodies = in.GetVector<engine::BodyState>();
  st.world.time = in.Get<double>();
  st.world.steps = in.Get<std::int64_t>();
  st.pending = in.Get<umv::Action>();
  st.applied = in.Get<umv::Action>();
  st.hold = in.Get<int>();
  sim_.Restore(st);
  max_contact_force_ = in.Get<double>();
  body_on_ground_ = in.Get<bool>();
}

}  // namespace rl
