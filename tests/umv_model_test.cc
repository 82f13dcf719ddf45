// umv_model/: the UMV's physics, actuators and determinism, each checked on numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <vector>
#include <thread>

#include "umv_model/scripted.h"
#include "umv_model/umv.h"

namespace umv {
namespace {

using engine::StepStatus;
constexpr double kG = 9.81;

double WheelRate(const UmvSim& sim, double speed) {
  return speed / sim.params().geometry.wheel_radius;
}

TEST(UmvModelTest, MassesAndKinematicsMatchTheParameters) {
  const UmvParams p;
  UmvSim sim(p);
  EXPECT_NEAR(sim.world().TotalMass(), 26.0, 1e-9);
  EXPECT_NEAR(p.mass.boing_lower + p.mass.boing_upper, 18.0, 1e-9);
  // the centre of mass of a child bike with a heavy boing: about 0.67-0.72 m up
  EXPECT_GT(sim.CenterOfMass().z(), 0.62);
  EXPECT_LT(sim.CenterOfMass().z(), 0.75);
  // both tyres touch the ground at rest
  EXPECT_NEAR(sim.front_wheel_state().clearance, 0.0, 1e-3);
  EXPECT_NEAR(sim.rear_wheel_state().clearance, 0.0, 1e-3);
  // forward kinematics of the reset agrees with ODE's joint angles
  InitialState init;
  init.upper_body = 1.7;
  init.lower_body = 0.9;
  init.fork = -0.3;
  init.yaw = 1.0;
  init.roll = 0.05;
  sim.Reset(init);
  EXPECT_NEAR(sim.JointPosition(kUpperBody), 1.7, 1e-9);
  EXPECT_NEAR(sim.JointPosition(kLowerBody), 0.9, 1e-9);
  EXPECT_NEAR(sim.JointPosition(kFork), -0.3, 1e-9);
  const Vec3 rpy = sim.BaseRollPitchYaw();
  EXPECT_NEAR(rpy.x(), 0.05, 1e-9);
  EXPECT_NEAR(rpy.z(), 1.0, 1e-9);
}

TEST(UmvModelTest, StandingWeightIsCarriedByTheTyres) {
  UmvSim sim(UmvParams{});
  const RollHolder hold(sim);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(sim.PolicyStep(sim.NominalAction()), StepStatus::kOk);
  const double total = sim.front_wheel_state().normal_force + sim.rear_wheel_state().normal_force;
  EXPECT_NEAR(total, 26.0 * kG, 0.01 * 26.0 * kG);
  EXPECT_FALSE(sim.BodyTouchedGround());
  const Sensors s = sim.ReadSensors();
  EXPECT_NEAR(s.gravity_in_base.z(), -1.0, 1e-4);
}

TEST(UmvModelTest, RearWheelSpeedCommandSettlesWithinThreePercent) {
  UmvSim sim(UmvParams{});
  const RollHolder hold(sim);  // holds roll, leaves pitch and yaw free
  const double command = 1.5;
  double mean = 0.0;
  int n = 0;
  for (int i = 0; i < 250; ++i) {  // 5 s at 50 Hz
    ASSERT_EQ(sim.PolicyStep(sim.NominalAction(WheelRate(sim, command))), StepStatus::kOk);
    if (i >= 200) {
      mean += sim.ReadSensors().base_linear_velocity.norm();
      ++n;
    }
  }
  EXPECT_NEAR(mean / n, command, 0.03 * command);
}

// Time for theta'' = lambda^2 sin(theta) to go from theta0 to theta1 from rest.
double PendulumFallTime(double lambda2, double theta0, double theta1) {
  double theta = theta0, rate = 0.0, t = 0.0;
  const double h = 1e-5;
  while (theta < theta1) {
    rate += h * lambda2 * std::sin(theta);
    theta += h * rate;
    t += h;
  }
  return t;
}

TEST(UmvModelTest, LeanedBikeFallsLikeAnInvertedPendulum) {
  // Derived bound: a rigid body pivoting on the line through both tyre contacts falls
  // as theta'' = (m g h / I_line) sin(theta), I_line = sum of body roll inertias about
  // that line. A point mass at the COM height (I_line = m h^2) is the fastest possible
  // fall, a strict lower bound. Tyre roll-off, contact compliance and the held fork
  // make the real fall differ from the rigid prediction by a few percent: we accept
  // [0.85, 1.2] x the rigid prediction.
  UmvSim sim(UmvParams{});
  auto& w = sim.world();
  const double m = w.TotalMass();
  const double h = sim.CenterOfMass().z();
  double inertia_line = 0.0;  // about the world x axis through the contacts (y = z = 0)
  for (int i = 0; i < w.num_bodies(); ++i) {
    const engine::BodyId b{i};
    const engine::Mat3 R = w.rotation(b);
    const engine::Mat3 Iw = R * w.mass(b).inertia * R.transpose();
    const Vec3 p = w.position(b);
    inertia_line += Iw(0, 0) + w.mass(b).mass * (p.y() * p.y() + p.z() * p.z());
  }
  const double t_rigid = PendulumFallTime(m * kG * h / inertia_line, 0.1, 0.7);
  const double t_point = PendulumFallTime(kG / h, 0.1, 0.7);
  ASSERT_GT(t_rigid, t_point);

  auto fall_time = [&](double roll0, double horizon) {
    InitialState init;
    init.roll = roll0;
    sim.Reset(init);
    const int steps = static_cast<int>(horizon / sim.params().sim.dt);
    for (int i = 0; i < steps; ++i) {
      // the fork holds its nominal angle: an unsteered bike
      sim.SetAction(sim.NominalAction());
      EXPECT_EQ(sim.PhysicsStep(), StepStatus::kOk);
      if (std::abs(sim.BaseRollPitchYaw().x()) > 0.7) return (i + 1) * sim.params().sim.dt;
    }
    return horizon;
  };
  const double t_lean = fall_time(0.1, 5.0);
  RecordProperty("fall_time_s", std::to_string(t_lean));
  RecordProperty("rigid_prediction_s", std::to_string(t_rigid));
  RecordProperty("point_mass_bound_s", std::to_string(t_point));
  EXPECT_GT(t_lean, t_point);
  EXPECT_GT(t_lean, 0.85 * t_rigid) << "rigid prediction " << t_rigid << " s";
  EXPECT_LT(t_lean, 1.2 * t_rigid) << "rigid prediction " << t_rigid << " s";
  const double t_small = fall_time(0.03, 5.0);
  const double t_upright = fall_time(0.0, 5.0);
  EXPECT_GT(t_small, t_lean);
  EXPECT_GT(t_upright, t_small);
  EXPECT_GE(t_upright, 5.0);  // a perfectly symmetric start stays up
}

TEST(UmvModelTest, BoingJointsTrackAStepWithinLimits) {
  for (const Actuator joint : {kUpperBody, kLowerBody}) {
    UmvSim sim(UmvParams{});
    const RollHolder hold(sim);
    for (int i = 0; i < 50; ++i) ASSERT_EQ(sim.PolicyStep(sim.NominalAction()), StepStatus::kOk);
    const double start = sim.JointPosition(joint);
    Action action = sim.NominalAction();
    const double step = 0.4;
    action[joint] += step;
    const double target = action[joint];
    const double limit = joint == kUpperBody ? sim.params().actuators.upper_body.torque_limit
                                             : sim.params().actuators.lower_body.torque_limit;
    double reached_at = -1.0, peak = start, peak_torque = 0.0;
    const double dt = sim.params().sim.dt;
    for (int i = 0; i < static_cast<int>(1.0 / dt); ++i) {
      sim.SetAction(action);
      ASSERT_EQ(sim.PhysicsStep(), StepStatus::kOk);
      const double q = sim.JointPosition(joint);
      peak = std::max(peak, q);
      peak_torque = std::max(peak_torque, std::abs(sim.AppliedTorque(joint)));
      if (reached_at < 0 && std::abs(q - target) < 0.1 * step) reached_at = (i + 1) * dt;
    }
    SCOPED_TRACE(joint == kUpperBody ? "upper-body" : "lower-body");
    EXPECT_GT(reached_at, 0.0);
    EXPECT_LT(reached_at, 0.3);
    EXPECT_LT((peak - target) / (target - start), 0.15);
    EXPECT_LE(peak_torque, limit * (1.0 + 1e-9));
    EXPECT_GT(peak_torque, 0.5 * limit);  // the step does use the motor
  }
}

TEST(UmvModelTest, ScriptedHopLiftsBothWheelsTwentyCentimetres) {
  UmvSim sim(UmvParams{});
  const RollHolder hold(sim);
  InitialState init;
  init.speed = 1.5;
  sim.Reset(init);
  const HopScript hop;
  const double z0 = sim.ReadSensors().base_position.z();
  double apex_clearance = 0.0, apex_rise = 0.0;
  const double policy_dt = sim.params().sim.dt * sim.params().sim.decimation;
  for (int i = 0; i * policy_dt < hop.duration() + 0.5; ++i) {
    const auto targets = hop.Targets(i * policy_dt, sim.params());
    Action a = sim.NominalAction(WheelRate(sim, 1.5));
    a[kUpperBody] = targets[0];
    a[kLowerBody] = targets[1];
    ASSERT_EQ(sim.PolicyStep(a), StepStatus::kOk);
    apex_clearance = std::max(apex_clearance, std::min(sim.front_wheel_state().clearance,
                                                       sim.rear_wheel_state().clearance));
    apex_rise = std::max(apex_rise, sim.ReadSensors().base_position.z() - z0);
  }
  RecordProperty("apex_clearance_m", std::to_string(apex_clearance));
  RecordProperty("apex_base_rise_m", std::to_string(apex_rise));
  EXPECT_GE(apex_clearance, 0.20);
  EXPECT_GT(apex_rise, 0.32);  // MiniHop's height is physically possible
}

double RearLateralSlip(double mu_lateral) {
  UmvParams p;
  p.contact.rear_tyre.mu_lateral = mu_lateral;
  UmvSim sim(p);
  const RollHolder hold(sim);
  InitialState init;
  init.speed = 2.0;
  sim.Reset(init);
  double mean = 0.0;
  int n = 0;
  for (int i = 0; i < 150; ++i) {
    Action a = sim.NominalAction(WheelRate(sim, 4.0));  // driven hard
    a[kFork] = i > 25 ? 0.4 : 0.0;                       // and steered left
    EXPECT_EQ(sim.PolicyStep(a), StepStatus::kOk);
    if (i > 50) {
      mean += std::abs(sim.rear_wheel_state().slip_lateral);
      ++n;
    }
  }
  return mean / n;
}

TEST(UmvModelTest, RearWheelDriftsOnLowLateralFrictionOnly) {
  EXPECT_GT(RearLateralSlip(0.15), 0.3);
  EXPECT_LT(RearLateralSlip(1.5), 0.05);
}

// A fixed, busy action sequence: hop and weave while rolling.
Action ScriptedAction(const UmvSim& sim, int i) {
  Action a = sim.NominalAction(WheelRate(sim, 1.5));
  a[kFork] = 0.2 * std::sin(0.05 * i);
  a[kUpperBody] += 0.5 * std::sin(0.11 * i);
  a[kLowerBody] += 0.3 * std::sin(0.07 * i);
  return a;
}

UmvState RunScripted(UmvSim& sim, int physics_steps) {
  for (int i = 0; i < physics_steps; ++i) {
    if (i % sim.params().sim.decimation == 0) sim.SetAction(ScriptedAction(sim, i));
    EXPECT_EQ(sim.PhysicsStep(), StepStatus::kOk);
  }
  return sim.Snapshot();
}

// One lean-steering controller riding and turning: steers into the lean toward the lean
// a turn of `turn(t)` rad/s needs at `speed`, with the boing swinging; `mirror` negates the
// turn and the steering. Records y, roll, yaw, fork and yaw rate every policy step.
struct MirrorTrace {
  std::vector<std::array<double, 5>> samples;  // y, roll, yaw, fork, yaw rate
};
MirrorTrace RideAndTurn(const InitialState& init, bool mirror, double seconds) {
  UmvSim sim(UmvParams{});
  sim.Reset(init);
  const double speed = init.speed;
  const double sign = mirror ? -1.0 : 1.0;
  const int steps = static_cast<int>(std::lround(seconds / 0.02));
  MirrorTrace out;
  for (int i = 0; i < steps; ++i) {
    const double t = i * 0.02;
    const Vec3 rpy = sim.BaseRollPitchYaw();
    const Sensors s = sim.ReadSensors();
    const double turn = sign * (t < 2.0 ? 0.6 : -0.4);           // left, then right [rad/s]
    const double lean = -std::atan(speed * turn / kG);           // + roll = right side down
    const double roll_rate = s.base_angular_velocity.x();
    Action a = sim.NominalAction(WheelRate(sim, speed));
    a[kFork] = std::clamp(-5.0 * (rpy.x() - lean) - 0.5 * roll_rate + 0.8 * turn / speed, -0.6, 0.6);
    a[kLowerBody] += 0.2 * std::sin(3.0 * t);  // the boing swings (mirror-free joints)
    a[kUpperBody] += 0.3 * std::sin(2.0 * t);
    EXPECT_EQ(sim.PolicyStep(a), StepStatus::kOk);
    const Vec3 r = sim.BaseRollPitchYaw();
    out.samples.push_back({s.base_position.y(), r.x(), r.z(), sim.JointPosition(kFork),
                           sim.ReadSensors().base_angular_velocity.z()});
  }
  return out;
}

TEST(UmvModelTest, MirroredStartAndActionsGiveTheMirroredRide) {
  // The UMV is left-right symmetric: a start mirrored in the xz-plane with mirrored actions
  // (the fork's target negated) must ride the mirrored trajectory (y, roll, yaw, fork and yaw
  // rate negated). 5 s of riding at 1.5 m/s, turning left then right, with the boing moving.
  InitialState init;
  init.y = 0.3;
  init.yaw = 0.4;
  init.roll = 0.03;
  init.fork = 0.05;
  init.speed = 1.5;
  InitialState mirrored = init;
  mirrored.y = -init.y;
  mirrored.yaw = -init.yaw;
  mirrored.roll = -init.roll;
  mirrored.fork = -init.fork;
  const MirrorTrace a = RideAndTurn(init, false, 5.0);
  const MirrorTrace b = RideAndTurn(mirrored, true, 5.0);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  double largest = 0.0, yaw_change = 0.0;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    for (std::size_t k = 0; k < 5; ++k)
      largest = std::max(largest, std::abs(a.samples[i][k] + b.samples[i][k]));
    yaw_change = std::max(yaw_change, std::abs(a.samples[i][2] - init.yaw));
    ASSERT_LT(std::abs(a.samples[i][1]), 0.5) << "the controller let the bike fall at step " << i;
  }
  EXPECT_GT(yaw_change, 0.5);  // it did turn
  std::ostringstream figure;
  figure << largest;
  RecordProperty("largest_mirror_error", figure.str());
  EXPECT_LT(largest, 1e-9);
}

TEST(UmvModelTest, TwoThousandStepsAreBitIdentical) {
  constexpr int kSteps = 2000;
  UmvSim a(UmvParams{});
  const RollHolder hold_a(a);
  const UmvState start = a.Snapshot();
  const UmvState first = RunScripted(a, kSteps);

  // twice in a row, on a second freshly built world
  UmvSim b(UmvParams{});
  const RollHolder hold_b(b);
  EXPECT_EQ(b.Snapshot(), start);  // fresh build == the state the reset path writes
  EXPECT_EQ(RunScripted(b, kSteps), first);

  // fresh build vs in-place restore after unrelated stepping
  RunScripted(b, 777);
  b.Restore(start);
  EXPECT_EQ(RunScripted(b, kSteps), first);
  b.Reset();
  EXPECT_EQ(b.Snapshot(), start);

  // two threads stepping two worlds at the same time
  UmvState t1, t2;
  std::thread th1([&] {
    UmvSim s(UmvParams{});
    const RollHolder hold_s(s);
    t1 = RunScripted(s, kSteps);
  });
  std::thread th2([&] {
    UmvSim s(UmvParams{});
    const RollHolder hold_s(s);
    t2 = RunScripted(s, kSteps);
  });
  th1.join();
  th2.join();
  EXPECT_EQ(t1, first);
  EXPECT_EQ(t2, first);
  EXPECT_NE(first, start);
}

// A resumed run restores a mid-ride snapshot into a model built and reset as the run's was:
// it must ride on bit for bit although its motors were never driven (World::CreateHingeMotor
// fixes their axes at the pose of their first step).
TEST(UmvModelTest, AFreshModelRestoredMidRideRidesOnBitForBit) {
  UmvSim a(UmvParams{});
  InitialState moving;
  moving.speed = 1.2;
  moving.yaw = 0.7;
  a.Reset(moving);
  RunScripted(a, 600);
  const UmvState mid = a.Snapshot();
  UmvSim b(UmvParams{});
  b.Reset(moving);
  b.Restore(mid);
  const UmvState later = RunScripted(a, 600);
  EXPECT_EQ(RunScripted(b, 600), later);
  EXPECT_NE(later, mid);
}

TEST(UmvModelTest, ActionDelayAppliesThePreviousAction) {
  UmvSim sim(UmvParams{});
  Randomization r;
  r.action_delay_steps = 1;
  sim.SetRandomization(r);
  Action a0 = sim.NominalAction(1.0), a1 = sim.NominalAction(2.0);
  const Action before = sim.applied_action();
  sim.SetAction(a0);
  EXPECT_EQ(sim.applied_action(), before);
  sim.SetAction(a1);
  EXPECT_EQ(sim.applied_action(), a0);
  r.action_delay_steps = 0;
  sim.SetRandomization(r);
  sim.SetAction(a1);
  EXPECT_EQ(sim.applied_action(), a1);
  EXPECT_THROW(sim.SetAction({NAN, 0, 0, 0}), std::invalid_argument);
}

// A delay in physics steps: the previous action holds for that many physics steps of the
// policy step, then the new one applies; a snapshot taken in between restores the hold.
TEST(UmvModelTest, PhysicsStepDelayHoldsThePreviousActionForThatManySteps) {
  UmvSim sim(UmvParams{});
  ASSERT_EQ(sim.params().sim.decimation, 4);
  Randomization r;
  r.action_delay_physics_steps = 3;
  sim.SetRandomization(r);
  const Action a0 = sim.applied_action(), a1 = sim.NominalAction(2.0);
  sim.SetAction(a1);
  const UmvState held = sim.Snapshot();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(sim.applied_action(), a0) << "physics step " << i;
    ASSERT_EQ(sim.PhysicsStep(), StepStatus::kOk);
  }
  EXPECT_EQ(sim.applied_action(), a1);
  ASSERT_EQ(sim.PhysicsStep(), StepStatus::kOk);
  const UmvState after = sim.Snapshot();
  sim.Restore(held);
  EXPECT_EQ(sim.applied_action(), a0);
  for (int i = 0; i < 4; ++i) ASSERT_EQ(sim.PhysicsStep(), StepStatus::kOk);
  EXPECT_TRUE(sim.Snapshot() == after);
  // 1 physics step: the first of the policy step
  r.action_delay_physics_steps = 1;
  sim.SetRandomization(r);
  const Action a2 = sim.NominalAction(0.5);
  sim.SetAction(a2);
  EXPECT_EQ(sim.applied_action(), a1);
  ASSERT_EQ(sim.PhysicsStep(), StepStatus::kOk);
  EXPECT_EQ(sim.applied_action(), a2);
  // a whole policy step is action_delay_steps' job
  r.action_delay_physics_steps = 4;
  EXPECT_THROW(sim.SetRandomization(r), std::invalid_argument);
}

TEST(UmvModelTest, RandomizationScalesMassAndMotorStrength) {
  UmvSim sim(UmvParams{});
  Randomization r;
  r.mass_scale = 1.1;
  r.motor_strength = 0.5;
  sim.SetRandomization(r);
  EXPECT_NEAR(sim.world().TotalMass(), 1.1 * 26.0, 1e-9);
  const RollHolder hold(sim);
  Action a = sim.NominalAction();
  a[kLowerBody] = sim.params().actuators.lower_body.upper_limit;
  double peak = 0.0;
  for (int i = 0; i < 20; ++i) {
    sim.SetAction(a);
    ASSERT_EQ(sim.PhysicsStep(), StepStatus::kOk);
    peak = std::max(peak, std::abs(sim.AppliedTorque(kLowerBody)));
  }
  EXPECT_NEAR(peak, 0.5 * sim.params().actuators.lower_body.torque_limit, 1e-6);
  r.mass_scale = 0.0;
  EXPECT_THROW(sim.SetRandomization(r), std::invalid_argument);
}

}  // namespace
}  // namespace umv
