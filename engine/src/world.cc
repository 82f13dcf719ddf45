#include "engine/world.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include "world_impl.h"

namespace engine {
namespace {

// ODE is initialised once per process.
void InitOdeOnce() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
}

std::string Str(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

}  // namespace

using detail::EnsureThreadData;
using detail::SetCanonicalQuaternion;
using detail::ToVec3;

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

}  // namespace engine
