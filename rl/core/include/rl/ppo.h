// PPO (rsl_rl's split): an asymmetric actor-critic with a diagonal Gaussian policy,
// rollout storage with GAE and time-out bootstrapping, and the clipped-surrogate update
// with a clipped value loss, entropy bonus, gradient-norm clipping and the adaptive
// learning rate from the KL. Defaults: IsaacLab's rsl_rl locomotion settings (docs/training.md).
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/fields.h"
#include "rl/env.h"
#include "rl/nn.h"
#include "rl/rollout.h"
#include "rl/random.h"
#include "rl/thread_pool.h"

namespace rl {

/// How the learning rate changes between mini-batches.
enum class LrSchedule {
  kAdaptive,  ///< from the KL: / factor above 2 desired_kl, * factor below desired_kl / 2
  kFixed,     ///< always learning_rate
};

struct PpoConfig {
  std::vector<int> actor_hidden{64, 64};     ///< hidden layer sizes (ELU)
  std::vector<int> critic_hidden{64, 64};
  double init_noise_std = 1.0;       ///< initial action standard deviation [-]
  /// Upper bound of the action std, applied after every update [-]. Without it an entropy
  /// bonus on a task that pays nothing yet drives the std up without limit: clipped actions
  /// turn bang-bang random, and the mean action (what umv eval runs) learns nothing.
  double max_noise_std = 1.5;
  /// With a value > 0, the upper bound falls linearly from max_noise_std at the first
  /// iteration to this at the run's last (ours): exploration for the stunt early, fine
  /// control for driving late; 0 = a constant bound [-].
  double final_max_noise_std = 0.0;
  /// Lower bound of the action std, applied after every update [-]; 0 = none. A fine-tune
  /// (umv train --init-from) of a policy whose std has collapsed explores again from it.
  double min_noise_std = 0.0;
  int steps_per_env = 24;            ///< rollout length per iteration
  int epochs = 5;
  int mini_batches = 4;
  double clip = 0.2;                 ///< surrogate and value clipping [-]
  double gamma = 0.99;
  double lambda = 0.95;              ///< GAE
  double value_coef = 1.0;
  double entropy_coef = 0.005;
  double learning_rate = 1e-3;
  LrSchedule schedule = LrSchedule::kAdaptive;  ///< YAML: adaptive or fixed
  double desired_kl = 0.01;
  double lr_factor = 1.5;            ///< the adaptive rule's step
  double lr_min = 1e-5;
  double lr_max = 1e-2;
  double max_grad_norm = 1.0;
  bool clipped_value_loss = true;
  bool normalize_advantages = true;
  /// With normalize_advantages, normalize the samples of each mode apart (ours; Ppo::SetModeEntry
  /// says which observation entry is the mode): the stunt's sparse, large rewards then no
  /// longer shrink the driving samples' share of the gradient.
  bool advantages_by_mode = false;
  bool normalize_observations = true;
  /// Weight of the symmetry loss (ours): mean |mu(mirror(s)) - mirror(mu(s))|^2 over the
  /// samples where the task is symmetric (SetSymmetry); 0 = off [-].
  double symmetry_coef = 0.0;
};

/// Every field under `prefix` (the config files keep these under "ppo.").
common::Fields PpoFields(PpoConfig& c, const std::string& prefix = "ppo.");
/// The checks across fields (the std bounds); throws common::ConfigError naming `origin`.
void ValidatePpoConfig(const PpoConfig& c, const std::string& origin);

/// Thrown when an action, std, loss or gradient is NaN or infinite.
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The adaptive rule of docs/training.md ("PPO and networks") applied once: returns the new learning rate.
double AdaptLearningRate(double lr, double kl, const PpoConfig& c);

/// Mean KL(old || new) of diagonal Gaussians over a batch (columns).
double MeanGaussianKl(const MatF& mean_old, const VecF& log_std_old, const MatF& mean_new,
                      const VecF& log_std_new);

/// GAE over a (T x N) rollout stored time-major (index t * N + n): fills advantages and
/// returns. `last_values` (N) are V of the observations after the last step. A done step
/// (terminated or timed out) does not bootstrap from the next step; time-outs are
/// bootstrapped through their reward beforehand (r += gamma V(s) at a time-out).
void ComputeGae(int T, int N, std::span<const float> rewards, std::span<const std::uint8_t> dones,
                std::span<const float> values, std::span<const float> last_values, double gamma,
                double lambda, std::span<float> advantages, std::span<float> returns);

/// The networks and their normalizers.
struct ActorCritic {
  Mlp actor;                 ///< normalized obs -> action mean
  Mlp critic;                ///< normalized (obs, privileged) -> value
  VecF log_std;              ///< learned action log standard deviation
  Normalizer actor_normalizer, critic_normalizer;

  ActorCritic() = default;
  ActorCritic(int num_obs, int num_privileged, int num_actions, const PpoConfig& c, Rng& rng);
  int num_obs() const { return actor.num_inputs(); }
  int num_critic_obs() const { return critic.num_inputs(); }
  int num_actions() const { return actor.num_outputs(); }
};

/// One mini-batch of the rollout, samples as columns; observations already normalized.
struct MiniBatch {
  MatF obs;          ///< num_obs x B
  MatF critic_obs;   ///< num_critic_obs x B
  MatF actions;      ///< num_actions x B
  MatF old_mean;     ///< num_actions x B
  VecF old_log_std;  ///< num_actions (the std at collection)
  VecF old_log_prob, old_value, advantages, returns;  ///< B each
  /// The symmetry loss's input (empty without one): the mirrored observations, normalized
  /// like `obs`, and each sample's weight (1 where the task is symmetric, else 0).
  MatF mirror_obs;   ///< num_obs x B
  VecF mirror_weight;  ///< B
};

/// The three loss terms and the total, and the gradients of the total.
struct PpoLoss {
  double surrogate = 0.0, value = 0.0, entropy = 0.0, total = 0.0;
  double symmetry = 0.0;       ///< the symmetry loss, unweighted
  double kl = 0.0;             ///< KL(old || new) of the batch
  double clip_fraction = 0.0;  ///< share of samples whose ratio left [1 - clip, 1 + clip]
  std::vector<float> actor_grad, critic_grad, log_std_grad;
};

/// Statistics of one Update().
struct PpoStats {
  double surrogate = 0.0, value_loss = 0.0, entropy = 0.0, kl = 0.0, clip_fraction = 0.0;
  double symmetry = 0.0;
  double learning_rate = 0.0, grad_norm = 0.0;
  double mean_std = 0.0;
};

class Ppo {
 public:
  /// `threads` split batched network work (inference and gradients) deterministically.
  Ppo(int num_envs, int num_obs, int num_privileged, int num_actions, const PpoConfig& config,
      std::uint64_t seed, int threads);

  const PpoConfig& config() const { return config_; }
  ActorCritic& model() { return model_; }
  const ActorCritic& model() const { return model_; }
  double learning_rate() const { return lr_; }
  void set_learning_rate(double lr) { lr_ = lr; }
  /// The action std's upper bound from now on (the runner's schedule); max_noise_std at the start.
  void set_max_noise_std(double s) { max_noise_std_ = s; }
  double max_noise_std() const { return max_noise_std_; }
  Rng& rng() { return rng_; }
  int num_envs() const { return num_envs_; }

  /// Data-parallel training: this Ppo holds the environments first_env .. first_env +
  /// num_envs - 1 of a job spread over `comm`'s ranks. Every rank starts from rank 0's
  /// networks; each environment draws its action noise from its own stream (seeded by
  /// `seed` and its global index); observation statistics, advantage normalization, the
  /// gradients of each mini-batch and the KL of the adaptive schedule are reduced over the
  /// ranks, so that K ranks of N environments update like one process of K x N. A single
  /// process can take the same path (comm of one rank) to be compared with them.
  void SetDistributed(const Communicator& comm, int first_env, std::uint64_t seed);
  /// The task's mirror symmetry, for the symmetry loss (used when config.symmetry_coef > 0).
  void SetSymmetry(const MirrorSymmetry& symmetry);
  /// The observation entry that is 1 in the task's second mode and 0 in its first (LineRides:
  /// the stunt flag), for config.advantages_by_mode; -1 (the default): one mode.
  void SetModeEntry(int obs_index);

  /// Samples actions for the current observations ((num_envs x num_obs) row-major as the
  /// VecEnv gives them) and stores them in the rollout; writes (num_envs x num_actions).
  void Act(std::span<const float> obs, std::span<const float> privileged, std::span<float> actions);
  /// Stores the step's rewards and dones; bootstraps time-outs.
  void ProcessEnvStep(std::span<const float> rewards, std::span<const std::uint8_t> dones,
                      std::span<const std::uint8_t> time_outs);
  /// GAE from the values of the observations after the rollout.
  void ComputeReturns(std::span<const float> obs, std::span<const float> privileged);
  /// The PPO epochs over the stored rollout; then the rollout is cleared.
  PpoStats Update();

  /// Loss and gradients of one mini-batch with the current parameters (tests use it for
  /// finite-difference checks).
  PpoLoss EvaluateLoss(const MiniBatch& batch) const;
  /// The mini-batch of the stored samples `indices` (time-major), as Update builds it: with
  /// the symmetry loss on, their mirror images too.
  MiniBatch Gather(std::span<const int> indices) const;
  /// Total loss only, for finite differences.
  double LossValue(const MiniBatch& batch) const { return EvaluateLoss(batch).total; }

  /// The rollout stored so far (for tests).
  const RolloutStorage& rollout() const { return rollout_; }

  /// Adam state, for checkpoints.
  Adam& actor_optimizer() { return actor_adam_; }
  Adam& critic_optimizer() { return critic_adam_; }
  Adam& std_optimizer() { return std_adam_; }

 private:
  void NormalizeInto(std::span<const float> rows, int width, const Normalizer& norm, MatF& out) const;
  void NormalizeAdvantages(std::size_t used);

  PpoConfig config_;
  LrSchedule schedule_;
  int num_envs_;
  Rng rng_;
  mutable ThreadPool pool_;
  ActorCritic model_;
  Adam actor_adam_, critic_adam_, std_adam_;
  double lr_;
  double max_noise_std_;

  RolloutStorage rollout_;

  // data-parallel training (SetDistributed); none: the single-process path
  const Communicator* comm_ = nullptr;
  std::vector<Rng> env_rngs_;  // per environment action noise
  std::optional<MirrorSymmetry> symmetry_;
  int mode_entry_ = -1;
};

}  // namespace rl
