// engine/: free fall, implicit motor law, torus tyre geometry, snapshots, blow-ups.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/world.h"

namespace engine {
namespace {

constexpr double kG = 9.81;

WorldConfig NoGravity() {
  WorldConfig c;
  c.gravity = Vec3::Zero();
  return c;
}

TEST(EngineTest, FreeFallMatchesGravityWithinOnePercent) {
  World w;
  const BodyId b = w.AddBody("ball", BoxMass(2.0, Vec3(0.1, 0.1, 0.1)), Vec3(0, 0, 100),
                             Quat::Identity());
  const int steps = static_cast<int>(std::lround(1.0 / w.config().dt));
  for (int i = 0; i < steps; ++i) ASSERT_EQ(w.Step(), StepStatus::kOk);
  const double t = w.time();
  EXPECT_NEAR(t, 1.0, 1e-12);
  // velocity: exact for semi-implicit Euler; drop: within 1% of g t^2 / 2
  EXPECT_NEAR(w.linear_velocity(b).z(), -kG * t, 1e-9);
  const double drop = 100.0 - w.position(b).z();
  EXPECT_NEAR(drop, 0.5 * kG * t * t, 0.01 * 0.5 * kG * t * t);
  EXPECT_GT(drop, 0.5 * kG * t * t);  // semi-implicit Euler overshoots by (n+1)/n
}

TEST(EngineTest, SoftHingeMotorIsAnImplicitDamper) {
  // one step of a body on a hinge, motor softness 1/kd: I (w1 - w0) / h = kd (v - w1)
  World w(NoGravity());
  const double inertia = 0.2, kd = 5.0, target = 2.0, h = w.config().dt;
  MassProperties m;
  m.mass = 1.0;
  m.inertia = Vec3(0.1, inertia, 0.1).asDiagonal();
  const BodyId b = w.AddBody("link", m, Vec3(0, 0, 1), Quat::Identity());
  const JointId j = w.AddHinge(b, kWorldBody, Vec3(0, 0, 1), Vec3::UnitY());
  double rate = 0.0;
  for (int i = 0; i < 5; ++i) {
    w.SetHingeMotor(j, target, 1e3, 1.0 / kd);
    ASSERT_EQ(w.Step(), StepStatus::kOk);
    const double expected = (inertia * rate + h * kd * target) / (inertia + h * kd);
    EXPECT_NEAR(w.HingeRate(j), expected, 1e-9) << "step " << i;
    EXPECT_NEAR(w.HingeAxialTorque(j), kd * (target - w.HingeRate(j)), 1e-6);
    rate = w.HingeRate(j);
  }
}

TEST(EngineTest, HingeMotorTorqueNeverExceedsItsLimit) {
  World w(NoGravity());
  const BodyId b = w.AddBody("arm", BoxMass(1.0, Vec3(0.5, 0.05, 0.05)), Vec3(0.25, 0, 1),
                             Quat::Identity());
  const JointId j = w.AddHinge(b, kWorldBody, Vec3(0, 0, 1), Vec3::UnitY());
  for (int i = 0; i < 20; ++i) {
    w.SetHingeMotor(j, 50.0, 0.5, 0.0);
    ASSERT_EQ(w.Step(), StepStatus::kOk);
    EXPECT_NEAR(w.HingeAxialTorque(j), 0.5, 1e-6);
  }
  // positive angle = child rotating about the axis relative to the parent
  EXPECT_GT(w.HingeAngle(j), 0.0);
  EXPECT_GT(w.angular_velocity(b).y(), 0.0);
}

TEST(EngineTest, TorusTyreLowestPointMatchesGeometry) {
  // a wheel leaned by phi about the x axis through its ground contact
  World w(NoGravity());
  const double ring = 0.175, tube = 0.025, R = ring + tube, phi = 0.3;
  const Vec3 centre(0, -R * std::sin(phi), R * std::cos(phi));
  const BodyId b = w.AddBody("wheel", CylinderMass(1.5, R, 0.05, 1), centre,
                             Quat(Eigen::AngleAxisd(phi, Vec3::UnitX())));
  const WheelId wheel = w.AddWheel(b, Vec3::UnitY(), ring, tube, World::kGroundMaterial);
  const WheelGroundState s = w.wheel_ground_state(wheel);
  // ring point straight "down" in the wheel plane: centre + ring (0, sin phi, -cos phi)
  const Vec3 expected = centre + ring * Vec3(0, std::sin(phi), -std::cos(phi)) - tube * Vec3::UnitZ();
  EXPECT_NEAR((s.point - expected).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.clearance, tube * (std::cos(phi) - 1.0), 1e-12);
  EXPECT_TRUE(s.in_contact);
  EXPECT_NEAR((s.rolling_direction - Vec3::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.lateral_direction - Vec3::UnitY()).norm(), 0.0, 1e-12);
}

TEST(EngineTest, WheelRestsOnGroundWithItsWeight) {
  World w;
  const double R = 0.2, tube = 0.025, mass = 1.5;
  const BodyId b = w.AddBody("wheel", CylinderMass(mass, R, 0.05, 1), Vec3(0, 0, R),
                             Quat::Identity());
  const WheelId wheel = w.AddWheel(b, Vec3::UnitY(), R - tube, tube, World::kGroundMaterial);
  // hold it upright: a hinge to the world about x would fight the contact, so use a
  // world-fixed angular motor about x
  const JointId hold = w.AddAngularMotor(b);
  for (int i = 0; i < 400; ++i) {
    w.SetAngularMotor(hold, Vec3::UnitX(), 0.0, 100.0);
    ASSERT_EQ(w.Step(), StepStatus::kOk);
  }
  const WheelGroundState s = w.wheel_ground_state(wheel);
  EXPECT_NEAR(s.normal_force, mass * kG, 1e-3 * mass * kG);
  // static sink of the soft contact: F / k, k = 1e5 N/m (plus the surface layer)
  const double sink = mass * kG / w.contact_material(MaterialId{0}, MaterialId{0}).stiffness;
  EXPECT_NEAR(s.penetration, sink + w.config().contact_surface_layer, 2e-4);
}

TEST(EngineTest, LateralFrictionSetsSlidingDeceleration) {
  // a held-upright wheel pushed sideways slides with deceleration mu_lateral g
  World w;
  const MaterialId tyre = w.AddMaterial("tyre");
  ContactMaterial m;
  m.mu_longitudinal = 1.0;
  m.mu_lateral = 0.3;
  w.SetContactMaterial(tyre, World::kGroundMaterial, m);
  const double R = 0.2, tube = 0.025;
  const BodyId b = w.AddBody("wheel", CylinderMass(2.0, R, 0.05, 1), Vec3(0, 0, R - 0.0015),
                             Quat::Identity());
  w.AddWheel(b, Vec3::UnitY(), R - tube, tube, tyre);
  const JointId hold = w.AddAngularMotor(b);
  w.SetVelocity(b, Vec3(0, 2.0, 0), Vec3::Zero());
  std::vector<double> vy;
  for (int i = 0; i < 100; ++i) {
    w.SetAngularMotor(hold, Vec3::UnitX(), 0.0, 1e4);
    ASSERT_EQ(w.Step(), StepStatus::kOk);
    vy.push_back(w.linear_velocity(b).y());
  }
  const double decel = (vy[20] - vy[80]) / (60 * w.config().dt);
  EXPECT_NEAR(decel, 0.3 * kG, 0.02 * 0.3 * kG);
}

TEST(EngineTest, RestoreReproducesTheFutureBitForBit) {
  auto build = [](World& w) {
    const BodyId a = w.AddBody("a", BoxMass(1, Vec3(0.2, 0.1, 0.1)), Vec3(0, 0, 0.3),
                               Quat(Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized())));
    const BodyId b = w.AddBody("b", BoxMass(2, Vec3(0.1, 0.1, 0.3)), Vec3(0.2, 0, 0.5),
                               Quat::Identity());
    w.AddBox(a, Vec3(0.2, 0.1, 0.1), Vec3::Zero(), Quat::Identity(), World::kGroundMaterial);
    w.AddBox(b, Vec3(0.1, 0.1, 0.3), Vec3::Zero(), Quat::Identity(), World::kGroundMaterial);
    w.AddHinge(b, a, Vec3(0.1, 0, 0.35), Vec3::UnitY());
    w.SetVelocity(a, Vec3(1, 0.5, 0), Vec3(0, 0, 3));
  };
  World w;
  build(w);
  for (int i = 0; i < 50; ++i) ASSERT_EQ(w.Step(), StepStatus::kOk);
  const WorldState mid = w.Snapshot();
  for (int i = 0; i < 500; ++i) ASSERT_EQ(w.Step(), StepStatus::kOk);
  const WorldState first = w.Snapshot();
  w.Restore(mid);
  EXPECT_EQ(w.Snapshot(), mid);
  for (int i = 0; i < 500; ++i) ASSERT_EQ(w.Step(), StepStatus::kOk);
  EXPECT_EQ(w.Snapshot(), first);
  EXPECT_NE(first, mid);
}

TEST(EngineTest, BlowUpsAreDetectedAndCounted) {
  World w;
  const BodyId b = w.AddBody("b", BoxMass(1, Vec3(0.1, 0.1, 0.1)), Vec3(0, 0, 10),
                             Quat::Identity());
  const WorldState good = w.Snapshot();
  w.SetVelocity(b, Vec3(0, 0, 2.0 * w.config().max_linear_speed), Vec3::Zero());
  EXPECT_EQ(w.Step(), StepStatus::kBlowUp);
  EXPECT_EQ(w.health().blow_ups, 1);
  w.Restore(good);
  EXPECT_EQ(w.Step(), StepStatus::kOk);
  EXPECT_EQ(w.health().blow_ups, 1);
  // non-finite input never reaches ODE
  EXPECT_THROW(w.SetVelocity(b, Vec3(NAN, 0, 0), Vec3::Zero()), std::invalid_argument);
  EXPECT_THROW(w.SetPose(b, Vec3::Zero(), Quat(0, 0, 0, 0)), std::invalid_argument);
}

TEST(EngineTest, ContactMaterialsArePerPairAndSymmetric) {
  World w;
  const MaterialId a = w.AddMaterial("a");
  const MaterialId b = w.AddMaterial("b");
  ContactMaterial m;
  m.mu_lateral = 0.25;
  w.SetContactMaterial(a, b, m);
  EXPECT_EQ(w.contact_material(b, a).mu_lateral, 0.25);
  EXPECT_EQ(w.contact_material(a, World::kGroundMaterial).mu_lateral, 1.0);
  m.stiffness = -1.0;
  EXPECT_THROW(w.SetContactMaterial(a, b, m), std::invalid_argument);
}

TEST(EngineTest, AddTorqueChangesTheSpinByTheImpulseOverTheInertiaForOneStep) {
  // a free box spun about a principal axis: I (w1 - w0) = T h, no gyroscopic term
  World w(NoGravity());
  const MassProperties m = BoxMass(3.0, Vec3(0.4, 0.2, 0.1));
  const BodyId b = w.AddBody("box", m, Vec3::Zero(), Quat::Identity());
  const double torque = 1.5, h = w.config().dt;
  w.AddTorque(b, Vec3(0, torque, 0));
  ASSERT_EQ(w.Step(), StepStatus::kOk);
  const double spin = torque * h / m.inertia(1, 1);
  EXPECT_NEAR(w.angular_velocity(b).y(), spin, 1e-12);
  EXPECT_NEAR(w.angular_velocity(b).x(), 0.0, 1e-12);
  ASSERT_EQ(w.Step(), StepStatus::kOk);  // for one step only
  EXPECT_NEAR(w.angular_velocity(b).y(), spin, 1e-12);
  EXPECT_THROW(w.AddTorque(b, Vec3(std::nan(""), 0, 0)), std::exception);
}

TEST(EngineTest, BoxMassIsTheSolidBoxInertia) {
  const MassProperties m = BoxMass(12.0, Vec3(1.0, 2.0, 3.0));
  EXPECT_DOUBLE_EQ(m.inertia(0, 0), 12.0 * (4.0 + 9.0) / 12.0);
  EXPECT_DOUBLE_EQ(m.inertia(1, 1), 12.0 * (1.0 + 9.0) / 12.0);
  EXPECT_DOUBLE_EQ(m.inertia(2, 2), 12.0 * (1.0 + 4.0) / 12.0);
  const MassProperties c = CylinderMass(2.0, 0.5, 1.0, 1);
  EXPECT_DOUBLE_EQ(c.inertia(1, 1), 0.5 * 2.0 * 0.25);
}

}  // namespace
}  // namespace engine
