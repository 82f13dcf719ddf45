// The on-policy runner (rsl_rl's OnPolicyRunner): owns the environments and PPO, runs the
// iterations, writes the log, the checkpoints and the policy file of a run directory:
//   DIR/config.yaml     the configuration actually used (task, ppo, runner)
//   DIR/log.jsonl       one JSON object per iteration, every reward term included
//   DIR/checkpoint.bin  everything needed to resume bit for bit (atomic)
//   DIR/policy.bin      the policy for evaluation and the DDS service (rl/policy.h)
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "rl/distributed.h"
#include "rl/guideline.h"
#include "rl/policy.h"
#include "rl/ppo.h"
#include "rl/tasks/curriculum.h"
#include "rl/train_config.h"
#include "rl/vec_env.h"
#include "rl/wasabi.h"
#include "umv_model/params.h"

namespace rl {

/// One iteration's numbers, as logged.
struct IterationLog {
  int iteration = 0;
  std::int64_t env_steps = 0;       ///< since the start of the run
  double steps_per_s = 0.0;         ///< env steps per second in this iteration, update included
  double collect_s = 0.0, update_s = 0.0;
  int episodes = 0;                 ///< episodes that ended in this iteration
  double mean_return = 0.0, mean_length = 0.0;
  int stunts_triggered = 0, stunts_succeeded = 0, falls = 0;
  double stunt_success_rate = 0.0;  ///< succeeded / triggered over the ended episodes
  double curriculum_level = 1.0;    ///< curriculum level after this iteration (1 = the stunt file)
  bool driving_phase = false;       ///< no environment triggered the stunt (runner.driving_iterations)
  /// mean |v - v_cmd| [m/s] and |w - w_cmd| [rad/s] over the driving-mode steps of the ended episodes
  double speed_error = 0.0, yaw_rate_error = 0.0;
  /// success rate of the curriculum's evaluation run in this iteration, if one ran
  /// (curriculum.eval_episodes), at the level before it
  std::optional<double> curriculum_eval;
  std::vector<double> mean_terms;   ///< per reward term, per ended episode
  PpoStats ppo;
  // the baseline's critic (zero for LineRides)
  double style_reward = 0.0;        ///< mean style reward per stunt-mode step
  CriticLoss critic;                ///< of the iteration's last critic step
  // data-parallel: this rank's time in MPI collectives and the bytes they reduced
  double comm_s = 0.0, comm_bytes = 0.0;
};

class OnPolicyRunner {
 public:
  /// A new run in `dir` (created; an existing checkpoint there is an error unless resuming).
  OnPolicyRunner(const TrainConfig& config, const std::string& stunt_file,
                 const umv::UmvParams& params, const std::string& dir);

  /// Runs until config.runner.iterations, the time budget, or *stop becomes true; then
  /// writes a checkpoint and the policy. `on_iteration` sees every iteration's numbers.
  void Learn(const std::atomic<bool>* stop = nullptr,
             const std::function<void(const IterationLog&)>& on_iteration = {});
  /// Resumes from DIR/checkpoint.bin (weights, Adam, normalizers, learning rate,
  /// iteration, random state and every environment's state).
  void Resume();

  /// One iteration (rollout and PPO update) with no log line or checkpoint.
  IterationLog RunIteration();

  void SaveCheckpoint(const std::string& path) const;
  void LoadCheckpoint(const std::string& path);
  /// Starts this new run from the networks, action std and normalizers of another run's
  /// checkpoint (fine-tuning, or a stunt from a driving policy); the iteration count,
  /// optimizer, learning rate, curriculum and environments start afresh. The networks'
  /// sizes must match.
  void InitFrom(const std::string& checkpoint_path);
  Policy ExportPolicy() const;
  /// The baseline's critic, or null for LineRides.
  const WassersteinCritic* critic() const { return critic_.get(); }

  int iteration() const { return iteration_; }
  /// Iteration of the last checkpoint written or loaded, or -1 when there is none.
  int last_checkpoint() const { return last_checkpoint_; }
  std::int64_t env_steps() const { return env_steps_; }
  /// The curriculum level (1 without a curriculum, or at its end).
  double curriculum_level() const { return curriculum_.level(); }
  const TrainConfig& config() const { return config_; }
  Ppo& ppo() { return *ppo_; }
  VecEnv& envs() { return *envs_; }
  const std::string& dir() const { return dir_; }

 private:
  const Communicator& comm_ = Communicator::World();  // data-parallel ranks (one without mpirun)
  TrainConfig config_;
  std::string stunt_file_, dir_;
  std::shared_ptr<const StuntSpec> stunt_;
  std::unique_ptr<VecEnv> envs_;
  std::unique_ptr<Ppo> ppo_;
  int iteration_ = 0;
  mutable int last_checkpoint_ = -1;
  std::int64_t env_steps_ = 0;
  std::vector<float> actions_;
  Curriculum curriculum_;  // the level and the stunts counted in the current window
  umv::UmvParams params_;  // of the environments, for the curriculum's evaluations
  void UpdateCurriculum(IterationLog& log);
  // which environments may trigger the stunt in the coming iteration (the driving phase and
  // runner.driving_share); true when none may
  bool ApplyDrivingPhase();
  void SetLevel(double level);
  void ReadCheckpoint(const std::string& path, bool networks_only);
  // the checkpoint's networks, their normalizers and the action std (ReadCheckpoint's parts)
  void ReadNetworks(BinaryReader& p, const std::string& path, bool networks_only);
  // the optimizers, schedule, curriculum, the baseline's critic and the environments
  void ReadTrainingState(BinaryReader& p, const std::string& path, std::size_t payload_size);
  // the WASABI-style baseline: critic, its optimizer, the style normalizer, the reference
  // transitions of the current level and the policy transitions of this iteration
  std::unique_ptr<WassersteinCritic> critic_;
  Adam critic_adam_;
  Normalizer style_normalizer_;
  Rng critic_rng_;
  MatF reference_transitions_;
  std::vector<float> policy_transitions_, rewards_;
  double policy_dt_ = 0.02;
  void BuildReference();
  std::span<const float> AddStyleReward(double& style_sum, int& style_steps);
  CriticLoss UpdateCritic();
};

}  // namespace rl
