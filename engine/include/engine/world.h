// A thin RAII layer over one ODE world: bodies, joints, geoms, analytic tyre contacts,
// contact materials per geom pair, fixed-step stepping, snapshot/restore and blow-up
// detection. Nothing here knows about the UMV; no ODE type leaks through this header.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/types.h"

namespace engine {

/// Which ODE solver advances the world.
enum class StepMethod {
  kDirect,     ///< dWorldStep: direct LCP, deterministic, the default (docs/simulation.md).
  kQuickStep,  ///< dWorldQuickStep: iterative; not bit-reproducible across processes.
};

/// Settings of one world; every field has a unit.
struct WorldConfig {
  double dt = 0.005;                       ///< physics step [s]
  Vec3 gravity{0.0, 0.0, -9.81};           ///< [m/s^2]
  StepMethod step_method = StepMethod::kDirect;
  int quickstep_iterations = 20;           ///< only for kQuickStep [-]
  double contact_surface_layer = 0.001;    ///< depth allowed before correction [m]
  double contact_max_correcting_vel = 1.0; ///< cap on penetration-correction speed [m/s]
  double ground_height = 0.0;              ///< the ground is the plane z = ground_height [m]
  double max_linear_speed = 100.0;         ///< a body faster than this is a blow-up [m/s]
  double max_angular_speed = 500.0;        ///< a body spinning faster is a blow-up [rad/s]
};

/// Contact properties of one pair of materials. Friction is a pyramid: for a wheel,
/// direction 1 is the rolling direction and direction 2 the lateral one.
struct ContactMaterial {
  double mu_longitudinal = 1.0;  ///< Coulomb coefficient along fdir1 (rolling) [-]
  double mu_lateral = 1.0;       ///< Coulomb coefficient along fdir2 (sideways) [-]
  double stiffness = 1.0e5;      ///< normal spring, turned into ERP [N/m]
  double damping = 1.0e3;        ///< normal damper, turned into CFM [N s/m]
  double lateral_slip = 0.0;     ///< force-dependent slip along fdir2 [m/s per N], 0 = off
  double restitution = 0.0;      ///< bounce [-]
};

/// Kinematic state of one body: everything ODE integrates.
struct BodyState {
  std::array<double, 3> position{};          ///< [m]
  std::array<double, 4> quaternion{1, 0, 0, 0};  ///< (w, x, y, z), as ODE keeps it
  std::array<double, 3> linear_velocity{};   ///< [m/s]
  std::array<double, 3> angular_velocity{};  ///< [rad/s], world frame
  friend bool operator==(const BodyState&, const BodyState&) = default;
};

/// A full snapshot of a world: restoring it reproduces the future bit for bit.
struct WorldState {
  std::vector<BodyState> bodies;
  double time = 0.0;        ///< simulated time [s]
  std::int64_t steps = 0;   ///< physics steps taken
  friend bool operator==(const WorldState&, const WorldState&) = default;
};

/// Outcome of one physics step.
enum class StepStatus {
  kOk,
  kBlowUp,  ///< a body became non-finite or faster than the WorldConfig limits
};

/// Counters of unhealthy events since the world was built.
struct Health {
  std::int64_t blow_ups = 0;         ///< steps that ended in StepStatus::kBlowUp
  std::int64_t contacts_dropped = 0; ///< contacts beyond the per-step capacity
};

/// State of a wheel's tyre against the ground, computed from the current body state.
struct WheelGroundState {
  bool in_contact = false;        ///< the torus touches or penetrates the ground
  Vec3 point = Vec3::Zero();      ///< lowest point of the tyre [m]
  double penetration = 0.0;       ///< > 0 when in contact [m]
  double clearance = 0.0;         ///< height of the lowest tyre point above ground [m]
  Vec3 rolling_direction = Vec3::Zero();  ///< unit, in the ground plane (fdir1)
  Vec3 lateral_direction = Vec3::Zero();  ///< unit, in the ground plane, along the axle
  double slip_longitudinal = 0.0; ///< contact-point speed along rolling_direction [m/s]
  double slip_lateral = 0.0;      ///< contact-point speed along lateral_direction [m/s]
  double normal_force = 0.0;      ///< ground reaction of the last step [N]
};

/// Mass and rotational inertia of a body about its centre of mass, in the body frame.
struct MassProperties {
  double mass = 1.0;                  ///< [kg]
  Mat3 inertia = Mat3::Identity();    ///< about the COM, body axes [kg m^2]
};

/// Solid box mass properties (size = full edge lengths).
MassProperties BoxMass(double mass, const Vec3& size);
/// Solid cylinder with its axis along the body's local `axis` (0 = x, 1 = y, 2 = z).
MassProperties CylinderMass(double mass, double radius, double length, int axis);

/// One ODE world with its own threading implementation (docs/simulation.md: the shared default
/// crashes when two threads step two worlds). Owns every ODE object it creates and
/// destroys them in the right order. Not copyable; movable through unique_ptr.
class World {
 public:
  explicit World(const WorldConfig& config = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const WorldConfig& config() const { return config_; }

  // ---- materials ---------------------------------------------------------------------
  /// Registers a named material. The ground uses kGroundMaterial.
  MaterialId AddMaterial(const std::string& name);
  /// Sets the contact properties for the pair (a, b); symmetric.
  void SetContactMaterial(MaterialId a, MaterialId b, const ContactMaterial& material);
  const ContactMaterial& contact_material(MaterialId a, MaterialId b) const;
  /// Multiplies every friction coefficient (domain randomization); 1 = as configured.
  void SetFrictionScale(double scale);
  static constexpr MaterialId kGroundMaterial{0};

  // ---- bodies --------------------------------------------------------------------------
  /// Adds a rigid body whose origin is its centre of mass.
  BodyId AddBody(const std::string& name, const MassProperties& mass, const Vec3& position,
                 const Quat& orientation);
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  const std::string& body_name(BodyId b) const;
  void SetMass(BodyId b, const MassProperties& mass);
  MassProperties mass(BodyId b) const;
  double TotalMass() const;

  Vec3 position(BodyId b) const;
  Quat orientation(BodyId b) const;
  Mat3 rotation(BodyId b) const;
  Vec3 linear_velocity(BodyId b) const;
  Vec3 angular_velocity(BodyId b) const;  ///< world frame [rad/s]
  /// Velocity of the material point of body b currently at world point p [m/s].
  Vec3 PointVelocity(BodyId b, const Vec3& p) const;
  void SetPose(BodyId b, const Vec3& position, const Quat& orientation);
  void SetVelocity(BodyId b, const Vec3& linear, const Vec3& angular);
  /// Adds a force at the centre of mass for the next step only [N].
  void AddForce(BodyId b, const Vec3& force);
  /// Adds a torque (world frame) for the next step only [N m].
  void AddTorque(BodyId b, const Vec3& torque);

  // ---- collision geoms -----------------------------------------------------------------
  /// A box attached to body b, offset in the body frame. Collides with the ground.
  GeomId AddBox(BodyId b, const Vec3& size, const Vec3& offset, const Quat& offset_rotation,
                MaterialId material);
  /// A sphere attached to body b, offset in the body frame. Collides with the ground.
  GeomId AddSphere(BodyId b, double radius, const Vec3& offset, MaterialId material);
  /// True when a geom of body b touched the ground in the last step (wheels excluded).
  bool TouchedGround(BodyId b) const;

  // ---- wheels --------------------------------------------------------------------------
  /// A tyre modelled as a torus around the body's local `axle` (unit) through its origin:
  /// a ring of `ring_radius` swept by a tube of `tube_radius`. Its contact with the flat
  /// ground is computed analytically: one contact at the lowest point, friction pyramid
  /// with fdir1 along the rolling direction (docs/simulation.md: flat cylinder treads give false
  /// roll stiffness).
  WheelId AddWheel(BodyId b, const Vec3& axle, double ring_radius, double tube_radius,
                   MaterialId material);
  WheelGroundState wheel_ground_state(WheelId w) const;
  /// The wheel's ground reaction in the last step [N] (cheaper than wheel_ground_state).
  double wheel_normal_force(WheelId w) const;

  // ---- joints --------------------------------------------------------------------------
  /// A hinge between `child` and `parent` (parent may be kWorldBody) through `anchor`
  /// about `axis`, both in world coordinates at the current pose. Its angle is 0 in the
  /// current pose and measures the child's rotation relative to the parent about `axis`.
  JointId AddHinge(BodyId child, BodyId parent, const Vec3& anchor, const Vec3& axis);
  /// Joint stops [rad]; lo <= hi.
  void SetHingeLimits(JointId j, double lo, double hi);
  /// Velocity servo on the hinge for the next steps: drives the angle rate toward
  /// `target_rate` [rad/s] with at most `max_torque` [N m]. `softness` is ODE's motor CFM,
  /// 1/damping [rad/s per N m]: 0 makes a rigid servo, 1/kd an implicit damper of gain kd.
  void SetHingeMotor(JointId j, double target_rate, double max_torque, double softness);
  /// Creates the hinge's motor now, idle (SetHingeMotor does it on first use). ODE stores
  /// the motor's axis in the child's frame, converted from the world frame at the pose of
  /// this moment, so the last bits of every later step depend on that pose: a world that
  /// restores a Snapshot() must have created its motors at the same pose as the world the
  /// snapshot came from (umv::UmvSim::Restore).
  void CreateHingeMotor(JointId j);
  double HingeAngle(JointId j) const;  ///< [rad]
  double HingeRate(JointId j) const;   ///< [rad/s]
  /// Torque about the hinge axis that the hinge's motor applied to the child in the last
  /// step, positive when it drives the angle up [N m]. Joint-stop reactions are not in it.
  double HingeAxialTorque(JointId j) const;
  Vec3 HingeAxis(JointId j) const;     ///< world frame
  Vec3 HingeAnchor(JointId j) const;   ///< world frame, as seen from the first body

  /// An angular motor on one body against the world, one axis given in world coordinates.
  JointId AddAngularMotor(BodyId b);
  /// Drives body b's angular rate about world `axis` toward `target_rate` [rad/s] with at
  /// most `max_torque` [N m].
  void SetAngularMotor(JointId j, const Vec3& axis, double target_rate, double max_torque);
  /// Disables (max torque 0) the angular motor.
  void DisableAngularMotor(JointId j);

  // ---- stepping and state --------------------------------------------------------------
  /// Collides, steps one dt, clears the contacts and checks the state. On kBlowUp the
  /// state is unusable until Restore() or Place().
  [[nodiscard]] StepStatus Step();
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  const Health& health() const { return health_; }

  /// The full state: Restore() of a snapshot reproduces the future bit for bit (its
  /// quaternions and rotations as the step left them, not renormalised by ODE).
  WorldState Snapshot() const;
  /// Restores a snapshot of this world in place (same bodies). Pending forces and the
  /// outputs of the last step (contact forces, ground touches) are cleared.
  void Restore(const WorldState& state);
  /// Sets a state built by hand (an initial pose): as Restore(), but each quaternion goes to
  /// a fixed point of ODE's normalisation first, as SetPose() does.
  void Place(const WorldState& state);

  /// Maximum number of contacts one step can hold.
  static constexpr int kMaxContacts = 64;

 private:
  void SetState(const WorldState& state, bool exact);
  struct Impl;
  void CheckBody(BodyId b) const;
  void CheckJoint(JointId j) const;
  void Collide();
  bool StateIsHealthy() const;

  WorldConfig config_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> bodies_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  Health health_;
};

}  // namespace engine
