#include "engine/world.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

namespace engine {
namespace {

// ODE is initialised once per process; each stepping thread gets its ODE data lazily.
void InitOdeOnce() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
}

void EnsureThreadData() {
  thread_local const bool allocated = dAllocateODEDataForThread(dAllocateMaskAll) != 0;
  (void)allocated;
}

Vec3 ToVec3(const dReal* v) { return Vec3(v[0], v[1], v[2]); }

bool Finite3(const dReal* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Sets a body's quaternion to exactly these bits, and its rotation matrix to ODE's of them,
// as a step leaves them. dBodySetQuaternion alone normalises, and a stepped quaternion need
// not be a fixed point of that normalisation (the check below rounds its q . q in another
// order than ODE does), so the values are written back into the body after it.
void SetExactQuaternion(dBodyID body, const dReal* q) {
  dBodySetQuaternion(body, q);  // (also marks the body's geoms moved)
  auto* live_q = const_cast<dReal*>(dBodyGetQuaternion(body));
  std::copy(q, q + 4, live_q);
  dQtoR(live_q, const_cast<dReal*>(dBodyGetRotation(body)));
}

// Sets a body's quaternion so that setting it again changes no bit. ODE normalises on
// every set, and normalising a unit quaternion can move its last bit; iterating reaches a
// fixed point.
void SetCanonicalQuaternion(dBodyID body, const dReal* q_in) {
  // already a fixed point when ODE's normalisation would scale by exactly 1 (its
  // dNormalize4 multiplies by 1/sqrt(q . q)): nothing to do
  const dReal l = q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3];
  if (dReal(1) / std::sqrt(l) == dReal(1) && dBodyGetQuaternion(body) == q_in) return;
  dQuaternion q = {q_in[0], q_in[1], q_in[2], q_in[3]};
  for (int k = 0; k < 8; ++k) {
    dBodySetQuaternion(body, q);
    const dReal* now = dBodyGetQuaternion(body);
    if (now[0] == q[0] && now[1] == q[1] && now[2] == q[2] && now[3] == q[3]) return;
    for (int i = 0; i < 4; ++i) q[i] = now[i];
  }
}

std::string Str(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

}  // namespace

MassProperties BoxMass(double mass, const Vec3& size) {
  ThrowUnless(mass > 0 && (size.array() > 0).all(),
              "BoxMass: mass and size must be positive, got mass " + std::to_string(mass) +
                  " size " + Str(size));
  const double x2 = size.x() * size.x(), y2 = size.y() * size.y(), z2 = size.z() * size.z();
  MassProperties m;
  m.mass = mass;
  m.inertia = Vec3(mass * (y2 + z2) / 12.0, mass * (x2 + z2) / 12.0, mass * (x2 + y2) / 12.0)
                  .asDiagonal();
  return m;
}

MassProperties CylinderMass(double mass, double radius, double length, int axis) {
  ThrowUnless(mass > 0 && radius > 0 && length > 0 && axis >= 0 && axis <= 2,
              "CylinderMass: mass, radius and length must be positive and axis in 0..2");
  const double along = 0.5 * mass * radius * radius;
  const double across = mass * (3.0 * radius * radius + length * length) / 12.0;
  Vec3 d = Vec3::Constant(across);
  d[axis] = along;
  MassProperties m;
  m.mass = mass;
  m.inertia = d.asDiagonal();
  return m;
}

// ---- private state ------------------------------------------------------------------------

struct World::Impl {
  struct Geom {
    dGeomID id = nullptr;
    int body = -1;
    MaterialId material;
    double reach = 0.0;  // farthest point of the geom from its body's origin [m]
  };
  struct Wheel {
    int body = -1;
    Vec3 axle = Vec3::UnitY();
    double ring_radius = 0.0;
    double tube_radius = 0.0;
    MaterialId material;
  };
  struct Joint {
    dJointID id = nullptr;
    bool hinge = true;
    int body_a = -1;
    int body_b = -1;  // -1: the world
    // A hinge's motor is a separate one-axis angular motor between the same bodies: then
    // the hinge's 5 rows stay purely unbounded, which ODE's LCP factorises in one block,
    // and only the motor row is a bounded LCP row.
    dJointID motor = nullptr;
    dJointFeedback motor_feedback{};
  };
  // Who a contact of the current step belongs to.
  struct ContactOwner {
    int wheel = -1;
    int body = -1;
  };

  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dGeomID ground = nullptr;
  dJointGroupID contact_group = nullptr;
  dThreadingImplementationID threading = nullptr;

  std::vector<dBodyID> bodies;
  std::vector<Geom> geoms;
  std::vector<Wheel> wheels;
  std::vector<std::unique_ptr<Joint>> joints;  // stable addresses for the feedback

  std::vector<std::string> material_names;
  std::vector<ContactMaterial> materials;  // n x n, symmetric
  double friction_scale = 1.0;

  // outputs of the last step
  std::vector<double> wheel_normal_force;
  std::vector<char> touched_ground;
  std::array<dJointFeedback, kMaxContacts> contact_feedback{};
  std::array<ContactOwner, kMaxContacts> contact_owner{};
  int num_contacts = 0;

  const ContactMaterial& pair(MaterialId a, MaterialId b) const {
    const std::size_t n = material_names.size();
    return materials[static_cast<std::size_t>(a.index) * n + static_cast<std::size_t>(b.index)];
  }
};

// ---- construction -------------------------------------------------------------------------

World::World(const WorldConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  ThrowUnless(config.dt > 0 && std::isfinite(config.dt),
              "WorldConfig.dt must be positive, got " + std::to_string(config.dt));
  ThrowUnless(config.quickstep_iterations > 0, "WorldConfig.quickstep_iterations must be > 0");
  InitOdeOnce();
  EnsureThreadData();
  auto& m = *impl_;
  m.world = dWorldCreate();
  dWorldSetGravity(m.world, config.gravity.x(), config.gravity.y(), config.gravity.z());
  dWorldSetContactSurfaceLayer(m.world, config.contact_surface_layer);
  dWorldSetContactMaxCorrectingVel(m.world, config.contact_max_correcting_vel);
  dWorldSetQuickStepNumIterations(m.world, config.quickstep_iterations);
  // each world its own threading implementation (docs/simulation.md)
  m.threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(m.world, dThreadingImplementationGetFunctions(m.threading),
                                       m.threading);
  m.space = dSimpleSpaceCreate(nullptr);
  m.ground = dCreatePlane(m.space, 0, 0, 1, config.ground_height);
  m.contact_group = dJointGroupCreate(0);
  AddMaterial("ground");
}

World::~World() {
  auto& m = *impl_;
  dWorldSetStepThreadingImplementation(m.world, nullptr, nullptr);
  dJointGroupDestroy(m.contact_group);
  dSpaceDestroy(m.space);  // destroys the geoms it holds
  dWorldDestroy(m.world);  // destroys bodies and joints
  dThreadingFreeImplementation(m.threading);
}

void World::CheckBody(BodyId b) const {
  if (b.index >= 0 && b.index < num_bodies()) [[likely]]
    return;
  throw std::invalid_argument("World: body index " + std::to_string(b.index) +
                              " out of range [0, " + std::to_string(num_bodies()) + ")");
}

void World::CheckJoint(JointId j) const {
  if (j.index >= 0 && j.index < static_cast<int>(impl_->joints.size())) [[likely]]
    return;
  throw std::invalid_argument("World: joint index " + std::to_string(j.index) +
                              " out of range");
}

// ---- materials ----------------------------------------------------------------------------

MaterialId World::AddMaterial(const std::string& name) {
  auto& m = *impl_;
  const std::size_t old_n = m.material_names.size();
  const std::size_t n = old_n + 1;
  std::vector<ContactMaterial> grown(n * n);
  for (std::size_t i = 0; i < old_n; ++i)
    for (std::size_t k = 0; k < old_n; ++k) grown[i * n + k] = m.materials[i * old_n + k];
  m.materials = std::move(grown);
  m.material_names.push_back(name);
  return MaterialId{static_cast<int>(old_n)};
}

void World::SetContactMaterial(MaterialId a, MaterialId b, const ContactMaterial& material) {
  const int n = static_cast<int>(impl_->material_names.size());
  ThrowUnless(a.index >= 0 && a.index < n && b.index >= 0 && b.index < n,
              "World::SetContactMaterial: unknown material index");
  ThrowUnless(material.mu_longitudinal >= 0 && material.mu_lateral >= 0 &&
                  material.stiffness > 0 && material.damping >= 0 && material.lateral_slip >= 0 &&
                  material.restitution >= 0 && material.restitution <= 1,
              "World::SetContactMaterial: friction, slip and damping must be >= 0, stiffness > 0, "
              "restitution in [0, 1]");
  const std::size_t un = static_cast<std::size_t>(n);
  impl_->materials[static_cast<std::size_t>(a.index) * un + static_cast<std::size_t>(b.index)] =
      material;
  impl_->materials[static_cast<std::size_t>(b.index) * un + static_cast<std::size_t>(a.index)] =
      material;
}

const ContactMaterial& World::contact_material(MaterialId a, MaterialId b) const {
  return impl_->pair(a, b);
}

void World::SetFrictionScale(double scale) {
  ThrowUnless(scale >= 0 && std::isfinite(scale),
              "World::SetFrictionScale: scale must be finite and >= 0");
  impl_->friction_scale = scale;
}

// ---- bodies -------------------------------------------------------------------------------

BodyId World::AddBody(const std::string& name, const MassProperties& mass, const Vec3& position,
                      const Quat& orientation) {
  auto& m = *impl_;
  dBodyID body = dBodyCreate(m.world);
  m.bodies.push_back(body);
  bodies_.push_back(name);
  m.touched_ground.push_back(0);
  const BodyId id{num_bodies() - 1};
  SetMass(id, mass);
  SetPose(id, position, orientation);
  return id;
}

const std::string& World::body_name(BodyId b) const {
  CheckBody(b);
  return bodies_[static_cast<std::size_t>(b.index)];
}

void World::SetMass(BodyId b, const MassProperties& mass) {
  CheckBody(b);
  ThrowUnless(mass.mass > 0 && std::isfinite(mass.mass),
              "World::SetMass: mass of '" + body_name(b) + "' must be positive");
  const Mat3& I = mass.inertia;
  ThrowUnless(I.allFinite() && I.diagonal().minCoeff() > 0,
              "World::SetMass: inertia of '" + body_name(b) + "' must be positive definite");
  dMass dm;
  dMassSetParameters(&dm, mass.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
                     I(1, 2));
  dBodySetMass(impl_->bodies[static_cast<std::size_t>(b.index)], &dm);
}

MassProperties World::mass(BodyId b) const {
  CheckBody(b);
  dMass dm;
  dBodyGetMass(impl_->bodies[static_cast<std::size_t>(b.index)], &dm);
  MassProperties out;
  out.mass = dm.mass;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.inertia(r, c) = dm.I[4 * r + c];
  return out;
}

double World::TotalMass() const {
  double total = 0.0;
  for (int i = 0; i < num_bodies(); ++i) total += mass(BodyId{i}).mass;
  return total;
}

Vec3 World::position(BodyId b) const {
  CheckBody(b);
  return ToVec3(dBodyGetPosition(impl_->bodies[static_cast<std::size_t>(b.index)]));
}

Quat World::orientation(BodyId b) const {
  CheckBody(b);
  const dReal* q = dBodyGetQuaternion(impl_->bodies[static_cast<std::size_t>(b.index)]);
  return Quat(q[0], q[1], q[2], q[3]);
}

Mat3 World::rotation(BodyId b) const {
  CheckBody(b);
  const dReal* R = dBodyGetRotation(impl_->bodies[static_cast<std::size_t>(b.index)]);
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = R[4 * r + c];
  return out;
}

Vec3 World::linear_velocity(BodyId b) const {
  CheckBody(b);
  return ToVec3(dBodyGetLinearVel(impl_->bodies[static_cast<std::size_t>(b.index)]));
}

Vec3 World::angular_velocity(BodyId b) const {
  CheckBody(b);
  return ToVec3(dBodyGetAngularVel(impl_->bodies[static_cast<std::size_t>(b.index)]));
}

Vec3 World::PointVelocity(BodyId b, const Vec3& p) const {
  CheckBody(b);
  dVector3 v;
  dBodyGetPointVel(impl_->bodies[static_cast<std::size_t>(b.index)], p.x(), p.y(), p.z(), v);
  return ToVec3(v);
}

void World::SetPose(BodyId b, const Vec3& position, const Quat& orientation) {
  CheckBody(b);
  ThrowUnless(position.allFinite() && orientation.coeffs().allFinite() &&
                  orientation.norm() > 1e-12,
              "World::SetPose: non-finite pose or zero quaternion for '" + body_name(b) + "'");
  dBodyID body = impl_->bodies[static_cast<std::size_t>(b.index)];
  const Quat q = orientation.normalized();
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetPosition(body, position.x(), position.y(), position.z());
  SetCanonicalQuaternion(body, dq);  // never dBodySetRotation: it rounds differently
}

void World::SetVelocity(BodyId b, const Vec3& linear, const Vec3& angular) {
  CheckBody(b);
  ThrowUnless(linear.allFinite() && angular.allFinite(),
              "World::SetVelocity: non-finite velocity for '" + body_name(b) + "'");
  dBodyID body = impl_->bodies[static_cast<std::size_t>(b.index)];
  dBodySetLinearVel(body, linear.x(), linear.y(), linear.z());
  dBodySetAngularVel(body, angular.x(), angular.y(), angular.z());
}

void World::AddForce(BodyId b, const Vec3& force) {
  CheckBody(b);
  dBodyAddForce(impl_->bodies[static_cast<std::size_t>(b.index)], force.x(), force.y(),
                force.z());
}

void World::AddTorque(BodyId b, const Vec3& torque) {
  CheckBody(b);
  ThrowUnless(torque.allFinite(), "World::AddTorque: non-finite torque for '" + body_name(b) + "'");
  dBodyAddTorque(impl_->bodies[static_cast<std::size_t>(b.index)], torque.x(), torque.y(),
                 torque.z());
}

// ---- geoms --------------------------------------------------------------------------------

namespace {
void AttachGeom(dGeomID g, dBodyID body, const Vec3& offset, const Quat& rot) {
  dGeomSetBody(g, body);
  dGeomSetOffsetPosition(g, offset.x(), offset.y(), offset.z());
  const Quat q = rot.normalized();
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dGeomSetOffsetQuaternion(g, dq);
}
}  // namespace

GeomId World::AddBox(BodyId b, const Vec3& size, const Vec3& offset, const Quat& offset_rotation,
                     MaterialId material) {
  CheckBody(b);
  ThrowUnless((size.array() > 0).all(), "World::AddBox: size must be positive");
  auto& m = *impl_;
  dGeomID g = dCreateBox(m.space, size.x(), size.y(), size.z());
  AttachGeom(g, m.bodies[static_cast<std::size_t>(b.index)], offset, offset_rotation);
  m.geoms.push_back({g, b.index, material, offset.norm() + 0.5 * size.norm()});
  return GeomId{static_cast<int>(m.geoms.size()) - 1};
}

GeomId World::AddSphere(BodyId b, double radius, const Vec3& offset, MaterialId material) {
  CheckBody(b);
  ThrowUnless(radius > 0, "World::AddSphere: radius must be positive");
  auto& m = *impl_;
  dGeomID g = dCreateSphere(m.space, radius);
  AttachGeom(g, m.bodies[static_cast<std::size_t>(b.index)], offset, Quat::Identity());
  m.geoms.push_back({g, b.index, material, offset.norm() + radius});
  return GeomId{static_cast<int>(m.geoms.size()) - 1};
}

bool World::TouchedGround(BodyId b) const {
  CheckBody(b);
  return impl_->touched_ground[static_cast<std::size_t>(b.index)] != 0;
}

// ---- wheels -------------------------------------------------------------------------------

WheelId World::AddWheel(BodyId b, const Vec3& axle, double ring_radius, double tube_radius,
                        MaterialId material) {
  CheckBody(b);
  ThrowUnless(axle.allFinite() && axle.norm() > 1e-9, "World::AddWheel: axle must be non-zero");
  ThrowUnless(ring_radius > 0 && tube_radius > 0,
              "World::AddWheel: ring and tube radius must be positive");
  auto& m = *impl_;
  m.wheels.push_back({b.index, axle.normalized(), ring_radius, tube_radius, material});
  m.wheel_normal_force.push_back(0.0);
  return WheelId{static_cast<int>(m.wheels.size()) - 1};
}

WheelGroundState World::wheel_ground_state(WheelId w) const {
  const auto& m = *impl_;
  ThrowUnless(w.index >= 0 && w.index < static_cast<int>(m.wheels.size()),
              "World: wheel index out of range");  // a literal: no allocation
  const auto& wheel = m.wheels[static_cast<std::size_t>(w.index)];
  const BodyId body{wheel.body};
  const Vec3 n = Vec3::UnitZ();
  const Vec3 centre = position(body);
  const Vec3 axle = rotation(body) * wheel.axle;

  WheelGroundState s;
  // lowest point of the ring: the component of -n perpendicular to the axle
  const Vec3 down = -n + n.dot(axle) * axle;
  const double down_norm = down.norm();
  Vec3 ring_point = centre;
  if (down_norm > 1e-9) {
    ring_point = centre + wheel.ring_radius * (down / down_norm);
    s.rolling_direction = axle.cross(n) / down_norm;
    s.lateral_direction = n.cross(s.rolling_direction);
  }
  s.point = ring_point - wheel.tube_radius * n;
  s.clearance = s.point.z() - config_.ground_height;
  s.penetration = std::max(0.0, -s.clearance);
  s.in_contact = s.clearance < 0.0;
  const Vec3 v = PointVelocity(body, s.point);
  s.slip_longitudinal = v.dot(s.rolling_direction);
  s.slip_lateral = v.dot(s.lateral_direction);
  s.normal_force = m.wheel_normal_force[static_cast<std::size_t>(w.index)];
  return s;
}

double World::wheel_normal_force(WheelId w) const {
  ThrowUnless(w.index >= 0 && w.index < static_cast<int>(impl_->wheels.size()),
              "World: wheel index out of range");
  return impl_->wheel_normal_force[static_cast<std::size_t>(w.index)];
}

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

// ---- stepping -----------------------------------------------------------------------------

void World::Collide() {
  auto& m = *impl_;
  m.num_contacts = 0;
  const double h = config_.dt;
  const MaterialId ground = kGroundMaterial;

  auto add_contact = [&](const dContactGeom& geom, const ContactMaterial& mat,
                         const Vec3* fdir1, int wheel, int body) {
    if (m.num_contacts >= kMaxContacts) {
      ++health_.contacts_dropped;
      return;
    }
    dContact c{};
    c.geom = geom;
    c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    c.surface.mu = mat.mu_longitudinal * m.friction_scale;
    if (fdir1 != nullptr) {
      c.surface.mode |= dContactMu2 | dContactFDir1;
      c.surface.mu2 = mat.mu_lateral * m.friction_scale;
      c.fdir1[0] = fdir1->x();
      c.fdir1[1] = fdir1->y();
      c.fdir1[2] = fdir1->z();
      if (mat.lateral_slip > 0) {
        c.surface.mode |= dContactSlip2;
        c.surface.slip2 = mat.lateral_slip;
      }
    }
    if (mat.restitution > 0) {
      c.surface.mode |= dContactBounce;
      c.surface.bounce = mat.restitution;
      c.surface.bounce_vel = 0.1;
    }
    // spring-damper to ERP/CFM (ODE manual): erp = h k / (h k + c), cfm = 1 / (h k + c)
    const double denom = h * mat.stiffness + mat.damping;
    c.surface.soft_erp = h * mat.stiffness / denom;
    c.surface.soft_cfm = 1.0 / denom;
    dJointID j = dJointCreateContact(m.world, m.contact_group, &c);
    dJointAttach(j, m.bodies[static_cast<std::size_t>(body)], nullptr);
    const auto k = static_cast<std::size_t>(m.num_contacts);
    dJointSetFeedback(j, &m.contact_feedback[k]);
    m.contact_owner[k] = {wheel, body};
    ++m.num_contacts;
  };

  // tyres: one analytic contact each at the torus' lowest point
  for (std::size_t w = 0; w < m.wheels.size(); ++w) {
    const WheelGroundState s = wheel_ground_state(WheelId{static_cast<int>(w)});
    if (!s.in_contact) continue;
    dContactGeom geom{};
    geom.pos[0] = s.point.x();
    geom.pos[1] = s.point.y();
    geom.pos[2] = s.point.z();
    geom.normal[2] = 1.0;
    geom.depth = s.penetration;
    const bool has_dir = s.rolling_direction.squaredNorm() > 0.5;  // skipped when lying flat
    add_contact(geom, m.pair(m.wheels[w].material, ground), has_dir ? &s.rolling_direction : nullptr,
                static_cast<int>(w), m.wheels[w].body);
  }

  // other geoms against the ground plane
  std::array<dContactGeom, 8> found{};
  const double reject_above = config_.ground_height + config_.contact_surface_layer;
  for (const auto& g : m.geoms) {
    // a geom whose every point is above the ground cannot touch it
    if (dBodyGetPosition(m.bodies[static_cast<std::size_t>(g.body)])[2] - g.reach > reject_above)
      continue;
    const int n = dCollide(g.id, m.ground, static_cast<int>(found.size()), found.data(),
                           sizeof(dContactGeom));
    for (int i = 0; i < n; ++i)
      add_contact(found[static_cast<std::size_t>(i)], m.pair(g.material, ground), nullptr, -1,
                  g.body);
  }
}

bool World::StateIsHealthy() const {
  const double v2 = config_.max_linear_speed * config_.max_linear_speed;
  const double w2 = config_.max_angular_speed * config_.max_angular_speed;
  for (dBodyID b : impl_->bodies) {
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    if (!Finite3(p) || !Finite3(v) || !Finite3(w) || !Finite3(q) || !std::isfinite(q[3]))
      return false;
    if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > v2) return false;
    if (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > w2) return false;
  }
  return true;
}

StepStatus World::Step() {
  EnsureThreadData();
  auto& m = *impl_;
  Collide();
  if (config_.step_method == StepMethod::kDirect)
    dWorldStep(m.world, config_.dt);
  else
    dWorldQuickStep(m.world, config_.dt);

  // read this step's contact forces before the contacts go
  std::fill(m.wheel_normal_force.begin(), m.wheel_normal_force.end(), 0.0);
  std::fill(m.touched_ground.begin(), m.touched_ground.end(), 0);
  for (int k = 0; k < m.num_contacts; ++k) {
    const auto& owner = m.contact_owner[static_cast<std::size_t>(k)];
    if (owner.wheel >= 0)
      m.wheel_normal_force[static_cast<std::size_t>(owner.wheel)] +=
          m.contact_feedback[static_cast<std::size_t>(k)].f1[2];
    else
      m.touched_ground[static_cast<std::size_t>(owner.body)] = 1;
  }
  dJointGroupEmpty(m.contact_group);
  // keep every quaternion at a fixed point of ODE's normalisation, so that a snapshot
  // restores to exactly the live state and taking one changes nothing
  for (dBodyID b : m.bodies) SetCanonicalQuaternion(b, dBodyGetQuaternion(b));
  time_ += config_.dt;
  ++steps_;
  if (!StateIsHealthy()) {
    ++health_.blow_ups;
    return StepStatus::kBlowUp;
  }
  return StepStatus::kOk;
}

WorldState World::Snapshot() const {
  WorldState s;
  s.time = time_;
  s.steps = steps_;
  s.bodies.resize(impl_->bodies.size());
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) {
    dBodyID b = impl_->bodies[i];
    BodyState& out = s.bodies[i];
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    for (int k = 0; k < 3; ++k) {
      out.position[static_cast<std::size_t>(k)] = p[k];
      out.linear_velocity[static_cast<std::size_t>(k)] = v[k];
      out.angular_velocity[static_cast<std::size_t>(k)] = w[k];
    }
    for (int k = 0; k < 4; ++k) out.quaternion[static_cast<std::size_t>(k)] = q[k];
  }
  return s;
}

void World::Restore(const WorldState& state) { SetState(state, true); }
void World::Place(const WorldState& state) { SetState(state, false); }

void World::SetState(const WorldState& state, bool exact) {
  auto& m = *impl_;
  ThrowUnless(state.bodies.size() == m.bodies.size(),
              "World::Restore: the state has " + std::to_string(state.bodies.size()) +
                  " bodies, world has " + std::to_string(m.bodies.size()));
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    dBodyID b = m.bodies[i];
    const BodyState& in = state.bodies[i];
    dBodySetPosition(b, in.position[0], in.position[1], in.position[2]);
    if (exact)
      SetExactQuaternion(b, in.quaternion.data());
    else
      SetCanonicalQuaternion(b, in.quaternion.data());
    dBodySetLinearVel(b, in.linear_velocity[0], in.linear_velocity[1], in.linear_velocity[2]);
    dBodySetAngularVel(b, in.angular_velocity[0], in.angular_velocity[1],
                       in.angular_velocity[2]);
    dBodySetForce(b, 0, 0, 0);
    dBodySetTorque(b, 0, 0, 0);
  }
  std::fill(m.wheel_normal_force.begin(), m.wheel_normal_force.end(), 0.0);
  std::fill(m.touched_ground.begin(), m.touched_ground.end(), 0);
  time_ = state.time;
  steps_ = state.steps;
}

}  // namespace engine
