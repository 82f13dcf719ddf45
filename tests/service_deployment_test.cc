// The deployment umv serve steps, without DDS: the scheduled push (DeploymentConfig::push_at).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "service/deployment.h"

namespace {

// steps a deployment of the shipped MiniHop until `seconds` of simulated time; returns the
// base's sideways (world y) velocity after each step and how many steps said "pushed"
struct Ride {
  std::vector<double> vy;
  int pushes = 0;
  double pushed_at = -1.0;
};

Ride RideFor(const service::DeploymentConfig& config, double seconds) {
  std::vector<service::StuntPolicy> policies;
  policies.push_back(service::LoadStuntPolicy("policies/minihop/policy.bin"));
  service::Deployment d(std::move(policies), config);
  Ride r;
  linerides::RobotState s;
  while (d.sim_time() < seconds - 1e-9) {
    const service::StepOutput out = d.Step();
    if (out.pushed) {
      ++r.pushes;
      r.pushed_at = d.sim_time();
      EXPECT_EQ(*out.pushed, config.push_speed);
    }
    d.FillState(s);
    r.vy.push_back(s.linear_velocity()[1]);
  }
  return r;
}

TEST(DeploymentTest, TheScheduledPushComesOnceAtItsTimeAndMovesTheBase) {
  service::DeploymentConfig plain;
  service::DeploymentConfig pushed = plain;
  pushed.push_at = 1.0;
  pushed.push_speed = 0.8;
  const Ride a = RideFor(plain, 2.0), b = RideFor(pushed, 2.0);
  EXPECT_EQ(a.pushes, 0);
  ASSERT_EQ(b.pushes, 1);
  // the first step that starts at or after 1 s (0.02 s steps: the one that ends at 1.02 s)
  EXPECT_NEAR(b.pushed_at, 1.02, 1e-9);
  ASSERT_EQ(a.vy.size(), b.vy.size());
  const std::size_t at = 50;  // that step's index
  for (std::size_t k = 0; k < at; ++k) ASSERT_EQ(a.vy[k], b.vy[k]) << k;  // same seed, same ride
  // the base leaves that step moving sideways by about the push (the tyres and the policy
  // change it little in 0.02 s)
  EXPECT_NEAR(b.vy[at] - a.vy[at], 0.8, 0.1);
}

}  // namespace
