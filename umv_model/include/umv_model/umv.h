// The UMV on the engine: builder, PD actuators with limits, delay and randomization,
// sensors, in-place reset and snapshots. One UmvSim per environment.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <memory>

#include "engine/world.h"
#include "umv_model/params.h"

namespace umv {

using engine::Quat;
using engine::Vec3;

/// Actuator order of actions and joint velocities (the paper's order).
enum Actuator : int {
  kUpperBody = 0,
  kLowerBody = 1,
  kFork = 2,
  kRearWheel = 3,
  kNumActuators = 4,
};
/// Joints with a bounded position (observed): upper-body, lower-body, fork.
inline constexpr int kNumPositionJoints = 3;

/// One action: position targets for upper-body, lower-body and fork [rad], and the rear
/// wheel's rate target [rad/s] (positive rolls forward).
using Action = std::array<double, kNumActuators>;

/// Per-episode randomization of the robot (the paper's domain randomization table).
struct Randomization {
  double mass_scale = 1.0;      ///< multiplies every body's mass and inertia [-]
  double friction_scale = 1.0;  ///< multiplies every friction coefficient [-]
  double motor_strength = 1.0;  ///< multiplies every torque limit [-]
  double gain_scale = 1.0;      ///< multiplies kp and kd [-]
  int action_delay_steps = 0;   ///< 0 or 1 policy steps
  /// 0 to decimation - 1: physics steps at the start of each policy step that still track
  /// the previous action (IsaacLab's DelayedPDActuator counts its delay this way); with
  /// action_delay_steps 1 the whole policy step does.
  int action_delay_physics_steps = 0;
};

/// Where and how the UMV starts after a reset.
struct InitialState {
  double x = 0.0;      ///< [m]
  double y = 0.0;      ///< [m]
  double yaw = 0.0;    ///< heading, about world z [rad]
  double roll = 0.0;   ///< lean about the line through both tyre contacts, + = right side down [rad]
  double speed = 0.0;  ///< forward speed, wheels rolling without slip [m/s]
  double upper_body = std::numeric_limits<double>::quiet_NaN();  ///< NaN = nominal [rad]
  double lower_body = std::numeric_limits<double>::quiet_NaN();  ///< NaN = nominal [rad]
  double fork = 0.0;   ///< steering angle, + = left [rad]
};

/// What the robot's sensors read (the policy's proprioception), plus the base pose and
/// velocity for rewards and the critic. The base is the frame body.
struct Sensors {
  std::array<double, kNumPositionJoints> joint_pos{};  ///< upper, lower, fork [rad]
  std::array<double, kNumActuators> joint_vel{};       ///< upper, lower, fork, rear [rad/s]
  Vec3 base_angular_velocity = Vec3::Zero();  ///< base frame [rad/s]
  Vec3 gravity_in_base = Vec3::Zero();        ///< unit gravity direction, base frame [-]
  Vec3 base_position = Vec3::Zero();          ///< world [m]
  Quat base_orientation = Quat::Identity();   ///< world
  Vec3 base_linear_velocity = Vec3::Zero();   ///< world [m/s]
  Vec3 base_linear_velocity_local = Vec3::Zero();  ///< base frame [m/s]
};

/// Full state of a UmvSim: restoring it reproduces the future bit for bit.
struct UmvState {
  engine::WorldState world;
  Action pending{};   ///< the action waiting out the delay
  Action applied{};   ///< the targets the actuators track now
  int hold = 0;       ///< physics steps before `pending` is applied (the physics-step delay)
  friend bool operator==(const UmvState&, const UmvState&) = default;
};

/// Body handles of the UMV in its world.
struct UmvBodies {
  engine::BodyId frame, fork, front_wheel, rear_wheel, boing_lower, boing_upper;
};

/// The collision shape of one body, centred on the body's origin and aligned with its frame
/// (for recordings and replays).
struct BodyShape {
  enum class Kind { kBox, kWheel };
  const char* name = "";
  engine::BodyId body;
  Kind kind = Kind::kBox;
  /// kBox: full extents along the body's x, y, z [m]; kWheel: outer radius, width and tyre
  /// tube radius [m], the axle along the body's y.
  Vec3 size = Vec3::Zero();
};
inline constexpr int kNumBodies = 6;

/// One simulated UMV in its own ODE world.
class UmvSim {
 public:
  /// Builds the UMV; throws ParamError when `params` are invalid.
  explicit UmvSim(const UmvParams& params);

  const UmvParams& params() const { return params_; }

  /// Resets in place (no rebuild) to `init`, with the actuators holding that pose.
  void Reset(const InitialState& init = {});
  /// Applies a randomization; lasts until the next call. Masses change immediately.
  void SetRandomization(const Randomization& r);
  const Randomization& randomization() const { return randomization_; }

  /// Starts a policy step with `action` (or the previous one when delayed). Throws on a
  /// non-finite action.
  void SetAction(const Action& action);
  /// One physics step: PD actuation, contacts, integration, health check.
  [[nodiscard]] engine::StepStatus PhysicsStep();
  /// SetAction and params().sim.decimation physics steps; stops early on a blow-up.
  [[nodiscard]] engine::StepStatus PolicyStep(const Action& action);
  /// The nominal pose's targets with the rear wheel at `wheel_rate` [rad/s].
  Action NominalAction(double wheel_rate = 0.0) const;

  Sensors ReadSensors() const;
  double JointPosition(Actuator a) const;   ///< [rad]
  double JointVelocity(Actuator a) const;   ///< [rad/s]
  /// Torque the actuator's motor applied about its joint axis in the last physics step
  /// [N m]; the joint stops' reactions are not included.
  double AppliedTorque(Actuator a) const;
  const Action& applied_action() const { return state_applied_; }

  engine::WheelGroundState front_wheel_state() const;
  engine::WheelGroundState rear_wheel_state() const;
  /// The larger of the two tyres' ground reactions in the last physics step [N].
  double MaxWheelNormalForce() const;
  /// True when frame, fork or boing touched the ground in the last physics step.
  bool BodyTouchedGround() const;
  /// Roll (lean, + = right side down), pitch (+ = nose down) and yaw of the base [rad].
  Vec3 BaseRollPitchYaw() const;
  /// Centre of mass of the whole robot [m].
  Vec3 CenterOfMass() const;

  /// The full state; Restore() of it reproduces the future bit for bit, in this model or in
  /// one built and reset as this one was before its first step (as a resumed run is).
  UmvState Snapshot() const;
  void Restore(const UmvState& state);

  /// A rig outside the robot that acts on its world before every physics step, after the
  /// actuators (umv::RollHolder in umv_model/scripted.h); an empty one removes it. The
  /// robot as trained and served has none.
  void SetRig(std::function<void(engine::World&)> rig) { rig_ = std::move(rig); }

  engine::World& world() { return *world_; }
  const engine::World& world() const { return *world_; }
  const UmvBodies& bodies() const { return bodies_; }
  /// Every body's shape: frame, fork, front wheel, rear wheel, boing lower, boing upper.
  const std::array<BodyShape, kNumBodies>& shapes() const { return shapes_; }
  /// The hinge of an actuator, and the passive front wheel's hinge.
  engine::JointId joint(Actuator a) const { return joints_[a]; }
  engine::JointId front_wheel_joint() const { return front_wheel_joint_; }

 private:
  struct Layout;  // the reference pose's key points, the bodies' sizes, the materials
  void Build();
  Layout ReferenceLayout();  // also sets ref_ and nominal_mass_ (not the materials)
  void AddBodies(const Layout& l);                  // bodies, collision, wheels, shapes
  void AddJoints(const Layout& l);
  engine::WorldState PoseState(const InitialState& init) const;
  /// upper-body and lower-body angles of `init`, the nominal ones where it gives NaN
  std::pair<double, double> BoingAngles(const InitialState& init) const;
  void ApplyActuators();

  UmvParams params_;
  std::unique_ptr<engine::World> world_;
  UmvBodies bodies_;
  std::array<BodyShape, kNumBodies> shapes_{};
  std::array<engine::JointId, kNumActuators> joints_{};
  engine::JointId front_wheel_joint_;
  engine::WheelId front_wheel_, rear_wheel_;
  std::function<void(engine::World&)> rig_;

  // reference (all joint angles 0) poses of the bodies in the model frame
  struct RefPose {
    Vec3 position;
    Quat orientation;
  };
  std::array<RefPose, kNumBodies> ref_{};
  std::array<engine::MassProperties, kNumBodies> nominal_mass_{};
  Vec3 steer_axis_ = Vec3::UnitZ(), steer_point_ = Vec3::Zero();
  Vec3 boing_pivot_ = Vec3::Zero(), upper_pivot_ = Vec3::Zero();

  Randomization randomization_;
  Action pending_{};
  Action state_applied_{};
  int hold_ = 0;  // physics steps before pending_ is applied
};

}  // namespace umv
