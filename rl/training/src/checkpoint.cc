// OnPolicyRunner's checkpoint file: the format, writing it atomically, reading it back with
// every check (header, checksum, version, sizes, finite numbers), --init-from and --resume.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/fields.h"
#include "rl/binary_io.h"
#include "rl/runner.h"
#include "rl/tasks/lineride.h"

namespace rl {
namespace {

namespace fs = std::filesystem;
constexpr char kCheckpointMagic[8] = {'U', 'M', 'V', 'C', 'K', 'P', 'T', '1'};
constexpr std::uint32_t kCheckpointVersion = 13;

void PutNormalizer(BinaryWriter& out, const Normalizer& n) {
  out.PutVector(std::vector<double>(n.mean().data(), n.mean().data() + n.mean().size()));
  out.PutVector(std::vector<double>(n.var().data(), n.var().data() + n.var().size()));
  out.Put(n.count());
}

void PutAdam(BinaryWriter& out, const Adam& a) {
  out.PutVector(std::vector<float>(a.m().begin(), a.m().end()));
  out.PutVector(std::vector<float>(a.v().begin(), a.v().end()));
  out.Put(a.steps());
}

void GetAdam(BinaryReader& in, Adam& a) {
  const auto m = in.GetVector<float>();
  const auto v = in.GetVector<float>();
  a.Set(m, v, in.Get<std::int64_t>());
}

void SetParams(const std::vector<float>& p, std::span<float> params, const std::string& what) {
  if (p.size() != params.size())
    throw std::invalid_argument(what + " has " + std::to_string(p.size()) +
                                " parameters, the configured network " +
                                std::to_string(params.size()));
  std::copy(p.begin(), p.end(), params.begin());
}

// A network and its normalizer as a checkpoint holds them, before they are set.
struct StoredNet {
  std::vector<float> params;
  std::vector<double> mean, var;
  double count = 0.0;
};

// `net`'s first layer and normalizer with `extra` inputs inserted before input `at`: zero
// weights (the same function of the other inputs) and unit variance.
void InsertInputs(StoredNet& net, const Mlp& to, int at, int extra) {
  std::vector<int> sizes = to.sizes();
  sizes.front() -= extra;
  Mlp from(sizes);
  if (static_cast<int>(net.params.size()) != from.num_params())
    throw std::invalid_argument("the checkpoint's network has " +
                                std::to_string(net.params.size()) + " parameters, the configured one " +
                                std::to_string(from.num_params()) + " without the new inputs");
  std::copy(net.params.begin(), net.params.end(), from.params().begin());
  Mlp wide = to;
  const int rest = sizes.front() - at;
  wide.weight(0).leftCols(at) = from.weight(0).leftCols(at);
  wide.weight(0).middleCols(at, extra).setZero();
  wide.weight(0).rightCols(rest) = from.weight(0).rightCols(rest);
  wide.bias(0) = from.bias(0);
  for (int l = 1; l < from.num_layers(); ++l) {
    wide.weight(l) = from.weight(l);
    wide.bias(l) = from.bias(l);
  }
  net.params.assign(wide.params().begin(), wide.params().end());
  net.mean.insert(net.mean.begin() + at, static_cast<std::size_t>(extra), 0.0);
  net.var.insert(net.var.begin() + at, static_cast<std::size_t>(extra), 1.0);
}

void SetStats(const StoredNet& n, Normalizer& normalizer, const std::string& what) {
  if (static_cast<int>(n.mean.size()) != normalizer.size())
    throw std::invalid_argument(what + "'s normalizer has " + std::to_string(n.mean.size()) +
                                " inputs, the configured network " +
                                std::to_string(normalizer.size()));
  const auto size = static_cast<Eigen::Index>(n.mean.size());
  normalizer.Set(Eigen::Map<const Eigen::VectorXd>(n.mean.data(), size),
                 Eigen::Map<const Eigen::VectorXd>(n.var.data(), size), n.count);
}

// A checkpoint whose checksum fits but whose numbers do not (a forged file or a buggy
// writer's): a weight or a normalizer that is not finite would train wrongly without a sound
// until the next update (LoadPolicy refuses the same in a policy file).
constexpr const char* kCheckpointFix = "restore the file or train again";

void CheckFinite(std::span<const float> params, const std::string& path, const std::string& what) {
  for (const float v : params)
    if (!std::isfinite(v))
      throw common::ConfigError(path + ": inconsistent: " + what +
                                " has a weight that is not finite; " + kCheckpointFix);
}

void CheckFinite(const StoredNet& n, const std::string& path, const std::string& what) {
  CheckFinite(n.params, path, what);
  const auto bad_var = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (!std::all_of(n.mean.begin(), n.mean.end(), [](double v) { return std::isfinite(v); }) ||
      std::any_of(n.var.begin(), n.var.end(), bad_var) || bad_var(n.count))
    throw common::ConfigError(path + ": inconsistent: " + what +
                              "'s normalizer has a non-finite mean, a bad variance or a bad "
                              "sample count; " + kCheckpointFix);
}

std::vector<float> GetFinite(BinaryReader& in, const std::string& path, const std::string& what) {
  std::vector<float> params = in.GetVector<float>();
  CheckFinite(params, path, what);
  return params;
}

// the normalizer of `n`, whose parameters are read; checks both
void GetStats(BinaryReader& in, StoredNet& n, const std::string& path, const std::string& what) {
  n.mean = in.GetVector<double>();
  n.var = in.GetVector<double>();
  n.count = in.Get<double>();
  CheckFinite(n, path, what);
}

void GetNormalizer(BinaryReader& in, Normalizer& n, const std::string& path,
                   const std::string& what) {
  StoredNet stats;
  GetStats(in, stats, path, what);
  SetStats(stats, n, what);
}

// a payload read to its end, as LoadPolicy requires of a policy file
void CheckAllRead(const BinaryReader& in, std::size_t size, const std::string& path) {
  if (!in.done())
    throw common::ConfigError(path + ": inconsistent: " + std::to_string(size - in.position()) +
                              " unread byte(s) after the environments' state; " + kCheckpointFix);
}

// Before a checkpoint is read whole: its header and, from version 11, its checksum, read in
// chunks. A refused file then costs a few MB and about a second however large it is (a
// 900 MB file of garbage took 945 MB and 4.9 s when it was read first). A file that passes
// is read and checked again whole (CheckpointPayload).
void PrecheckCheckpoint(const std::string& path, std::uintmax_t size) {
  std::ifstream in(path, std::ios::binary);
  char header[8 + 4 + 8] = {};
  if (!in.read(header, sizeof(header)))
    throw common::ConfigError(path + ": truncated: the checkpoint ends early");
  if (!std::equal(header, header + 8, kCheckpointMagic))
    throw common::ConfigError(path + ": not a checkpoint of umv train");
  std::uint32_t version = 0;
  std::uint64_t length = 0;
  std::memcpy(&version, header + 8, sizeof(version));
  std::memcpy(&length, header + 12, sizeof(length));
  if (version < 2 || version > kCheckpointVersion)
    throw common::ConfigError(path + ": checkpoint format version " + std::to_string(version) +
                              ", this build reads version " + std::to_string(kCheckpointVersion));
  if (version < 11) return;  // (the checksum covers the payload alone: checked once read)
  if (length > size || size - length < sizeof(header) + 8)
    throw common::ConfigError(path + ": truncated: the checkpoint ends early");
  if (size - length > sizeof(header) + 8)
    throw common::ConfigError(path + ": corrupted: " +
                              std::to_string(size - length - sizeof(header) - 8) +
                              " byte(s) after the checksum");
  std::uint64_t h = Fnv1a64(std::string_view(header, sizeof(header)));
  std::string chunk(1 << 20, '\0');
  for (std::uint64_t left = length; left > 0;) {
    const auto n = static_cast<std::streamsize>(std::min<std::uint64_t>(left, chunk.size()));
    if (!in.read(chunk.data(), n))
      throw common::ConfigError(path + ": truncated: the checkpoint ends early");
    h = Fnv1a64(std::string_view(chunk.data(), static_cast<std::size_t>(n)), h);
    left -= static_cast<std::uint64_t>(n);
  }
  std::uint64_t stored = 0;
  if (!in.read(reinterpret_cast<char*>(&stored), sizeof(stored)) || stored != h)
    throw common::ConfigError(path + ": corrupted: the checksum does not match");
}

// The payload of the checkpoint file `data` after its header, checksum and version are
// checked; throws TruncatedError when the file ends early.
std::string CheckpointPayload(const std::string& path, const std::string& data,
                              bool networks_only) {
  BinaryReader file(data);
  char magic[8];
  file.GetArray(magic, sizeof(magic));
  if (!std::equal(magic, magic + 8, kCheckpointMagic))
    throw common::ConfigError(path + ": not a checkpoint of umv train");
  const auto version = file.Get<std::uint32_t>();
  std::string payload = file.GetString();
  // the checksum covers the header too from version 11 on, the payload alone before
  const std::string_view summed =
      version >= 11 ? std::string_view(data).substr(0, file.position()) : payload;
  if (file.Get<std::uint64_t>() != Fnv1a64(summed))
    throw common::ConfigError(path + ": corrupted: the checksum does not match");
  if (!file.done())
    throw common::ConfigError(path + ": corrupted: " +
                              std::to_string(data.size() - file.position()) +
                              " byte(s) after the checksum");
  // versions 2 (before the baseline's critic), 3 (before the slip and pitch-rotation
  // metrics in the environments' state), 4 (a first layout of those), 5 (before the
  // fork_target_limit reward term), 6 (before the heading observation), 7 (before the
  // physics-step action delay), 8 (before episode.settle_s), 9 (before the speed_error
  // reward term), 10 (before episode.trigger_max_wait_s), 11 (stunt metrics with their
  // padding bytes) and 12 (before the episode's observation-noise flag) have the same
  // networks: fine for --init-from
  const bool older = version >= 2 && version < kCheckpointVersion;
  if (version != kCheckpointVersion && !(networks_only && older))
    throw common::ConfigError(
        path + ": checkpoint format version " + std::to_string(version) +
        ", this build reads version " + std::to_string(kCheckpointVersion) +
        (older ? "; its networks can start a new run: umv train --init-from its run directory"
               : ""));
  return payload;
}

}  // namespace

void OnPolicyRunner::SaveCheckpoint(const std::string& path) const {
  BinaryWriter p;
  p.PutString(FormatTrainConfig(config_));
  p.PutString(stunt_file_);
  p.Put(iteration_);
  p.Put(env_steps_);
  const ActorCritic& m = ppo_->model();
  p.PutVector(std::vector<float>(m.actor.params().begin(), m.actor.params().end()));
  p.PutVector(std::vector<float>(m.critic.params().begin(), m.critic.params().end()));
  p.PutVector(std::vector<float>(m.log_std.data(), m.log_std.data() + m.log_std.size()));
  PutNormalizer(p, m.actor_normalizer);
  PutNormalizer(p, m.critic_normalizer);
  PutAdam(p, ppo_->actor_optimizer());
  PutAdam(p, ppo_->critic_optimizer());
  PutAdam(p, ppo_->std_optimizer());
  p.Put(ppo_->learning_rate());
  p.Put(ppo_->rng().state());
  p.Put(curriculum_.level());
  p.Put(curriculum_.window_triggered());
  p.Put(curriculum_.window_succeeded());
  p.Put<bool>(critic_ != nullptr);
  if (critic_) {
    p.PutVector(std::vector<float>(critic_->mlp().params().begin(), critic_->mlp().params().end()));
    PutAdam(p, critic_adam_);
    PutNormalizer(p, style_normalizer_);
    p.Put(critic_rng_.state());
  }
  envs_->SaveState(p);

  BinaryWriter file;
  file.PutArray(kCheckpointMagic, sizeof(kCheckpointMagic));
  file.Put(kCheckpointVersion);
  file.PutString(p.data());
  file.Put(Fnv1a64(file.data()));  // header and payload (from version 11)
  common::WriteFileAtomic(path, file.data());
  last_checkpoint_ = iteration_;
}

void OnPolicyRunner::LoadCheckpoint(const std::string& path) { ReadCheckpoint(path, false); }

void OnPolicyRunner::InitFrom(const std::string& path) { ReadCheckpoint(path, true); }

void OnPolicyRunner::ReadCheckpoint(const std::string& path, bool networks_only) {
  PrecheckCheckpoint(path, common::CheckRegularFile(path, "the checkpoint",
                                                    "is this a run directory of umv train?",
                                                    common::kCheckpointFileLimit));
  const std::string data =
      common::ReadFile(path, "the checkpoint", "is this a run directory of umv train?",
                       common::kCheckpointFileLimit);
  try {
    const std::string payload = CheckpointPayload(path, data, networks_only);
    BinaryReader p(payload);
    p.GetString();  // the config: the run directory's config.yaml is the one used
    p.GetString();
    const int iteration = p.Get<int>();
    const std::int64_t env_steps = p.Get<std::int64_t>();
    ReadNetworks(p, path, networks_only);
    if (networks_only) return;
    iteration_ = iteration;
    env_steps_ = env_steps;
    ReadTrainingState(p, path, payload.size());
    last_checkpoint_ = iteration_;
  } catch (const TruncatedError&) {
    throw common::ConfigError(path + ": truncated: the checkpoint ends early");
  } catch (const std::invalid_argument& e) {
    throw common::ConfigError(path + ": does not fit this configuration: " + e.what());
  }
}

void OnPolicyRunner::ReadNetworks(BinaryReader& p, const std::string& path, bool networks_only) {
  ActorCritic& m = ppo_->model();
  StoredNet actor, critic;
  actor.params = p.GetVector<float>();
  critic.params = p.GetVector<float>();
  SetParams(GetFinite(p, path, "the checkpoint's action std"),
            std::span<float>(m.log_std.data(), static_cast<std::size_t>(m.log_std.size())),
            "the checkpoint's action std");
  GetStats(p, actor, path, "the checkpoint's actor");
  GetStats(p, critic, path, "the checkpoint's critic");
  // --init-from a run without the heading observation into one with it: the heading's
  // inputs start with zero weights, so the networks start as the checkpoint's
  constexpr int kHeadingInputs = ObsLayout::kHeadingSize;
  if (networks_only && config_.task.observations.heading &&
      static_cast<int>(actor.mean.size()) + kHeadingInputs == m.num_obs()) {
    const int heading = static_cast<const LineRideEnv&>(envs_->env(0)).obs_layout().heading;
    InsertInputs(actor, m.actor, heading, kHeadingInputs);
    InsertInputs(critic, m.critic, heading, kHeadingInputs);
  }
  SetParams(actor.params, m.actor.params(), "the checkpoint's actor");
  SetStats(actor, m.actor_normalizer, "the checkpoint's actor");
  SetParams(critic.params, m.critic.params(), "the checkpoint's critic");
  SetStats(critic, m.critic_normalizer, "the checkpoint's critic");
  if (networks_only) {
    // a new run: optimizer, schedule, curriculum and environments start afresh. An
    // observation the other run never varied (x_stunt of a driving-only run) starts at unit
    // variance, not at 1/eps. (Capping the normalizers' counts to let them adapt faster
    // broke a trained LargeHop policy: the first rollout, all environments fresh from reset
    // in driving mode, then dominates the statistics.)
    for (Normalizer* n : {&m.actor_normalizer, &m.critic_normalizer}) {
      const Eigen::VectorXd var = (n->var().array() < 1e-12).select(1.0, n->var());
      n->Set(n->mean(), var, n->count());
    }
  }
}

void OnPolicyRunner::ReadTrainingState(BinaryReader& p, const std::string& path,
                                       std::size_t payload_size) {
  GetAdam(p, ppo_->actor_optimizer());
  GetAdam(p, ppo_->critic_optimizer());
  GetAdam(p, ppo_->std_optimizer());
  ppo_->set_learning_rate(p.Get<double>());
  ppo_->rng().set_state(p.Get<std::array<std::uint64_t, 4>>());
  const double level = p.Get<double>();
  const int window_triggered = p.Get<int>();
  curriculum_.Restore(level, window_triggered, p.Get<int>());
  if (p.Get<bool>() != (critic_ != nullptr))
    throw std::invalid_argument("the checkpoint's task.method differs from this run's");
  if (critic_) {
    SetParams(GetFinite(p, path, "the checkpoint's Wasserstein critic"),
              critic_->mlp().params(), "the checkpoint's Wasserstein critic");
    GetAdam(p, critic_adam_);
    GetNormalizer(p, style_normalizer_, path, "the checkpoint's Wasserstein critic");
    critic_rng_.set_state(p.Get<std::array<std::uint64_t, 4>>());
    BuildReference();
  }
  // data-parallel: the checkpoint holds rank 0's environments; the other ranks keep theirs
  // fresh from reset
  if (comm_.rank() == 0) {
    envs_->LoadState(p);
    CheckAllRead(p, payload_size, path);
  }
}

void OnPolicyRunner::Resume() {
  LoadCheckpoint(dir_ + "/checkpoint.bin");
  if (comm_.rank() != 0) return;
  // drop log lines of iterations after the checkpoint (a run killed between checkpoints)
  const std::string log_path = dir_ + "/log.jsonl";
  std::ifstream in(log_path);
  std::string kept, line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.value("iteration", 0) <= iteration_) kept += line + "\n";
  }
  in.close();
  common::WriteFileAtomic(log_path, kept);
}

}  // namespace rl
