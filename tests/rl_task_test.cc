// rl/tasks: rewards and terminations on synthetic base trajectories (no physics), then the
// LineRides environment on the simulated UMV: modes, masking, observation layout, domain
// randomization ranges, and thread-count-independent vectorized stepping.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <numbers>

#include "rl/config.h"
#include "rl/robots/registry.h"
#include "rl/robots/umv_robot.h"
#include "rl/runner.h"
#include "rl/tasks/curriculum.h"
#include "rl/tasks/lineride.h"
#include "rl/tasks/stunt_tracker.h"
#include "rl/thread_pool.h"
#include "rl/vec_env.h"

namespace rl {
namespace {

constexpr double kDt = 0.02;
constexpr double kDeg = std::numbers::pi / 180.0;

// a straight guideline along x with waypoints at 1, 2, ... m (d_i = i)
StuntSpec StraightStunt(int n, double margin = 0.3) {
  StuntSpec s;
  s.name = "Straight";
  s.margin = margin;
  std::vector<Vec3> pts = {Vec3::Zero()};
  for (int i = 1; i <= n; ++i) {
    s.waypoints.push_back({Vec3(i, 0, 0), static_cast<double>(i)});
    pts.push_back(Vec3(i, 0, 0));
  }
  s.dense = PolylineCurve(pts);
  return s;
}

Quat Pitch(double deg) { return QuatFromRollPitchYawDeg(0, deg, 0); }

TEST(StuntTrackerTest, MovingTenCentimetresTowardTheGoalGivesPointOne) {
  const StuntSpec spec = StraightStunt(2);
  StuntTracker t(spec);
  t.Start();
  EXPECT_NEAR(t.Update(Vec3(0.1, 0, 0), Quat::Identity(), false, kDt).line, 0.1, 1e-12);
  EXPECT_NEAR(t.Update(Vec3(0.1, 0, 0), Quat::Identity(), false, kDt).line, 0.0, 1e-12);
  // moving away costs the same amount
  EXPECT_NEAR(t.Update(Vec3(0.0, 0, 0), Quat::Identity(), false, kDt).line, -0.1, 1e-12);
  EXPECT_NEAR(t.traveled(), 0.2, 1e-12);
}

TEST(StuntTrackerTest, GoalAdvancesExactlyInsideTheMargin) {
  const StuntSpec spec = StraightStunt(2, 0.25);  // 0.25 and 0.75 are exact in binary
  StuntTracker t(spec);
  t.Start();
  StuntStep s = t.Update(Vec3(0.75, 0, 0), Quat::Identity(), false, kDt);  // distance 0.25
  EXPECT_EQ(s.waypoints_reached, 0);
  EXPECT_EQ(t.goal(), 0);
  s = t.Update(Vec3(std::nextafter(0.75, 1.0), 0, 0), Quat::Identity(), false, kDt);
  EXPECT_EQ(s.waypoints_reached, 1);
  EXPECT_EQ(t.goal(), 1);
  // the line term of the next step is measured to the new goal
  s = t.Update(Vec3(1.0, 0, 0), Quat::Identity(), false, kDt);
  EXPECT_NEAR(s.line, 0.25, 1e-12);
  s = t.Update(Vec3(1.8, 0, 0), Quat::Identity(), false, kDt);
  EXPECT_TRUE(s.finished);
  EXPECT_FALSE(t.active());
  EXPECT_EQ(t.metrics().waypoints_reached, 2);
}

TEST(StuntTrackerTest, TraveledDistanceTerminatesOnTheFirstStepPastDi) {
  const StuntSpec spec = StraightStunt(2);
  StuntTracker t(spec);
  t.Start();
  // sideways, never near p_1 (d_1 = 1 m), in exact steps of 0.125 m
  for (int i = 1; i <= 8; ++i) {
    const StuntStep s = t.Update(Vec3(0, 0.125 * i, 0), Quat::Identity(), false, kDt);
    ASSERT_EQ(s.failure, StuntFailure::kNone) << "step " << i << " traveled " << t.traveled();
  }
  EXPECT_EQ(t.traveled(), 1.0);  // d_t == d_1: not yet past it
  const StuntStep s = t.Update(Vec3(0, 1.125, 0), Quat::Identity(), false, kDt);
  EXPECT_EQ(s.failure, StuntFailure::kMissedWaypoint);
  EXPECT_EQ(s.failed_waypoint, 0);
  EXPECT_FALSE(t.active());
}

StuntSpec WithPositionKey(double pitch_deg, double threshold) {
  StuntSpec spec = StraightStunt(2);
  KeyOrientation k;
  k.kind = KeyOrientationKind::kPosition;
  k.waypoint = 0;
  k.q = Pitch(pitch_deg);
  k.threshold = threshold;
  spec.key_orientations.push_back(k);
  return spec;
}

TEST(StuntTrackerTest, PositionKeyOrientationRewardsExpMinusTheta) {
  const StuntSpec spec = WithPositionKey(17.0, 0.5);
  for (const double off_deg : {0.0, 10.0, 20.0}) {
    StuntTracker t(spec);
    t.Start();
    const StuntStep s = t.Update(Vec3(0.9, 0, 0), Pitch(17.0 + off_deg), false, kDt);
    ASSERT_EQ(s.failure, StuntFailure::kNone) << off_deg;
    EXPECT_EQ(s.key_orientations_met, 1);
    EXPECT_NEAR(s.key_orientation, std::exp(-off_deg * kDeg), 1e-9) << off_deg;
  }
  // beyond the threshold (0.5 rad = 28.6 deg): terminate
  StuntTracker t(spec);
  t.Start();
  const StuntStep s = t.Update(Vec3(0.9, 0, 0), Pitch(17.0 + 30.0), false, kDt);
  EXPECT_EQ(s.failure, StuntFailure::kKeyOrientation);
  EXPECT_EQ(s.failed_key, 0);
  EXPECT_NEAR(s.failed_theta, 30.0 * kDeg, 1e-9);
}

TEST(OrientationTest, ThetaIsTwiceTheAcosOfTheQuaternionDot) {
  EXPECT_NEAR(OrientationDistance(Pitch(0), Pitch(90)), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(OrientationDistance(Pitch(10), Pitch(-20)), 30.0 * kDeg, 1e-12);
  const Quat q = Pitch(40);
  EXPECT_NEAR(OrientationDistance(q, Quat(-q.coeffs())), 0.0, 1e-7);
}

// start key (identity) at waypoint 0, then pitch targets 90 and 180, end key at waypoint 1
StuntSpec WithSequence() {
  StuntSpec spec = StraightStunt(2);
  KeyOrientation start;
  start.waypoint = 0;
  start.threshold = 0.5;
  spec.key_orientations.push_back(start);
  for (const double deg : {90.0, 180.0}) {
    KeyOrientation k;
    k.kind = KeyOrientationKind::kSequence;
    k.q = Pitch(deg);
    k.advance = 0.35;
    k.tolerance = 0.1;
    spec.key_orientations.push_back(k);
  }
  KeyOrientation end;
  end.waypoint = 1;
  end.q = Pitch(180);
  end.threshold = 0.5;
  spec.key_orientations.push_back(end);
  return spec;
}

TEST(StuntTrackerTest, SequenceRewardsProgressAdvancesAndTerminatesWhenThetaGrows) {
  const StuntSpec spec = WithSequence();
  StuntTracker t(spec);
  t.Start();
  // reach waypoint 0 upright: the start key is met and the sequence begins (target 90)
  StuntStep s = t.Update(Vec3(0.9, 0, 0), Quat::Identity(), false, kDt);
  ASSERT_EQ(s.key_orientations_met, 1);
  EXPECT_NEAR(t.sequence_theta(), 90.0 * kDeg, 1e-9);
  // pitch up 20 degrees: reward = the 20 degrees of progress
  s = t.Update(Vec3(0.9, 0, 0), Pitch(20), false, kDt);
  EXPECT_NEAR(s.sequence, 20.0 * kDeg, 1e-9);
  // within 0.35 rad of 90: advance to 180 (theta is then 180 - 75 degrees)
  s = t.Update(Vec3(0.9, 0, 0), Pitch(75), false, kDt);
  EXPECT_NEAR(s.sequence, 55.0 * kDeg, 1e-9);
  EXPECT_NEAR(t.sequence_theta(), 105.0 * kDeg, 1e-9);
  // falling back by less than the tolerance (0.1 rad = 5.7 deg) is allowed ...
  s = t.Update(Vec3(0.9, 0, 0), Pitch(70), false, kDt);
  EXPECT_EQ(s.failure, StuntFailure::kNone);
  EXPECT_NEAR(s.sequence, -5.0 * kDeg, 1e-9);
  // ... by more, it terminates
  s = t.Update(Vec3(0.9, 0, 0), Pitch(68), false, kDt);
  EXPECT_EQ(s.failure, StuntFailure::kSequenceDiverged);
  EXPECT_EQ(s.failed_key, 2);
}

TEST(StuntTrackerTest, SequenceNotDoneByItsEndWaypointFails) {
  const StuntSpec spec = WithSequence();
  StuntTracker t(spec);
  t.Start();
  ASSERT_EQ(t.Update(Vec3(0.9, 0, 0), Quat::Identity(), false, kDt).key_orientations_met, 1);
  const StuntStep s = t.Update(Vec3(1.9, 0, 0), Pitch(5), false, kDt);
  EXPECT_EQ(s.failure, StuntFailure::kSequenceIncomplete);
}

TEST(StuntTrackerTest, MetricsOfAHop) {
  // a parabola 0.4 m high over x in [0.5, 1.5], airborne in between, nose up 10 deg; the
  // guideline is the same path, so the base follows it exactly
  auto height = [](double x) {
    return x > 0.5 && x < 1.5 ? 0.4 * (1.0 - std::pow((x - 1.0) / 0.5, 2)) : 0.0;
  };
  std::vector<Vec3> path = {Vec3::Zero()};
  for (int i = 1; i <= 40; ++i) path.emplace_back(0.05 * i, 0.0, height(0.05 * i));
  StuntSpec spec;
  spec.margin = 0.3;
  spec.dense = PolylineCurve(path);
  spec.waypoints = ResampleByArcLength(spec.dense, 8);
  StuntTracker t(spec);
  t.Start();
  StuntStep s;
  for (std::size_t i = 1; i < path.size() && t.active(); ++i)
    s = t.Update(path[i], Pitch(10), path[i].z() > 0, kDt);
  const StuntMetrics& m = t.metrics();
  EXPECT_TRUE(s.finished);
  EXPECT_NEAR(m.apex_height, 0.4, 1e-9);
  EXPECT_TRUE(m.pitch_at_15cm_valid);
  EXPECT_NEAR(m.pitch_at_15cm_deg, 10.0, 1e-9);
  EXPECT_NEAR(m.airborne_length, 1.5 - 0.55, 1e-9);  // first airborne sample to landing
  EXPECT_NEAR(m.max_distance, 0.0, 1e-9);
  EXPECT_NEAR(m.traveled, spec.dense.length(), 0.3);  // finished within the last margin
}

// final_yaw_deg is the heading change, unwrapped: a U-turn left ends at +180 (not -180
// half the time), a turn and a half at 540, and a flip (whose x-axis yaw jumps by 180 through
// the vertical) turns the heading by nothing
TEST(StuntTrackerTest, HeadingChangeUnwrapsTurnsAndIgnoresFlips) {
  const StuntSpec spec = StraightStunt(2);
  StuntTracker t(spec);
  t.Start();
  for (int i = 0; i <= 108; ++i)  // 5-degree steps to 540 degrees left
    t.Update(Vec3::Zero(), Quat(Eigen::AngleAxisd(5.0 * i * kDeg, Vec3::UnitZ())), false, kDt);
  EXPECT_NEAR(t.metrics().final_yaw_deg, 540.0, 1e-9);
  t.Start();
  for (int i = 0; i <= 37; ++i)  // 185 degrees right
    t.Update(Vec3::Zero(), Quat(Eigen::AngleAxisd(-5.0 * i * kDeg, Vec3::UnitZ())), false, kDt);
  EXPECT_NEAR(t.metrics().final_yaw_deg, -185.0, 1e-9);
  t.Start();
  const Quat left(Eigen::AngleAxisd(30.0 * kDeg, Vec3::UnitZ()));
  for (int i = 0; i <= 72; ++i) {  // turned 30 degrees left, a backflip in 5-degree steps
    t.Update(Vec3::Zero(), left * Quat(Eigen::AngleAxisd(-5.0 * i * kDeg, Vec3::UnitY())), false,
             kDt);
    EXPECT_NEAR(t.metrics().final_yaw_deg, 30.0, 1e-6) << 5 * i;
  }
}

TEST(StuntTrackerTest, PitchRotationUnwrapsAFullFlip) {
  const StuntSpec spec = StraightStunt(2);
  StuntTracker t(spec);
  t.Start();
  // a backward flip in 5-degree steps on the spot, through upside down, then 30 degrees back:
  // the largest rotation stays 360 (counted from the first update)
  for (int i = 0; i <= 72; ++i)
    t.Update(Vec3::Zero(), Quat(Eigen::AngleAxisd(-5.0 * i * kDeg, Vec3::UnitY())), false, kDt);
  EXPECT_NEAR(t.metrics().pitch_rotation_deg, 360.0, 1e-9);
  for (int i = 1; i <= 6; ++i)
    t.Update(Vec3::Zero(), Quat(Eigen::AngleAxisd(5.0 * i * kDeg, Vec3::UnitY())), false, kDt);
  EXPECT_NEAR(t.metrics().pitch_rotation_deg, 360.0, 1e-9);
  // a turn about z is no pitch rotation; a new attempt starts from its own first orientation
  t.Start();
  for (int i = 0; i <= 18; ++i)
    t.Update(Vec3::Zero(), Quat(Eigen::AngleAxisd(10.0 * i * kDeg, Vec3::UnitZ())), false, kDt);
  EXPECT_NEAR(t.metrics().pitch_rotation_deg, 0.0, 1e-9);
  // turned 90 degrees left, a flip about the body's own lateral axis still counts 360
  t.Start();
  const Quat left(Eigen::AngleAxisd(90.0 * kDeg, Vec3::UnitZ()));
  for (int i = 0; i <= 72; ++i)
    t.Update(Vec3::Zero(), left * Quat(Eigen::AngleAxisd(5.0 * i * kDeg, Vec3::UnitY())), false,
             kDt);
  EXPECT_NEAR(t.metrics().pitch_rotation_deg, 360.0, 1e-9);
}

TEST(StuntTrackerTest, DriveWheelSlipMetricsCountOnlyContactDuringTheAttempt) {
  const StuntSpec spec = StraightStunt(2);
  StuntTracker t(spec);
  t.AddDriveWheelSlip({true, 1.0, 3.0}, kDt);  // before the trigger: ignored
  t.Start();
  for (int i = 0; i < 10; ++i) t.AddDriveWheelSlip({true, 1.0, i % 2 ? 0.5 : -0.5}, kDt);
  t.AddDriveWheelSlip({false, 1.0, 2.0}, kDt);  // airborne: ignored
  t.AddDriveWheelSlip({true, 0.1, 0.2}, kDt);   // 0.22 m/s: slides, but no slip angle
  const StuntMetrics& m = t.metrics();
  EXPECT_NEAR(m.rear_slip_max, 0.5, 1e-12);
  EXPECT_NEAR(m.rear_slip_distance, 10 * 0.5 * kDt + 0.2 * kDt, 1e-12);
  EXPECT_NEAR(m.rear_slip_angle_max_deg, std::atan(0.5) / kDeg, 1e-9);  // 26.565 deg
  t.Abort();
  t.AddDriveWheelSlip({true, 0.0, 5.0}, kDt);  // after the attempt: ignored
  EXPECT_NEAR(t.metrics().rear_slip_max, 0.5, 1e-12);
}

// ---- the environment on the UMV -------------------------------------------------------

std::shared_ptr<const StuntSpec> ShortStunt() {
  return std::make_shared<const StuntSpec>(StraightStunt(3, 0.3));
}

// Deployment options: the test triggers and commands, no randomization.
LineRideOptions Deployment(bool record_events) {
  LineRideOptions o;
  o.auto_trigger = false;
  o.auto_commands = false;
  o.randomize = false;
  o.record_events = record_events;
  return o;
}

std::unique_ptr<LineRideEnv> MakeEnv(const LineRideOptions& options,
                                     const TaskConfig& config = {}) {
  return std::make_unique<LineRideEnv>(std::make_unique<UmvRobot>(umv::UmvParams{}), ShortStunt(),
                                       config, options);
}

// the registry makes the UMV by default, and names the known robots for an unknown one
TEST(RobotRegistryTest, MakesTheUmvAndNamesTheKnownRobots) {
  ASSERT_FALSE(Robots().empty());
  EXPECT_EQ(Robots().front().name, "umv");
  const std::unique_ptr<Robot> robot = MakeRobot(umv::UmvParams{});
  ASSERT_NE(dynamic_cast<UmvRobot*>(robot.get()), nullptr);
  EXPECT_EQ(robot->num_actions(), 4);
  EXPECT_NEAR(robot->policy_dt(), 0.02, 1e-12);
  try {
    (void)MakeRobot(umv::UmvParams{}, "tricycle");
    ADD_FAILURE() << "an unknown robot was made";
  } catch (const common::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "robot \"tricycle\": unknown; the robots are umv (rl/tasks/src/registry.cc)");
  }
}

TEST(UmvRobotTest, DriveWheelRollsWithoutSideSlipGoingStraight) {
  UmvRobot robot{umv::UmvParams{}};
  robot.Reset({0.0, 1.5}, PhysicsRandomization{});
  std::vector<double> targets(static_cast<std::size_t>(robot.num_actions()));
  robot.DefaultTargets(targets);
  targets[umv::kRearWheel] = 1.5 / umv::UmvParams{}.geometry.wheel_radius;  // hold 1.5 m/s
  for (int i = 0; i < 25; ++i) ASSERT_TRUE(robot.Step(targets));
  const WheelSlip rear = robot.DriveWheelSlip();
  EXPECT_TRUE(rear.in_contact);
  // the centre moves at the base's speed; the contact point does not slide sideways
  EXPECT_NEAR(rear.forward, robot.base().linear_velocity.norm(), 0.02);
  EXPECT_NEAR(rear.forward, 1.5, 0.15);
  EXPECT_LT(std::abs(rear.lateral), 0.02);
}

TEST(UmvRobotTest, SteeringTargetExcessIsTheDistanceBeyondTheForkStops) {
  const umv::UmvParams p;
  UmvRobot robot{p};
  std::vector<double> targets(static_cast<std::size_t>(robot.num_actions()));
  robot.DefaultTargets(targets);
  EXPECT_EQ(robot.SteeringTargetExcess(targets), 0.0);
  targets[umv::kUpperBody] = p.actuators.upper_body.lower_limit - 0.2;  // not the fork
  targets[umv::kRearWheel] = 1e3;
  EXPECT_EQ(robot.SteeringTargetExcess(targets), 0.0);
  targets[umv::kFork] = p.actuators.fork.upper_limit + 0.3;
  EXPECT_NEAR(robot.SteeringTargetExcess(targets), 0.3, 1e-12);
  targets[umv::kFork] = p.actuators.fork.lower_limit - 0.25;
  EXPECT_NEAR(robot.SteeringTargetExcess(targets), 0.25, 1e-12);
  targets[umv::kFork] = p.actuators.fork.lower_limit;  // at the stop: nothing
  EXPECT_EQ(robot.SteeringTargetExcess(targets), 0.0);
}

TEST(LineRideEnvTest, ForkTargetLimitTermPenalizesAForkTargetPastItsStop) {
  LineRideOptions o;
  o.randomize = false;
  TaskConfig c;
  c.rewards.fork_target_limit = -2.0;
  auto env = MakeEnv(o, c);
  env->Reset(5);
  // fork action 3: target 0.5 rad x 3 = 1.5 rad, 0.8 past the 0.7 rad stop
  ASSERT_EQ(c.actions.scale[umv::kFork], 0.5);
  ASSERT_EQ(umv::UmvParams{}.actuators.fork.upper_limit, 0.7);
  (void)env->Step(std::vector<float>{0.0f, 0.0f, 3.0f, 0.0f});
  EXPECT_NEAR(env->last_terms()[kForkTargetLimitTerm], -2.0 * 0.8 * 0.8 * 0.02, 1e-12);
  (void)env->Step(std::vector<float>{0.0f, 0.0f, 1.0f, 0.0f});  // 0.5 rad: within
  EXPECT_EQ(env->last_terms()[kForkTargetLimitTerm], 0.0);
  // off by default
  auto plain = MakeEnv(o);
  plain->Reset(5);
  (void)plain->Step(std::vector<float>{0.0f, 0.0f, 3.0f, 0.0f});
  EXPECT_EQ(plain->last_terms()[kForkTargetLimitTerm], 0.0);
}

TEST(LineRideEnvTest, StuntSpeedLimitThresholdAppliesInStuntModeOnly) {
  const LineRideOptions o = Deployment(false);
  TaskConfig c;
  c.rewards.speed_limit = -10.0;
  c.rewards.speed_limit_threshold = 2.0;
  c.rewards.stunt_speed_limit_threshold = 0.5;
  auto env = MakeEnv(o, c);
  env->Reset(3);
  env->SetCommand({1.0, 0.0, {0.5, 0.5}});
  const std::vector<float> drive = {0.0f, 0.0f, 0.0f, 0.5f};
  for (int i = 0; i < 60; ++i) (void)env->Step(drive);
  const double v = env->robot().base().linear_velocity.head<2>().norm();
  ASSERT_GT(v, 0.6);
  ASSERT_LT(v, 2.0);
  EXPECT_EQ(env->last_terms()[kSpeedLimitTerm], 0.0);  // driving: below 2 m/s
  ASSERT_TRUE(env->TriggerStunt());
  (void)env->Step(drive);
  const double u = env->robot().base().linear_velocity.head<2>().norm();
  EXPECT_NEAR(env->last_terms()[kSpeedLimitTerm], -10.0 * (u - 0.5) * (u - 0.5) * kDt, 1e-12);
}

// 60 driving steps told to back up at 0.8 m/s while the rear wheel drives forward
std::unique_ptr<LineRideEnv> ToldToBackUpDrivenForward(const TaskConfig& c) {
  auto env = MakeEnv(Deployment(false), c);
  env->Reset(3);
  env->SetCommand({-0.8, 0.0, {0.5, 0.5}});
  const std::vector<float> drive = {0.0f, 0.0f, 0.0f, 0.5f};
  for (int i = 0; i < 60; ++i) (void)env->Step(drive);
  return env;
}

// rewards.speed_tracking_sigma narrows the speed kernel: exp(-(dv / sigma)^2), the paper's
// exp(-dv^2) at the default 1 m/s
TEST(LineRideEnvTest, SpeedTrackingSigmaNarrowsTheSpeedKernel) {
  for (const double sigma : {1.0, 0.4}) {
    TaskConfig c;
    c.rewards.speed_tracking_sigma = sigma;
    const auto env = ToldToBackUpDrivenForward(c);
    const double dv = env->last_tracking().speed_error;
    ASSERT_GT(dv, 0.8);  // it rolls forward
    EXPECT_NEAR(env->last_terms()[kSpeedTrackingTerm],
                3.0 * std::exp(-dv * dv / (sigma * sigma)) * kDt, 1e-12) << sigma;
  }
}

// rewards.speed_error (ours): -|dv| per second times its weight in driving mode, at any
// distance from the command; off (0) by default
TEST(LineRideEnvTest, SpeedErrorPullsTowardTheCommandAtAnyDistance) {
  for (const double weight : {0.0, -2.0}) {
    TaskConfig c;
    c.rewards.speed_error = weight;
    const auto env = ToldToBackUpDrivenForward(c);
    const double dv = env->last_tracking().speed_error;
    ASSERT_GT(dv, 0.8);
    EXPECT_NEAR(env->last_terms()[kSpeedErrorTerm], weight * dv * kDt, 1e-12) << weight;
    // the other terms do not see it: the speed kernel is the paper's
    EXPECT_NEAR(env->last_terms()[kSpeedTrackingTerm], 3.0 * std::exp(-dv * dv) * kDt, 1e-12);
  }
}

// one driving step under a fixed command, riding straight on the rear wheel
std::unique_ptr<LineRideEnv> OneDrivingStep(const TaskConfig& c, const DrivingCommand& command) {
  auto env = MakeEnv(Deployment(false), c);
  env->Reset(3);
  env->SetCommand(command);
  (void)env->Step(std::vector<float>{0.0f, 0.0f, 0.0f, 0.5f});
  return env;
}

// rewards.yaw_rate_tracking_sigma and rewards.yaw_rate_error (ours): the yaw-rate kernel's
// width and a linear pull, like the speed's
// rewards.track_stand_speed_sigma and track_stand_yaw_rate_sigma (ours): the speed and
// yaw-rate kernels' widths while the command is a track-stand (speed and yaw rate 0),
// speed_tracking_sigma and yaw_rate_tracking_sigma otherwise; backward_speed_sigma the speed
// kernel's while the speed command is below 0
TEST(LineRideEnvTest, TrackStandAndBackwardSigmasNarrowTheKernelsForTheirCommandsOnly) {
  TaskConfig c;
  c.rewards.track_stand_speed_sigma = 0.25;
  c.rewards.track_stand_yaw_rate_sigma = 0.4;
  c.rewards.backward_speed_sigma = 0.6;
  for (const DrivingCommand& command : {DrivingCommand{0.0, 0.0, {0.5, 0.5}},
                                        DrivingCommand{0.0, 0.3, {0.5, 0.5}},
                                        DrivingCommand{0.4, 0.0, {0.5, 0.5}},
                                        DrivingCommand{-0.4, 0.0, {0.5, 0.5}}}) {
    const auto env = OneDrivingStep(c, command);
    // steered until it turns, so that the yaw-rate kernel has an error to weigh
    for (int i = 0; i < 25; ++i) (void)env->Step(std::vector<float>{0.0f, 0.0f, 1.0f, 0.5f});
    const double dv = env->last_tracking().speed_error, dw = env->last_tracking().yaw_rate_error;
    ASSERT_GT(std::abs(dv), 0.05);
    ASSERT_GT(std::abs(dw), 0.05);
    const bool stand = command.speed == 0.0 && command.yaw_rate == 0.0;
    const double sv = stand ? 0.25 : command.speed < 0.0 ? 0.6 : 1.0, sw = stand ? 0.4 : 1.0;
    EXPECT_NEAR(env->last_terms()[kSpeedTrackingTerm],
                3.0 * std::exp(-dv * dv / (sv * sv)) * kDt, 1e-12) << command.yaw_rate;
    EXPECT_NEAR(env->last_terms()[kYawRateTrackingTerm],
                3.0 * std::exp(-dw * dw / (sw * sw)) * kDt, 1e-12) << command.yaw_rate;
  }
}

TEST(LineRideEnvTest, YawRateSigmaAndErrorShapeTheYawRateTerms) {
  for (const double sigma : {1.0, 0.5}) {
    TaskConfig c;
    c.rewards.yaw_rate_tracking_sigma = sigma;
    c.rewards.yaw_rate_error = -2.0;
    const auto env = OneDrivingStep(c, DrivingCommand{1.0, -1.2, {0.5, 0.5}});
    const double dw = env->last_tracking().yaw_rate_error;
    ASSERT_GT(dw, 1.0);  // it rides straight
    EXPECT_NEAR(env->last_terms()[kYawRateTrackingTerm],
                3.0 * std::exp(-dw * dw / (sigma * sigma)) * kDt, 1e-12) << sigma;
    EXPECT_NEAR(env->last_terms()[kYawRateErrorTerm], -2.0 * dw * kDt, 1e-12);
  }
}

// rewards.posture_error (ours): a linear pull toward the boing posture command
TEST(LineRideEnvTest, PostureErrorPullsTowardTheCommandAtAnyDistance) {
  for (const double weight : {0.0, -1.5}) {
    TaskConfig c;
    c.rewards.posture_error = weight;
    const auto env = OneDrivingStep(c, DrivingCommand{1.0, 0.0, {0.9, 0.2}});
    const auto& e = env->last_tracking().posture_error;
    const double norm = std::hypot(e[0], e[1]);
    ASSERT_GT(norm, 0.1);
    EXPECT_NEAR(env->last_terms()[kPostureErrorTerm], weight * norm * kDt, 1e-12) << weight;
    EXPECT_NEAR(env->last_terms()[kPostureTrackingTerm], 3.0 * std::exp(-norm * norm) * kDt, 1e-12);
  }
}
// rewards.posture_tracking_sigma (ours): the boing posture kernel's width,
// exp(-|rho - rho_cmd|^2 / sigma^2), the paper's exp(-|rho - rho_cmd|^2) at the default 1 rad
TEST(LineRideEnvTest, PostureTrackingSigmaNarrowsThePostureKernel) {
  for (const double sigma : {1.0, 0.3}) {
    TaskConfig c;
    c.rewards.posture_tracking_sigma = sigma;
    // far from the nominal posture
    const auto env = OneDrivingStep(c, DrivingCommand{1.0, 0.0, {0.9, 0.2}});
    const auto& e = env->last_tracking().posture_error;
    const double e2 = e[0] * e[0] + e[1] * e[1];
    ASSERT_GT(e2, 0.01);
    EXPECT_NEAR(env->last_terms()[kPostureTrackingTerm],
                3.0 * std::exp(-e2 / (sigma * sigma)) * kDt, 1e-12) << sigma;
  }
}

// commands.standing_share (ours): that share of the speed commands are track-stands (speed
// and yaw rate 0); the rest stay uniform
TEST(LineRideEnvTest, StandingShareAsksForTrackStandsWithNoTurning) {
  TaskConfig c;
  c.commands.standing_share = 0.3;
  c.commands.speed_interval = {0.02, 0.02};  // a new speed command every step
  LineRideOptions o;
  o.randomize = false;
  o.auto_trigger = false;
  auto env = MakeEnv(o, c);
  env->Reset(11);
  int standing = 0, n = 0;
  for (; n < 2000; ++n) {
    if (env->Step(std::vector<float>{0.0f, 0.0f, 0.0f, 0.5f}).done()) env->Reset(11 + n);
    if (env->command().speed == 0.0) {
      ++standing;
      EXPECT_EQ(env->command().yaw_rate, 0.0);
    }
  }
  EXPECT_NEAR(static_cast<double>(standing) / n, 0.3, 0.04);
}

// commands.backward_share (ours): that share of the speed commands that are not track-stands
// back up, uniform in [speed.min, 0); the rest are uniform in [0, speed.max]
TEST(LineRideEnvTest, BackwardShareSplitsTheSpeedCommandsAtZero) {
  TaskConfig c;
  c.commands.standing_share = 0.2;
  c.commands.backward_share = 0.6;
  c.commands.speed = {-1.0, 2.0};
  c.commands.speed_interval = {0.02, 0.02};  // a new speed command every step
  LineRideOptions o;
  o.randomize = false;
  o.auto_trigger = false;
  auto env = MakeEnv(o, c);
  env->Reset(11);
  int standing = 0, backward = 0, n = 0;
  double backward_sum = 0.0, forward_sum = 0.0;
  for (; n < 4000; ++n) {
    if (env->Step(std::vector<float>{0.0f, 0.0f, 0.0f, 0.5f}).done()) env->Reset(11 + n);
    const double v = env->command().speed;
    ASSERT_GE(v, -1.0);
    ASSERT_LE(v, 2.0);
    if (v == 0.0) ++standing;
    else if (v < 0.0) ++backward, backward_sum += v;
    else forward_sum += v;
  }
  const int moving = n - standing;
  EXPECT_NEAR(static_cast<double>(standing) / n, 0.2, 0.03);
  EXPECT_NEAR(static_cast<double>(backward) / moving, 0.6, 0.03);  // not 1/3, the range's
  EXPECT_NEAR(backward_sum / backward, -0.5, 0.05);                // uniform on [-1, 0)
  EXPECT_NEAR(forward_sum / (moving - backward), 1.0, 0.1);        // uniform on [0, 2]
}

// episode.start_at_command (ours): the robot starts at its first speed command, backing up
// included, instead of a speed from initial_speed
TEST(LineRideEnvTest, StartAtCommandStartsAtTheFirstSpeedCommand) {
  TaskConfig c;
  c.episode.initial_speed = {1.5, 1.5};
  c.episode.start_at_command = true;
  c.commands.standing_share = 0.0;
  c.commands.speed = {-1.0, 2.0};
  LineRideOptions o;
  o.randomize = false;
  o.auto_trigger = false;
  auto env = MakeEnv(o, c);
  int backward = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    env->Reset(seed);
    const auto& b = env->robot().base();
    const double forward = b.linear_velocity.dot(b.orientation * Vec3::UnitX());
    EXPECT_NEAR(forward, env->command().speed, 1e-9) << "seed " << seed;
    if (env->command().speed < 0.0) ++backward;
  }
  EXPECT_GT(backward, 2);  // about a third of [-1, 2]
  c.episode.start_at_command = false;
  auto plain = MakeEnv(o, c);
  plain->Reset(1);
  const auto& b = plain->robot().base();
  EXPECT_NEAR(b.linear_velocity.dot(b.orientation * Vec3::UnitX()), 1.5, 1e-9);
}

// commands.backward_yaw_rate (ours): while the speed command backs up, the yaw-rate command
// is clipped to +-that; forward commands keep the whole range
TEST(LineRideEnvTest, BackwardYawRateBoundsTheTurnsWhileBackingUp) {
  TaskConfig c;
  c.commands.backward_share = 0.5;
  c.commands.backward_yaw_rate = 0.4;
  c.commands.speed = {-1.0, 2.0};
  c.commands.yaw_rate = {-1.5, 1.5};
  c.commands.speed_interval = {0.02, 0.1};
  c.commands.yaw_rate_interval = {0.02, 0.1};
  LineRideOptions o;
  o.randomize = false;
  o.auto_trigger = false;
  auto env = MakeEnv(o, c);
  env->Reset(5);
  int backward = 0, at_bound = 0, forward_wide = 0;
  for (int n = 0; n < 4000; ++n) {
    if (env->Step(std::vector<float>{0.0f, 0.0f, 0.0f, 0.5f}).done()) env->Reset(5 + n);
    const double v = env->command().speed, w = env->command().yaw_rate;
    if (v < 0.0) {
      ++backward;
      ASSERT_LE(std::abs(w), 0.4) << n;
      if (std::abs(w) == 0.4) ++at_bound;
    } else if (std::abs(w) > 0.4) {
      ++forward_wide;
    }
  }
  EXPECT_GT(backward, 1000);
  // uniform on [-1.5, 1.5] clipped to +-0.4: 1.1/1.5 of the backward commands at the bound
  EXPECT_NEAR(static_cast<double>(at_bound) / backward, 1.1 / 1.5, 0.05);
  EXPECT_GT(forward_wide, 1000);  // forward commands turn as fast as the range allows
}

// The task is left-right symmetric in driving mode: two UMVs given mirrored yaw-rate commands
// and mirrored actions (a lean-steering controller on the first one's observation) see
// mirrored observations (LineRidesMirror) and earn the same reward, term by term, over 4 s.
// actions.command_feedforward (ours): in driving mode a zero action rides as the paper's
// mapping does with the action that puts the boing at the posture command and the rear wheel
// at the speed command (hand computed from the nominal pose, the scales and the wheel radius);
// in stunt mode the mapping is the paper's
TEST(LineRideEnvTest, CommandFeedforwardStartsDrivingTargetsFromTheCommand) {
  const umv::UmvParams p;
  TaskConfig on, off;
  on.actions.command_feedforward = true;
  const DrivingCommand command{0.6, 0.0, {0.9, 0.2}};
  const std::vector<float> zero(4, 0.0f);
  const std::vector<float> same = {
      static_cast<float>((0.9 - p.actuators.upper_body.nominal) / off.actions.scale[0]),
      static_cast<float>((0.2 - p.actuators.lower_body.nominal) / off.actions.scale[1]), 0.0f,
      static_cast<float>(0.6 / p.geometry.wheel_radius / off.actions.scale[3])};
  auto joints_after = [&](const TaskConfig& c, const std::vector<float>& action, bool stunt) {
    auto env = MakeEnv(Deployment(false), c);
    env->Reset(3);
    env->SetCommand(command);
    if (stunt) {
      EXPECT_TRUE(env->TriggerStunt());
    }
    for (int i = 0; i < 15; ++i) EXPECT_FALSE(env->Step(action).done()) << i;
    std::vector<float> obs(static_cast<std::size_t>(env->num_obs())), priv(PrivilegedObs::kSize);
    env->Observe(obs, priv);
    return std::vector<float>(obs.begin(), obs.begin() + kUmvObs.joint_vel + 4);
  };
  const std::vector<float> fed = joints_after(on, zero, false);
  const std::vector<float> paper = joints_after(off, same, false);
  for (std::size_t k = 0; k < fed.size(); ++k) EXPECT_NEAR(fed[k], paper[k], 1e-4) << k;
  EXPECT_NEAR(fed[kUmvObs.joint_pos], 0.9, 0.1);      // the boing goes to its command
  EXPECT_NEAR(fed[kUmvObs.joint_pos + 1], 0.2, 0.1);
  EXPECT_GT(fed[kUmvObs.joint_vel + 3], 0.5 * 0.6 / p.geometry.wheel_radius);  // the wheel spins up
  const std::vector<float> off_zero = joints_after(off, zero, false);
  EXPECT_GT(std::abs(off_zero[kUmvObs.joint_pos + 1] - fed[kUmvObs.joint_pos + 1]), 0.25);  // it differs
  // stunt mode: the paper's mapping either way
  const std::vector<float> stunt_on = joints_after(on, zero, true);
  const std::vector<float> stunt_off = joints_after(off, zero, true);
  for (std::size_t k = 0; k < stunt_on.size(); ++k) EXPECT_EQ(stunt_on[k], stunt_off[k]) << k;
}

// randomization.noise_free_share (ours): that share of randomized episodes observes the
// joints exactly; the others with the joint-position noise N(0, 0.001 rad)
TEST(LineRideEnvTest, NoiseFreeShareOfEpisodesObservesTheJointsExactly) {
  LineRideOptions o;
  o.auto_trigger = false;
  for (const double share : {0.0, 0.5, 1.0}) {
    TaskConfig c;
    c.randomization.noise_free_share = share;
    auto env = MakeEnv(o, c);
    int exact = 0;
    constexpr int kEpisodes = 40;
    for (int e = 0; e < kEpisodes; ++e) {
      env->Reset(static_cast<std::uint64_t>(100 + e));
      std::vector<float> obs(static_cast<std::size_t>(env->num_obs())), priv(PrivilegedObs::kSize);
      env->Observe(obs, priv);
      std::array<double, 3> q{};
      std::array<double, 4> qd{};
      env->robot().ReadJoints(q, qd);
      bool same = true;
      for (int i = 0; i < 3; ++i)
        same = same && obs[kUmvObs.joint_pos + i] == static_cast<float>(q[static_cast<std::size_t>(i)]);
      exact += same ? 1 : 0;
    }
    if (share == 0.0) {
      EXPECT_EQ(exact, 0);
    } else if (share == 1.0) {
      EXPECT_EQ(exact, kEpisodes);
    } else {  // binomial(40, 0.5): 10 or fewer (30 or more) has probability 0.1%
      EXPECT_GT(exact, 10);
      EXPECT_LT(exact, 30);
    }
  }
}

TEST(LineRideEnvTest, MirroredCommandsAndActionsGiveMirroredObservationsAndEqualRewards) {
  LineRideOptions o;
  o.randomize = false;
  o.auto_commands = false;
  o.auto_trigger = false;
  TaskConfig c;
  c.episode.initial_speed = {1.5, 1.5};
  auto a = MakeEnv(o, c), b = MakeEnv(o, c);
  a->Reset(5);
  b->Reset(5);  // the same start heading: the ride does not depend on it
  a->SetCommand(DrivingCommand{1.5, 0.8, {0.4, 0.6}});
  b->SetCommand(DrivingCommand{1.5, -0.8, {0.4, 0.6}});
  const MirrorSymmetry m = LineRidesMirror(kUmvObs);
  std::vector<float> oa(kUmvObs.size), ob(kUmvObs.size), mirrored(kUmvObs.size), pa(PrivilegedObs::kSize),
      pb(PrivilegedObs::kSize);
  double largest_obs = 0.0, largest_reward = 0.0, yaw = 0.0;
  for (int i = 0; i < 200; ++i) {
    a->Observe(oa, pa);
    b->Observe(ob, pb);
    m.MirrorObs(oa, mirrored);
    for (int k = 0; k < kUmvObs.size; ++k)
      largest_obs = std::max(largest_obs, static_cast<double>(std::abs(mirrored[k] - ob[k])));
    // steer into the lean toward the lean of the commanded turn (roll = -gravity_y)
    const double roll = -oa[kUmvObs.gravity + 1], roll_rate = oa[kUmvObs.ang_vel];
    const double lean = -std::atan(1.5 * 0.8 / 9.81);
    const float fork = static_cast<float>(
        std::clamp((-5.0 * (roll - lean) - 0.5 * roll_rate + 0.8 * 0.8 / 1.5) / 0.5, -1.2, 1.2));
    const std::vector<float> act = {0.2f * std::sin(0.1f * static_cast<float>(i)), -0.1f, fork, 0.75f};
    std::vector<float> act_m = act;
    for (std::size_t k = 0; k < act.size(); ++k) act_m[k] *= m.action_sign[k];
    const EnvStep sa = a->Step(act), sb = b->Step(act_m);
    ASSERT_FALSE(sa.done() || sb.done()) << "step " << i;
    largest_reward = std::max(largest_reward, static_cast<double>(std::abs(sa.reward - sb.reward)));
    for (int t = 0; t < kNumRewardTerms; ++t)
      EXPECT_NEAR(a->last_terms()[t], b->last_terms()[t], 1e-9) << RewardTermNames()[t];
    yaw += a->robot().base().angular_velocity.z() * kDt;
  }
  EXPECT_GT(yaw, 1.0);  // it turned
  EXPECT_LT(largest_obs, 1e-5);
  EXPECT_LT(largest_reward, 1e-6);
}

// A straight stunt ridden to its end with episode.settle_s = 1: the success and its reward
// come a second after the last waypoint, or a fall in that second fails it.
TEST(LineRideEnvTest, SettleSDefersTheSuccessAndAFallMeanwhileFailsIt) {
  const LineRideOptions o = Deployment(true);
  TaskConfig c;
  c.episode.settle_s = 1.0;
  const std::vector<float> drive = {0.0f, 0.0f, 0.0f, 0.5f};
  auto ride_to_the_end = [&](LineRideEnv& env) {
    env.Reset(3);
    env.SetCommand({1.0, 0.0, {0.5, 0.5}});
    for (int i = 0; i < 50; ++i) (void)env.Step(drive);
    EXPECT_TRUE(env.TriggerStunt());
    int steps = 0;
    while (env.mode() == Mode::kStunt && steps < 500) {
      EXPECT_FALSE(env.Step(drive).done());
      ++steps;
    }
    EXPECT_EQ(env.mode(), Mode::kDriving);
    EXPECT_EQ(env.events().back().type, StuntEvent::Type::kWaypointReached);  // no result yet
    EXPECT_EQ(env.episode().stunts_succeeded, 0);
    EXPECT_EQ(env.last_terms()[kStuntSuccessTerm], 0.0);
    return env.time();
  };
  auto env = MakeEnv(o, c);
  const double finished = ride_to_the_end(*env);
  // 50 policy steps (1 s) later it counts
  for (int i = 0; i < 49; ++i) {
    (void)env->Step(drive);
    EXPECT_EQ(env->episode().stunts_succeeded, 0) << i;
  }
  (void)env->Step(drive);
  EXPECT_NEAR(env->time() - finished, 1.0, 1e-9);
  EXPECT_EQ(env->episode().stunts_succeeded, 1);
  EXPECT_EQ(env->last_terms()[kStuntSuccessTerm], c.rewards.stunt_success);
  ASSERT_EQ(env->events().back().type, StuntEvent::Type::kSucceeded);
  EXPECT_EQ(env->events().back().metrics.waypoints_reached, 3);  // the metrics at the end
  EXPECT_EQ(env->events().back().attempt, 0);

  // the same ride, then full lock and the boing thrown: a fall inside the second
  auto fall = MakeEnv(o, c);
  ride_to_the_end(*fall);
  const std::vector<float> throw_over = {-3.0f, 3.0f, 3.0f, 3.0f};
  bool terminated = false;
  for (int i = 0; i < 50 && !terminated; ++i) terminated = fall->Step(throw_over).terminated;
  ASSERT_TRUE(terminated) << "the robot did not fall within settle_s";
  EXPECT_EQ(fall->episode().falls, 1);
  EXPECT_EQ(fall->episode().stunts_succeeded, 0);
  ASSERT_EQ(fall->events().back().type, StuntEvent::Type::kFailed);
  EXPECT_EQ(fall->events().back().failure, StuntFailure::kFellAfterFinish);
  EXPECT_EQ(fall->events().back().waypoint, 2);  // the last waypoint (0-based)
  EXPECT_EQ(StuntFailureName(StuntFailure::kFellAfterFinish), "fell_after_finish");
}

TEST(LineRideEnvTest, ObservationLayout) {
  LineRideOptions o;
  o.randomize = false;
  auto env = MakeEnv(o);
  env->Reset(7);
  std::vector<float> obs(kUmvObs.size), priv(PrivilegedObs::kSize);
  env->Observe(obs, priv);
  EXPECT_EQ(kUmvObs.size, 25);
  EXPECT_EQ(kUmvObs.stunt_pos + 3, kUmvObs.size);
  const auto& sim = static_cast<UmvRobot&>(env->robot()).sim();
  EXPECT_FLOAT_EQ(obs[kUmvObs.joint_pos + 0], static_cast<float>(sim.JointPosition(umv::kUpperBody)));
  EXPECT_FLOAT_EQ(obs[kUmvObs.joint_pos + 1], static_cast<float>(sim.JointPosition(umv::kLowerBody)));
  EXPECT_FLOAT_EQ(obs[kUmvObs.joint_pos + 2], static_cast<float>(sim.JointPosition(umv::kFork)));
  EXPECT_FLOAT_EQ(obs[kUmvObs.joint_vel + 3], static_cast<float>(sim.JointVelocity(umv::kRearWheel)));
  EXPECT_NEAR(obs[kUmvObs.gravity + 2], -1.0f, 1e-5f);
  EXPECT_EQ(obs[kUmvObs.mode], 0.0f);
  EXPECT_FLOAT_EQ(obs[kUmvObs.speed_cmd], static_cast<float>(env->command().speed));
  EXPECT_FLOAT_EQ(obs[kUmvObs.yaw_rate_cmd], static_cast<float>(env->command().yaw_rate));
  EXPECT_FLOAT_EQ(obs[kUmvObs.posture_cmd + 1], static_cast<float>(env->command().posture[1]));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(obs[kUmvObs.stunt_pos + i], 0.0f);
  EXPECT_NEAR(priv[PrivilegedObs::kHeight], sim.ReadSensors().base_position.z(), 1e-6);
  // the previous action is observed
  const std::vector<float> a = {0.25f, -0.5f, 0.125f, 1.0f};
  (void)env->Step(a);
  env->Observe(obs, priv);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(obs[kUmvObs.last_action + i], a[static_cast<std::size_t>(i)]);
}

// task.observations.heading: two more numbers after the paper's 25, zero in driving mode,
// then the sine and cosine of the base's yaw less the yaw at the trigger.
TEST(LineRideEnvTest, HeadingIsObservedInTheTriggerFrameWhenAskedFor) {
  LineRideOptions o;
  o.auto_trigger = false;
  o.randomize = false;
  TaskConfig c;
  c.observations.heading = true;
  auto env = MakeEnv(o, c);
  EXPECT_EQ(env->num_obs(), 27);
  EXPECT_EQ(MakeEnv(o)->num_obs(), 25);
  env->Reset(3);
  const std::vector<float> steer = {0.0f, 0.0f, 0.3f, 0.5f};
  std::vector<float> obs(27), priv(PrivilegedObs::kSize);
  for (int i = 0; i < 50; ++i) ASSERT_FALSE(env->Step(steer).done());
  env->Observe(obs, priv);
  EXPECT_EQ(obs[kUmvObs.With(true, false).heading], 0.0f);
  EXPECT_EQ(obs[kUmvObs.With(true, false).heading + 1], 0.0f);
  const auto yaw = [&] {
    const Eigen::Vector3d forward = env->robot().base().orientation * Eigen::Vector3d::UnitX();
    return std::atan2(forward.y(), forward.x());
  };
  const double at_trigger = yaw();
  EXPECT_GT(std::abs(at_trigger), 0.05);  // it has turned away from the world's x axis
  ASSERT_TRUE(env->TriggerStunt());
  EXPECT_NEAR(env->trigger_yaw(), at_trigger, 1e-9);
  for (int i = 0; i < 10; ++i) ASSERT_FALSE(env->Step(steer).done());
  env->Observe(obs, priv);
  const double turned = yaw() - at_trigger;
  EXPECT_GT(std::abs(turned), 0.02);
  EXPECT_NEAR(obs[kUmvObs.With(true, false).heading], std::sin(turned), 1e-5);
  EXPECT_NEAR(obs[kUmvObs.With(true, false).heading + 1], std::cos(turned), 1e-5);
}

// The DDS service runs paper-observation policies on an environment that observes the
// heading for another policy: EnvActor's `leading` hands them the first 25 numbers.
TEST(LineRideEnvTest, A25InputPolicyActsOnTheLeadingNumbersOfTheHeadingObservation) {
  LineRideOptions o;
  o.randomize = false;
  TaskConfig c;
  c.observations.heading = true;
  auto env = MakeEnv(o, c);
  env->Reset(3);
  for (int i = 0; i < 5; ++i) (void)env->Step(std::vector<float>{0.1f, 0.0f, 0.2f, 0.5f});
  Rng rng(2);
  const ActorCritic ac(kUmvObs.size, PrivilegedObs::kSize, 4, PpoConfig{}, rng);
  Policy p;
  p.actor = ac.actor;
  p.normalizer = ac.actor_normalizer;
  p.log_std = ac.log_std;
  std::vector<float> obs(27), priv(PrivilegedObs::kSize);
  env->Observe(obs, priv);
  MatF first = Eigen::Map<const MatF>(obs.data(), kUmvObs.size, 1), expected;
  p.Act(first, expected);
  EnvActor actor;
  const std::span<const float> a = actor.Act(p, *env, /*leading=*/true);
  ASSERT_EQ(a.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(a[static_cast<std::size_t>(k)], expected(k));
  EXPECT_THROW((void)actor.Act(p, *env), std::invalid_argument);  // not without it
}

TEST(LineRideEnvTest, StuntStartsAtTSwitchAndMasksTheCommands) {
  LineRideOptions o;
  o.randomize = false;
  auto env = MakeEnv(o);
  env->Reset(11);
  const double t_switch = env->next_switch();
  EXPECT_GE(t_switch, 2.0);
  EXPECT_LE(t_switch, 5.0);
  const std::vector<float> drive = {0.0f, 0.0f, 0.0f, 0.3f};
  while (env->mode() == Mode::kDriving) {
    const double before = env->time();
    ASSERT_FALSE(env->Step(drive).done()) << "fell at " << env->time();
    if (env->mode() == Mode::kStunt) {
      // the first step whose end time reaches t_switch
      EXPECT_GE(env->time(), t_switch);
      EXPECT_LT(before, t_switch);
    }
  }
  std::vector<float> obs(kUmvObs.size), priv(PrivilegedObs::kSize);
  env->Observe(obs, priv);
  EXPECT_EQ(obs[kUmvObs.mode], 1.0f);
  EXPECT_EQ(obs[kUmvObs.speed_cmd], 0.0f);
  EXPECT_EQ(obs[kUmvObs.yaw_rate_cmd], 0.0f);
  EXPECT_EQ(obs[kUmvObs.posture_cmd], 0.0f);
  EXPECT_EQ(obs[kUmvObs.posture_cmd + 1], 0.0f);
  EXPECT_NE(env->command().posture[0], 0.0);  // masked in the observation, still held
  // rolling forward in stunt mode: x_stunt grows along the trigger heading
  for (int i = 0; i < 10; ++i) (void)env->Step(drive);
  env->Observe(obs, priv);
  if (env->mode() == Mode::kStunt) {
    EXPECT_GT(obs[kUmvObs.stunt_pos], 0.01f);
    EXPECT_NEAR(obs[kUmvObs.stunt_pos + 1], 0.0f, 0.05f);
  }
}

// episode.trigger_min_speed (ours): past t_switch the stunt still waits while the speed
// command is below it, and starts on the first step that ends with both the command and
// the forward speed at least it
TEST(LineRideEnvTest, TriggerMinSpeedWaitsForAForwardCommandAndSpeed) {
  TaskConfig c;
  c.episode.trigger_min_speed = 0.5;
  c.episode.initial_speed = {1.0, 1.0};
  LineRideOptions o = Deployment(false);
  o.auto_trigger = true;
  auto env = MakeEnv(o, c);
  env->Reset(11);
  const double t_switch = env->next_switch();
  env->SetCommand({-0.5, 0.0, {0.5, 0.5}});
  const std::vector<float> slow = {0.0f, 0.0f, 0.0f, 0.0f}, drive = {0.0f, 0.0f, 0.0f, 0.5f};
  while (env->time() < t_switch + 1.0) {
    ASSERT_FALSE(env->Step(slow).done()) << "fell at " << env->time();
    ASSERT_EQ(env->mode(), Mode::kDriving) << "triggered at " << env->time();
  }
  EXPECT_FALSE(env->TriggerReady());
  env->SetCommand({1.0, 0.0, {0.5, 0.5}});
  int slow_steps = 0;
  while (env->mode() == Mode::kDriving && env->time() < t_switch + 6.0) {
    ASSERT_FALSE(env->Step(drive).done()) << "fell at " << env->time();
    const BaseState b = env->robot().base();
    const double yaw = RollPitchYawDegFromQuat(b.orientation).z() * kDeg;
    const double v = b.linear_velocity.x() * std::cos(yaw) + b.linear_velocity.y() * std::sin(yaw);
    EXPECT_EQ(env->mode() == Mode::kStunt, v >= 0.5) << "at " << env->time() << ", v " << v;
    if (v < 0.5) ++slow_steps;
  }
  EXPECT_EQ(env->mode(), Mode::kStunt);
  EXPECT_GT(slow_steps, 0);  // it had to speed up first: the speed half of the gate was tried
  // the default triggers at t_switch whatever the command (the test above)
  EXPECT_EQ(TaskConfig{}.episode.trigger_min_speed, -10.0);
}

// episode.approach_speed with the yaw-rate and tracking halves of the gate (ours): a stunt
// that is due gets a straight approach command at once and starts only when the robot rides
// straight within the tolerance of it; the sampled commands return after the stunt.
TEST(LineRideEnvTest, ApproachCommandComesWhenAStuntIsDueAndTheGateWaitsForTracking) {
  TaskConfig c;
  c.episode.approach_speed = {1.2, 1.2};
  c.episode.trigger_min_speed = 0.5;
  c.episode.trigger_max_yaw_rate = 0.3;
  c.episode.trigger_speed_tolerance = 0.2;
  c.episode.initial_speed = {0.0, 0.0};
  c.commands.speed = {-1.0, -1.0};  // every sampled command backs up
  c.commands.yaw_rate = {1.0, 1.0};
  LineRideOptions o;
  o.randomize = false;
  auto env = MakeEnv(o, c);
  env->Reset(13);
  const double t_switch = env->next_switch();
  ASSERT_EQ(env->command().speed, -1.0);
  const std::vector<float> stand = {0.0f, 0.0f, 0.0f, 0.0f}, ride = {0.0f, 0.0f, 0.0f, 0.6f};
  while (env->time() < t_switch - 1e-9) ASSERT_FALSE(env->Step(stand).done());
  // due: the approach command, and no trigger while standing still
  (void)env->Step(stand);
  EXPECT_TRUE(env->stunt_requested());
  EXPECT_EQ(env->command().speed, 1.2);
  EXPECT_EQ(env->command().yaw_rate, 0.0);
  for (int i = 0; i < 100; ++i) ASSERT_FALSE(env->Step(stand).done());
  EXPECT_EQ(env->mode(), Mode::kDriving);
  EXPECT_EQ(env->command().speed, 1.2);  // held: no resampling while it waits
  // riding at the wheel's 6 rad/s x 0.2 m = 1.2 m/s, it starts once within 0.2 m/s
  int steps = 0;
  while (env->mode() == Mode::kDriving && steps < 200) {
    ASSERT_FALSE(env->Step(ride).done());
    ++steps;
    if (env->mode() == Mode::kDriving) {
      EXPECT_FALSE(env->TriggerReady()) << steps;  // the step would have started it
    }
  }
  ASSERT_EQ(env->mode(), Mode::kStunt);
  EXPECT_FALSE(env->stunt_requested());
  const BaseState b = env->robot().base();
  EXPECT_NEAR(b.linear_velocity.head<2>().norm(), 1.2, 0.2 + 1e-6);
  EXPECT_GT(steps, 5);  // it had to speed up first
}

// episode.trigger_max_wait_s (ours): a due stunt whose gate stays shut starts anyway once it
// has waited that long, so riding outside the gate cannot put it off
TEST(LineRideEnvTest, TriggerMaxWaitStartsADueStuntWhoseGateStaysShut) {
  for (const double wait : {0.0, 1.0}) {
    TaskConfig c;
    c.episode.approach_speed = {1.2, 1.2};
    c.episode.trigger_min_speed = 0.5;
    c.episode.trigger_max_wait_s = wait;
    c.episode.initial_speed = {0.0, 0.0};
    LineRideOptions o;
    o.randomize = false;
    auto env = MakeEnv(o, c);
    env->Reset(13);
    const double t_switch = env->next_switch();
    const std::vector<float> stand = {0.0f, 0.0f, 0.0f, 0.0f};
    double requested = -1.0;
    while (env->mode() == Mode::kDriving && env->time() < t_switch + 3.0) {
      ASSERT_FALSE(env->Step(stand).done()) << "fell at " << env->time();
      if (requested < 0.0 && env->stunt_requested()) requested = env->time();
      ASSERT_FALSE(env->TriggerReady());  // standing still: the gate is shut throughout
    }
    ASSERT_GE(requested, t_switch - 1e-9);
    if (wait == 0.0) {
      EXPECT_EQ(env->mode(), Mode::kDriving) << wait;  // it waits for the gate
      EXPECT_TRUE(env->stunt_requested());
    } else {
      ASSERT_EQ(env->mode(), Mode::kStunt);
      EXPECT_NEAR(env->time() - requested, wait, 0.5 * kDt);  // on the step the wait ran out
    }
  }
}

TEST(CurriculumTest, StuntAtLevelWidensMarginAndThresholdsLinearlyBackToTheFile) {
  const StuntSpec turn = LoadStunt("stunts/threepointturn.yaml");
  rl::CurriculumConfig c;
  c.height_start = 0.4;
  c.margin_start = 2.0;
  c.threshold_start = 1.5;
  const StuntSpec start = StuntAtLevel(turn, c, 0.4);
  EXPECT_NEAR(start.margin, 2.0 * turn.margin, 1e-12);
  EXPECT_NEAR(start.key_orientations[0].threshold, 1.5 * turn.key_orientations[0].threshold, 1e-12);
  const StuntSpec middle = StuntAtLevel(turn, c, 0.7);  // half way
  EXPECT_NEAR(middle.margin, 1.5 * turn.margin, 1e-12);
  EXPECT_NEAR(middle.key_orientations[2].threshold, 1.25 * turn.key_orientations[2].threshold, 1e-12);
  const StuntSpec end = StuntAtLevel(turn, c, 1.0);
  EXPECT_EQ(end.margin, turn.margin);
  EXPECT_EQ(end.key_orientations[1].threshold, turn.key_orientations[1].threshold);
  c.threshold_start = 10.0;  // capped at 180 degrees
  EXPECT_NEAR(StuntAtLevel(turn, c, 0.4).key_orientations[0].threshold, std::numbers::pi, 1e-12);
  // without a curriculum (start 1) nothing changes
  c.height_start = 1.0;
  EXPECT_EQ(StuntAtLevel(turn, c, 1.0).margin, turn.margin);
}

// curriculum.length_start: the first ceil(f x n) waypoints, f growing linearly from
// length_start at the curriculum's start to 1 at level 1; keys on cut waypoints go, and so
// does a sequence whose closing key goes.
TEST(CurriculumTest, StuntAtLevelCutsTheStuntToLengthStartAndGrowsItBack) {
  const StuntSpec turn = LoadStunt("stunts/variants/threepointturn_straight.yaml");
  ASSERT_EQ(turn.waypoints.size(), 26u);
  ASSERT_EQ(turn.key_orientations.size(), 3u);
  rl::CurriculumConfig c;
  c.height_start = 0.4;
  c.length_start = 0.4;
  const StuntSpec start = StuntAtLevel(turn, c, 0.4);  // ceil(26 x 0.4) = ceil(10.4)
  ASSERT_EQ(start.waypoints.size(), 11u);
  for (std::size_t i = 0; i < 11; ++i) {
    EXPECT_EQ(start.waypoints[i].p, turn.waypoints[i].p);
    EXPECT_EQ(start.waypoints[i].d, turn.waypoints[i].d);
  }
  ASSERT_EQ(start.key_orientations.size(), 1u);  // the first reversal point's, waypoint 10
  EXPECT_EQ(start.key_orientations[0].waypoint, 9);
  const StuntSpec middle = StuntAtLevel(turn, c, 0.7);  // ceil(26 x 0.7) = ceil(18.2)
  EXPECT_EQ(middle.waypoints.size(), 19u);
  EXPECT_EQ(middle.key_orientations.size(), 2u);
  EXPECT_EQ(StuntAtLevel(turn, c, 1.0).waypoints.size(), 26u);
  EXPECT_EQ(StuntAtLevel(turn, c, 1.0).key_orientations.size(), 3u);

  // Backflip: upright at waypoint 4, the 90/180/270 sequence, upright at waypoint 16
  const StuntSpec flip = LoadStunt("stunts/backflip.yaml");
  ASSERT_EQ(flip.key_orientations.size(), 5u);
  for (int k = 1; k <= 3; ++k) ASSERT_EQ(flip.key_orientations[k].kind, KeyOrientationKind::kSequence);
  c.length_start = 0.5;
  const StuntSpec half = StuntAtLevel(flip, c, 0.4);
  EXPECT_EQ(half.waypoints.size(), 8u);
  ASSERT_EQ(half.key_orientations.size(), 1u);  // the sequence goes with waypoint 16's key
  EXPECT_EQ(half.key_orientations[0].waypoint, 3);
}

// The nose's height (the forward axis' z) each step after a trigger on WithSequence(), the
// assist curriculum at `level`; `entered` is the first step with the sequence tracked.
// With `flight_only` the assist waits for the wheels to leave the ground; `lift` [m/s] kicks
// the base upward when the sequence starts.
std::vector<double> NoseAfterTrigger(double assist, double level, int& entered,
                                     bool flight_only = false, double lift = 0.0) {
  const LineRideOptions o = Deployment(false);
  TaskConfig c;
  c.curriculum.height_start = 0.6;
  c.curriculum.assist_torque_start = assist;
  c.curriculum.assist_in_flight_only = flight_only;
  LineRideEnv env(std::make_unique<UmvRobot>(umv::UmvParams{}),
                  std::make_shared<const StuntSpec>(WithSequence()), c, o);
  env.Reset(3);
  env.SetDifficulty(level);
  env.SetCommand({1.0, 0.0, {0.5, 0.5}});
  const std::vector<float> drive = {0.0f, 0.0f, 0.0f, 0.5f};
  for (int i = 0; i < 50; ++i) EXPECT_FALSE(env.Step(drive).done());
  EXPECT_TRUE(env.TriggerStunt());
  std::vector<double> nose;
  entered = -1;
  for (int i = 0; i < 60 && env.mode() == Mode::kStunt; ++i) {
    if (entered < 0 && env.tracker().in_sequence()) {
      entered = i;
      if (lift > 0.0) env.robot().Kick(Vec3(0.0, 0.0, lift));
    }
    (void)env.Step(drive);
    nose.push_back((env.robot().base().orientation * Vec3::UnitX()).z());
  }
  return nose;
}

TEST(LineRideEnvTest, AssistTorquePitchesNoseUpDuringTheSequenceAndFadesWithTheLevel) {
  EXPECT_EQ(CurriculumLeft(TaskConfig{}.curriculum, 0.4), 1.0);
  CurriculumConfig cu;
  cu.height_start = 0.6;
  EXPECT_NEAR(CurriculumLeft(cu, 0.8), 0.5, 1e-12);
  EXPECT_EQ(CurriculumLeft(cu, 1.0), 0.0);
  cu.height_start = 1.0;
  EXPECT_EQ(CurriculumLeft(cu, 1.0), 0.0);  // no height curriculum, no assist

  int entered = -1, e_full = -1, e_half = -1, e_done = -1;
  const std::vector<double> plain = NoseAfterTrigger(0.0, 0.6, entered);
  const std::vector<double> full = NoseAfterTrigger(20.0, 0.6, e_full);
  const std::vector<double> half = NoseAfterTrigger(20.0, 0.8, e_half);
  const std::vector<double> done = NoseAfterTrigger(20.0, 1.0, e_done);
  ASSERT_GT(entered, 0);  // the start key is met on the way to waypoint 0
  ASSERT_EQ(e_full, entered);
  ASSERT_EQ(e_half, entered);
  const auto k = static_cast<std::size_t>(entered);
  ASSERT_GT(std::min({plain.size(), full.size(), half.size()}), k + 5);
  // nothing before the sequence: the same trajectory bit for bit
  for (std::size_t i = 0; i < k; ++i) {
    EXPECT_EQ(full[i], plain[i]) << i;
    EXPECT_EQ(half[i], plain[i]) << i;
  }
  // then nose up, half as much at level 0.8 (a torque half as large, the response linear)
  const double up_full = full[k + 4] - plain[k + 4], up_half = half[k + 4] - plain[k + 4];
  EXPECT_GT(up_full, 1e-4);  // 6.4e-4 with both wheels down (the weight holds the nose)
  EXPECT_NEAR(up_half / up_full, 0.5, 0.01);
  // none at level 1
  EXPECT_EQ(done, NoseAfterTrigger(0.0, 1.0, e_done));
}

TEST(LineRideEnvTest, AssistInFlightOnlyWaitsForTheWheelsToLeaveTheGround) {
  int e_plain = -1, e_ground = -1, e_kick = -1, e_flight = -1;
  const std::vector<double> plain = NoseAfterTrigger(0.0, 0.6, e_plain);
  // both wheels stay down after the trigger: the same trajectory bit for bit
  EXPECT_EQ(NoseAfterTrigger(20.0, 0.6, e_ground, true), plain);
  // kicked up 2 m/s as the sequence starts (about 0.4 s of flight): nose up against the
  // same kick without the assist, once the first step has left the ground
  const std::vector<double> kicked = NoseAfterTrigger(0.0, 0.6, e_kick, false, 2.0);
  const std::vector<double> flight = NoseAfterTrigger(20.0, 0.6, e_flight, true, 2.0);
  ASSERT_EQ(e_kick, e_plain);
  ASSERT_EQ(e_flight, e_plain);
  const auto k = static_cast<std::size_t>(e_plain);
  ASSERT_GT(std::min(kicked.size(), flight.size()), k + 6);
  EXPECT_EQ(flight[k], kicked[k]);  // the step that lifts off is still on the ground
  EXPECT_GT(flight[k + 6] - kicked[k + 6], 1e-3);
}

TEST(LineRideEnvTest, DeploymentTriggerAndTermSums) {
  const LineRideOptions o = Deployment(true);
  auto env = MakeEnv(o);
  env->Reset(3);
  env->SetCommand({1.0, 0.0, {0.5, 0.5}});
  const std::vector<float> drive = {0.0f, 0.0f, 0.0f, 0.5f};
  for (int i = 0; i < 200; ++i) ASSERT_FALSE(env->Step(drive).done());
  EXPECT_EQ(env->mode(), Mode::kDriving);  // no trigger without TriggerStunt
  // another stunt for the next trigger: taken in driving mode, refused in stunt mode
  const auto turn = std::make_shared<const StuntSpec>(LoadStunt("stunts/threepointturn.yaml"));
  EXPECT_TRUE(env->SetStunt(turn));
  EXPECT_EQ(env->active_stunt().name, "ThreePointTurn");
  EXPECT_TRUE(env->TriggerStunt());
  EXPECT_FALSE(env->TriggerStunt());  // refused while a stunt runs
  EXPECT_FALSE(env->SetStunt(std::make_shared<const StuntSpec>(LoadStunt("stunts/minihop.yaml"))));
  EXPECT_EQ(env->active_stunt().name, "ThreePointTurn");
  EXPECT_EQ(env->tracker().metrics().waypoints_total, 14);
  EXPECT_EQ(env->events().back().type, StuntEvent::Type::kTriggered);
  // the per-term sums add up to the return
  double sum = 0.0;
  for (double v : env->episode().term_sums) sum += v;
  EXPECT_NEAR(sum, env->episode().total_return, 1e-9);
  EXPECT_GT(env->episode().term_sums[kSpeedTrackingTerm], 0.0);
  EXPECT_EQ(RewardTermNames().size(), static_cast<std::size_t>(kNumRewardTerms));
}

TaskConfig BaselineTask(double interval_s) {
  TaskConfig c;
  c.method = TaskMethod::kWasabi;
  c.wasabi.interval_s = interval_s;
  c.episode.initial_speed = {0.0, 0.0};
  return c;
}

TEST(BaselineEnvTest, TracksTheTimeIndexedTargetAndEndsOffIt) {
  // waypoints 1 m apart, one every 0.5 s: the target moves at 2 m/s; a robot that stays
  // put is 0.3 m behind after 0.15 s
  const LineRideOptions o = Deployment(true);
  const TaskConfig c = BaselineTask(0.5);
  auto env = MakeEnv(o, c);
  env->Reset(5);
  EXPECT_EQ(env->num_obs(), 26);
  EXPECT_EQ(env->num_style(), StyleState::kTransition);
  ASSERT_NE(env->reference(), nullptr);
  EXPECT_NEAR(env->reference()->speed(), 2.0, 1e-12);
  EXPECT_NEAR(env->reference()->duration(), 1.5, 1e-12);
  std::vector<float> style(StyleState::kTransition);
  const std::vector<float> hold = {0.0f, 0.0f, 0.0f, 0.0f};
  (void)env->Step(hold);
  EXPECT_FALSE(env->StyleTransition(style));  // driving mode makes none
  ASSERT_TRUE(env->TriggerStunt());
  (void)env->Step(hold);
  // the tracking term from the base's own position: 10 exp(-|x - r(0.02)|^2 / 0.15^2) dt
  const Vec3 x = env->StuntPosition();
  const double err = (x - Vec3(0.04, 0, 0)).norm();
  EXPECT_NEAR(env->last_terms()[kReferenceTrackingTerm], 10.0 * std::exp(-err * err / 0.0225) * kDt, 1e-9);
  EXPECT_EQ(env->last_terms()[kLineTerm], 0.0);  // LineRides' line reward is not the baseline's
  std::vector<float> obs(26), priv(PrivilegedObs::kSize);
  env->Observe(obs, priv);
  EXPECT_NEAR(obs[kUmvObs.With(false, true).phase], kDt / 1.5, 1e-6);
  EXPECT_NEAR(priv[PrivilegedObs::kGoal], 0.04 - x.x(), 1e-6);  // r(t) - x_stunt
  // the transition starts at the trigger state (rise 0) and ends at this one
  ASSERT_TRUE(env->StyleTransition(style));
  EXPECT_EQ(style[9], 0.0f);
  EXPECT_NEAR(style[StyleState::kSize + 9], x.z(), 1e-6);
  EXPECT_NEAR(style[StyleState::kSize + 8], -1.0f, 0.05f);  // upright: gravity along -z
  // left behind: off the reference within a few steps of 0.15 s
  bool ended = false;
  while (!ended && env->time() < 1.0) ended = env->Step(hold).terminated;
  ASSERT_TRUE(ended);
  const StuntEvent& e = env->events().back();
  EXPECT_EQ(e.type, StuntEvent::Type::kFailed);
  EXPECT_EQ(e.failure, StuntFailure::kOffReference);
  EXPECT_GT(e.time - 0.02, 0.13);
  EXPECT_LT(e.time - 0.02, 0.25);
  EXPECT_FALSE(env->StyleTransition(style));  // an ended episode makes none
}

TEST(BaselineEnvTest, AFailedAttemptFollowsTheReferenceToItsEndPlusTheHold) {
  // two waypoints within the margin of the trigger point, the first with a 90 degree pitch
  // key: the tracker fails at once, yet stunt mode lasts 2 x 0.2 s + hold 0.31 s, and the
  // stunt ends back in driving mode without a second result
  StuntSpec spec;
  spec.name = "Short";
  spec.margin = 0.3;
  spec.waypoints = {{Vec3(0.2, 0, 0), 0.2}, {Vec3(0.25, 0, 0), 0.25}};
  spec.dense = PolylineCurve({Vec3::Zero(), Vec3(0.2, 0, 0), Vec3(0.25, 0, 0)});
  KeyOrientation k;
  k.waypoint = 0;
  k.q = Pitch(90);
  k.threshold = 10 * kDeg;
  spec.key_orientations.push_back(k);
  const LineRideOptions o = Deployment(true);
  TaskConfig c = BaselineTask(0.2);
  c.wasabi.hold_s = 0.31;
  LineRideEnv env(std::make_unique<UmvRobot>(umv::UmvParams{}),
                  std::make_shared<const StuntSpec>(spec), c, o);
  env.Reset(5);
  ASSERT_TRUE(env.TriggerStunt());
  const std::vector<float> hold = {0.0f, 0.0f, 0.0f, 0.0f};
  ASSERT_FALSE(env.Step(hold).done());
  ASSERT_EQ(env.events().back().type, StuntEvent::Type::kFailed);
  EXPECT_EQ(env.events().back().failure, StuntFailure::kKeyOrientation);
  EXPECT_EQ(env.mode(), Mode::kStunt);  // still following the reference
  int steps = 1;
  while (env.mode() == Mode::kStunt && steps < 100) {
    ASSERT_FALSE(env.Step(hold).done()) << "at " << env.time();
    ++steps;
  }
  EXPECT_EQ(steps, 36);  // the first step past 0.71 s
  EXPECT_EQ(env.mode(), Mode::kDriving);
  int results = 0;
  for (const StuntEvent& e : env.events())
    results += e.type == StuntEvent::Type::kFailed || e.type == StuntEvent::Type::kSucceeded;
  EXPECT_EQ(results, 1);
  EXPECT_EQ(env.episode().stunts_triggered, 1);
  EXPECT_EQ(env.episode().stunts_succeeded, 0);
}

TEST(LineRideEnvTest, RandomizationStaysInsideAndCoversItsRanges) {
  LineRideOptions o;
  auto env = MakeEnv(o);
  const TaskConfig c;
  double mass_lo = 9, mass_hi = 0, fr_lo = 9, fr_hi = 0, ms_lo = 9, ms_hi = 0, g_lo = 9, g_hi = 0;
  int delays[2] = {0, 0};
  double v_lo = 9, v_hi = -9;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    env->Reset(DeriveSeed(5, seed));
    const PhysicsRandomization& r = env->randomization();
    mass_lo = std::min(mass_lo, r.mass_scale);
    mass_hi = std::max(mass_hi, r.mass_scale);
    fr_lo = std::min(fr_lo, r.friction_scale);
    fr_hi = std::max(fr_hi, r.friction_scale);
    ms_lo = std::min(ms_lo, r.motor_strength);
    ms_hi = std::max(ms_hi, r.motor_strength);
    g_lo = std::min(g_lo, r.gain_scale);
    g_hi = std::max(g_hi, r.gain_scale);
    ++delays[r.action_delay_steps];
    v_lo = std::min(v_lo, env->command().speed);
    v_hi = std::max(v_hi, env->command().speed);
    ASSERT_GE(env->command().yaw_rate, c.commands.yaw_rate.min);
    ASSERT_LE(env->command().yaw_rate, c.commands.yaw_rate.max);
  }
  auto covers = [](double lo, double hi, const RandomRange& r) {
    const double w = r.max - r.min;
    return lo >= r.min && hi <= r.max && lo < r.min + 0.05 * w && hi > r.max - 0.05 * w;
  };
  EXPECT_TRUE(covers(mass_lo, mass_hi, c.randomization.mass)) << mass_lo << " " << mass_hi;
  EXPECT_TRUE(covers(fr_lo, fr_hi, c.randomization.friction)) << fr_lo << " " << fr_hi;
  EXPECT_TRUE(covers(ms_lo, ms_hi, c.randomization.motor_strength));
  EXPECT_TRUE(covers(g_lo, g_hi, c.randomization.gains));
  EXPECT_GT(delays[0], 100);
  EXPECT_GT(delays[1], 100);
  // in physics steps (task.randomization.action_delay_unit): the same draw, the other field
  TaskConfig physics;
  physics.randomization.action_delay_unit = DelayUnit::kPhysics;
  auto penv = MakeEnv(o, physics);
  int physics_delays[2] = {0, 0};
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    penv->Reset(DeriveSeed(5, seed));
    ASSERT_EQ(penv->randomization().action_delay_steps, 0);
    ++physics_delays[penv->randomization().action_delay_physics_steps];
  }
  EXPECT_EQ(physics_delays[1], delays[1]);
  EXPECT_GE(v_lo, -1.0);
  EXPECT_LE(v_hi, 2.0);
  EXPECT_LT(v_lo, -0.9);
  EXPECT_GT(v_hi, 1.9);
  // switching a row off pins it
  TaskConfig off;
  off.randomization.mass.enabled = false;
  auto env2 = MakeEnv(o, off);
  env2->Reset(99);
  EXPECT_EQ(env2->randomization().mass_scale, 1.0);
}

TEST(LineRideEnvTest, ObservationNoiseHasThePapersScale) {
  // every row off but the observation noise: the observation minus the true value is noise
  TaskConfig only_noise;
  only_noise.randomization.kicks = false;
  only_noise.randomization.mass.enabled = only_noise.randomization.friction.enabled = false;
  only_noise.randomization.motor_strength.enabled = only_noise.randomization.gains.enabled = false;
  only_noise.randomization.action_delay = false;
  LineRideOptions on;
  auto env = MakeEnv(on, only_noise);
  double sum2 = 0.0;
  int n = 0;
  std::vector<float> obs(kUmvObs.size), priv(PrivilegedObs::kSize);
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    env->Reset(seed);
    env->Observe(obs, priv);
    const auto& sim = static_cast<UmvRobot&>(env->robot()).sim();
    const double d = obs[kUmvObs.joint_vel] - sim.JointVelocity(umv::kUpperBody);
    sum2 += d * d;
    ++n;
    const double g = obs[kUmvObs.gravity] - sim.ReadSensors().gravity_in_base.x();
    ASSERT_LE(std::abs(g), 0.015 + 1e-6);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.1, 0.015);  // N(0, 0.1) rad/s
}

TEST(ThreadPoolTest, AnExceptionInAChunkReachesTheCallerAfterAllChunks) {
  ThreadPool pool(2);
  std::vector<int> done(10, 0);
  auto job = [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      if (i == 7) throw std::runtime_error("chunk failed at 7");
      done[static_cast<std::size_t>(i)] = 1;
    }
  };
  EXPECT_THROW(pool.ParallelFor(10, job), std::runtime_error);
  EXPECT_EQ(done[0] + done[1] + done[2] + done[3] + done[4], 5);  // the other chunk ran
  // the pool is still usable
  std::vector<int> again(10, 0);
  pool.ParallelFor(10, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) again[static_cast<std::size_t>(i)] = 1;
  });
  EXPECT_EQ(std::accumulate(again.begin(), again.end(), 0), 10);
}

TEST(StuntTrackerTest, AFlightStillGoingAtTheEndIsMeasured) {
  const StuntSpec spec = StraightStunt(3, 0.3);
  StuntTracker t(spec);
  t.Start();
  (void)t.Update(Vec3(0.1, 0, 0), Quat::Identity(), false, kDt);
  (void)t.Update(Vec3(0.2, 0, 0.05), Quat::Identity(), true, kDt);
  (void)t.Update(Vec3(0.4, 0, 0.10), Quat::Identity(), true, kDt);
  t.Abort();  // a fall, say, before landing
  EXPECT_NEAR(t.metrics().airborne_length, 0.2, 1e-12);
  EXPECT_NEAR(t.metrics().airborne_time, kDt, 1e-12);
}

TEST(VecEnvTest, BitIdenticalWhateverTheThreadCount) {
  auto make = [](int) -> std::unique_ptr<Env> {
    LineRideOptions o;
    return std::make_unique<LineRideEnv>(std::make_unique<UmvRobot>(umv::UmvParams{}),
                                         ShortStunt(), TaskConfig{}, o);
  };
  constexpr int kEnvs = 6, kSteps = 150;
  auto run = [&](int threads) {
    VecEnv v(kEnvs, make, threads, 1234);
    std::vector<float> actions(kEnvs * 4);
    std::vector<float> trace;
    int dones = 0;
    for (int t = 0; t < kSteps; ++t) {
      for (std::size_t i = 0; i < actions.size(); ++i)
        actions[i] = static_cast<float>(0.5 * std::sin(0.37 * t + 1.3 * static_cast<double>(i)));
      v.Step(actions);
      trace.insert(trace.end(), v.obs().begin(), v.obs().end());
      trace.insert(trace.end(), v.rewards().begin(), v.rewards().end());
      for (auto d : v.dones()) dones += d;
    }
    return std::make_pair(trace, dones);
  };
  const auto one = run(1);
  const auto two = run(2);
  const auto three = run(3);
  ASSERT_EQ(one.first.size(), two.first.size());
  EXPECT_TRUE(one.first == two.first);
  EXPECT_TRUE(one.first == three.first);
  EXPECT_EQ(one.second, two.second);
  EXPECT_GT(one.second, 0);  // random actions fall: auto-reset was exercised
}

// What a checkpoint stores: a VecEnv saved mid-episode and loaded into a fresh one steps on
// bit for bit, randomization, kicks and resets included. (It failed while the fresh one created
// its joint motors at the loaded pose: World::CreateHingeMotor.)
TEST(VecEnvTest, SavedAndLoadedStateStepsOnBitForBit) {
  auto make = [](int) -> std::unique_ptr<Env> {
    return std::make_unique<LineRideEnv>(std::make_unique<UmvRobot>(umv::UmvParams{}),
                                         ShortStunt(), TaskConfig{}, LineRideOptions{});
  };
  constexpr int kEnvs = 64, kSteps = 300;  // (4 envs passed while 1 in 64 failed)
  std::vector<float> actions(kEnvs * 4);
  auto step = [&](VecEnv& v, int t) {
    for (std::size_t i = 0; i < actions.size(); ++i)
      actions[i] = static_cast<float>(0.5 * std::sin(0.37 * t + 1.3 * static_cast<double>(i)));
    v.Step(actions);
  };
  VecEnv live(kEnvs, make, 1, 1234);
  for (int t = 0; t < kSteps; ++t) step(live, t);
  BinaryWriter saved;
  live.SaveState(saved);
  VecEnv loaded(kEnvs, make, 1, 1234);  // as a resumed run builds it
  BinaryReader in(saved.data());
  loaded.LoadState(in);
  EXPECT_TRUE(in.done());
  BinaryWriter again;
  loaded.SaveState(again);
  EXPECT_TRUE(again.data() == saved.data());  // loading then saving changes no byte
  int dones = 0;
  for (int t = kSteps; t < 2 * kSteps; ++t) {
    step(live, t);
    step(loaded, t);
    for (auto d : live.dones()) dones += d;
    ASSERT_EQ(live.finished().size(), loaded.finished().size());
    for (std::size_t k = 0; k < live.finished().size(); ++k) {
      const EpisodeStats &a = live.finished()[k], &b = loaded.finished()[k];
      EXPECT_EQ(a.total_return, b.total_return) << "step " << t;
      EXPECT_TRUE(a.term_sums == b.term_sums) << "step " << t;
      EXPECT_EQ(a.speed_error_sum, b.speed_error_sum) << "step " << t;
      EXPECT_EQ(a.yaw_rate_error_sum, b.yaw_rate_error_sum) << "step " << t;
      EXPECT_EQ(a.length, b.length);
    }
    ASSERT_TRUE(std::vector<float>(live.obs().begin(), live.obs().end()) ==
                std::vector<float>(loaded.obs().begin(), loaded.obs().end()))
        << "step " << t;
    ASSERT_TRUE(std::vector<float>(live.rewards().begin(), live.rewards().end()) ==
                std::vector<float>(loaded.rewards().begin(), loaded.rewards().end()))
        << "step " << t;
  }
  EXPECT_GT(dones, 0);  // resets after the load were exercised
}

// umv eval --task-override: the file's keys over the policy's task, the rest kept; the
// policy's inputs cannot change.
TEST(TaskConfigTest, OverrideSetsItsKeysKeepsTheRestAndRefusesInputChanges) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "umv_override_test";
  std::filesystem::create_directories(dir);
  const std::string floor = (dir / "floor.yaml").string(), heading = (dir / "heading.yaml").string();
  std::ofstream(floor) << "task:\n  randomization:\n    friction: {min: 0.45, max: 0.45}\n"
                          "    action_delay_unit: physics\n";
  std::ofstream(heading) << "task:\n  observations:\n    heading: true\n";
  TaskConfig policy;
  policy.rewards.line = 7.0;
  const TaskConfig t = OverrideTask(policy, floor);
  EXPECT_EQ(t.randomization.friction.min, 0.45);
  EXPECT_EQ(t.randomization.friction.max, 0.45);
  EXPECT_EQ(t.randomization.action_delay_unit, DelayUnit::kPhysics);
  EXPECT_EQ(t.rewards.line, 7.0);  // kept
  try {
    (void)OverrideTask(policy, heading);
    ADD_FAILURE() << "an override changed the observation";
  } catch (const common::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), heading + ": task.method and task.observations set the "
                                               "policy's inputs; leave them out of an override");
  }
  EXPECT_THROW((void)OverrideTask(policy, (dir / "missing.yaml").string()), common::ConfigError);
}

TEST(TaskConfigTest, ShippedFileIsTheDefaultsAndBadInputIsNamed) {
  // the task section of the shipped training configuration is the compiled-in default (the
  // paper's task) with the driving recipe of ours on top (docs/training.md, "Driving commands")
  TaskConfig recipe;
  recipe.episode.trigger_min_speed = 0.5;
  recipe.episode.trigger_max_yaw_rate = 0.3;
  recipe.episode.trigger_speed_tolerance = 0.3;
  recipe.episode.approach_speed = {0.8, 1.5};
  recipe.commands.standing_share = 0.15;
  recipe.rewards.termination = -20.0;
  recipe.rewards.speed_tracking = 10.0;
  recipe.rewards.yaw_rate_tracking = 10.0;
  recipe.episode.switch_s = {3.0, 8.0};
  recipe.actions.command_feedforward = true;
  recipe.randomization.noise_free_share = 0.5;
  recipe.rewards.track_stand_speed_sigma = 0.5;
  recipe.curriculum.demote_below = 0.3;
  recipe.episode.start_at_command = true;
  EXPECT_EQ(FormatTaskConfig(LoadTrainConfig("configs/train.yaml").task), FormatTaskConfig(recipe));
  auto error = [](const std::string& yaml) {
    try {
      ParseTaskConfig(yaml, "c.yaml");
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("task:\n  rewards:\n    lin: 1\n").substr(0, 44),
            "c.yaml: task.rewards.lin: unknown key (known");
  EXPECT_EQ(error("task:\n  episode:\n    switch_s: {min: 6, max: 5}\n"),
            "c.yaml: task.episode.switch_s.min (6) must not exceed task.episode.switch_s.max (5)");
  EXPECT_EQ(error("task:\n  randomization:\n    kicks: maybe\n"),
            "c.yaml: task.randomization.kicks: expected true or false, got \"maybe\"");
  EXPECT_EQ(error("task:\n  randomization:\n    action_delay_unit: ms\n"),
            "c.yaml: task.randomization.action_delay_unit: expected policy or physics, got \"ms\"");
}

}  // namespace
}  // namespace rl

// rl::Curriculum, by hand: windows of 10 stunts, promote at 80%, demote below 30% as far as
// height_min; steps of 0.1 reach exactly 1 (not 0.9999999999999999), where nothing moves it
TEST(CurriculumTest, WindowsPromoteAndDemoteWithinTheirBounds) {
  rl::CurriculumConfig c;
  c.height_start = 0.4;
  c.height_step = 0.1;
  c.window = 10;
  c.promote_at = 0.8;
  c.demote_below = 0.3;
  c.height_min = 0.25;
  rl::Curriculum k(c);
  EXPECT_DOUBLE_EQ(k.level(), 0.4);
  EXPECT_FALSE(k.AddStunts(6, 6));  // the window is not full yet
  EXPECT_FALSE(k.AddStunts(4, 1));  // 7 of 10: neither
  EXPECT_DOUBLE_EQ(k.level(), 0.4);
  EXPECT_TRUE(k.AddStunts(10, 2));  // 2 of 10: one step back
  EXPECT_NEAR(k.level(), 0.3, 1e-12);
  EXPECT_TRUE(k.AddStunts(10, 0));
  EXPECT_EQ(k.level(), 0.25);  // height_min, not 0.2
  EXPECT_FALSE(k.AddStunts(10, 0));  // the floor
  EXPECT_EQ(k.level(), 0.25);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(k.AddStunts(10, 8)) << i;
  EXPECT_EQ(k.level(), 1.0);  // not 0.9999999999999999
  EXPECT_TRUE(k.done());
  EXPECT_FALSE(k.AddStunts(10, 0));
  EXPECT_FALSE(k.AddEvaluation(0.0));
  EXPECT_EQ(k.level(), 1.0);
  EXPECT_EQ(k.window_triggered(), 0);

  // on evaluations: every eval_every iterations, the rate alone decides
  c.eval_episodes = 5;
  c.eval_every = 50;
  rl::Curriculum e(c);
  EXPECT_TRUE(e.evaluates());
  EXPECT_FALSE(e.EvaluationDue(49));
  EXPECT_TRUE(e.EvaluationDue(100));
  EXPECT_FALSE(e.AddEvaluation(0.5));
  EXPECT_TRUE(e.AddEvaluation(0.8));
  EXPECT_NEAR(e.level(), 0.5, 1e-12);
}
