// The small interface through which tasks talk to a robot: base pose and velocity, joint
// state, apply an action. The LineRides task depends on this, not on the UMV, so another
// robot (a quadruped, say) can be added without touching the task.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <string>
#include <vector>

#include "rl/binary_io.h"

namespace rl {

/// Base state in the world frame (x forward at reset, z up).
struct BaseState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          ///< [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   ///< world [m/s]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< world [rad/s]
};

/// A body as recordings show it: its collision shape, centred on the body's origin and
/// aligned with its frame.
struct BodyShape {
  std::string name;
  bool wheel = false;  ///< a wheel (torus tyre, axle along the body's y), else a box
  /// box: full extents along x, y, z [m]; wheel: outer radius, width, tyre tube radius [m]
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

/// The driven wheel on the ground: how fast its contact point slides sideways (the tyre's
/// lateral slip) and how fast its centre moves along the rolling direction.
struct WheelSlip {
  bool in_contact = false;
  double forward = 0.0;  ///< wheel centre speed along the rolling direction [m/s]
  double lateral = 0.0;  ///< contact-point speed along the axle's ground direction [m/s]
};

/// A body's pose in the world frame.
struct BodyPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// One episode's physical randomization (the paper's domain randomization table).
struct PhysicsRandomization {
  double mass_scale = 1.0;
  double friction_scale = 1.0;
  double motor_strength = 1.0;
  double gain_scale = 1.0;
  int action_delay_steps = 0;          ///< 0 or 1 policy steps
  int action_delay_physics_steps = 0;  ///< or this many physics steps of each policy step
};

/// Where a robot starts.
struct RobotStart {
  double yaw = 0.0;    ///< [rad]
  double speed = 0.0;  ///< forward [m/s]
};

/// A robot as the tasks see it. One instance per environment; not thread-safe.
/// The signals of a robot that rides on a steered and a driven wheel (Robot::bicycle()).
class Bicycle {
 public:
  virtual ~Bicycle() = default;
  /// How far the steering target among `targets` (one per action) lies beyond the steering
  /// joint's stops [rad], 0 within them.
  virtual double SteeringTargetExcess(std::span<const double> targets) const = 0;
  /// Steering joint rate [rad/s].
  virtual double SteeringRate() const = 0;
  /// The driven (rear) wheel's ground contact, for the slip metrics of drift stunts.
  virtual WheelSlip DriveWheelSlip() const = 0;
};

class Robot {
 public:
  virtual ~Robot() = default;

  /// Number of action entries (targets in the robot's own units after scaling).
  virtual int num_actions() const = 0;
  /// Number of bounded joints whose positions are observed.
  virtual int num_joint_positions() const = 0;
  /// Number of joint velocities observed.
  virtual int num_joint_velocities() const = 0;
  /// Number of posture entries a driving command can set (the UMV: the two boing joints).
  virtual int num_posture() const = 0;
  /// Time one Step() advances [s].
  virtual double policy_dt() const = 0;

  /// Resets in place and applies the randomization.
  virtual void Reset(const RobotStart& start, const PhysicsRandomization& randomization) = 0;
  /// Applies `targets` (num_actions entries, robot units) for one policy step. Returns
  /// false if the simulation blew up (the robot must then be reset).
  [[nodiscard]] virtual bool Step(std::span<const double> targets) = 0;
  /// Adds `delta` to the base's linear velocity (a push) [m/s].
  virtual void Kick(const Eigen::Vector3d& delta) = 0;
  /// An external torque on the base (world frame) during every following Step, until set
  /// again; Reset clears it, SaveState leaves it out (the task sets it before every Step)
  /// [N m]. The assist curriculum's (curriculum.assist_torque_start).
  virtual void SetBaseTorque(const Eigen::Vector3d& torque) = 0;

  virtual BaseState base() const = 0;
  /// Writes joint positions (num_joint_positions) and velocities (num_joint_velocities).
  virtual void ReadJoints(std::span<double> positions, std::span<double> velocities) const = 0;
  /// Current posture (num_posture entries), in the same units as posture commands.
  virtual void ReadPosture(std::span<double> posture) const = 0;
  /// The bodies, in the order ReadBodyPoses writes them.
  virtual std::vector<BodyShape> BodyShapes() const = 0;
  /// Writes every body's pose (BodyShapes().size() entries).
  virtual void ReadBodyPoses(std::span<BodyPose> poses) const = 0;
  /// Names of the joints whose positions ReadJoints writes, in its order.
  virtual std::vector<std::string> JointNames() const = 0;
  /// Action targets of the robot's resting pose (what a zero policy output maps to).
  virtual void DefaultTargets(std::span<double> targets) const = 0;
  /// Action targets that follow a driving command by themselves (a zero policy output with
  /// actions.command_feedforward): the posture joints at `posture`, the drive at `speed`
  /// [m/s]. Robots without such a mapping keep their resting pose.
  virtual void CommandTargets(double speed, std::span<const double, 2> posture,
                              std::span<double> targets) const {
    (void)speed;
    (void)posture;
    DefaultTargets(targets);
  }

  /// Largest ground contact normal force in the last policy step [N].
  virtual double MaxContactForce() const = 0;
  /// How many bounded joints are outside their limits now.
  virtual int JointLimitViolations() const = 0;
  /// True when a part that must not touch the ground did (a fall).
  virtual bool BodyOnGround() const = 0;
  /// True when no wheel or foot touches the ground.
  virtual bool Airborne() const = 0;
  /// What only a bicycle has (a steered wheel, a driven wheel), or nullptr for a robot
  /// without: the fork reward terms and the drift stunts' slip metrics read it.
  virtual const Bicycle* bicycle() const { return nullptr; }

  /// The full simulation state and randomization, for checkpoints: LoadState of a saved
  /// state reproduces the future bit for bit.
  virtual void SaveState(BinaryWriter& out) const = 0;
  virtual void LoadState(BinaryReader& in) = 0;
};

}  // namespace rl
