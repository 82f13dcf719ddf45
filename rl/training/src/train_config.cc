#include "rl/train_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>

namespace rl {
namespace {
namespace fs = std::filesystem;
}  // namespace

common::Fields TrainFields(TrainConfig& c) {
  common::Fields f = TaskFields(c.task, "task.");
  const common::Fields ppo = PpoFields(c.ppo, "ppo.");
  f.insert(f.end(), ppo.begin(), ppo.end());
  auto& w = c.wasabi;
  f.push_back({"wasabi.style", &w.style, 0.0, 1e6, "1/s", "baseline: style reward weight (normalized critic output)"});
  f.push_back({"wasabi.critic_hidden", &w.critic_hidden, 1, 4096, "-", "baseline: Wasserstein critic hidden layers (ELU)"});
  f.push_back({"wasabi.learning_rate", &w.learning_rate, 1e-8, 1.0, "-", "baseline: critic learning rate"});
  f.push_back({"wasabi.gradient_penalty", &w.gradient_penalty, 0.0, 1e6, "-", "baseline: gradient penalty weight on reference samples"});
  f.push_back({"wasabi.epochs", &w.epochs, 1, 1000, "-", "baseline: critic steps per iteration"});
  f.push_back({"wasabi.batch", &w.batch, 1, 1000000, "-", "baseline: policy transitions per critic step, at most"});
  auto& r = c.runner;
  f.push_back({"runner.num_envs", &r.num_envs, 1, 65536, "-", "parallel environments"});
  f.push_back({"runner.iterations", &r.iterations, 1, 10000000, "-", "iterations of the run"});
  f.push_back({"runner.threads", &r.threads, 1, 256, "-", "worker threads"});
  f.push_back({"runner.seed", &r.seed, 0, 2147483647, "-", "random seed of the run"});
  f.push_back({"runner.checkpoint_every", &r.checkpoint_every, 1, 1000000, "-", "iterations between checkpoints"});
  f.push_back({"runner.time_budget_s", &r.time_budget_s, 0.0, 1e7, "s", "stop after this wall time, 0 = none"});
  f.push_back({"runner.driving_only", &r.driving_only, 0, 0, "-", "never trigger the stunt"});
  f.push_back({"runner.driving_iterations", &r.driving_iterations, 0, 100000000, "-",
               "first phase: iterations in which no environment triggers the stunt (ours)"});
  f.push_back({"runner.driving_share", &r.driving_share, 0.0, 1.0, "-",
               "share of the environments that never trigger the stunt (ours)"});
  return f;
}

namespace {

// `yaml_text`'s keys over `c`, then the checks of the whole
TrainConfig ParseTrainConfigOver(TrainConfig c, const std::string& yaml_text,
                                 const std::string& origin) {
  common::ParseFields(yaml_text, TrainFields(c), origin, "configs/train.yaml");
  ValidateTaskConfig(c.task, origin);
  ValidatePpoConfig(c.ppo, origin);
  return c;
}

// LoadTrainConfig's work: `chain` holds the files that lead here, to catch a cycle
TrainConfig LoadTrainConfigFrom(const std::string& path, std::vector<std::string>& chain) {
  const std::string text =
      common::ReadFile(path, "the training configuration", "the default is configs/train.yaml",
                       common::kTextFileLimit);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return ParseTrainConfig(text, path);  // which names the line
  }
  if (!root.IsMap() || !root["base"]) return ParseTrainConfig(text, path);
  const YAML::Node base = root["base"];
  if (!base.IsScalar() || base.Scalar().empty())
    throw common::ConfigError(path + ": base: expected the file name of another training "
                              "configuration, relative to this file's folder");
  const std::string base_path =
      (fs::path(path).parent_path() / base.Scalar()).lexically_normal().string();
  chain.push_back(fs::path(path).lexically_normal().string());
  if (std::find(chain.begin(), chain.end(), base_path) != chain.end())
    throw common::ConfigError(path + ": base: " + base.Scalar() + " leads back to " + base_path +
                              " (a cycle); one of the files must not name a base");
  root.remove("base");
  return ParseTrainConfigOver(LoadTrainConfigFrom(base_path, chain), YAML::Dump(root), path);
}

}  // namespace

TrainConfig ParseTrainConfig(const std::string& yaml_text, const std::string& origin) {
  return ParseTrainConfigOver(TrainConfig{}, yaml_text, origin);
}

TrainConfig LoadTrainConfig(const std::string& path) {
  std::vector<std::string> chain;
  return LoadTrainConfigFrom(path, chain);
}

std::string FormatTrainConfig(const TrainConfig& config) {
  TrainConfig c = config;
  return common::FormatFields(TrainFields(c),
                              "# LineRides-CPU training configuration (umv train). Units in the "
                              "comments; keys left out keep their defaults.\n");
}

void ApplyOverrides(const TrainOverrides& o, TrainConfig& c) {
  RunnerConfig& r = c.runner;
  if (o.envs > 0) r.num_envs = o.envs;
  if (o.iterations > 0) r.iterations = o.iterations;
  if (o.seed >= 0) r.seed = o.seed;
  if (o.threads > 0) r.threads = o.threads;
  if (o.checkpoint_every > 0) r.checkpoint_every = o.checkpoint_every;
  if (o.time_budget_s >= 0) r.time_budget_s = o.time_budget_s;
  if (o.driving_only) r.driving_only = true;
  if (o.baseline) c.task.method = TaskMethod::kWasabi;
  if (o.interval_s > 0.0) c.task.wasabi.interval_s = o.interval_s;
}

TaskConfig PolicyTask(const Policy& policy, const std::string& path) {
  return policy.config_yaml.empty() ? TaskConfig{}
                                    : ParseTrainConfig(policy.config_yaml, path + " (its config)").task;
}
}  // namespace rl
