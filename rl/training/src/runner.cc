#include "rl/runner.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/memory.h"
#include "rl/binary_io.h"
#include "rl/evaluation.h"
#include "rl/robots/umv_robot.h"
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
  ParseSchedule(c.ppo, origin);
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

TaskConfig PolicyTask(const Policy& policy, const std::string& path) {
  return policy.config_yaml.empty() ? TaskConfig{}
                                    : ParseTrainConfig(policy.config_yaml, path + " (its config)").task;
}

namespace {

// Refuses a job whose environments and rollout storage would not fit in the memory left: ODE
// crashes when an allocation fails. An environment (its ODE world and buffers) maps about
// 190 KB and each rollout step of it about 256 bytes: 1024 and 4096 environments of 24 steps
// differed by 195 KB per environment in VmPeak (88 KB in resident memory).
void CheckEnvironmentsFit(int num_envs, int steps_per_env) {
  const std::uint64_t per_env = 190 * 1024 + 256 * static_cast<std::uint64_t>(steps_per_env);
  common::CheckMemoryFits(static_cast<std::uint64_t>(num_envs), per_env,
                          "runner.num_envs " + std::to_string(num_envs), [](std::uint64_t fit) {
                            return "use fewer environments (--envs; about " + std::to_string(fit) +
                                   " fit), or free memory";
                          });
}

}  // namespace

OnPolicyRunner::OnPolicyRunner(const TrainConfig& config, const std::string& stunt_file,
                               const umv::UmvParams& params, const std::string& dir)
    : config_(config),
      stunt_file_(stunt_file),
      dir_(dir),
      stunt_(std::make_shared<const StuntSpec>(LoadStunt(stunt_file))),
      params_(params) {
  const auto& r = config_.runner;
  LineRideOptions options;
  const TaskConfig task = config_.task;
  const auto stunt = stunt_;
  const int first_env = comm_.rank() * r.num_envs;  // data-parallel: this rank's slice of the job
  CheckEnvironmentsFit(r.num_envs, config_.ppo.steps_per_env);
  envs_ = std::make_unique<VecEnv>(
      r.num_envs,
      [&](int) -> std::unique_ptr<Env> {
        return std::make_unique<LineRideEnv>(std::make_unique<UmvRobot>(params), stunt, task,
                                             options);
      },
      r.threads, DeriveSeed(static_cast<std::uint64_t>(r.seed), 0xE5), first_env);
  ppo_ = std::make_unique<Ppo>(r.num_envs, envs_->num_obs(), envs_->num_privileged(),
                               envs_->num_actions(), config_.ppo,
                               DeriveSeed(static_cast<std::uint64_t>(r.seed), 0x9F), r.threads);
  if (comm_.distributed()) {
    if (IsBaseline(config_.task))
      throw common::ConfigError("task.method wasabi: the baseline trains single-process only (run "
                                "it without mpirun)");
    ppo_->SetDistributed(comm_, first_env, DeriveSeed(static_cast<std::uint64_t>(r.seed), 0xA7));
  }
  if (config_.ppo.symmetry_coef > 0.0) {
    const auto mirror = envs_->env(0).Mirror();
    if (!mirror)
      throw common::ConfigError("ppo.symmetry_coef: this task has no mirror symmetry; set it to 0");
    ppo_->SetSymmetry(*mirror);
  }
  actions_.assign(static_cast<std::size_t>(r.num_envs * envs_->num_actions()), 0.0f);
  level_ = config_.task.curriculum.height_start;
  envs_->SetDifficulty(level_);
  if (IsBaseline(config_.task)) {
    policy_dt_ = static_cast<const LineRideEnv&>(envs_->env(0)).robot().policy_dt();
    critic_rng_.Seed(DeriveSeed(static_cast<std::uint64_t>(r.seed), 0xC7));
    critic_ = std::make_unique<WassersteinCritic>(StyleState::kTransition,
                                                  config_.wasabi.critic_hidden, critic_rng_);
    critic_adam_ = Adam(critic_->num_params());
    style_normalizer_ = Normalizer(1);
    BuildReference();
  }
  fs::create_directories(dir_);
}

// promotes the curriculum level after a window of stunts that succeeded often enough; each window
// starts afresh, so the rate is that of the current level. With curriculum.eval_episodes the
// rate is instead that of an evaluation (umv eval's protocol, the mean action, no exploration
// noise) every eval_every iterations, on seeds of its own.
void OnPolicyRunner::UpdateCurriculum(IterationLog& log) {
  const CurriculumConfig& c = config_.task.curriculum;
  if (level_ >= 1.0) return;
  if (c.eval_episodes > 0) {
    if (iteration_ % c.eval_every != 0) return;
    EvalConfig e;
    e.episodes = c.eval_episodes;
    e.seed = DeriveSeed(static_cast<std::uint64_t>(config_.runner.seed), 0xEC,
                        static_cast<std::uint64_t>(iteration_));
    e.threads = config_.runner.threads;
    e.level = level_;
    // data-parallel: the episodes are spread over the ranks and rank 0 alone has the result
    double rate[1] = {Evaluate(ExportPolicy(), *stunt_, config_.task, params_, e).success_rate};
    if (comm_.distributed()) {
      if (comm_.rank() != 0) rate[0] = 0.0;
      comm_.Sum(rate);
    }
    log.curriculum_eval = rate[0];
    if (rate[0] >= c.promote_at) Promote();
    else if (rate[0] < c.demote_below) Demote();
    return;
  }
  window_triggered_ += log.stunts_triggered;
  window_succeeded_ += log.stunts_succeeded;
  if (window_triggered_ < c.window) return;
  if (window_succeeded_ >= c.promote_at * window_triggered_) Promote();
  else if (window_succeeded_ < c.demote_below * window_triggered_) Demote();
  window_triggered_ = window_succeeded_ = 0;
}

void OnPolicyRunner::Promote() {
  const double higher = level_ + config_.task.curriculum.height_step;
  SetLevel(higher > 1.0 - 1e-9 ? 1.0 : higher);  // 0.4 + 6 x 0.1 is 0.9999999999999999
}

void OnPolicyRunner::Demote() {
  const CurriculumConfig& c = config_.task.curriculum;
  const double floor = c.height_min > 0.0 ? std::min(c.height_min, c.height_start) : c.height_start;
  const double lower = std::max(floor, level_ - c.height_step);
  if (lower < level_) SetLevel(lower);
}

void OnPolicyRunner::SetLevel(double level) {
  level_ = level;
  envs_->SetDifficulty(level_);
  if (critic_) BuildReference();
}

bool OnPolicyRunner::ApplyDrivingPhase() {
  const RunnerConfig& r = config_.runner;
  const bool phase = r.driving_only || iteration_ < r.driving_iterations;
  // the first environments of the whole job drive only (data-parallel: by global index)
  const auto driving_envs =
      static_cast<int>(std::lround(r.driving_share * r.num_envs * comm_.size()));
  const int first_env = comm_.rank() * r.num_envs;
  for (int i = 0; i < r.num_envs; ++i)
    envs_->env(i).SetStuntsEnabled(!phase && first_env + i >= driving_envs);
  return phase;
}

IterationLog OnPolicyRunner::RunIteration() {
  using Clock = std::chrono::steady_clock;
  IterationLog log;
  const double comm_s0 = comm_.comm_seconds(), comm_b0 = comm_.comm_bytes();
  log.mean_terms.assign(kNumRewardTerms, 0.0);
  const auto t0 = Clock::now();
  double style_sum = 0.0;
  int style_steps = 0;
  log.driving_phase = ApplyDrivingPhase();
  int driving_steps = 0;
  // rollout
  for (int s = 0; s < config_.ppo.steps_per_env; ++s) {
    ppo_->Act(envs_->obs(), envs_->privileged(), actions_);
    envs_->Step(actions_);
    ppo_->ProcessEnvStep(critic_ ? AddStyleReward(style_sum, style_steps) : envs_->rewards(),
                         envs_->dones(), envs_->time_outs());
    for (const EpisodeStats& e : envs_->finished()) {
      ++log.episodes;
      log.mean_return += e.total_return;
      log.mean_length += e.length;
      log.stunts_triggered += e.stunts_triggered;
      log.stunts_succeeded += e.stunts_succeeded;
      log.falls += e.falls;
      driving_steps += e.driving_steps;
      log.speed_error += e.speed_error_sum;
      log.yaw_rate_error += e.yaw_rate_error_sum;
      for (std::size_t k = 0; k < e.term_sums.size(); ++k) log.mean_terms[k] += e.term_sums[k];
    }
  }
  ppo_->ComputeReturns(envs_->obs(), envs_->privileged());
  const PpoConfig& pc = config_.ppo;
  if (pc.final_max_noise_std > 0.0)  // the std bound's schedule, from the iteration alone
    ppo_->set_max_noise_std(pc.max_noise_std + (pc.final_max_noise_std - pc.max_noise_std) *
                                                   std::min(1.0, static_cast<double>(iteration_) /
                                                                     config_.runner.iterations));
  const auto t1 = Clock::now();
  log.ppo = ppo_->Update();
  if (critic_) {
    log.critic = UpdateCritic();
    log.style_reward = style_steps > 0 ? style_sum / style_steps : 0.0;
  }
  const auto t2 = Clock::now();

  // the iteration's numbers (of the whole job when data-parallel)
  if (comm_.distributed()) {
    std::vector<double> sums{static_cast<double>(log.episodes), log.mean_return, log.mean_length,
                             static_cast<double>(log.stunts_triggered),
                             static_cast<double>(log.stunts_succeeded), static_cast<double>(log.falls),
                             static_cast<double>(driving_steps), log.speed_error, log.yaw_rate_error};
    sums.insert(sums.end(), log.mean_terms.begin(), log.mean_terms.end());
    comm_.Sum(sums);
    driving_steps = static_cast<int>(sums[6]);
    log.speed_error = sums[7];
    log.yaw_rate_error = sums[8];
    log.episodes = static_cast<int>(sums[0]);
    log.mean_return = sums[1];
    log.mean_length = sums[2];
    log.stunts_triggered = static_cast<int>(sums[3]);
    log.stunts_succeeded = static_cast<int>(sums[4]);
    log.falls = static_cast<int>(sums[5]);
    std::copy(sums.begin() + 9, sums.end(), log.mean_terms.begin());
  }
  const std::int64_t steps = static_cast<std::int64_t>(config_.ppo.steps_per_env) *
                             config_.runner.num_envs * comm_.size();
  env_steps_ += steps;
  ++iteration_;
  log.iteration = iteration_;
  log.env_steps = env_steps_;
  log.collect_s = std::chrono::duration<double>(t1 - t0).count();
  log.update_s = std::chrono::duration<double>(t2 - t1).count();
  log.steps_per_s = static_cast<double>(steps) / (log.collect_s + log.update_s);
  if (log.episodes > 0) {
    log.mean_return /= log.episodes;
    log.mean_length /= log.episodes;
    for (double& t : log.mean_terms) t /= log.episodes;
  }
  if (driving_steps > 0) {
    log.speed_error /= driving_steps;
    log.yaw_rate_error /= driving_steps;
  }
  log.stunt_success_rate =
      log.stunts_triggered > 0 ? static_cast<double>(log.stunts_succeeded) / log.stunts_triggered : 0.0;
  UpdateCurriculum(log);
  log.curriculum_level = level_;
  log.comm_s = comm_.comm_seconds() - comm_s0;
  log.comm_bytes = comm_.comm_bytes() - comm_b0;
  return log;
}

void OnPolicyRunner::Learn(const std::atomic<bool>* stop,
                           const std::function<void(const IterationLog&)>& on_iteration) {
  const auto start = std::chrono::steady_clock::now();
  const bool writer = comm_.rank() == 0;  // data-parallel: rank 0 alone writes
  std::ofstream log_file;
  if (writer) {
    common::WriteFileAtomic(dir_ + "/config.yaml", FormatTrainConfig(config_));
    log_file.open(dir_ + "/log.jsonl", std::ios::app);
    if (!log_file) throw std::runtime_error(dir_ + "/log.jsonl: cannot write the training log");
  }
  const auto& names = RewardTermNames();
  while (iteration_ < config_.runner.iterations) {
    const IterationLog it = RunIteration();
    // one JSON line per iteration, every reward term included
    nlohmann::json j;
    j["iteration"] = it.iteration;
    j["env_steps"] = it.env_steps;
    j["steps_per_s"] = it.steps_per_s;
    j["collect_s"] = it.collect_s;
    j["update_s"] = it.update_s;
    j["episodes"] = it.episodes;
    j["mean_return"] = it.mean_return;
    j["mean_length"] = it.mean_length;
    j["stunts_triggered"] = it.stunts_triggered;
    j["stunts_succeeded"] = it.stunts_succeeded;
    j["stunt_success_rate"] = it.stunt_success_rate;
    j["falls"] = it.falls;
    j["curriculum_level"] = it.curriculum_level;
    j["driving_phase"] = it.driving_phase;
    j["speed_error"] = it.speed_error;
    j["yaw_rate_error"] = it.yaw_rate_error;
    if (it.curriculum_eval) j["curriculum_eval_success"] = *it.curriculum_eval;
    for (std::size_t k = 0; k < names.size(); ++k) j["reward/" + names[k]] = it.mean_terms[k];
    j["ppo/surrogate"] = it.ppo.surrogate;
    j["ppo/value_loss"] = it.ppo.value_loss;
    j["ppo/entropy"] = it.ppo.entropy;
    j["ppo/kl"] = it.ppo.kl;
    j["ppo/clip_fraction"] = it.ppo.clip_fraction;
    j["ppo/learning_rate"] = it.ppo.learning_rate;
    j["ppo/grad_norm"] = it.ppo.grad_norm;
    j["ppo/mean_std"] = it.ppo.mean_std;
    if (config_.ppo.symmetry_coef > 0.0) j["ppo/symmetry"] = it.ppo.symmetry;
    if (comm_.distributed()) {
      j["mpi/ranks"] = comm_.size();
      j["mpi/comm_s"] = it.comm_s;
      j["mpi/comm_bytes"] = it.comm_bytes;
    }
    if (critic_) {
      j["wasabi/style_reward"] = it.style_reward;
      j["wasabi/critic_loss"] = it.critic.total;
      j["wasabi/gradient_penalty"] = it.critic.penalty;
      j["wasabi/d_reference"] = it.critic.d_reference;
      j["wasabi/d_policy"] = it.critic.d_policy;
    }
    if (writer) log_file << j.dump() << "\n" << std::flush;
    if (on_iteration && writer) on_iteration(it);

    const bool periodic = iteration_ % config_.runner.checkpoint_every == 0;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bool out_of_time = config_.runner.time_budget_s > 0 && elapsed >= config_.runner.time_budget_s;
    bool stopped = stop != nullptr && stop->load();
    if (comm_.distributed()) {  // every rank stops at the same iteration
      double flags[2] = {out_of_time ? 1.0 : 0.0, stopped ? 1.0 : 0.0};
      comm_.Sum(flags);
      out_of_time = flags[0] > 0.0;
      stopped = flags[1] > 0.0;
    }
    if (writer && (periodic || out_of_time || stopped || iteration_ == config_.runner.iterations)) {
      SaveCheckpoint(dir_ + "/checkpoint.bin");
      SavePolicy(ExportPolicy(), dir_ + "/policy.bin");
    }
    if (out_of_time || stopped) return;
  }
}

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
  p.Put(level_);
  p.Put(window_triggered_);
  p.Put(window_succeeded_);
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
    constexpr int kHeadingInputs = Obs::Size(true, false) - Obs::Size(false, false);
    if (networks_only && config_.task.observations.heading &&
        static_cast<int>(actor.mean.size()) + kHeadingInputs == m.num_obs()) {
      InsertInputs(actor, m.actor, Obs::kHeading, kHeadingInputs);
      InsertInputs(critic, m.critic, Obs::kHeading, kHeadingInputs);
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
      return;
    }
    iteration_ = iteration;
    env_steps_ = env_steps;
    GetAdam(p, ppo_->actor_optimizer());
    GetAdam(p, ppo_->critic_optimizer());
    GetAdam(p, ppo_->std_optimizer());
    ppo_->set_learning_rate(p.Get<double>());
    ppo_->rng().set_state(p.Get<std::array<std::uint64_t, 4>>());
    level_ = p.Get<double>();
    window_triggered_ = p.Get<int>();
    window_succeeded_ = p.Get<int>();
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
      CheckAllRead(p, payload.size(), path);
    }
    last_checkpoint_ = iteration_;
  } catch (const TruncatedError&) {
    throw common::ConfigError(path + ": truncated: the checkpoint ends early");
  } catch (const std::invalid_argument& e) {
    throw common::ConfigError(path + ": does not fit this configuration: " + e.what());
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

// the reference transitions of the stunt at the current curriculum level
void OnPolicyRunner::BuildReference() {
  const StuntSpec at_level = StuntAtLevel(*stunt_, config_.task.curriculum, level_);
  reference_transitions_ =
      TimeIndexedReference(at_level, config_.task.wasabi.interval_s).Transitions(policy_dt_);
}

// the rewards of the last step with the style reward added where the step made a style
// transition: style weight x the running-normalized D x dt; keeps the transitions for the
// critic's update
std::span<const float> OnPolicyRunner::AddStyleReward(double& style_sum, int& style_steps) {
  const std::span<const float> env_rewards = envs_->rewards();
  rewards_.assign(env_rewards.begin(), env_rewards.end());
  const auto valid = envs_->style_valid();
  const std::span<const float> style = envs_->style();
  const int ns = StyleState::kTransition;
  std::vector<int> rows;
  for (std::size_t k = 0; k < valid.size(); ++k)
    if (valid[k]) rows.push_back(static_cast<int>(k));
  if (rows.empty()) return rewards_;
  MatF x(ns, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const float* src = style.data() + static_cast<std::size_t>(rows[j]) * ns;
    x.col(static_cast<Eigen::Index>(j)) = Eigen::Map<const VecF>(src, ns);
    policy_transitions_.insert(policy_transitions_.end(), src, src + ns);
  }
  MatF d = critic_->Evaluate(x).transpose();  // 1 x B
  MatF normalized = d;
  style_normalizer_.Apply(normalized);
  style_normalizer_.Update(d);
  const double w = config_.wasabi.style * policy_dt_;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const double r = w * static_cast<double>(normalized(0, static_cast<Eigen::Index>(j)));
    rewards_[static_cast<std::size_t>(rows[j])] += static_cast<float>(r);
    style_sum += r;
  }
  style_steps += static_cast<int>(rows.size());
  return rewards_;
}

// a few Adam steps on the Wasserstein loss with the gradient penalty: the iteration's policy
// transitions (a random batch of them) against all the reference transitions
CriticLoss OnPolicyRunner::UpdateCritic() {
  const int ns = StyleState::kTransition;
  const auto n = static_cast<int>(policy_transitions_.size() / static_cast<std::size_t>(ns));
  CriticLoss loss;
  if (n == 0) return loss;
  const Eigen::Map<const MatF> all(policy_transitions_.data(), ns, n);
  const int batch = std::min(n, config_.wasabi.batch);
  // an Eigen vector, aligned like Eigen's own: a std::vector's varying 16/32-byte alignment
  // changes the vectorized sums in the last bit and would break bit-exact resumes
  VecF grad(critic_->num_params());
  MatF policy(ns, batch);
  for (int e = 0; e < config_.wasabi.epochs; ++e) {
    for (int j = 0; j < batch; ++j)
      policy.col(j) = all.col(batch == n ? j : critic_rng_.UniformInt(0, n - 1));
    loss = critic_->Loss(policy, reference_transitions_, config_.wasabi.gradient_penalty,
                         std::span<float>(grad.data(), static_cast<std::size_t>(grad.size())));
    for (float g : grad)
      if (!std::isfinite(g)) throw NonFiniteError("the Wasserstein critic's gradient is not finite");
    critic_adam_.Step(critic_->mlp().params(),
                      std::span<const float>(grad.data(), static_cast<std::size_t>(grad.size())),
                      static_cast<float>(config_.wasabi.learning_rate));
  }
  policy_transitions_.clear();
  return loss;
}

Policy OnPolicyRunner::ExportPolicy() const {
  const ActorCritic& m = ppo_->model();
  Policy p;
  p.actor = m.actor;
  p.normalizer = m.actor_normalizer;
  p.log_std = m.log_std;
  p.stunt = stunt_->name;
  p.stunt_file = stunt_file_;
  p.config_yaml = FormatTrainConfig(config_);
  p.iterations = iteration_;
  p.env_steps = env_steps_;
  return p;
}

}  // namespace rl
