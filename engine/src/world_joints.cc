// engine::World: hinges, their motors and angular motors.
#include "engine/world.h"

#include <ode/ode.h>

#include <cmath>

#include "world_impl.h"

namespace engine {

using detail::ToVec3;

// ---- joints -------------------------------------------------------------------------------

JointId World::AddHinge(BodyId child, BodyId parent, const Vec3& anchor, const Vec3& axis) {
  const BodyId a = child, b = parent;
  CheckBody(a);
  if (!(b == kWorldBody)) CheckBody(b);
  ThrowUnless(anchor.allFinite() && axis.allFinite() && axis.norm() > 1e-9,
              "World::AddHinge: anchor must be finite and axis non-zero");
  auto& m = *impl_;
  auto joint = std::make_unique<Impl::Joint>();
  joint->id = dJointCreateHinge(m.world, nullptr);
  joint->hinge = true;
  joint->body_a = a.index;
  joint->body_b = b.index;
  dJointAttach(joint->id, m.bodies[static_cast<std::size_t>(a.index)],
               b == kWorldBody ? nullptr : m.bodies[static_cast<std::size_t>(b.index)]);
  const Vec3 u = axis.normalized();
  dJointSetHingeAnchor(joint->id, anchor.x(), anchor.y(), anchor.z());
  dJointSetHingeAxis(joint->id, u.x(), u.y(), u.z());
  m.joints.push_back(std::move(joint));
  return JointId{static_cast<int>(m.joints.size()) - 1};
}

void World::SetHingeLimits(JointId j, double lo, double hi) {
  CheckJoint(j);
  ThrowUnless(lo <= hi, "World::SetHingeLimits: lo " + std::to_string(lo) + " > hi " +
                            std::to_string(hi));
  dJointID id = impl_->joints[static_cast<std::size_t>(j.index)]->id;
  // widen first so that ODE never sees lo > hi
  dJointSetHingeParam(id, dParamLoStop, -dInfinity);
  dJointSetHingeParam(id, dParamHiStop, hi);
  dJointSetHingeParam(id, dParamLoStop, lo);
}

void World::CreateHingeMotor(JointId j) {
  CheckJoint(j);
  auto& m = *impl_;
  auto& joint = *m.joints[static_cast<std::size_t>(j.index)];
  ThrowUnless(joint.hinge, "World::CreateHingeMotor: joint is not a hinge");
  if (joint.motor != nullptr) return;
  // the motor: one axis fixed in the child's frame, driving (w_child - w_parent) . axis
  joint.motor = dJointCreateAMotor(m.world, nullptr);
  dJointAttach(joint.motor, m.bodies[static_cast<std::size_t>(joint.body_a)],
               joint.body_b < 0 ? nullptr : m.bodies[static_cast<std::size_t>(joint.body_b)]);
  dJointSetAMotorMode(joint.motor, dAMotorUser);
  dJointSetAMotorNumAxes(joint.motor, 1);
  dVector3 axis;
  dJointGetHingeAxis(joint.id, axis);
  dJointSetAMotorAxis(joint.motor, 0, 1, axis[0], axis[1], axis[2]);
  dJointSetAMotorParam(joint.motor, dParamFMax, 0.0);  // no row until SetHingeMotor
  dJointSetFeedback(joint.motor, &joint.motor_feedback);
}

void World::SetHingeMotor(JointId j, double target_rate, double max_torque, double softness) {
  CheckJoint(j);
  auto& joint = *impl_->joints[static_cast<std::size_t>(j.index)];
  ThrowUnless(joint.hinge, "World::SetHingeMotor: joint is not a hinge");
  if (joint.motor == nullptr) {
    if (max_torque <= 0) return;  // a passive hinge needs no motor row
    CreateHingeMotor(j);
  }
  dJointSetAMotorParam(joint.motor, dParamVel, target_rate);
  dJointSetAMotorParam(joint.motor, dParamFMax, max_torque);
  dJointSetAMotorParam(joint.motor, dParamCFM, softness);
}

double World::HingeAngle(JointId j) const {
  CheckJoint(j);
  return dJointGetHingeAngle(impl_->joints[static_cast<std::size_t>(j.index)]->id);
}

double World::HingeRate(JointId j) const {
  CheckJoint(j);
  return dJointGetHingeAngleRate(impl_->joints[static_cast<std::size_t>(j.index)]->id);
}

Vec3 World::HingeAxis(JointId j) const {
  CheckJoint(j);
  dVector3 a;
  dJointGetHingeAxis(impl_->joints[static_cast<std::size_t>(j.index)]->id, a);
  return ToVec3(a);
}

Vec3 World::HingeAnchor(JointId j) const {
  CheckJoint(j);
  dVector3 a;
  dJointGetHingeAnchor(impl_->joints[static_cast<std::size_t>(j.index)]->id, a);
  return ToVec3(a);
}

double World::HingeAxialTorque(JointId j) const {
  CheckJoint(j);
  const auto& joint = *impl_->joints[static_cast<std::size_t>(j.index)];
  ThrowUnless(joint.hinge && joint.motor != nullptr,
              "World::HingeAxialTorque: only hinges with a motor (max torque > 0) sense torque");
  // the motor has no linear rows: its torque on the child is axis * lambda, so |t1| is
  // the torque and the sign comes from the axis (exact whatever the step rotated)
  const Vec3 t1 = ToVec3(joint.motor_feedback.t1);
  return t1.dot(HingeAxis(j)) >= 0 ? t1.norm() : -t1.norm();
}

JointId World::AddAngularMotor(BodyId b) {
  CheckBody(b);
  auto& m = *impl_;
  auto joint = std::make_unique<Impl::Joint>();
  joint->id = dJointCreateAMotor(m.world, nullptr);
  joint->hinge = false;
  joint->body_a = b.index;
  dJointAttach(joint->id, m.bodies[static_cast<std::size_t>(b.index)], nullptr);
  dJointSetAMotorMode(joint->id, dAMotorUser);
  dJointSetAMotorNumAxes(joint->id, 1);
  dJointSetAMotorAxis(joint->id, 0, 0, 1, 0, 0);
  dJointSetAMotorParam(joint->id, dParamFMax, 0);
  m.joints.push_back(std::move(joint));
  return JointId{static_cast<int>(m.joints.size()) - 1};
}

void World::SetAngularMotor(JointId j, const Vec3& axis, double target_rate, double max_torque) {
  CheckJoint(j);
  const auto& joint = *impl_->joints[static_cast<std::size_t>(j.index)];
  ThrowUnless(!joint.hinge, "World::SetAngularMotor: joint is not an angular motor");
  ThrowUnless(axis.norm() > 1e-9, "World::SetAngularMotor: axis must be non-zero");
  const Vec3 u = axis.normalized();
  dJointSetAMotorAxis(joint.id, 0, 0, u.x(), u.y(), u.z());
  dJointSetAMotorParam(joint.id, dParamVel, target_rate);
  dJointSetAMotorParam(joint.id, dParamFMax, max_torque);
}

void World::DisableAngularMotor(JointId j) {
  CheckJoint(j);
  dJointSetAMotorParam(impl_->joints[static_cast<std::size_t>(j.index)]->id, dParamFMax, 0);
}

}  // namespace engine
