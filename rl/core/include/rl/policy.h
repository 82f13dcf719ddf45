// A trained policy as evaluation, the DDS service and ONNX export use it: the actor, its
// observation normalizer and the action noise, with a little metadata. Stored in a
// versioned binary file with a checksum (format in policy.cc).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/fields.h"
#include "rl/env.h"
#include "rl/nn.h"

namespace rl {

/// A bad policy file; what() names the file and the problem.
using PolicyError = common::ConfigError;

struct Policy {
  Mlp actor;                 ///< normalized observation -> action mean
  Normalizer normalizer;     ///< of the actor's observation
  VecF log_std;              ///< action noise of training (evaluation uses the mean)
  std::string stunt;         ///< stunt name, e.g. "MiniHop"
  std::string stunt_file;    ///< the stunt file it was trained on
  std::string config_yaml;   ///< the full training configuration used
  std::int64_t iterations = 0;
  std::int64_t env_steps = 0;

  /// Deterministic actions (the mean) for a batch of raw observations (num_obs x B).
  void Act(const MatF& obs, MatF& actions) const;
  int num_obs() const { return actor.num_inputs(); }
  int num_actions() const { return actor.num_outputs(); }
};

/// Runs a policy on an environment's current observation, keeping the observation and
/// action buffers from call to call (evaluation loops and the DDS service).
class EnvActor {
 public:
  /// The policy's deterministic action for `env`'s observation; valid until the next call.
  /// With `leading`, a policy may take the first num_obs() numbers of a longer observation
  /// (the DDS service: the paper's 25 of an environment that also observes the heading for
  /// another policy; optional inputs come after them, rl::Obs).
  std::span<const float> Act(const Policy& policy, const Env& env, bool leading = false);
  /// The observation the last Act read (env.num_obs() numbers).
  std::span<const float> obs() const { return obs_; }

 private:
  std::vector<float> obs_, privileged_;
  MatF x_, action_;
};

/// Current format version written by SavePolicy.
inline constexpr std::uint32_t kPolicyFormatVersion = 1;

/// Writes the policy atomically (temporary file, then rename).
void SavePolicy(const Policy& policy, const std::string& path);
/// Reads a policy; throws PolicyError for a missing, truncated, corrupted (checksum) or
/// wrong-version file, naming the file and what to do.
Policy LoadPolicy(const std::string& path);

}  // namespace rl
