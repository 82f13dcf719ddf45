#include "rl/runner.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/memory.h"
#include "rl/binary_io.h"
#include "rl/evaluation.h"
#include "rl/robots/registry.h"
#include "rl/tasks/lineride.h"

namespace rl {
namespace {

namespace fs = std::filesystem;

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

// a finished episode into the iteration's sums
void AddEpisode(const EpisodeStats& e, IterationLog& log, int& driving_steps) {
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

// data-parallel: every rank's sums become the job's
void SumOverRanks(const Communicator& comm, IterationLog& log, int& driving_steps) {
  std::vector<double> sums{static_cast<double>(log.episodes), log.mean_return, log.mean_length,
                           static_cast<double>(log.stunts_triggered),
                           static_cast<double>(log.stunts_succeeded), static_cast<double>(log.falls),
                           static_cast<double>(driving_steps), log.speed_error, log.yaw_rate_error};
  sums.insert(sums.end(), log.mean_terms.begin(), log.mean_terms.end());
  comm.Sum(sums);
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

// sums to means: per episode, per driving step, per triggered stunt
void FinishMeans(int driving_steps, IterationLog& log) {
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
}

}  // namespace

OnPolicyRunner::OnPolicyRunner(const TrainConfig& config, const std::string& stunt_file,
                               const umv::UmvParams& params, const std::string& dir)
    : config_(config),
      stunt_file_(stunt_file),
      dir_(dir),
      stunt_(std::make_shared<const StuntSpec>(LoadStunt(stunt_file))),
      curriculum_(config.task.curriculum),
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
        return std::make_unique<LineRideEnv>(MakeRobot(params), stunt, task,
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
  if (config_.ppo.advantages_by_mode) {
    const int mode = envs_->env(0).ModeEntry();
    if (mode < 0)
      throw common::ConfigError("ppo.advantages_by_mode: this task has one mode; set it to false");
    ppo_->SetModeEntry(mode);
  }
  actions_.assign(static_cast<std::size_t>(r.num_envs * envs_->num_actions()), 0.0f);
  envs_->SetDifficulty(curriculum_.level());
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

// the curriculum's rule (rl/tasks/curriculum.h) on this iteration's stunts, or on an
// evaluation when one is due: umv eval's protocol (the mean action, no exploration noise) on
// seeds of its own
void OnPolicyRunner::UpdateCurriculum(IterationLog& log) {
  bool changed = false;
  if (curriculum_.EvaluationDue(iteration_)) {
    EvalConfig e;
    e.episodes = config_.task.curriculum.eval_episodes;
    e.seed = DeriveSeed(static_cast<std::uint64_t>(config_.runner.seed), 0xEC,
                        static_cast<std::uint64_t>(iteration_));
    e.threads = config_.runner.threads;
    e.level = curriculum_.level();
    // data-parallel: the episodes are spread over the ranks and rank 0 alone has the result
    double rate[1] = {Evaluate(ExportPolicy(), *stunt_, config_.task, params_, e).success_rate};
    if (comm_.distributed()) {
      if (comm_.rank() != 0) rate[0] = 0.0;
      comm_.Sum(rate);
    }
    log.curriculum_eval = rate[0];
    changed = curriculum_.AddEvaluation(rate[0]);
  } else if (!curriculum_.evaluates()) {
    changed = curriculum_.AddStunts(log.stunts_triggered, log.stunts_succeeded);
  }
  if (changed) SetLevel(curriculum_.level());
}

void OnPolicyRunner::SetLevel(double level) {
  envs_->SetDifficulty(level);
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
    for (const EpisodeStats& e : envs_->finished()) AddEpisode(e, log, driving_steps);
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
  if (comm_.distributed()) SumOverRanks(comm_, log, driving_steps);
  const std::int64_t steps = static_cast<std::int64_t>(config_.ppo.steps_per_env) *
                             config_.runner.num_envs * comm_.size();
  env_steps_ += steps;
  ++iteration_;
  log.iteration = iteration_;
  log.env_steps = env_steps_;
  log.collect_s = std::chrono::duration<double>(t1 - t0).count();
  log.update_s = std::chrono::duration<double>(t2 - t1).count();
  log.steps_per_s = static_cast<double>(steps) / (log.collect_s + log.update_s);
  FinishMeans(driving_steps, log);
  UpdateCurriculum(log);
  log.curriculum_level = curriculum_.level();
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

// the reference transitions of the stunt at the current curriculum level
void OnPolicyRunner::BuildReference() {
  const StuntSpec at_level = StuntAtLevel(*stunt_, config_.task.curriculum, curriculum_.level());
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
