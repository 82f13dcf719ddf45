// The trained policies under policies/ (one folder per stunt: policy.bin and how it was
// made): each loads and still does its stunt and drives. A change to the physics, the task
// or the network code that breaks a shipped policy fails here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rl/evaluation.h"
#include "rl/runner.h"

namespace rl {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> ShippedPolicies() {
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator("policies"))
    if (fs::exists(entry.path() / "policy.bin")) out.push_back(entry.path() / "policy.bin");
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ShippedPoliciesTest, EachDoesItsStuntAndDrives) {
  const auto policies = ShippedPolicies();
  ASSERT_FALSE(policies.empty()) << "no policies/*/policy.bin";
  for (const fs::path& path : policies) {
    SCOPED_TRACE(path.string());
    const Policy policy = LoadPolicy(path.string());
    ASSERT_FALSE(policy.stunt_file.empty());
    // the stunt file the shipped figure was measured on (eval.json's stunt_file: a policy
    // trained on a tighter copy of its stunt is evaluated on the stunt itself), else the
    // one it was trained on
    const auto shipped = nlohmann::json::parse(std::ifstream(path.parent_path() / "eval.json"));
    const StuntSpec stunt = LoadStunt(shipped.value("stunt_file", policy.stunt_file));
    EXPECT_EQ(stunt.name, policy.stunt);
    const TaskConfig task = PolicyTask(policy, path.string());
    // 8 episodes of 3 stunts with randomization on, seeds not used in training: the mean
    // score may fall short of the one measured at shipping (eval.json, 100 episodes) by at
    // most 0.9 of 3, about two standard deviations of an 8-episode mean; a broken policy
    // scores near 0
    EvalConfig c;
    c.episodes = 8;
    c.seed = 7000;
    const EvalResult r = Evaluate(policy, stunt, task, umv::UmvParams{}, c);
    EXPECT_GE(r.mean_score, shipped.at("mean_score").get<double>() - 0.9)
        << r.ToJson(path.string(), stunt);
    EXPECT_GE(r.mean_score, 1.5);
    // hops are real hops: the guideline's top is high, the apex of the successful ones too
    double top = 0.0;
    for (const Waypoint& w : stunt.waypoints) top = std::max(top, w.p.z());
    if (top > 0.1) {
      EXPECT_GT(r.mean_apex_height, 0.2);
    }
    // a drift is a drift: about 90 degrees left with the rear tyre sliding sideways
    if (stunt.name == "DriftTurn") {
      EXPECT_NEAR(r.mean_final_yaw_deg, 90.0, 20.0);
      EXPECT_GT(r.mean_rear_slip_max, 0.3);  // [m/s]; 1 mm, 0.04 m/s on a grippy floor
    }
    // a flip turns over once; a three-point turn ends facing back
    if (stunt.name == "Backflip") {
      EXPECT_NEAR(r.mean_pitch_rotation_deg, 360.0, 45.0);
    }
    if (stunt.name == "ThreePointTurn") {
      EXPECT_NEAR(std::abs(r.mean_final_yaw_deg), 180.0, 30.0);
    }
    // and it drives: at least one of 3 rides the whole 50 s driving test (a broken policy
    // falls in all; the shipped ones fell in none of 10)
    c.episodes = 3;
    const DrivingEvalResult d =
        EvaluateDriving(policy, stunt, task, umv::UmvParams{}, c, DefaultDrivingSequence());
    EXPECT_LE(d.falls, 2) << d.ToJson(path.string());
    EXPECT_LT(d.mean_speed_error, 1.0);  // a regression guard: the shipped ones track 0.65-0.9
    // the mean measured speed of a leg is off its command by at most the mean |error|
    for (const DrivingLegResult& l : d.legs)
      EXPECT_LE(std::abs(l.mean_speed - l.leg.speed), l.speed_error + 1e-12) << l.leg.name;
    // a policy trained with the driving recipe (configs/train.yaml) obeys its commands, a
    // regression guard: each forward leg within 0.1 m/s of the error its driving.json
    // measured (50 tests), the +-1 rad/s turns within 0.4 rad/s (the shipped MiniHops: 0.10
    // and 0.31-0.35 rad/s in 150 tests, LargeHop 0.09-0.11), left and right alike
    if (ParseTrainConfig(policy.config_yaml, path.string()).ppo.symmetry_coef > 0.0) {
      const auto measured =
          nlohmann::json::parse(std::ifstream(path.parent_path() / "driving.json"));
      ASSERT_EQ(measured.at("legs").size(), d.legs.size());
      double left = 0.0, right = 0.0;
      for (std::size_t k = 0; k < d.legs.size(); ++k) {
        const DrivingLegResult& l = d.legs[k];
        if (l.leg.speed > 0.0) {
          EXPECT_LT(l.speed_error, measured["legs"][k].at("speed_error").get<double>() + 0.1)
              << l.leg.name;
        }
        if (std::abs(l.leg.yaw_rate) == 1.0) {
          EXPECT_LT(l.yaw_rate_error, 0.4) << l.leg.name;
        }
        if (l.leg.yaw_rate == 1.0) left = l.mean_yaw_rate;
        if (l.leg.yaw_rate == -1.0) right = l.mean_yaw_rate;
      }
      EXPECT_NEAR(left, -right, 0.2 * std::max(left, -right));
    }
  }
}

}  // namespace
}  // namespace rl
