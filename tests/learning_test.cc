// Learning on the real UMV task: a CI-sized, driving-mode-only PPO run with a fixed seed
// must improve the deterministic policy's time before a fall and its return. Labelled
// `slow` (about 35 s on 2 cores); CI runs it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "rl/robots/umv_robot.h"
#include "rl/runner.h"
#include "rl/tasks/lineride.h"

namespace rl {
namespace {

struct DrivingScore {
  double seconds_before_fall = 0.0;  // mean over episodes, capped at the horizon
  double mean_return = 0.0;
};

// the policy's mean action in driving mode, domain randomization on, fixed seeds
DrivingScore Evaluate(const Policy& policy, const TrainConfig& config, int episodes) {
  auto stunt = std::make_shared<const StuntSpec>(LoadStunt("stunts/minihop.yaml"));
  LineRideOptions options;
  options.auto_trigger = false;
  LineRideEnv env(std::make_unique<UmvRobot>(umv::UmvParams{}), stunt, config.task, options);
  DrivingScore score;
  std::vector<float> obs(kUmvObs.size), priv(PrivilegedObs::kSize);
  MatF x(kUmvObs.size, 1), a;
  constexpr int kHorizon = 500;  // 10 s
  for (int e = 0; e < episodes; ++e) {
    env.Reset(DeriveSeed(777, static_cast<std::uint64_t>(e)));
    int steps = 0;
    double ret = 0.0;
    for (; steps < kHorizon; ++steps) {
      env.Observe(obs, priv);
      x = Eigen::Map<const MatF>(obs.data(), kUmvObs.size, 1);
      policy.Act(x, a);
      const EnvStep s = env.Step(std::span<const float>(a.data(), 4));
      ret += s.reward;
      if (s.done()) break;
    }
    score.seconds_before_fall += (steps + 1) * 0.02;
    score.mean_return += ret;
  }
  score.seconds_before_fall /= episodes;
  score.mean_return /= episodes;
  return score;
}

TEST(LearningTest, DrivingModeImprovesTimeBeforeAFallAndReturn) {
  const char* seed_env = std::getenv("UMV_LEARNING_SEED");
  const int seed = seed_env != nullptr ? std::atoi(seed_env) : 1;
  // the paper's task (the compiled-in defaults): configs/train.yaml's driving recipe is
  // tuned for 3000 iterations (its std schedule spans them) and is checked by the shipped
  // policies instead
  TrainConfig config;
  config.runner.driving_only = true;
  config.runner.num_envs = 256;
  config.runner.iterations = 150;
  config.runner.seed = seed;
  config.runner.checkpoint_every = 1000;
  const auto dir = std::filesystem::temp_directory_path() / "umv_learning_test";
  std::filesystem::remove_all(dir);
  OnPolicyRunner runner(config, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
  const DrivingScore before = Evaluate(runner.ExportPolicy(), config, 32);
  runner.Learn();
  const DrivingScore after = Evaluate(runner.ExportPolicy(), config, 32);
  RecordProperty("seconds_before_fall_before", std::to_string(before.seconds_before_fall));
  RecordProperty("seconds_before_fall_after", std::to_string(after.seconds_before_fall));
  RecordProperty("return_before", std::to_string(before.mean_return));
  RecordProperty("return_after", std::to_string(after.mean_return));
  std::printf("seed %d: time before a fall %.2f s -> %.2f s, return %.2f -> %.2f\n", seed,
              before.seconds_before_fall, after.seconds_before_fall, before.mean_return,
              after.mean_return);
  // the stated margin: twice as long before a fall and twice the return (seeds 1, 2, 3
  // measured 2.85-3.12 s -> 9.11-9.96 s and 15.9-17.4 -> 59.6-67.1)
  EXPECT_GT(after.seconds_before_fall, 2.0 * before.seconds_before_fall);
  EXPECT_GT(after.mean_return, 2.0 * before.mean_return);
}

}  // namespace
}  // namespace rl
