// A training run's configuration: the task (rl/config.h), PPO (rl/ppo.h), the WASABI-style
// baseline's critic and the runner, read from a YAML file such as configs/train.yaml.
#pragma once

#include <string>
#include <vector>

#include "common/fields.h"
#include "rl/config.h"
#include "rl/policy.h"
#include "rl/ppo.h"

namespace rl {

struct RunnerConfig {
  int num_envs = 256;         ///< parallel environments
  int iterations = 1500;      ///< total iterations of the run
  int threads = 2;            ///< worker threads (environments and networks)
  int seed = 1;               ///< everything random derives from it
  int checkpoint_every = 50;  ///< iterations between checkpoints
  double time_budget_s = 0.0; ///< stop (with a checkpoint) after this wall time; 0 = none
  bool driving_only = false;  ///< never trigger the stunt (driving-mode training)
  /// The run's first phase: for this many iterations no environment triggers the stunt, so
  /// the policy learns to follow its driving commands before it learns the stunt (ours).
  int driving_iterations = 0;
  /// Share of the environments that never trigger the stunt after that phase either: they
  /// keep the driving commands in every rollout (ours) [-].
  double driving_share = 0.0;
};

/// The WASABI-style baseline's critic and style reward (used when task.method is wasabi).
struct WasabiConfig {
  double style = 3.0;                ///< style reward weight, times the normalized D, per second
  std::vector<int> critic_hidden{128, 128};  ///< Wasserstein critic hidden layers (ELU)
  double learning_rate = 5e-4;       ///< critic Adam step
  double gradient_penalty = 5.0;     ///< weight of mean |dD/dx|^2 on reference samples
  int epochs = 4;                    ///< critic steps per iteration
  int batch = 1024;                  ///< policy transitions per critic step (at most)
};

struct TrainConfig {
  TaskConfig task;
  PpoConfig ppo;
  WasabiConfig wasabi;
  RunnerConfig runner;
};

/// Every field: "task.", "ppo." and "runner." sections.
common::Fields TrainFields(TrainConfig& c);
TrainConfig ParseTrainConfig(const std::string& yaml_text, const std::string& origin);
/// A configuration file; one that says `base: FILE` (relative to its own folder) starts from
/// that file's configuration instead of the defaults, and its keys override the base's.
TrainConfig LoadTrainConfig(const std::string& path);
std::string FormatTrainConfig(const TrainConfig& c);
/// `umv train`'s command-line overrides of a configuration; a value left at its default here
/// keeps the configuration's own.
struct TrainOverrides {
  int envs = 0, iterations = 0, seed = -1, threads = 0, checkpoint_every = 0;
  double time_budget_s = -1.0;
  bool driving_only = false;
  bool baseline = false;  ///< --baseline wasabi: task.method wasabi
  double interval_s = 0.0;  ///< --interval: task.wasabi.interval_s
};
void ApplyOverrides(const TrainOverrides& o, TrainConfig& c);

/// The task a policy was trained on (from its config; the defaults for a policy without
/// one); `path` names the policy file in errors.
TaskConfig PolicyTask(const Policy& policy, const std::string& path);

}  // namespace rl
