// N environments stepped in parallel with automatic reset (rsl_rl's VecEnv). Results are
// bit-identical for a given seed whatever the thread count: each environment's episodes
// draw their randomness from DeriveSeed(seed, env, episode).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "rl/env.h"
#include "rl/thread_pool.h"

namespace rl {

class VecEnv {
 public:
  /// Builds environment i with make_env(i).
  using Factory = std::function<std::unique_ptr<Env>(int index)>;
  /// `first_env`: the global index of env 0 (data-parallel ranks hold consecutive slices of
  /// one job's environments, seeded as one process holding all of them would seed them).
  VecEnv(int num_envs, const Factory& make_env, int num_threads, std::uint64_t seed, int first_env = 0);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_obs() const { return num_obs_; }
  int num_privileged() const { return num_privileged_; }
  int num_actions() const { return num_actions_; }

  /// Starts every environment's first episode.
  void Reset();
  /// One step of every environment; actions are (num_envs x num_actions), row-major.
  /// Environments that finish are reset at once: obs() then holds the new episode's first
  /// observation, and their finished episode is in finished().
  void Step(std::span<const float> actions);

  /// (num_envs x num_obs) actor observations.
  std::span<const float> obs() const { return obs_; }
  /// (num_envs x num_privileged) critic extras.
  std::span<const float> privileged() const { return privileged_; }
  /// (num_envs) rewards of the last step.
  std::span<const float> rewards() const { return rewards_; }
  /// (num_envs) 1 where the episode ended in the last step (terminated or timed out).
  std::span<const std::uint8_t> dones() const { return dones_; }
  /// (num_envs) 1 where the episode ended by its time limit (bootstrap these).
  std::span<const std::uint8_t> time_outs() const { return time_outs_; }
  /// Style transitions of the last step (num_envs x num_style, row-major) and where they
  /// are valid (the WASABI-style baseline; empty for tasks without them).
  int num_style() const { return num_style_; }
  std::span<const float> style() const { return style_; }
  std::span<const std::uint8_t> style_valid() const { return style_valid_; }
  /// Stats of the episodes that ended in the last step, in environment order.
  const std::vector<EpisodeStats>& finished() const { return finished_; }

  Env& env(int i) { return *envs_[static_cast<std::size_t>(i)]; }
  const Env& env(int i) const { return *envs_[static_cast<std::size_t>(i)]; }
  int threads() const { return pool_.size(); }

  /// All environments, episode counters and current observations, for checkpoints.
  /// Env::SetDifficulty on every environment.
  void SetDifficulty(double level);
  void SaveState(BinaryWriter& out) const;
  /// Restores SaveState's data; throws TruncatedError or std::invalid_argument when it
  /// does not fit (another number of environments).
  void LoadState(BinaryReader& in);

 private:
  void ResetEnv(int i);
  void ObserveInto(std::size_t k);  // env k's observation into its rows of obs_/privileged_

  std::vector<std::unique_ptr<Env>> envs_;
  ThreadPool pool_;
  int first_env_ = 0;
  std::uint64_t seed_;
  int num_obs_ = 0, num_privileged_ = 0, num_actions_ = 0, num_style_ = 0;
  std::vector<std::uint64_t> episodes_;  // per env: episodes started
  std::vector<float> obs_, privileged_, rewards_, style_;
  std::vector<std::uint8_t> dones_, time_outs_, style_valid_;
  std::vector<EpisodeStats> done_stats_;  // per env, filled when it finishes
  std::vector<EpisodeStats> finished_;
};

}  // namespace rl
