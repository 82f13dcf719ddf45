// rl/evaluation: the paper's 3-stunts-per-episode scoring, its invariants, determinism
// (same seed, any thread count) and `umv eval` with its JSON.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "rl/evaluation.h"
#include "rl/ppo.h"
#include "rl/runner.h"
#include "rl/tasks/lineride.h"
#include "umv_cli.h"

namespace rl {
namespace {

using umv_test::RunUmv;

namespace fs = std::filesystem;

// an untrained policy: near-zero actions (the nominal pose, a standing rear wheel)
Policy UntrainedPolicy() {
  PpoConfig c;
  Rng rng(5);
  ActorCritic ac(kUmvObs.size, PrivilegedObs::kSize, 4, c, rng);
  Policy p;
  p.actor = ac.actor;
  p.normalizer = ac.actor_normalizer;
  p.log_std = ac.log_std;
  p.stunt = "MiniHop";
  p.stunt_file = "stunts/minihop.yaml";
  return p;
}

TEST(EvaluationTest, InvariantsAndDeterminism) {
  const Policy policy = UntrainedPolicy();
  const StuntSpec stunt = LoadStunt("stunts/minihop.yaml");
  EvalConfig c;
  c.episodes = 12;
  c.threads = 2;
  const EvalResult a = Evaluate(policy, stunt, TaskConfig{}, umv::UmvParams{}, c);
  c.threads = 1;
  const EvalResult b = Evaluate(policy, stunt, TaskConfig{}, umv::UmvParams{}, c);
  EXPECT_EQ(a.ToJson("p", stunt), b.ToJson("p", stunt));  // any thread count, same bits
  EXPECT_EQ(a.episodes, 12);
  EXPECT_EQ(a.score_histogram[0] + a.score_histogram[1] + a.score_histogram[2] +
                a.score_histogram[3],
            12);
  EXPECT_LE(a.successes, a.attempts);
  EXPECT_LE(a.attempts, 3 * 12);
  int failed = 0;
  for (const auto& [reason, n] : a.failures) failed += n;
  EXPECT_EQ(a.successes + failed, a.attempts);  // every triggered stunt has one outcome
  // the failed attempts' measurements: every one that has an end event
  const int unmeasured = a.failures.contains("episode_terminated") ? a.failures.at("episode_terminated") : 0;
  EXPECT_EQ(a.failed_measured, failed - unmeasured);
  ASSERT_GT(a.failed_measured, 0);
  EXPECT_GE(a.failed_mean_apex_height, 0.0);
  EXPECT_LT(a.failed_mean_apex_height, 0.1);  // an untrained policy does not hop
  if (a.attempts > 0) {
    EXPECT_DOUBLE_EQ(a.success_rate, static_cast<double>(a.successes) / a.attempts);
  }
  // an untrained policy does not hop
  EXPECT_LT(a.success_rate, 0.5);
}

// A hand-made policy that stands still when told to stand and, told to ride, rides at 1 m/s
// on full left lock: ELU(v_cmd) through one hidden unit to the fork (1.2, a 0.6 rad target)
// and the rear wheel (0.5, 5 rad/s). The normalizer is the identity (mean 0, variance 1).
Policy FullLockRider() {
  Policy p;
  p.actor = Mlp({kUmvObs.size, 1, 4});
  for (float& w : p.actor.params()) w = 0.0f;
  p.actor.weight(0)(0, kUmvObs.speed_cmd) = 1.0f;
  p.actor.weight(1)(2, 0) = 1.2f;
  p.actor.weight(1)(3, 0) = 0.5f;
  p.normalizer = Normalizer(kUmvObs.size);
  p.normalizer.Set(Eigen::VectorXd::Zero(kUmvObs.size),
                   Eigen::VectorXd::Constant(kUmvObs.size, 1.0 - Normalizer::kEps), 1.0);
  p.log_std = VecF::Zero(4);
  return p;
}

// The driving test's falls, by leg: an episode ends in the leg it fell in, so that leg
// counts it and the legs after it have none of its steps. The full-lock rider stands through
// two 2 s legs (the first push comes after 5 s), then falls riding on full lock in the third.
TEST(EvaluationTest, DrivingTestCountsEachFallInTheLegItHappenedIn) {
  const Policy policy = FullLockRider();
  const StuntSpec stunt = LoadStunt("stunts/minihop.yaml");
  const TaskConfig task;
  const std::vector<DrivingLeg> sequence = {{"stand", 2.0, 0.0, 0.0, {0.5, 0.5}},
                                            {"stand on", 2.0, 0.0, 0.0, {0.5, 0.5}},
                                            {"ride on full lock", 20.0, 1.0, 0.0, {0.5, 0.5}},
                                            {"never reached", 5.0, 1.0, 0.0, {0.5, 0.5}}};
  EvalConfig c;
  c.episodes = 1;
  c.threads = 1;
  for (std::uint64_t seed = 1000; seed < 1005; ++seed) {
    c.seed = seed;
    const DrivingEvalResult r = EvaluateDriving(policy, stunt, task, umv::UmvParams{}, c, sequence);
    ASSERT_EQ(r.legs.size(), sequence.size());
    EXPECT_EQ(r.falls, 1) << seed;
    EXPECT_EQ(r.legs[0].falls + r.legs[1].falls + r.legs[3].falls, 0) << seed;
    EXPECT_EQ(r.legs[2].falls, 1) << seed;
    // the leg before the fall was measured; nothing after it
    EXPECT_GT(r.legs[1].speed_error, 0.0) << seed;
    EXPECT_EQ(r.legs[3].speed_error, 0.0) << seed;
    EXPECT_EQ(r.legs[3].mean_speed, 0.0) << seed;
    // the rear-wheel gain at v_cmd 0, by hand: (ELU(0.5) - ELU(-0.5)) / 1 m/s x 0.5 x 10 rad/s
    // x 0.2 m = 0.5 + 1 - exp(-0.5) on every step, whatever the state
    EXPECT_NEAR(r.legs[1].rear_wheel_gain, 1.5 - std::exp(-0.5), 1e-5) << seed;
  }
}

TEST(EvaluationCliTest, WritesTheJsonAndRefusesBadInput) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const fs::path dir = fs::temp_directory_path() / "umv_eval_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  SavePolicy(UntrainedPolicy(), (dir / "policy.bin").string());
  ASSERT_EQ(RunUmv("eval --policy " + (dir / "policy.bin").string() + " --episodes 6 --json " +
                   (dir / "eval.json").string())
                .code,
            0);
  std::ifstream in(dir / "eval.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["episodes"], 6);
  EXPECT_TRUE(j.contains("attempts"));
  EXPECT_TRUE(j.contains("success_rate"));
  EXPECT_EQ(j["score_histogram"].size(), 4u);
  EXPECT_EQ(j["stunt"], "MiniHop");
  EXPECT_EQ(j["stunt_file"], "stunts/minihop.yaml");  // the policy's own: no --stunt
  EXPECT_EQ(j["level"], 1.0);
  EXPECT_EQ(j["seed"], 1000);
  EXPECT_EQ(j["randomized"], true);
  // --stunt and --seed are what the JSON names
  ASSERT_EQ(RunUmv("eval --policy " + (dir / "policy.bin").string() +
                   " --stunt stunts/minihop_no_ko.yaml --seed 2024 --no-randomization "
                   "--episodes 2 --json " + (dir / "other.json").string())
                .code,
            0);
  const auto other = nlohmann::json::parse(std::ifstream(dir / "other.json"));
  EXPECT_EQ(other["stunt_file"], "stunts/minihop_no_ko.yaml");
  EXPECT_EQ(other["seed"], 2024);
  EXPECT_EQ(other["randomized"], false);
  EXPECT_EQ(RunUmv("eval --policy " + (dir / "missing.bin").string()).code, 2);
  std::ofstream(dir / "bad.bin") << "not a policy";
  EXPECT_EQ(RunUmv("eval --policy " + (dir / "bad.bin").string()).code, 2);
  // --task-override: other conditions for the same policy; its inputs cannot change
  std::ofstream(dir / "floor.yaml") << "task:\n  randomization:\n    friction: {min: 0.45, max: 0.45}\n";
  std::ofstream(dir / "heading.yaml") << "task:\n  observations:\n    heading: true\n";
  const std::string eval = "eval --policy " + (dir / "policy.bin").string() + " --episodes 2";
  EXPECT_EQ(RunUmv(eval + " --task-override " + (dir / "floor.yaml").string()).code, 0);
  EXPECT_EQ(RunUmv(eval + " --task-override " + (dir / "heading.yaml").string()).code, 2);
  // --level: the stunt at a curriculum level, in (0, 1]
  const umv_test::UmvRun level = RunUmv(eval + " --level 0.5");
  EXPECT_EQ(level.code, 0);
  EXPECT_NE(level.out.find("MiniHop at curriculum level 0.5:"), std::string::npos) << level.out;
  ASSERT_EQ(RunUmv(eval + " --level 0.5 --json " + (dir / "level.json").string()).code, 0);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "level.json"))["level"], 0.5);
  const umv_test::UmvRun zero = RunUmv(eval + " --level 0");
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("--level"), std::string::npos) << zero.err;
}

}  // namespace
}  // namespace rl
