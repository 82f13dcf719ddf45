// rl/runner: reproducibility of training (same seed, resume after an interruption) and
// checkpoint errors, on the real UMV task with small networks.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "common/fields.h"
#include "rl/evaluation.h"
#include "rl/runner.h"
#include "rl/tasks/lineride.h"
#include "umv_cli.h"

namespace rl {
namespace {

using umv_test::RunUmv;

namespace fs = std::filesystem;

// `c` with a short run: 8 environments, 12 steps each per iteration, no periodic checkpoint
TrainConfig ShortRun(TrainConfig c, int iterations) {
  c.runner.num_envs = 8;
  c.runner.iterations = iterations;
  c.runner.threads = 2;
  c.runner.checkpoint_every = 1000;
  c.ppo.steps_per_env = 12;
  return c;
}

TrainConfig SmallConfig(int seed, int iterations) {
  TrainConfig c = ShortRun(TrainConfig{}, iterations);
  c.runner.seed = seed;
  c.ppo.actor_hidden = {32, 32};
  c.ppo.critic_hidden = {32, 32};
  // stunts early, so stunt mode is in the rollouts too
  c.task.episode.switch_s = {0.2, 0.4};
  // a curriculum that moves, so checkpoints must carry it
  c.task.curriculum.height_start = 0.5;
  c.task.curriculum.height_step = 0.1;
  c.task.curriculum.promote_at = 0.0;
  c.task.curriculum.window = 2;
  return c;
}

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("umv_train_test_" + name);
  fs::remove_all(d);
  return d;
}

std::vector<float> Weights(OnPolicyRunner& r) {
  const auto& m = r.ppo().model();
  std::vector<float> w(m.actor.params().begin(), m.actor.params().end());
  w.insert(w.end(), m.critic.params().begin(), m.critic.params().end());
  w.insert(w.end(), m.log_std.data(), m.log_std.data() + m.log_std.size());
  return w;
}

double MaxHeight(const StuntSpec& s) {
  double z = 0.0;
  for (const Waypoint& w : s.waypoints) z = std::max(z, w.p.z());
  return z;
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::string LoadError(const fs::path& path) {
  try {
    LoadTrainConfig(path.string());
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfigTest, ABaseFileIsLoadedFirstAndOverriddenKeyByKey) {
  const fs::path d = FreshDir("config_base");
  WriteText(d / "a.yaml", "ppo:\n  learning_rate: 0.0002\n  entropy_coef: 0.01\nrunner:\n  num_envs: 128\n");
  WriteText(d / "sub/b.yaml", "base: ../a.yaml\nppo:\n  entropy_coef: 0\n");
  WriteText(d / "sub/c.yaml", "base: b.yaml\nrunner:\n  num_envs: 64\n");
  const TrainConfig b = LoadTrainConfig((d / "sub/b.yaml").string());
  EXPECT_DOUBLE_EQ(b.ppo.learning_rate, 2e-4);  // from a
  EXPECT_DOUBLE_EQ(b.ppo.entropy_coef, 0.0);    // b overrides a
  EXPECT_EQ(b.runner.num_envs, 128);
  EXPECT_DOUBLE_EQ(b.ppo.gamma, TrainConfig{}.ppo.gamma);  // neither says: the default
  const TrainConfig c = LoadTrainConfig((d / "sub/c.yaml").string());  // two levels down
  EXPECT_DOUBLE_EQ(c.ppo.learning_rate, 2e-4);
  EXPECT_DOUBLE_EQ(c.ppo.entropy_coef, 0.0);
  EXPECT_EQ(c.runner.num_envs, 64);
}

TEST(TrainConfigTest, BadBasesAreNamed) {
  const fs::path d = FreshDir("config_bad_base");
  WriteText(d / "x.yaml", "base: y.yaml\n");
  WriteText(d / "y.yaml", "base: x.yaml\nppo:\n  entropy_coef: 0\n");
  WriteText(d / "missing.yaml", "base: nothere.yaml\n");
  WriteText(d / "list.yaml", "base: [a.yaml]\n");
  WriteText(d / "good.yaml", "ppo:\n  entropy_coef: 0\n");
  WriteText(d / "typo.yaml", "base: good.yaml\nppo:\n  entropy: 0\n");
  EXPECT_EQ(LoadError(d / "x.yaml"), (d / "y.yaml").string() + ": base: x.yaml leads back to " +
                                         (d / "x.yaml").string() +
                                         " (a cycle); one of the files must not name a base");
  EXPECT_NE(LoadError(d / "missing.yaml").find((d / "nothere.yaml").string()), std::string::npos)
      << LoadError(d / "missing.yaml");
  EXPECT_EQ(LoadError(d / "list.yaml"),
            (d / "list.yaml").string() +
                ": base: expected the file name of another training configuration, relative to "
                "this file's folder");
  // an error in the file on top names that file, not its base
  EXPECT_EQ(LoadError(d / "typo.yaml").substr(0, (d / "typo.yaml").string().size() + 26),
            (d / "typo.yaml").string() + ": ppo.entropy: unknown key");
}

// every training configuration in configs/ loads (its base chain included)
TEST(TrainConfigTest, EveryShippedTrainingConfigLoads) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator("configs")) {
    const std::string path = entry.path().string();
    if (entry.path().extension() != ".yaml" || path.find("trajopt") != std::string::npos)
      continue;  // the trajectory optimizer's settings are another format
    EXPECT_NO_THROW(LoadTrainConfig(path)) << path;
    ++n;
  }
  EXPECT_GE(n, 2);  // train.yaml and wasabi_baseline.yaml at least
}

// The command in every policies/**/training.json gives exactly the configuration its run was
// trained with (the folder's config.yaml), the way `umv train` builds it: its --config (or
// configs/train.yaml), then --seed, --envs, --baseline and --interval. The run length, the
// threads and the time budget are not compared (runs were stopped by hand, on other machines).
// In a command of several steps the last `umv train --stunt` is the folder's run.
TEST(TrainConfigTest, EveryPolicyCommandGivesItsRunsConfiguration) {
  int n = 0;
  for (const auto& entry : fs::recursive_directory_iterator("policies")) {
    if (entry.path().filename() != "training.json") continue;
    const fs::path folder = entry.path().parent_path();
    std::ifstream in(entry.path());
    const std::string command = nlohmann::json::parse(in).at("command").get<std::string>();
    const std::size_t start = command.rfind("umv train --stunt ");
    ASSERT_NE(start, std::string::npos) << entry.path();
    std::istringstream words(command.substr(start, command.find_first_of(";#(", start) - start));
    std::map<std::string, std::string> flags;
    for (std::string w, value; words >> w;)
      if (w.starts_with("--") && words >> value) flags[w] = value;
    ASSERT_TRUE(flags.contains("--out")) << entry.path() << ": " << command;
    const auto flag = [&](const std::string& key, const std::string& otherwise) {
      return flags.contains(key) ? flags.at(key) : otherwise;
    };
    TrainConfig config = LoadTrainConfig(flag("--config", "configs/train.yaml"));
    TrainOverrides over;
    over.seed = std::stoi(flag("--seed", "-1"));
    over.envs = std::stoi(flag("--envs", "0"));
    over.baseline = flags.contains("--baseline");
    over.interval_s = std::stod(flag("--interval", "0"));
    ApplyOverrides(over, config);
    const TrainConfig shipped = LoadTrainConfig((folder / "config.yaml").string());
    config.runner.iterations = shipped.runner.iterations;
    config.runner.threads = shipped.runner.threads;
    config.runner.time_budget_s = shipped.runner.time_budget_s;
    EXPECT_EQ(FormatTrainConfig(config), FormatTrainConfig(shipped)) << entry.path() << ": " << command;
    ++n;
  }
  EXPECT_GE(n, 17);  // the shipped policies, their stages and the baselines  // every shipped policy, its stages and the baselines
}

TEST(TrainTest, SameSeedSameWeightsOtherSeedDiffers) {
  auto run = [](int seed, int threads, const std::string& name) {
    TrainConfig c = SmallConfig(seed, 2);
    c.runner.threads = threads;
    c.runner.num_envs = 300;  // more than one 256-sample block, so the threads share work
    c.ppo.steps_per_env = 4;
    OnPolicyRunner r(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir(name).string());
    r.Learn();
    return Weights(r);
  };
  const auto a = run(3, 2, "seed_a");
  const auto b = run(3, 2, "seed_b");
  const auto c = run(4, 2, "seed_c");
  const auto one_thread = run(3, 1, "seed_d");
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
  EXPECT_TRUE(a == one_thread);  // fixed blocks: the thread count changes no bit
}

// runner.driving_iterations, runner.driving_share and ppo.final_max_noise_std (ours): no
// stunt in the first phase, none ever in the driving share's environments, and the std bound
// falls linearly over the run: 1.0 - 0.8 k / 4 at the k-th of 4 iterations' updates.
TEST(TrainTest, DrivingPhaseDrivingShareAndTheStdSchedule) {
  TrainConfig c = SmallConfig(8, 4);
  c.runner.driving_iterations = 2;
  c.runner.driving_share = 0.5;
  c.ppo.init_noise_std = 1.0;
  c.ppo.max_noise_std = 1.0;
  c.ppo.final_max_noise_std = 0.2;
  c.ppo.entropy_coef = 0.5;  // pushes the std up against its bound
  OnPolicyRunner r(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("phase").string());
  auto triggered = [&](int env) {
    return static_cast<const LineRideEnv&>(r.envs().env(env)).episode().stunts_triggered;
  };
  for (int k = 0; k < 4; ++k) {
    const IterationLog it = r.RunIteration();
    EXPECT_EQ(it.driving_phase, k < 2);
    if (k < 2) {
      EXPECT_EQ(it.stunts_triggered, 0);
    }
    EXPECT_NEAR(r.ppo().max_noise_std(), 1.0 - 0.8 * k / 4.0, 1e-12);
    EXPECT_LE(r.ppo().model().log_std.array().exp().maxCoeff(), r.ppo().max_noise_std() * (1 + 1e-6));
    for (int e = 0; e < 4; ++e) EXPECT_EQ(triggered(e), 0) << "driving-only env " << e;
  }
  int later = 0;
  for (int e = 4; e < 8; ++e) later += triggered(e);
  EXPECT_GT(later, 0);  // the other half triggers after the phase (stunts every 0.2-0.4 s)
}

// Every line of the log but its timings, and the policy and checkpoint files byte for byte
std::vector<nlohmann::json> LogWithoutTimings(const fs::path& dir) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(dir / "log.jsonl");
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    for (const char* timing : {"collect_s", "update_s", "steps_per_s"}) j.erase(timing);
    lines.push_back(j);
  }
  return lines;
}

TEST(TrainTest, InterruptedAndResumedMatchesUninterruptedBitForBit) {
  // stopped between two checkpoints, so that the resumed run restarts from the one the stop
  // writes; randomization (the defaults) on
  constexpr int kTotal = 30, kStopAt = 13;
  TrainConfig c = SmallConfig(9, kTotal);
  c.runner.checkpoint_every = 7;
  c.runner.num_envs = 64;  // (8 environments passed where 64 did not)
  c.ppo.steps_per_env = 24;
  ASSERT_TRUE(c.task.randomization.kicks && c.task.randomization.friction.enabled);
  // uninterrupted
  const fs::path full_dir = FreshDir("full");
  OnPolicyRunner full(c, "stunts/minihop.yaml", umv::UmvParams{}, full_dir.string());
  full.Learn();
  // interrupted after kStopAt iterations (as Ctrl-C does: the flag is seen after an
  // iteration, a checkpoint is written), then resumed by a new runner
  const fs::path dir = FreshDir("resumed");
  {
    OnPolicyRunner first(c, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
    std::atomic<bool> stop{false};
    first.Learn(&stop, [&](const IterationLog& it) {
      if (it.iteration == kStopAt) stop = true;
    });
    ASSERT_EQ(first.iteration(), kStopAt);
  }
  OnPolicyRunner second(c, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
  second.Resume();
  EXPECT_EQ(second.iteration(), kStopAt);
  second.Learn();
  EXPECT_EQ(second.iteration(), kTotal);
  EXPECT_EQ(second.env_steps(), full.env_steps());
  EXPECT_GT(full.curriculum_level(), 0.5);  // the curriculum moved during the run
  const auto full_log = LogWithoutTimings(full_dir), resumed_log = LogWithoutTimings(dir);
  ASSERT_EQ(full_log.size(), static_cast<std::size_t>(kTotal));
  ASSERT_EQ(resumed_log.size(), full_log.size());
  for (std::size_t i = 0; i < full_log.size(); ++i)
    EXPECT_EQ(resumed_log[i].dump(), full_log[i].dump()) << "iteration " << i + 1;
  for (const char* file : {"policy.bin", "checkpoint.bin"})
    EXPECT_TRUE(common::ReadFile((dir / file).string(), file, "", common::kStateFileLimit) ==
                common::ReadFile((full_dir / file).string(), file, "", common::kStateFileLimit))
        << file;
}

TEST(TrainTest, TheBaselineResumesBitForBitCriticIncluded) {
  constexpr int kTotal = 4, kStopAt = 2;
  TrainConfig c = SmallConfig(6, kTotal);
  c.task.method = TaskMethod::kWasabi;
  c.task.wasabi.interval_s = 0.08;
  c.wasabi.critic_hidden = {16, 16};
  c.task.episode.initial_speed = {1.0, 1.5};
  OnPolicyRunner full(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("wasabi_full").string());
  ASSERT_NE(full.critic(), nullptr);
  double style_seen = 0.0;
  full.Learn(nullptr, [&](const IterationLog& it) { style_seen += std::abs(it.style_reward); });
  EXPECT_GT(style_seen, 0.0);  // stunt-mode steps got a style reward
  const fs::path dir = FreshDir("wasabi_resumed");
  {
    OnPolicyRunner first(c, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
    std::atomic<bool> stop{false};
    first.Learn(&stop, [&](const IterationLog& it) {
      if (it.iteration == kStopAt) stop = true;
    });
  }
  OnPolicyRunner second(c, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
  second.Resume();
  second.Learn();
  EXPECT_TRUE(Weights(second) == Weights(full));
  const auto critic_params = [](const OnPolicyRunner& r) {
    return std::vector<float>(r.critic()->mlp().params().begin(), r.critic()->mlp().params().end());
  };
  EXPECT_TRUE(critic_params(second) == critic_params(full));
  // a LineRides run cannot resume a baseline checkpoint
  TrainConfig lineride = SmallConfig(6, kTotal);
  OnPolicyRunner other(lineride, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("wasabi_other").string());
  try {
    other.LoadCheckpoint((dir / "checkpoint.bin").string());
    ADD_FAILURE() << "a baseline checkpoint loaded into a LineRides run";
  } catch (const common::ConfigError& e) {
    // (the baseline's actor has a 26th input, so the sizes differ first)
    EXPECT_NE(std::string(e.what()).find("does not fit this configuration"), std::string::npos)
        << e.what();
  }
}

TEST(TrainTest, CurriculumPromotesAfterEachFullWindow) {
  TrainConfig c = SmallConfig(5, 6);
  c.task.curriculum.height_start = 0.4;
  c.task.curriculum.height_step = 0.25;
  c.task.curriculum.promote_at = 0.0;  // every full window promotes
  c.task.curriculum.window = 1;
  // expected: +0.25 after each iteration that ended an episode with a triggered stunt
  const fs::path dir = FreshDir("curriculum");
  OnPolicyRunner r(c, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
  EXPECT_DOUBLE_EQ(r.curriculum_level(), 0.4);
  double expected = 0.4;
  int promotions = 0;
  r.Learn(nullptr, [&](const IterationLog& it) {
    if (it.stunts_triggered > 0 && expected < 1.0) {
      expected = std::min(1.0, expected + 0.25);
      ++promotions;
    }
    EXPECT_DOUBLE_EQ(it.curriculum_level, expected) << it.iteration;
  });
  EXPECT_GE(promotions, 1);  // the test must see the curriculum move
  EXPECT_DOUBLE_EQ(r.curriculum_level(), expected);
  // the environments track a level of the curriculum, a promoted one from their next trigger
  double highest = 0.0;
  for (int i = 0; i < r.envs().num_envs(); ++i) {
    const auto& env = dynamic_cast<const LineRideEnv&>(r.envs().env(i));
    const double ratio = MaxHeight(env.active_stunt()) / MaxHeight(env.stunt());
    bool a_level = false;
    for (double level : {0.4, 0.65, 0.9, 1.0}) a_level = a_level || std::abs(ratio - level) < 1e-9;
    EXPECT_TRUE(a_level) << ratio;
    highest = std::max(highest, ratio);
  }
  EXPECT_GT(highest, 0.4 + 1e-9);

  // steps that do not add up to 1 in floating point still end exactly at the stunt file
  c.task.curriculum.height_step = 0.1;
  c.runner.iterations = 40;
  OnPolicyRunner tenths(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("curriculum_tenths").string());
  int changes = 0;
  double last = 0.4;
  tenths.Learn(nullptr, [&](const IterationLog& it) {
    if (it.curriculum_level != last) ++changes;
    last = it.curriculum_level;
  });
  EXPECT_EQ(tenths.curriculum_level(), 1.0);
  EXPECT_EQ(changes, 6);  // 0.5 ... 0.9, then 1.0 (not 0.9999999999999999 and once more)

  // a window that misses promote_at does not promote, and starts afresh
  c.task.curriculum.promote_at = 1.0;
  c.runner.iterations = 3;
  OnPolicyRunner strict(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("curriculum_strict").string());
  strict.Learn(nullptr, [&](const IterationLog& it) {
    if (it.stunts_triggered > it.stunts_succeeded) {
      EXPECT_DOUBLE_EQ(it.curriculum_level, 0.4);
    }
  });
}

// curriculum.demote_below: a window that failed too often steps the level back by height_step,
// never below height_start, or with curriculum.height_min never below that; one that promotes
// does not demote
TEST(TrainTest, CurriculumStepsBackAfterAWindowThatFailedAndStopsAtItsFloor) {
  TrainConfig c = SmallConfig(5, 40);
  c.task.curriculum.height_start = 0.4;
  c.task.curriculum.height_step = 0.25;
  c.task.curriculum.promote_at = 0.0;
  c.task.curriculum.window = 1;
  const fs::path dir = FreshDir("curriculum_demote");
  {  // up to 0.9 first
    OnPolicyRunner up(c, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
    std::atomic<bool> stop{false};
    up.Learn(&stop, [&](const IterationLog& it) { stop = it.curriculum_level > 0.8; });
    ASSERT_DOUBLE_EQ(up.curriculum_level(), 0.9);
  }
  // then a curriculum that promotes only a window without a failure, and demotes any other
  c.task.curriculum.promote_at = 1.0;
  c.task.curriculum.demote_below = 1.0;
  c.task.curriculum.height_min = 0.15;  // one step below the start
  OnPolicyRunner r(c, "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
  r.Resume();
  double expected = 0.9;
  int demotions = 0;
  r.Learn(nullptr, [&](const IterationLog& it) {
    if (it.stunts_triggered > 0 && expected < 1.0) {
      if (it.stunts_succeeded == it.stunts_triggered) {
        expected = std::min(1.0, expected + 0.25);
      } else if (expected > 0.15) {
        expected = std::max(0.15, expected - 0.25);
        ++demotions;
      }
    }
    EXPECT_NEAR(it.curriculum_level, expected, 1e-12) << it.iteration;
  });
  EXPECT_GE(demotions, 3);  // the test must see the level step back past its start to the floor
  EXPECT_NEAR(r.curriculum_level(), expected, 1e-12);
}

// curriculum.eval_episodes: the runner promotes on an evaluation of the mean action every
// eval_every iterations, and that evaluation is exactly umv eval's (Evaluate) on the policy
// of that iteration, at the level it stood at, on the run's own evaluation seeds.
TEST(TrainTest, CurriculumPromotesOnAnEvaluationOfTheMeanAction) {
  // LargeHop's first stage (from MiniHop) finishes enough of its hops at level 0.975 for an
  // evaluation to promote it
  const std::string source = "policies/largehop/stage1";
  TrainConfig c = ShortRun(LoadTrainConfig(source + "/config.yaml"), 4);
  c.task.curriculum.height_start = 0.975;
  c.task.curriculum.height_step = 0.0125;
  c.task.curriculum.promote_at = 0.2;
  c.task.curriculum.window = 1;  // would promote after every stunt; the evaluation decides
  c.task.curriculum.eval_episodes = 4;
  c.task.curriculum.eval_every = 2;
  OnPolicyRunner r(c, "stunts/largehop.yaml", umv::UmvParams{}, FreshDir("curriculum_eval").string());
  r.InitFrom(source + "/checkpoint.bin");
  const StuntSpec stunt = LoadStunt("stunts/largehop.yaml");
  double level = 0.975;
  int evaluations = 0;
  r.Learn(nullptr, [&](const IterationLog& it) {
    ASSERT_EQ(it.curriculum_eval.has_value(), it.iteration % 2 == 0) << it.iteration;
    if (!it.curriculum_eval) {
      EXPECT_DOUBLE_EQ(it.curriculum_level, level) << it.iteration;
      return;
    }
    ++evaluations;
    EvalConfig e;
    e.episodes = 4;
    e.seed = DeriveSeed(static_cast<std::uint64_t>(c.runner.seed), 0xEC,
                        static_cast<std::uint64_t>(it.iteration));
    e.threads = 1;  // the result does not depend on the thread count
    e.level = level;
    const EvalResult expected = Evaluate(r.ExportPolicy(), stunt, c.task, umv::UmvParams{}, e);
    EXPECT_EQ(*it.curriculum_eval, expected.success_rate) << it.iteration;
    EXPECT_GT(expected.attempts, 0);
    if (*it.curriculum_eval >= 0.2) level = std::min(1.0, level + 0.0125);
    EXPECT_DOUBLE_EQ(it.curriculum_level, level) << it.iteration;
  });
  EXPECT_EQ(evaluations, 2);
  EXPECT_GT(level, 0.975);  // the test must see a promotion

  // the JSON log carries the evaluations' rates, and only on their iterations
  std::ifstream log(fs::path(r.dir()) / "log.jsonl");
  int lines = 0, rated = 0;
  for (std::string line; std::getline(log, line); ++lines)
    rated += line.find("\"curriculum_eval_success\"") != std::string::npos;
  EXPECT_EQ(lines, 4);
  EXPECT_EQ(rated, 2);
}

// Equal state gives equal checkpoint bytes: two runs of the same seed write the same file
// (structs with padding are written field by field)
TEST(TrainTest, SameSeedRunsWriteByteIdenticalCheckpoints) {
  std::string bytes[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path dir = FreshDir("same_bytes_" + std::to_string(k));
    OnPolicyRunner r(SmallConfig(2, 3), "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
    r.Learn();
    std::ifstream in(dir / "checkpoint.bin", std::ios::binary);
    bytes[k].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes[0].size(), 1000u);
  EXPECT_TRUE(bytes[0] == bytes[1]);
}

TEST(TrainTest, BadCheckpointsAreNamed) {
  const fs::path dir = FreshDir("bad_checkpoint");
  OnPolicyRunner r(SmallConfig(1, 1), "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
  r.Learn();
  const std::string path = (dir / "checkpoint.bin").string();
  std::string data;
  {
    std::ifstream in(path, std::ios::binary);
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto error_of = [&](const std::string& bytes) {
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out << bytes;
    }
    try {
      r.LoadCheckpoint(path);
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of(data.substr(0, data.size() / 2)),
            path + ": truncated: the checkpoint ends early");
  std::string flipped = data;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_EQ(error_of(flipped), path + ": corrupted: the checksum does not match");
  EXPECT_EQ(error_of("not a checkpoint at all"), path + ": not a checkpoint of umv train");
  EXPECT_EQ(error_of(data + "x"), path + ": corrupted: 1 byte(s) after the checksum");
  // the header is under the checksum: an older version number does not let it through
  std::string older = data;
  older[8] = 10;  // the version's low byte, after the 8-byte magic
  EXPECT_EQ(error_of(older), path + ": corrupted: the checksum does not match");
  std::string huge_length = data;
  huge_length[12 + 7] = 0x7f;  // the payload length's high byte: far beyond the file
  EXPECT_EQ(error_of(huge_length), path + ": truncated: the checkpoint ends early");
  // a different network size does not fit
  TrainConfig other = SmallConfig(1, 1);
  other.ppo.actor_hidden = {16};
  OnPolicyRunner o(other, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("other").string());
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << data;
  }
  try {
    o.LoadCheckpoint(path);
    ADD_FAILURE() << "a checkpoint of another network size loaded";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit this configuration"), std::string::npos)
        << e.what();
  }
}

TEST(TrainTest, InitFromTakesTheNetworksAndStartsTheRestAfresh) {
  // a driving-only source run: x_stunt never varies there
  TrainConfig src = SmallConfig(4, 2);
  src.runner.driving_only = true;
  const fs::path src_dir = FreshDir("init_source");
  OnPolicyRunner source(src, "stunts/minihop.yaml", umv::UmvParams{}, src_dir.string());
  source.Learn();
  const auto& sm = source.ppo().model();
  ASSERT_LT(sm.actor_normalizer.var()(kUmvObs.stunt_pos), 1e-12);

  TrainConfig c = SmallConfig(7, 3);
  c.ppo.learning_rate = 3e-4;
  OnPolicyRunner r(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("init_target").string());
  r.InitFrom((src_dir / "checkpoint.bin").string());
  EXPECT_TRUE(Weights(r) == Weights(source));
  const auto& m = r.ppo().model();
  EXPECT_EQ(r.iteration(), 0);
  EXPECT_EQ(r.env_steps(), 0);
  EXPECT_EQ(r.ppo().learning_rate(), 3e-4);          // the new run's, not the adapted one
  EXPECT_EQ(r.ppo().actor_optimizer().steps(), 0);    // a fresh optimizer
  EXPECT_DOUBLE_EQ(r.curriculum_level(), 0.5);        // the new run's curriculum start
  // normalizers carried over; the never-varied x_stunt entries start at unit variance
  EXPECT_EQ(m.actor_normalizer.count(), sm.actor_normalizer.count());
  EXPECT_EQ(m.actor_normalizer.mean()(kUmvObs.joint_pos), sm.actor_normalizer.mean()(kUmvObs.joint_pos));
  EXPECT_EQ(m.actor_normalizer.var()(kUmvObs.joint_vel), sm.actor_normalizer.var()(kUmvObs.joint_vel));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m.actor_normalizer.var()(kUmvObs.stunt_pos + i), 1.0);
  r.Learn();
  EXPECT_EQ(r.iteration(), 3);

  // another network size is refused, naming the checkpoint
  TrainConfig other = SmallConfig(1, 1);
  other.ppo.actor_hidden = {16};
  OnPolicyRunner o(other, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("init_other").string());
  try {
    o.InitFrom((src_dir / "checkpoint.bin").string());
    ADD_FAILURE() << "networks of another size were taken";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit this configuration"), std::string::npos)
        << e.what();
  }
}

// A run that observes the heading starts from one that did not: the two heading inputs get
// zero weights and unit variance, so the actor and the critic compute what the source's did
// whatever the heading, and training then gives them weight.
TEST(TrainTest, InitFromARunWithoutTheHeadingKeepsItsNetworksFunction) {
  const fs::path src_dir = FreshDir("heading_source");
  OnPolicyRunner source(SmallConfig(4, 2), "stunts/minihop.yaml", umv::UmvParams{}, src_dir.string());
  source.Learn();
  TrainConfig c = SmallConfig(7, 3);
  c.task.observations.heading = true;
  OnPolicyRunner r(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("heading_target").string());
  r.InitFrom((src_dir / "checkpoint.bin").string());
  const ActorCritic& sm = source.ppo().model();
  const ActorCritic& m = r.ppo().model();
  ASSERT_EQ(sm.num_obs(), 25);
  ASSERT_EQ(m.num_obs(), 27);
  ASSERT_EQ(m.num_critic_obs(), 27 + PrivilegedObs::kSize);
  EXPECT_EQ(m.actor_normalizer.mean()(kUmvObs.With(true, false).heading), 0.0);
  EXPECT_EQ(m.actor_normalizer.var()(kUmvObs.With(true, false).heading + 1), 1.0);
  EXPECT_EQ(m.actor_normalizer.mean()(kUmvObs.stunt_pos), sm.actor_normalizer.mean()(kUmvObs.stunt_pos));
  EXPECT_EQ(m.critic_normalizer.var()(kUmvObs.With(true, false).heading + 2), sm.critic_normalizer.var()(kUmvObs.With(true, false).heading));
  EXPECT_EQ(m.actor_normalizer.count(), sm.actor_normalizer.count());

  // raw inputs around the statistics; an input the source never varied stays at its mean
  // (--init-from gives it unit variance)
  Rng rng(3);
  const auto outputs = [](const Mlp& net, const Normalizer& n, MatF x) {
    n.Apply(x);
    MatF y;
    net.Forward(x, y);
    return y;
  };
  const auto check = [&](const Mlp& wide, const Normalizer& wn, const Mlp& narrow,
                         const Normalizer& nn, int size) {
    MatF without(size - 2, 6);
    for (int i = 0; i < size - 2; ++i)
      for (int j = 0; j < 6; ++j)
        without(i, j) = static_cast<float>(nn.var()(i) < 1e-12 ? nn.mean()(i) : rng.Normal(1.0));
    MatF x(size, 6);
    x << without.topRows(kUmvObs.With(true, false).heading), MatF::Constant(2, 6, -0.3f),
        without.bottomRows(size - kUmvObs.With(true, false).heading - 2);
    const MatF y = outputs(narrow, nn, without);
    EXPECT_LT((outputs(wide, wn, x) - y).cwiseAbs().maxCoeff(), 1e-5f);
    x.middleRows(kUmvObs.With(true, false).heading, 2).setConstant(0.7f);
    EXPECT_LT((outputs(wide, wn, x) - y).cwiseAbs().maxCoeff(), 1e-5f);
  };
  check(m.actor, m.actor_normalizer, sm.actor, sm.actor_normalizer, 27);
  check(m.critic, m.critic_normalizer, sm.critic, sm.critic_normalizer, 27 + PrivilegedObs::kSize);

  // training reaches the new inputs
  r.Learn();
  EXPECT_GT(r.ppo().model().actor.weight(0).middleCols(kUmvObs.With(true, false).heading, 2).norm(), 0.0f);
  // resuming (not --init-from) a run of the other observation is refused
  OnPolicyRunner o(c, "stunts/minihop.yaml", umv::UmvParams{}, FreshDir("heading_resume").string());
  try {
    o.LoadCheckpoint((src_dir / "checkpoint.bin").string());
    ADD_FAILURE() << "a run without the heading resumed into one with it";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit this configuration"), std::string::npos)
        << e.what();
  }
}

// The shipped LargeHop stage-1 checkpoint is format version 2 (before the baseline's critic
// and the slip and pitch-rotation metrics): its networks start a new run, but resuming it is
// refused with both versions named.
TEST(TrainTest, OlderCheckpointInitsANewRunButDoesNotResume) {
  const std::string old = "policies/largehop/stage1/checkpoint.bin";
  TrainConfig c = SmallConfig(1, 1);
  c.ppo.actor_hidden = {64, 64};
  c.ppo.critic_hidden = {64, 64};
  OnPolicyRunner r(c, "stunts/largehop.yaml", umv::UmvParams{}, FreshDir("init_v2").string());
  r.InitFrom(old);
  EXPECT_GT(r.ppo().model().actor_normalizer.count(), 1e6);  // 67.6M steps of statistics
  try {
    r.LoadCheckpoint(old);
    ADD_FAILURE() << "a version-2 checkpoint resumed";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint format version 2, this build reads version 13"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("umv train --init-from"), std::string::npos) << e.what();
  }
}

TEST(TrainTest, NonFiniteWeightsStopTrainingWithoutAPoisonedCheckpoint) {
  const fs::path dir = FreshDir("nan");
  OnPolicyRunner r(SmallConfig(2, 3), "stunts/minihop.yaml", umv::UmvParams{}, dir.string());
  std::atomic<bool> stop{false};
  r.Learn(&stop, [&](const IterationLog&) { stop = true; });  // one iteration, checkpointed
  const auto read = [&] {
    std::ifstream in(dir / "checkpoint.bin", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const std::string good = read();
  r.ppo().model().actor.params()[0] = std::numeric_limits<float>::quiet_NaN();
  stop = false;
  try {
    r.Learn();
    ADD_FAILURE() << "training went on with a NaN weight";
  } catch (const NonFiniteError& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(), good);  // the last good checkpoint is untouched
  EXPECT_EQ(r.iteration(), 1);
}

TEST(TrainCliTest, SigtermCheckpointsAndResumeContinues) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const fs::path dir = FreshDir("cli");
  // a long run stopped by SIGTERM after 3 s: a clean exit with a checkpoint
  const int code = RunUmv("train --stunt stunts/minihop.yaml --out " + dir.string() +
                          " --envs 16 --iterations 100000 --seed 5 & pid=$!; sleep 3; "
                          "kill -TERM $pid; wait $pid").code;
  EXPECT_EQ(code, 0);
  ASSERT_TRUE(fs::exists(dir / "checkpoint.bin"));
  ASSERT_TRUE(fs::exists(dir / "policy.bin"));
  std::ifstream log(dir / "log.jsonl");
  int lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  ASSERT_GT(lines, 0);
  // resume to two more iterations; a new run into the same folder is refused
  EXPECT_EQ(RunUmv("train --resume " + dir.string() + " --iterations " +
                   std::to_string(lines + 2))
                .code,
            0);
  std::ifstream log2(dir / "log.jsonl");
  int lines2 = 0;
  for (std::string line; std::getline(log2, line);) ++lines2;
  EXPECT_EQ(lines2, lines + 2);
  EXPECT_EQ(RunUmv("train --stunt stunts/minihop.yaml --out " + dir.string()).code, 2);
  EXPECT_EQ(RunUmv("train --stunt stunts/minihop.yaml").code, 2);  // --out missing
}

// A run stopped before its first checkpoint (SIGKILL: no checkpoint on the way out) has
// nothing to resume: --resume says how to start it again, and --out into it starts afresh
// More environments than the memory left: refused with the figures and the fix before any
// allocation or file (ODE crashed when its allocator failed), and the suggested count runs.
TEST(TrainCliTest, EnvironmentsThatDoNotFitAreRefusedWithTheFigure) {
  const fs::path dir = FreshDir("too_many_envs");
  const std::string limit = "ulimit -v 1000000; ";  // 1 GB of address space
  const auto r = umv_test::RunUmv("train --stunt stunts/minihop.yaml --out " + dir.string() +
                                      " --envs 16384 --iterations 1 --threads 1",
                                  limit);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("runner.num_envs 16384 needs about 3136 MB"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("RLIMIT_AS"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir));
  const auto fit = r.err.find("about ", r.err.find("--envs"));
  ASSERT_NE(fit, std::string::npos) << r.err;
  const int suggested = std::stoi(r.err.substr(fit + 6));
  EXPECT_GT(suggested, 1000);
  EXPECT_LT(suggested, 16384);
  const auto ok = umv_test::RunUmv("train --stunt stunts/minihop.yaml --out " + dir.string() +
                                       " --envs " + std::to_string(suggested) +
                                       " --iterations 1 --threads 1",
                                   limit);
  EXPECT_EQ(ok.code, 0) << ok.err;
  fs::remove_all(dir);
}

// Outputs that cannot be written are refused before the work, with the path and the fix
// (a raw "filesystem error" came after it, or an evaluation's JSON was lost after the run).
TEST(TrainCliTest, UnwritableOutputsAreRefusedBeforeTheWork) {
  const fs::path ro = FreshDir("read_only");
  fs::create_directories(ro);
  const std::string policy = " --policy policies/minihop/policy.bin --episodes 1";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"train --stunt stunts/minihop.yaml --iterations 1 --envs 8 --out /proc/umv_test_run",
       "umv train --out /proc/umv_test_run: cannot write in /proc"},
      {"eval" + policy + " --json /proc/umv_test.json",
       "umv eval --json /proc/umv_test.json: cannot write in /proc"},
      {"eval" + policy + " --json " + (ro / "no_such_folder" / "e.json").string(),
       "does not exist); create it or choose another path"},
      {"eval" + policy + " --record /proc/umv_test.jsonl", "umv eval --record /proc/umv_test.jsonl"},
      {"report --stunt stunts/minihop.yaml --policies policies/minihop/policy.bin --out "
       "/proc/umv_test_report",
       "umv report --out /proc/umv_test_report: cannot write in /proc"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = umv_test::RunUmv(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(r.out.find("episodes"), std::string::npos) << "the work ran: " << r.out;
  }
  EXPECT_TRUE(fs::is_empty(ro));  // no probe file left behind
  fs::remove_all(ro);
}

TEST(TrainCliTest, ARunWithoutACheckpointIsStartedAgainNotStuck) {
  if (std::getenv("UMV_BINARY") == nullptr) GTEST_SKIP() << "run through ctest";
  const fs::path dir = FreshDir("no_checkpoint");
  (void)RunUmv("train --stunt stunts/minihop.yaml --out " + dir.string() +
               " --envs 16 --iterations 100000 --checkpoint-every 100000 --seed 5 & pid=$!; "
               "sleep 3; kill -KILL $pid; wait $pid");
  ASSERT_TRUE(fs::exists(dir / "run.json"));
  ASSERT_FALSE(fs::exists(dir / "checkpoint.bin"));
  const auto resumed = RunUmv("train --resume " + dir.string());
  EXPECT_EQ(resumed.code, 2);
  EXPECT_NE(resumed.err.find("no checkpoint yet"), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find("--config " + dir.string() + "/config.yaml --out " + dir.string()),
            std::string::npos)
      << resumed.err;
  EXPECT_EQ(RunUmv("train --stunt stunts/minihop.yaml --config " + dir.string() +
                   "/config.yaml --out " + dir.string() + " --iterations 2")
                .code,
            0);
  std::ifstream log(dir / "log.jsonl");
  int lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  EXPECT_EQ(lines, 2);  // the new run's log alone
  EXPECT_TRUE(fs::exists(dir / "checkpoint.bin"));
}

}  // namespace
}  // namespace rl
