#include "umv_model/umv.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace umv {
namespace {

using engine::BodyId;
using engine::MassProperties;
using engine::StepStatus;
using Iso = Eigen::Isometry3d;
using AngleAxis = Eigen::AngleAxisd;

constexpr double kDegToRad = std::numbers::pi / 180.0;

// body slots in ref_ and nominal_mass_
enum Slot : int { kFrame, kForkBody, kFrontWheel, kRearWheelBody, kBoingLower, kBoingUpper };

Iso MakeIso(const Vec3& p, const Quat& q) {
  Iso t = Iso::Identity();
  t.translate(p);
  t.rotate(q);
  return t;
}

// a rotation of `angle` about the line through `point` along `axis`
Iso RotationAbout(const Vec3& point, const Vec3& axis, double angle) {
  Iso t = Iso::Identity();
  t.translate(point);
  t.rotate(AngleAxis(angle, axis.normalized()));
  t.translate(-point);
  return t;
}

MassProperties Scaled(const MassProperties& m, double s) {
  MassProperties out = m;
  out.mass *= s;
  out.inertia *= s;
  return out;
}

}  // namespace

UmvSim::UmvSim(const UmvParams& params) : params_(params) {
  ValidateParams(params_, "UMV parameters");
  Build();
}

struct UmvSim::Layout {
  engine::MaterialId front_tyre, rear_tyre, body;
  Vec3 rear_axle, front_axle;
  Vec3 frame_size, fork_size, lower_size, upper_size;
};

void UmvSim::Build() {
  engine::WorldConfig wc;
  wc.dt = params_.sim.dt;
  wc.contact_surface_layer = params_.contact.surface_layer;
  wc.contact_max_correcting_vel = params_.contact.max_correcting_vel;
  wc.max_linear_speed = params_.sim.max_linear_speed;
  wc.max_angular_speed = params_.sim.max_angular_speed;
  world_ = std::make_unique<engine::World>(wc);
  auto& w = *world_;

  // materials
  Layout l = ReferenceLayout();
  l.front_tyre = w.AddMaterial("front_tyre");
  l.rear_tyre = w.AddMaterial("rear_tyre");
  l.body = w.AddMaterial("body");
  w.SetContactMaterial(l.front_tyre, engine::World::kGroundMaterial, params_.contact.front_tyre);
  w.SetContactMaterial(l.rear_tyre, engine::World::kGroundMaterial, params_.contact.rear_tyre);
  w.SetContactMaterial(l.body, engine::World::kGroundMaterial, params_.contact.body);

  AddBodies(l);
  AddJoints(l);
  // one pass through the reset path so that a fresh world and a reset one share bits
  Reset();
}

UmvSim::Layout UmvSim::ReferenceLayout() {
  const auto& g = params_.geometry;
  const auto& m = params_.mass;
  Layout l;
  // key points of the reference pose (model frame: x forward, z up, ground midpoint)
  const double R = g.wheel_radius;
  l.rear_axle = Vec3(-0.5 * g.wheelbase, 0, R);
  l.front_axle = Vec3(0.5 * g.wheelbase, 0, R);
  const double rake = g.steering_rake_deg * kDegToRad;
  steer_axis_ = Vec3(-std::sin(rake), 0, std::cos(rake));
  const Vec3 steer_ground(0.5 * g.wheelbase + g.trail, 0, 0);
  steer_point_ = steer_ground + (g.head_height / std::cos(rake)) * steer_axis_;  // head
  // the front axle sits on the fork; the fork runs from it to the head
  const Vec3 fork_span = steer_point_ - l.front_axle;
  const double fold = g.boing_fold_angle_deg * kDegToRad;
  boing_pivot_ = Vec3(g.boing_pivot_x, 0, g.boing_pivot_height);
  const Vec3 lower_dir(-std::cos(fold), 0, std::sin(fold));  // backward and up
  upper_pivot_ = boing_pivot_ + g.lower_link_length * lower_dir;
  const Vec3 upper_dir(std::cos(fold), 0, std::sin(fold));   // forward and up

  // frame: a box from the rear axle to the head
  const double frame_len = steer_point_.x() - l.rear_axle.x();
  l.frame_size = Vec3(frame_len, g.frame_width, g.frame_thickness);
  ref_[kFrame] = {Vec3(l.rear_axle.x() + 0.5 * frame_len, 0, g.frame_height), Quat::Identity()};
  nominal_mass_[kFrame] = engine::BoxMass(m.frame, l.frame_size);
  // fork: a bar along the steering axis
  l.fork_size = Vec3(0.04, 0.10, fork_span.norm());
  ref_[kForkBody] = {l.front_axle + 0.5 * fork_span,
                     Quat::FromTwoVectors(Vec3::UnitZ(), fork_span.normalized())};
  nominal_mass_[kForkBody] = engine::BoxMass(m.fork, l.fork_size);
  // wheels: axle along y
  ref_[kFrontWheel] = {l.front_axle, Quat::Identity()};
  ref_[kRearWheelBody] = {l.rear_axle, Quat::Identity()};
  nominal_mass_[kFrontWheel] = engine::CylinderMass(m.front_wheel, R, g.wheel_width, 1);
  nominal_mass_[kRearWheelBody] = engine::CylinderMass(m.rear_wheel, R, g.wheel_width, 1);
  // boing: lower link from the pivot backward-up, upper link forward-up with its mass
  // concentrated in the battery box at upper_link_com_offset
  l.lower_size = Vec3(g.lower_link_length, 0.06, 0.06);
  ref_[kBoingLower] = {boing_pivot_ + 0.5 * g.lower_link_length * lower_dir,
                       Quat::FromTwoVectors(Vec3::UnitX(), lower_dir)};
  nominal_mass_[kBoingLower] = engine::BoxMass(m.boing_lower, l.lower_size);
  l.upper_size = Vec3(g.upper_box_length, g.upper_box_width, g.upper_box_height);
  ref_[kBoingUpper] = {upper_pivot_ + g.upper_link_com_offset * upper_dir,
                       Quat::FromTwoVectors(Vec3::UnitX(), upper_dir)};
  nominal_mass_[kBoingUpper] = engine::BoxMass(m.boing_upper, l.upper_size);
  return l;
}

void UmvSim::AddBodies(const Layout& l) {
  const auto& g = params_.geometry;
  const double R = g.wheel_radius;
  auto& w = *world_;
  auto add = [&](const char* name, Slot s) {
    return w.AddBody(name, nominal_mass_[s], ref_[s].position, ref_[s].orientation);
  };
  bodies_.frame = add("frame", kFrame);
  bodies_.fork = add("fork", kForkBody);
  bodies_.front_wheel = add("front_wheel", kFrontWheel);
  bodies_.rear_wheel = add("rear_wheel", kRearWheelBody);
  bodies_.boing_lower = add("boing_lower", kBoingLower);
  bodies_.boing_upper = add("boing_upper", kBoingUpper);

  // collision: boxes for the frame, fork and boing; torus tyres for the wheels
  const Quat I = Quat::Identity();
  w.AddBox(bodies_.frame, l.frame_size, Vec3::Zero(), I, l.body);
  w.AddBox(bodies_.fork, l.fork_size, Vec3::Zero(), I, l.body);
  w.AddBox(bodies_.boing_lower, l.lower_size, Vec3::Zero(), I, l.body);
  w.AddBox(bodies_.boing_upper, l.upper_size, Vec3::Zero(), I, l.body);
  const double ring = R - g.tyre_tube_radius;
  front_wheel_ = w.AddWheel(bodies_.front_wheel, Vec3::UnitY(), ring, g.tyre_tube_radius,
                            l.front_tyre);
  rear_wheel_ = w.AddWheel(bodies_.rear_wheel, Vec3::UnitY(), ring, g.tyre_tube_radius,
                           l.rear_tyre);
  using Kind = BodyShape::Kind;
  const Vec3 wheel_size(R, g.wheel_width, g.tyre_tube_radius);
  shapes_ = {BodyShape{"frame", bodies_.frame, Kind::kBox, l.frame_size},
             BodyShape{"fork", bodies_.fork, Kind::kBox, l.fork_size},
             BodyShape{"front_wheel", bodies_.front_wheel, Kind::kWheel, wheel_size},
             BodyShape{"rear_wheel", bodies_.rear_wheel, Kind::kWheel, wheel_size},
             BodyShape{"boing_lower", bodies_.boing_lower, Kind::kBox, l.lower_size},
             BodyShape{"boing_upper", bodies_.boing_upper, Kind::kBox, l.upper_size}};
}

void UmvSim::AddJoints(const Layout& l) {
  auto& w = *world_;
  // joints (angle = child relative to parent); signs: + extends the boing, + steers
  // left, + rolls forward
  const auto& a = params_.actuators;
  joints_[kUpperBody] = w.AddHinge(bodies_.boing_upper, bodies_.boing_lower, upper_pivot_,
                                   -Vec3::UnitY());
  joints_[kLowerBody] = w.AddHinge(bodies_.boing_lower, bodies_.frame, boing_pivot_,
                                   Vec3::UnitY());
  joints_[kFork] = w.AddHinge(bodies_.fork, bodies_.frame, steer_point_, steer_axis_);
  joints_[kRearWheel] = w.AddHinge(bodies_.rear_wheel, bodies_.frame, l.rear_axle, Vec3::UnitY());
  front_wheel_joint_ = w.AddHinge(bodies_.front_wheel, bodies_.fork, l.front_axle, Vec3::UnitY());
  w.SetHingeLimits(joints_[kUpperBody], a.upper_body.lower_limit, a.upper_body.upper_limit);
  w.SetHingeLimits(joints_[kLowerBody], a.lower_body.lower_limit, a.lower_body.upper_limit);
  w.SetHingeLimits(joints_[kFork], a.fork.lower_limit, a.fork.upper_limit);
}

std::pair<double, double> UmvSim::BoingAngles(const InitialState& init) const {
  const auto& a = params_.actuators;
  return {std::isnan(init.upper_body) ? a.upper_body.nominal : init.upper_body,
          std::isnan(init.lower_body) ? a.lower_body.nominal : init.lower_body};
}

engine::WorldState UmvSim::PoseState(const InitialState& init) const {
  const auto [q_upper, q_lower] = BoingAngles(init);
  const double wheel_rate = init.speed / params_.geometry.wheel_radius;

  // forward kinematics in the model frame, then place the whole bike
  std::array<Iso, 6> local;
  for (std::size_t s = 0; s < local.size(); ++s)
    local[s] = MakeIso(ref_[s].position, ref_[s].orientation);
  const Iso lower_t = RotationAbout(boing_pivot_, Vec3::UnitY(), q_lower);
  const Iso upper_t = lower_t * RotationAbout(upper_pivot_, -Vec3::UnitY(), q_upper);
  const Iso steer_t = RotationAbout(steer_point_, steer_axis_, init.fork);
  local[kBoingLower] = lower_t * local[kBoingLower];
  local[kBoingUpper] = upper_t * local[kBoingUpper];
  local[kForkBody] = steer_t * local[kForkBody];
  local[kFrontWheel] = steer_t * local[kFrontWheel];
  Iso place = Iso::Identity();
  place.translate(Vec3(init.x, init.y, 0.0));
  place.rotate(AngleAxis(init.yaw, Vec3::UnitZ()));
  place.rotate(AngleAxis(init.roll, Vec3::UnitX()));

  const Vec3 heading(std::cos(init.yaw), std::sin(init.yaw), 0.0);
  engine::WorldState state;
  state.bodies.resize(local.size());
  for (std::size_t s = 0; s < local.size(); ++s) {
    const Iso t = place * local[s];
    const Vec3 p = t.translation();
    const Quat q(t.rotation());
    auto& b = state.bodies[s];
    b.position = {p.x(), p.y(), p.z()};
    b.quaternion = {q.w(), q.x(), q.y(), q.z()};
    const Vec3 v = init.speed * heading;
    b.linear_velocity = {v.x(), v.y(), v.z()};
    if (s == kFrontWheel || s == kRearWheelBody) {
      const Vec3 w = wheel_rate * (t.rotation() * Vec3::UnitY());
      b.angular_velocity = {w.x(), w.y(), w.z()};
    }
  }
  return state;
}

void UmvSim::Reset(const InitialState& init) {
  world_->Place(PoseState(init));
  const auto [q_upper, q_lower] = BoingAngles(init);
  state_applied_ = {q_upper, q_lower, init.fork, init.speed / params_.geometry.wheel_radius};
  pending_ = state_applied_;
  hold_ = 0;
}

void UmvSim::SetRandomization(const Randomization& r) {
  engine::ThrowUnless(r.mass_scale > 0 && r.friction_scale >= 0 && r.motor_strength >= 0 &&
                          r.gain_scale > 0 &&
                          (r.action_delay_steps == 0 || r.action_delay_steps == 1) &&
                          r.action_delay_physics_steps >= 0 &&
                          r.action_delay_physics_steps < params_.sim.decimation,
                      "UmvSim::SetRandomization: scales must be positive, the action delay "
                      "0 or 1 policy steps and 0 to decimation - 1 physics steps");
  randomization_ = r;
  const std::array<BodyId, 6> ids = {bodies_.frame,      bodies_.fork,        bodies_.front_wheel,
                                     bodies_.rear_wheel, bodies_.boing_lower, bodies_.boing_upper};
  for (std::size_t s = 0; s < ids.size(); ++s)
    world_->SetMass(ids[s], Scaled(nominal_mass_[s], r.mass_scale));
  world_->SetFrictionScale(r.friction_scale);
}

Action UmvSim::NominalAction(double wheel_rate) const {
  const auto& a = params_.actuators;
  return {a.upper_body.nominal, a.lower_body.nominal, a.fork.nominal, wheel_rate};
}

void UmvSim::SetAction(const Action& action) {
  for (double v : action)
    engine::ThrowUnless(std::isfinite(v), "UmvSim::SetAction: non-finite action");
  const int delay = std::max(params_.sim.action_delay_steps, randomization_.action_delay_steps);
  if (delay == 1) {
    state_applied_ = pending_;
  } else if (randomization_.action_delay_physics_steps == 0) {
    state_applied_ = action;
  }  // else the previous action holds for the first physics steps (PhysicsStep)
  hold_ = delay == 1 ? 0 : randomization_.action_delay_physics_steps;
  pending_ = action;
}

void UmvSim::ApplyActuators() {
  auto& w = *world_;
  const auto& a = params_.actuators;
  const double strength = randomization_.motor_strength;
  const double gain = randomization_.gain_scale;
  // PD as ODE's implicit velocity servo: target rate (kp/kd)(q_des - q) + qd_des clipped to
  // the speed limit, motor CFM 1/kd, force limit = torque limit. Then the applied torque is
  // kp (q_des - q) + kd (qd_des - qd_next), clipped: stable for any kd at this dt.
  auto position_joint = [&](Actuator i, const PositionActuatorParams& p) {
    const double error = state_applied_[i] - w.HingeAngle(joints_[i]);
    const double rate = std::clamp(p.kp / p.kd * error, -p.speed_limit, p.speed_limit);
    w.SetHingeMotor(joints_[i], rate, p.torque_limit * strength, 1.0 / (p.kd * gain));
  };
  position_joint(kUpperBody, a.upper_body);
  position_joint(kLowerBody, a.lower_body);
  position_joint(kFork, a.fork);
  const auto& rw = a.rear_wheel;
  w.SetHingeMotor(joints_[kRearWheel],
                  std::clamp(state_applied_[kRearWheel], -rw.speed_limit, rw.speed_limit),
                  rw.torque_limit * strength, 1.0 / (rw.kd * gain));

  if (rig_) rig_(w);
}

StepStatus UmvSim::PhysicsStep() {
  ApplyActuators();
  const StepStatus status = world_->Step();
  if (hold_ > 0 && --hold_ == 0) state_applied_ = pending_;
  return status;
}

StepStatus UmvSim::PolicyStep(const Action& action) {
  SetAction(action);
  for (int i = 0; i < params_.sim.decimation; ++i)
    if (PhysicsStep() == StepStatus::kBlowUp) return StepStatus::kBlowUp;
  return StepStatus::kOk;
}

double UmvSim::JointPosition(Actuator a) const { return world_->HingeAngle(joints_[a]); }
double UmvSim::JointVelocity(Actuator a) const { return world_->HingeRate(joints_[a]); }
double UmvSim::AppliedTorque(Actuator a) const { return world_->HingeAxialTorque(joints_[a]); }

Sensors UmvSim::ReadSensors() const {
  const auto& w = *world_;
  Sensors s;
  for (int i = 0; i < kNumPositionJoints; ++i)
    s.joint_pos[static_cast<std::size_t>(i)] = JointPosition(static_cast<Actuator>(i));
  for (int i = 0; i < kNumActuators; ++i)
    s.joint_vel[static_cast<std::size_t>(i)] = JointVelocity(static_cast<Actuator>(i));
  const engine::Mat3 R = w.rotation(bodies_.frame);
  s.base_position = w.position(bodies_.frame);
  s.base_orientation = w.orientation(bodies_.frame);
  s.base_linear_velocity = w.linear_velocity(bodies_.frame);
  s.base_linear_velocity_local = R.transpose() * s.base_linear_velocity;
  s.base_angular_velocity = R.transpose() * w.angular_velocity(bodies_.frame);
  s.gravity_in_base = R.transpose() * Vec3(0, 0, -1);
  return s;
}

engine::WheelGroundState UmvSim::front_wheel_state() const {
  return world_->wheel_ground_state(front_wheel_);
}
engine::WheelGroundState UmvSim::rear_wheel_state() const {
  return world_->wheel_ground_state(rear_wheel_);
}

double UmvSim::MaxWheelNormalForce() const {
  return std::max(world_->wheel_normal_force(front_wheel_), world_->wheel_normal_force(rear_wheel_));
}

bool UmvSim::BodyTouchedGround() const {
  const auto& w = *world_;
  return w.TouchedGround(bodies_.frame) || w.TouchedGround(bodies_.fork) ||
         w.TouchedGround(bodies_.boing_lower) || w.TouchedGround(bodies_.boing_upper);
}

Vec3 UmvSim::BaseRollPitchYaw() const {
  const engine::Mat3 R = world_->rotation(bodies_.frame);
  // z-y-x (yaw, pitch, roll) Euler angles of the frame; + pitch = nose down about +y
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Vec3(roll, pitch, yaw);
}

Vec3 UmvSim::CenterOfMass() const {
  const auto& w = *world_;
  Vec3 sum = Vec3::Zero();
  double total = 0.0;
  for (int i = 0; i < w.num_bodies(); ++i) {
    const double m = w.mass(engine::BodyId{i}).mass;
    sum += m * w.position(engine::BodyId{i});
    total += m;
  }
  return sum / total;
}

UmvState UmvSim::Snapshot() const { return {world_->Snapshot(), pending_, state_applied_, hold_}; }

void UmvSim::Restore(const UmvState& state) {
  // The motors fix their axes at the pose of their first step (World::CreateHingeMotor). A
  // model rebuilt to resume a run has been reset as the run's model was before its first
  // step: creating them now, before the snapshot's pose, gives the run's axes.
  for (engine::JointId j : joints_) world_->CreateHingeMotor(j);
  world_->Restore(state.world);
  pending_ = state.pending;
  state_applied_ = state.applied;
  hold_ = state.hold;
}

}  // namespace umv
