// One environment as the vectorized environment and the trainer see it.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rl/binary_io.h"

namespace rl {

/// What one step of an environment returns.
struct EnvStep {
  float reward = 0.0f;
  bool terminated = false;  ///< a failure ended the episode (no bootstrapping)
  bool time_out = false;    ///< the episode ran out of time (bootstrap from the value)
  bool done() const { return terminated || time_out; }
};

/// Sums over one finished episode, for logs.
struct EpisodeStats {
  double total_return = 0.0;
  int length = 0;                    ///< policy steps
  std::vector<double> term_sums;     ///< per reward term, weighted, in term_names() order
  int stunts_triggered = 0;
  int stunts_succeeded = 0;
  int falls = 0;
  bool time_out = false;
  // driving command tracking, over the driving-mode steps
  int driving_steps = 0;
  double speed_error_sum = 0.0;     ///< sum of |v - v_cmd| [m/s]
  double yaw_rate_error_sum = 0.0;  ///< sum of |w - w_cmd| [rad/s]
};

/// A mirror symmetry of a task (left-right for a bicycle): the observation and action
/// entries that change sign in the mirror image, and where it holds. A policy that is
/// symmetric maps the mirrored observation to the mirrored action.
struct MirrorSymmetry {
  std::vector<float> obs_sign;     ///< num_obs entries, +1 or -1
  std::vector<float> action_sign;  ///< num_actions entries, +1 or -1
  /// Only samples whose observation entry `gate` is below 0.5 are symmetric (the LineRides
  /// mode flag: the driving mode is, a drawn stunt need not be); -1 = every sample.
  int gate = -1;
  /// Writes the mirror image of `obs` (num_obs) into `out`.
  void MirrorObs(std::span<const float> obs, std::span<float> out) const {
    for (std::size_t i = 0; i < obs_sign.size(); ++i) out[i] = obs_sign[i] * obs[i];
  }
};

class Env {
 public:
  virtual ~Env() = default;
  virtual int num_obs() const = 0;         ///< actor observation size
  virtual int num_privileged() const = 0;  ///< extra critic observation size
  virtual int num_actions() const = 0;
  /// Names of the reward terms, in EpisodeStats::term_sums order.
  virtual const std::vector<std::string>& term_names() const = 0;

  /// Starts a new episode; everything random in it comes from `seed`.
  virtual void Reset(std::uint64_t seed) = 0;
  /// One policy step with `action` (num_actions, policy units).
  virtual EnvStep Step(std::span<const float> action) = 0;
  /// The current observation (num_obs) and privileged observation (num_privileged).
  virtual void Observe(std::span<float> obs, std::span<float> privileged) const = 0;
  /// Stats of the episode so far (complete after a done step, before Reset).
  virtual const EpisodeStats& episode() const = 0;

  /// Size of a style transition (the WASABI-style baseline's critic input), 0 for tasks
  /// without one.
  virtual int num_style() const { return 0; }
  /// The last step's style transition into `out` (num_style()); false when the step made
  /// none (not in stunt mode, or the episode ended).
  virtual bool StyleTransition(std::span<float> /*out*/) const { return false; }

  /// A curriculum's difficulty in (0, 1] (1 = the task as specified); tasks without a
  /// curriculum ignore it.
  virtual void SetDifficulty(double /*level*/) {}
  /// Whether the environment may start its stunt on its own (training's driving phase and
  /// driving-only environments); tasks without one ignore it.
  virtual void SetStuntsEnabled(bool /*on*/) {}
  /// The task's mirror symmetry, if it has one (PPO's symmetry loss, ppo.symmetry_coef).
  virtual std::optional<MirrorSymmetry> Mirror() const { return std::nullopt; }
  /// The observation entry that is 1 in the task's second mode and 0 in its first, if it has
  /// two (PPO's advantages by mode, ppo.advantages_by_mode); -1: one mode.
  virtual int ModeEntry() const { return -1; }

  /// The whole environment state, for checkpoints (LoadState reproduces the future).
  virtual void SaveState(BinaryWriter& out) const = 0;
  virtual void LoadState(BinaryReader& in) = 0;
};

}  // namespace rl
