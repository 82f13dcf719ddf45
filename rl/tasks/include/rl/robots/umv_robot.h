// The UMV behind rl::Robot.
#pragma once

#include <memory>

#include "rl/robot.h"
#include "umv_model/umv.h"

namespace rl {

/// rl::Robot over umv::UmvSim. Actions are the UMV's targets: upper-body, lower-body and
/// fork positions [rad], rear wheel rate [rad/s]; posture is (upper-body, lower-body) [rad].
class UmvRobot final : public Robot, public Bicycle {
 public:
  explicit UmvRobot(const umv::UmvParams& params);

  int num_actions() const override { return umv::kNumActuators; }
  int num_joint_positions() const override { return umv::kNumPositionJoints; }
  int num_joint_velocities() const override { return umv::kNumActuators; }
  int num_posture() const override { return 2; }
  double policy_dt() const override {
    return sim_.params().sim.dt * sim_.params().sim.decimation;
  }

  void Reset(const RobotStart& start, const PhysicsRandomization& randomization) override;
  [[nodiscard]] bool Step(std::span<const double> targets) override;
  void Kick(const Eigen::Vector3d& delta) override;
  void SetBaseTorque(const Eigen::Vector3d& torque) override;

  BaseState base() const override;
  void ReadJoints(std::span<double> positions, std::span<double> velocities) const override;
  void ReadPosture(std::span<double> posture) const override;
  void DefaultTargets(std::span<double> targets) const override;
  void CommandTargets(double speed, std::span<const double, 2> posture,
                      std::span<double> targets) const override;
  std::vector<BodyShape> BodyShapes() const override;
  void ReadBodyPoses(std::span<BodyPose> poses) const override;
  std::vector<std::string> JointNames() const override;

  double MaxContactForce() const override { return max_contact_force_; }
  int JointLimitViolations() const override;
  bool BodyOnGround() const override { return body_on_ground_; }
  bool Airborne() const override;
  const Bicycle* bicycle() const override { return this; }
  double SteeringTargetExcess(std::span<const double> targets) const override;
  double SteeringRate() const override { return sim_.JointVelocity(umv::kFork); }
  WheelSlip DriveWheelSlip() const override;
  void SaveState(BinaryWriter& out) const override;
  void LoadState(BinaryReader& in) override;

  umv::UmvSim& sim() { return sim_; }
  const umv::UmvSim& sim() const { return sim_; }

 private:
  umv::UmvSim sim_;
  double max_contact_force_ = 0.0;
  bool body_on_ground_ = false;
  Eigen::Vector3d base_torque_ = Eigen::Vector3d::Zero();  // world frame [N m]
};

}  // namespace rl
