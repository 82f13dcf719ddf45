// One rollout's samples, what PPO learns from (rl/ppo.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rl/nn.h"

namespace rl {

/// The samples of one rollout, time-major (index t * num_envs + n), with normalized
/// observations; Ppo::Act and ProcessEnvStep fill it, ComputeReturns adds the advantages
/// and returns, Update learns from it and clears it.
struct RolloutStorage {
  RolloutStorage() = default;
  RolloutStorage(int steps_per_env, int num_envs, int num_obs, int num_privileged,
                 int num_actions) {
    const auto cap = static_cast<std::size_t>(steps_per_env) * static_cast<std::size_t>(num_envs);
    obs.resize(cap * static_cast<std::size_t>(num_obs));
    critic_obs.resize(cap * static_cast<std::size_t>(num_obs + num_privileged));
    actions.resize(cap * static_cast<std::size_t>(num_actions));
    means.resize(cap * static_cast<std::size_t>(num_actions));
    log_probs.resize(cap);
    values.resize(cap);
    rewards.resize(cap);
    dones.resize(cap);
    modes.resize(cap);
    advantages.resize(cap);
    returns.resize(cap);
  }

  int step = 0;  ///< steps stored so far (each of every environment)
  std::vector<float> obs, critic_obs, actions, means, log_probs, values;
  std::vector<float> rewards;       ///< with time-outs bootstrapped
  std::vector<std::uint8_t> dones;
  std::vector<std::uint8_t> modes;  ///< 1 where the sample's mode entry is set (Ppo::SetModeEntry)
  std::vector<float> advantages, returns;
  VecF log_std;  ///< the action std during this rollout
};

}  // namespace rl
