#include "rl/ppo.h"

#include <malloc.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <numeric>

namespace rl {
namespace {

using RowMajorMap = Eigen::Map<const MatF>;

bool AllFinite(std::span<const float> v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

// Networks run on blocks of this many samples (columns), spread over the threads; fixed,
// so that every product and every sum (taken in block order) is the same whatever the
// thread count.
constexpr int kLossBlock = 256;

// glibc serves allocations above 128 KB (a 40 x 1536 mini-batch, a layer's activations)
// with mmap and returns them with munmap, so every temporary cost page faults and the
// kernel's zeroing: the update ran 7x slower. Keep such blocks in the heap instead.
void KeepLargeBlocksInTheHeap() {
  static std::once_flag once;
  std::call_once(once, [] {
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  });
}

}  // namespace

common::Fields PpoFields(PpoConfig& c, const std::string& p) {
  common::Fields f;
  f.push_back({p + "actor_hidden", &c.actor_hidden, 1, 4096, "-", "actor hidden layer sizes (ELU)"});
  f.push_back({p + "critic_hidden", &c.critic_hidden, 1, 4096, "-", "critic hidden layer sizes (ELU)"});
  f.push_back({p + "init_noise_std", &c.init_noise_std, 1e-3, 10.0, "-", "initial action standard deviation"});
  f.push_back({p + "max_noise_std", &c.max_noise_std, 1e-3, 100.0, "-", "action standard deviation upper bound"});
  f.push_back({p + "final_max_noise_std", &c.final_max_noise_std, 0.0, 100.0, "-", "that bound at the run's last iteration, falling linearly from max_noise_std (ours; 0 = constant)"});
  f.push_back({p + "min_noise_std", &c.min_noise_std, 0.0, 100.0, "-", "action standard deviation lower bound, 0 = none"});
  f.push_back({p + "steps_per_env", &c.steps_per_env, 1, 10000, "-", "rollout steps per environment and iteration"});
  f.push_back({p + "epochs", &c.epochs, 1, 100, "-", "passes over each rollout"});
  f.push_back({p + "mini_batches", &c.mini_batches, 1, 1024, "-", "mini-batches per epoch"});
  f.push_back({p + "clip", &c.clip, 0.0, 1.0, "-", "surrogate and value clipping"});
  f.push_back({p + "gamma", &c.gamma, 0.0, 1.0, "-", "discount"});
  f.push_back({p + "lambda", &c.lambda, 0.0, 1.0, "-", "GAE lambda"});
  f.push_back({p + "value_coef", &c.value_coef, 0.0, 1e3, "-", "value loss weight"});
  f.push_back({p + "entropy_coef", &c.entropy_coef, 0.0, 1.0, "-", "entropy bonus weight"});
  f.push_back({p + "learning_rate", &c.learning_rate, 1e-7, 1.0, "-", "initial learning rate"});
  f.push_back({p + "schedule", common::BindEnum(&c.schedule, {"adaptive", "fixed"}), 0, 0, "-", "adaptive (from the KL) or fixed"});
  f.push_back({p + "desired_kl", &c.desired_kl, 1e-6, 1.0, "-", "target KL of the adaptive schedule"});
  f.push_back({p + "lr_factor", &c.lr_factor, 1.0, 10.0, "-", "adaptive schedule step"});
  f.push_back({p + "lr_min", &c.lr_min, 1e-8, 1.0, "-", "adaptive schedule lower bound"});
  f.push_back({p + "lr_max", &c.lr_max, 1e-8, 1.0, "-", "adaptive schedule upper bound"});
  f.push_back({p + "max_grad_norm", &c.max_grad_norm, 1e-6, 1e6, "-", "gradient-norm clipping"});
  f.push_back({p + "clipped_value_loss", &c.clipped_value_loss, 0, 0, "-", "clip the value loss"});
  f.push_back({p + "normalize_advantages", &c.normalize_advantages, 0, 0, "-", "normalize advantages per rollout"});
  f.push_back({p + "advantages_by_mode", &c.advantages_by_mode, 0, 0, "-", "normalize the driving-mode and the stunt-mode advantages apart (ours)"});
  f.push_back({p + "normalize_observations", &c.normalize_observations, 0, 0, "-", "empirical observation normalization"});
  f.push_back({p + "symmetry_coef", &c.symmetry_coef, 0.0, 1e3, "-", "symmetry loss weight: the mirrored driving observation gives the mirrored action (ours; 0 = off)"});
  return f;
}

void ValidatePpoConfig(const PpoConfig& c, const std::string& origin) {
  if (c.init_noise_std > c.max_noise_std)
    throw common::ConfigError(origin + ": ppo.init_noise_std (" +
                              common::FormatNumber(c.init_noise_std) +
                              ") must not exceed ppo.max_noise_std (" +
                              common::FormatNumber(c.max_noise_std) + ")");
  if (c.min_noise_std > c.max_noise_std)
    throw common::ConfigError(origin + ": ppo.min_noise_std (" +
                              common::FormatNumber(c.min_noise_std) +
                              ") must not exceed ppo.max_noise_std (" +
                              common::FormatNumber(c.max_noise_std) + ")");
}

double AdaptLearningRate(double lr, double kl, const PpoConfig& c) {
  if (kl > 2.0 * c.desired_kl) return std::max(c.lr_min, lr / c.lr_factor);
  if (kl < 0.5 * c.desired_kl && kl > 0.0) return std::min(c.lr_max, lr * c.lr_factor);
  return lr;
}

double MeanGaussianKl(const MatF& mean_old, const VecF& log_std_old, const MatF& mean_new,
                      const VecF& log_std_new) {
  const Eigen::ArrayXf var_old = (2.0f * log_std_old.array()).exp();
  const Eigen::ArrayXf inv_var_new = (-2.0f * log_std_new.array()).exp();
  const float base = (log_std_new - log_std_old).sum() +
                     0.5f * (var_old * inv_var_new).sum() -
                     0.5f * static_cast<float>(log_std_old.size());
  const Eigen::ArrayXXf diff2 = (mean_old - mean_new).array().square();
  const double quad = (diff2.colwise() * (0.5f * inv_var_new)).sum();
  return base + quad / static_cast<double>(std::max<Eigen::Index>(1, mean_old.cols()));
}

void ComputeGae(int T, int N, std::span<const float> rewards, std::span<const std::uint8_t> dones,
                std::span<const float> values, std::span<const float> last_values, double gamma,
                double lambda, std::span<float> advantages, std::span<float> returns) {
  for (int n = 0; n < N; ++n) {
    double gae = 0.0;
    for (int t = T - 1; t >= 0; --t) {
      const auto k = static_cast<std::size_t>(t) * static_cast<std::size_t>(N) + static_cast<std::size_t>(n);
      const double next_value =
          t == T - 1 ? last_values[static_cast<std::size_t>(n)] : values[k + static_cast<std::size_t>(N)];
      const double not_done = dones[k] ? 0.0 : 1.0;
      const double delta = rewards[k] + gamma * next_value * not_done - values[k];
      gae = delta + gamma * lambda * not_done * gae;
      advantages[k] = static_cast<float>(gae);
      returns[k] = static_cast<float>(gae + values[k]);
    }
  }
}

ActorCritic::ActorCritic(int num_obs, int num_privileged, int num_actions, const PpoConfig& c,
                         Rng& rng) {
  std::vector<int> a = {num_obs};
  a.insert(a.end(), c.actor_hidden.begin(), c.actor_hidden.end());
  a.push_back(num_actions);
  std::vector<int> v = {num_obs + num_privileged};
  v.insert(v.end(), c.critic_hidden.begin(), c.critic_hidden.end());
  v.push_back(1);
  actor = Mlp(a);
  critic = Mlp(v);
  // rsl_rl's gains: sqrt(2) for hidden layers, 0.01 for the action mean, 1 for the value
  actor.InitOrthogonal(rng, std::sqrt(2.0f), 0.01f);
  critic.InitOrthogonal(rng, std::sqrt(2.0f), 1.0f);
  log_std = VecF::Constant(num_actions, static_cast<float>(std::log(c.init_noise_std)));
  actor_normalizer = Normalizer(num_obs);
  critic_normalizer = Normalizer(num_obs + num_privileged);
}

Ppo::Ppo(int num_envs, int num_obs, int num_privileged, int num_actions, const PpoConfig& config,
         std::uint64_t seed, int threads)
    : config_(config),
      schedule_((ValidatePpoConfig(config, "PPO configuration"), config.schedule)),
      num_envs_(num_envs),
      rng_(seed),
      pool_(threads),
      model_(num_obs, num_privileged, num_actions, config, rng_),
      actor_adam_(model_.actor.num_params()),
      critic_adam_(model_.critic.num_params()),
      std_adam_(num_actions),
      lr_(config.learning_rate),
      max_noise_std_(config.max_noise_std) {
  KeepLargeBlocksInTheHeap();  // before the rollout's buffers are allocated
  rollout_ = RolloutStorage(config.steps_per_env, num_envs, num_obs, num_privileged, num_actions);
}

void Ppo::SetDistributed(const Communicator& comm, int first_env, std::uint64_t seed) {
  comm_ = &comm;
  env_rngs_.clear();
  for (int n = 0; n < num_envs_; ++n)
    env_rngs_.emplace_back(DeriveSeed(seed, 0xA11, static_cast<std::uint64_t>(first_env + n)));
  comm.Broadcast(model_.actor.params());
  comm.Broadcast(model_.critic.params());
  comm.Broadcast(std::span<float>(model_.log_std.data(), static_cast<std::size_t>(model_.log_std.size())));
}

void Ppo::SetSymmetry(const MirrorSymmetry& symmetry) {
  if (static_cast<int>(symmetry.obs_sign.size()) != model_.num_obs() ||
      static_cast<int>(symmetry.action_sign.size()) != model_.num_actions() ||
      symmetry.gate >= model_.num_obs())
    throw std::invalid_argument("Ppo::SetSymmetry: the symmetry does not fit the networks");
  symmetry_ = symmetry;
}

void Ppo::SetModeEntry(int obs_index) {
  if (obs_index < -1 || obs_index >= model_.num_obs())
    throw std::invalid_argument("Ppo::SetModeEntry: entry " + std::to_string(obs_index) +
                                " is not in the observation");
  mode_entry_ = obs_index;
}

void Ppo::NormalizeInto(std::span<const float> rows, int width, const Normalizer& norm,
                        MatF& out) const {
  out = RowMajorMap(rows.data(), width, static_cast<Eigen::Index>(rows.size()) / width);
  if (config_.normalize_observations) norm.Apply(out);
}

void Ppo::Act(std::span<const float> obs, std::span<const float> privileged,
              std::span<float> actions) {
  if (rollout_.step >= config_.steps_per_env)
    throw std::logic_error("Ppo::Act: the rollout is full; call ComputeReturns and Update");
  const int N = num_envs_, no = model_.num_obs(), nc = model_.num_critic_obs();
  const int na = model_.num_actions(), np = nc - no;
  // the critic sees (obs, privileged) per environment
  MatF raw_obs = RowMajorMap(obs.data(), no, N);
  MatF raw_critic(nc, N);
  raw_critic.topRows(no) = raw_obs;
  raw_critic.bottomRows(np) = RowMajorMap(privileged.data(), np, N);
  if (config_.normalize_observations) {
    if (comm_) {
      model_.actor_normalizer.Update(raw_obs, *comm_);
      model_.critic_normalizer.Update(raw_critic, *comm_);
    } else {
      model_.actor_normalizer.Update(raw_obs);
      model_.critic_normalizer.Update(raw_critic);
    }
    model_.actor_normalizer.Apply(raw_obs);
    model_.critic_normalizer.Apply(raw_critic);
  }
  if (rollout_.step == 0) rollout_.log_std = model_.log_std;

  // batched inference in fixed blocks of columns, spread over the threads (fixed blocks:
  // the same products whatever the thread count, so the same bits)
  MatF mean(na, N), value(1, N);
  const int blocks = (N + kLossBlock - 1) / kLossBlock;
  pool_.ParallelFor(blocks, [&](int begin, int end) {
    for (int block = begin; block < end; ++block) {
      const int c0 = block * kLossBlock, n = std::min(kLossBlock, N - c0);
      MatF m, v;
      model_.actor.Forward(raw_obs.middleCols(c0, n), m);
      model_.critic.Forward(raw_critic.middleCols(c0, n), v);
      mean.middleCols(c0, n) = m;
      value.middleCols(c0, n) = v;
    }
  });

  // sample a = mean + std * eps, in environment order (one random stream, or one per
  // environment when data-parallel)
  const VecF std_dev = model_.log_std.array().exp();
  MatF a(na, N);
  for (int n = 0; n < N; ++n) {
    Rng& rng = env_rngs_.empty() ? rng_ : env_rngs_[static_cast<std::size_t>(n)];
    for (int k = 0; k < na; ++k) a(k, n) = mean(k, n) + std_dev(k) * static_cast<float>(rng.Normal());
  }
  if (!a.allFinite() || !std_dev.allFinite())
    throw NonFiniteError(!std_dev.allFinite() ? "the action std is not finite"
                                              : "an action is not finite (the actor's output)");
  const VecF logp = GaussianLogProb(a, mean, model_.log_std);

  // store the transition's half that is known now
  const auto s = static_cast<std::size_t>(rollout_.step) * static_cast<std::size_t>(N);
  std::copy_n(raw_obs.data(), raw_obs.size(), rollout_.obs.begin() + static_cast<std::ptrdiff_t>(s * static_cast<std::size_t>(no)));
  std::copy_n(raw_critic.data(), raw_critic.size(), rollout_.critic_obs.begin() + static_cast<std::ptrdiff_t>(s * static_cast<std::size_t>(nc)));
  std::copy_n(a.data(), a.size(), rollout_.actions.begin() + static_cast<std::ptrdiff_t>(s * static_cast<std::size_t>(na)));
  std::copy_n(mean.data(), mean.size(), rollout_.means.begin() + static_cast<std::ptrdiff_t>(s * static_cast<std::size_t>(na)));
  std::copy_n(logp.data(), N, rollout_.log_probs.begin() + static_cast<std::ptrdiff_t>(s));
  std::copy_n(value.data(), N, rollout_.values.begin() + static_cast<std::ptrdiff_t>(s));
  if (mode_entry_ >= 0)  // (the rollout's modes stay 0 otherwise)
    for (int n = 0; n < N; ++n)
      rollout_.modes[s + static_cast<std::size_t>(n)] =
          obs[static_cast<std::size_t>(n * no + mode_entry_)] >= 0.5f;
  std::copy_n(a.data(), a.size(), actions.begin());
}

void Ppo::ProcessEnvStep(std::span<const float> rewards, std::span<const std::uint8_t> dones,
                         std::span<const std::uint8_t> time_outs) {
  const auto s = static_cast<std::size_t>(rollout_.step) * static_cast<std::size_t>(num_envs_);
  for (std::size_t n = 0; n < static_cast<std::size_t>(num_envs_); ++n) {
    // time-out bootstrapping: the value of the state the episode was cut in
    const float boot = time_outs[n] ? static_cast<float>(config_.gamma) * rollout_.values[s + n] : 0.0f;
    rollout_.rewards[s + n] = rewards[n] + boot;
    rollout_.dones[s + n] = dones[n];
  }
  ++rollout_.step;
}

void Ppo::ComputeReturns(std::span<const float> obs, std::span<const float> privileged) {
  const int N = num_envs_, no = model_.num_obs(), nc = model_.num_critic_obs();
  MatF critic_in(nc, N);
  critic_in.topRows(no) = RowMajorMap(obs.data(), no, N);
  critic_in.bottomRows(nc - no) = RowMajorMap(privileged.data(), nc - no, N);
  if (config_.normalize_observations) model_.critic_normalizer.Apply(critic_in);
  MatF last;
  model_.critic.Forward(critic_in, last);
  const auto used = static_cast<std::size_t>(rollout_.step) * static_cast<std::size_t>(N);
  ComputeGae(rollout_.step, N, std::span<const float>(rollout_.rewards).first(used),
             std::span<const std::uint8_t>(rollout_.dones).first(used),
             std::span<const float>(rollout_.values).first(used),
             std::span<const float>(last.data(), static_cast<std::size_t>(N)), config_.gamma,
             config_.lambda, std::span<float>(rollout_.advantages).first(used),
             std::span<float>(rollout_.returns).first(used));
  if (config_.normalize_advantages && used > 1) NormalizeAdvantages(used);
}

// To mean 0 and standard deviation 1 over the rollout (every rank's when data-parallel), or
// per mode with advantages_by_mode; a mode with fewer than two samples takes the pooled
// statistics.
void Ppo::NormalizeAdvantages(std::size_t used) {
  std::vector<float>& adv = rollout_.advantages;
  struct Moments {
    double mean, std_dev, count;
  };
  // of the samples whose mode is `mode` (-1: all), over every rank
  auto moments = [&](int mode) {
    auto in = [&](std::size_t k) { return mode < 0 || rollout_.modes[k] == mode; };
    double sums[2] = {0.0, 0.0};
    for (std::size_t k = 0; k < used; ++k)
      if (in(k)) sums[0] += adv[k], sums[1] += 1.0;
    if (comm_) comm_->Sum(sums);
    const double mean = sums[0] / sums[1];
    double sq = 0.0;
    for (std::size_t k = 0; k < used; ++k)
      if (in(k)) sq += (adv[k] - mean) * (adv[k] - mean);
    if (comm_) comm_->Sum(std::span<double>(&sq, 1));
    return Moments{mean, std::sqrt(sq / (sums[1] - 1.0)) + 1e-8, sums[1]};
  };
  std::array<Moments, 2> m{};
  if (config_.advantages_by_mode && mode_entry_ >= 0) {
    m = {moments(0), moments(1)};
    if (m[0].count < 2.0 || m[1].count < 2.0) {
      const Moments pooled = moments(-1);
      for (Moments& g : m)
        if (g.count < 2.0) g = pooled;
    }
  } else {
    m[0] = m[1] = moments(-1);
  }
  for (std::size_t k = 0; k < used; ++k) {
    const Moments& g = m[rollout_.modes[k]];
    adv[k] = static_cast<float>((adv[k] - g.mean) / g.std_dev);
  }
}

MiniBatch Ppo::Gather(std::span<const int> indices) const {
  const int B = static_cast<int>(indices.size());
  const int no = model_.num_obs(), nc = model_.num_critic_obs(), na = model_.num_actions();
  MiniBatch b;
  b.obs.resize(no, B);
  b.critic_obs.resize(nc, B);
  b.actions.resize(na, B);
  b.old_mean.resize(na, B);
  b.old_log_prob.resize(B);
  b.old_value.resize(B);
  b.advantages.resize(B);
  b.returns.resize(B);
  b.old_log_std = rollout_.log_std;
  for (int j = 0; j < B; ++j) {
    const auto k = static_cast<std::size_t>(indices[static_cast<std::size_t>(j)]);
    b.obs.col(j) = Eigen::Map<const VecF>(rollout_.obs.data() + k * static_cast<std::size_t>(no), no);
    b.critic_obs.col(j) = Eigen::Map<const VecF>(rollout_.critic_obs.data() + k * static_cast<std::size_t>(nc), nc);
    b.actions.col(j) = Eigen::Map<const VecF>(rollout_.actions.data() + k * static_cast<std::size_t>(na), na);
    b.old_mean.col(j) = Eigen::Map<const VecF>(rollout_.means.data() + k * static_cast<std::size_t>(na), na);
    b.old_log_prob(j) = rollout_.log_probs[k];
    b.old_value(j) = rollout_.values[k];
    b.advantages(j) = rollout_.advantages[k];
    b.returns(j) = rollout_.returns[k];
  }
  if (symmetry_ && config_.symmetry_coef > 0.0) {
    // mirror in raw units: x = x_n sd + m, x' = S x, x'_n = (x' - m) / sd = S x_n + (S - 1) m / sd
    const MirrorSymmetry& sym = *symmetry_;
    VecF mean = VecF::Zero(no), sd = VecF::Ones(no);
    if (config_.normalize_observations) {
      mean = model_.actor_normalizer.mean().cast<float>();
      sd = (model_.actor_normalizer.var().array() + Normalizer::kEps).sqrt().cast<float>();
    }
    const Eigen::Map<const VecF> sign(sym.obs_sign.data(), no);
    const VecF offset = ((sign.array() - 1.0f) * mean.array() / sd.array()).matrix();
    b.mirror_obs = (b.obs.array().colwise() * sign.array()).matrix().colwise() + offset;
    b.mirror_weight.resize(B);
    for (int j = 0; j < B; ++j)
      b.mirror_weight(j) =
          sym.gate < 0 || b.obs(sym.gate, j) * sd(sym.gate) + mean(sym.gate) < 0.5f ? 1.0f : 0.0f;
  }
  return b;
}

namespace {

// one block of a mini-batch: its partial sums and gradients of the PPO loss
struct LossPartial {
  double surrogate = 0.0, value = 0.0, symmetry = 0.0;
  int clipped = 0;
  std::vector<float> actor_grad, critic_grad;
  VecF log_std_grad;
};

// the clipped surrogate of columns c0.. of the batch (mean: the actor's output for them), and
// its gradient through log pi(a | s): d loss / d mu into dmean, d loss / d log_std into p
void SurrogateBlock(const MiniBatch& batch, int c0, const MatF& mean, const VecF& log_std,
                    const Eigen::ArrayXf& inv_var, float clip, float inv_b, MatF& dmean,
                    LossPartial& p) {
  const int n = static_cast<int>(mean.cols());
  const MatF actions = batch.actions.middleCols(c0, n);
  const VecF logp = GaussianLogProb(actions, mean, log_std);
  const MatF diff = actions - mean;  // a - mu
  for (int j = 0; j < n; ++j) {
    const int g = c0 + j;
    const float adv = batch.advantages(g);
    const float ratio = std::exp(logp(j) - batch.old_log_prob(g));
    const float surr1 = -adv * ratio;
    const float surr2 = -adv * std::clamp(ratio, 1.0f - clip, 1.0f + clip);
    p.surrogate += std::max(surr1, surr2);
    if (ratio < 1.0f - clip || ratio > 1.0f + clip) ++p.clipped;
    // d max(surr1, surr2) / d logp: the unclipped branch is active, or nothing is
    const float g_logp = surr1 >= surr2 ? -adv * ratio * inv_b : 0.0f;
    // d logp / d mu = (a - mu) / var; d logp / d log_std = ((a - mu) / std)^2 - 1
    dmean.col(j) = g_logp * (diff.col(j).array() * inv_var).matrix();
    p.log_std_grad += g_logp * ((diff.col(j).array().square() * inv_var) - 1.0f).matrix();
  }
}

// symmetry: |mu(s') - S mu(s)|^2 of columns c0.., its gradient through both forward passes
// (the mirrored one's into p.actor_grad here, the other's added to dmean)
void SymmetryBlock(const Mlp& actor, const MiniBatch& batch, int c0, const MatF& mean,
                   const VecF& action_sign, float cs, float inv_b, MatF& dmean, LossPartial& p) {
  const int n = static_cast<int>(mean.cols());
  MlpCache mirror_cache;
  MatF mirror_mean;
  actor.Forward(batch.mirror_obs.middleCols(c0, n), mirror_mean, &mirror_cache);
  MatF dmirror(mirror_mean.rows(), n);
  for (int j = 0; j < n; ++j) {
    const float w = batch.mirror_weight(c0 + j);
    const VecF d = mirror_mean.col(j) - action_sign.cwiseProduct(mean.col(j));
    p.symmetry += w * d.squaredNorm();
    dmirror.col(j) = 2.0f * cs * w * inv_b * d;
    dmean.col(j) -= action_sign.cwiseProduct(dmirror.col(j));
  }
  actor.Backward(mirror_cache, dmirror, p.actor_grad);
}

// the value loss of columns c0..c0 + n (clipped squared error) and its gradient into p
void ValueBlock(const Mlp& critic, const MiniBatch& batch, int c0, int n, const PpoConfig& config,
                float inv_b, LossPartial& p) {
  const float clip = static_cast<float>(config.clip);
  const float cv = static_cast<float>(config.value_coef);
  MlpCache critic_cache;
  MatF value;
  critic.Forward(batch.critic_obs.middleCols(c0, n), value, &critic_cache);
  MatF dvalue(1, n);
  for (int j = 0; j < n; ++j) {
    const int g = c0 + j;
    const float v = value(0, j), ret = batch.returns(g), old = batch.old_value(g);
    const float unclipped = (v - ret) * (v - ret);
    float dv = 2.0f * (v - ret);
    float loss = unclipped;
    if (config.clipped_value_loss) {
      const float delta = v - old;
      const float vc = old + std::clamp(delta, -clip, clip);
      const float clipped = (vc - ret) * (vc - ret);
      if (clipped > unclipped) {
        loss = clipped;
        dv = delta > -clip && delta < clip ? 2.0f * (vc - ret) : 0.0f;
      }
    }
    p.value += loss;
    dvalue(0, j) = cv * dv * inv_b;
  }
  critic.Backward(critic_cache, dvalue, p.critic_grad);
}

}  // namespace

PpoLoss Ppo::EvaluateLoss(const MiniBatch& batch) const {
  const int B = static_cast<int>(batch.obs.cols());
  const float inv_b = 1.0f / static_cast<float>(B);
  const float clip = static_cast<float>(config_.clip);
  const VecF& log_std = model_.log_std;
  const Eigen::ArrayXf inv_var = (-2.0f * log_std.array()).exp();
  const int parts = (B + kLossBlock - 1) / kLossBlock;

  // per block: partial sums and gradients
  const bool mirror = batch.mirror_obs.size() > 0;
  const float cs = static_cast<float>(config_.symmetry_coef);
  VecF action_sign = VecF::Ones(model_.num_actions());
  if (mirror && symmetry_)
    action_sign = Eigen::Map<const VecF>(symmetry_->action_sign.data(), model_.num_actions());
  std::vector<LossPartial> partial(static_cast<std::size_t>(parts));
  MatF new_mean(model_.num_actions(), B);
  pool_.ParallelFor(parts, [&](int begin, int end) {
    for (int part = begin; part < end; ++part) {
      LossPartial& p = partial[static_cast<std::size_t>(part)];
      p.actor_grad.assign(static_cast<std::size_t>(model_.actor.num_params()), 0.0f);
      p.critic_grad.assign(static_cast<std::size_t>(model_.critic.num_params()), 0.0f);
      p.log_std_grad = VecF::Zero(log_std.size());
      const int c0 = part * kLossBlock;
      const int n = std::min(kLossBlock, B - c0);
      MlpCache actor_cache;
      MatF mean;
      model_.actor.Forward(batch.obs.middleCols(c0, n), mean, &actor_cache);
      MatF dmean(mean.rows(), n);
      SurrogateBlock(batch, c0, mean, log_std, inv_var, clip, inv_b, dmean, p);
      if (mirror) SymmetryBlock(model_.actor, batch, c0, mean, action_sign, cs, inv_b, dmean, p);
      model_.actor.Backward(actor_cache, dmean, p.actor_grad);
      new_mean.middleCols(c0, n) = mean;
      ValueBlock(model_.critic, batch, c0, n, config_, inv_b, p);
    }
  });

  // sum the blocks in order
  PpoLoss out;
  out.actor_grad.assign(static_cast<std::size_t>(model_.actor.num_params()), 0.0f);
  out.critic_grad.assign(static_cast<std::size_t>(model_.critic.num_params()), 0.0f);
  VecF log_std_grad = VecF::Zero(log_std.size());
  int clipped = 0;
  for (const LossPartial& p : partial) {
    out.surrogate += p.surrogate;
    out.value += p.value;
    out.symmetry += p.symmetry;
    clipped += p.clipped;
    for (std::size_t i = 0; i < out.actor_grad.size(); ++i) out.actor_grad[i] += p.actor_grad[i];
    for (std::size_t i = 0; i < out.critic_grad.size(); ++i) out.critic_grad[i] += p.critic_grad[i];
    log_std_grad += p.log_std_grad;
  }
  out.surrogate /= B;
  out.value /= B;
  out.symmetry /= B;
  out.entropy = GaussianEntropy(log_std);
  out.total = out.surrogate + config_.value_coef * out.value - config_.entropy_coef * out.entropy +
              (mirror ? config_.symmetry_coef * out.symmetry : 0.0);
  // the entropy bonus: d(-c_e H)/d log_std = -c_e for each dimension
  log_std_grad.array() -= static_cast<float>(config_.entropy_coef);
  out.log_std_grad.assign(log_std_grad.data(), log_std_grad.data() + log_std_grad.size());
  out.kl = MeanGaussianKl(batch.old_mean, batch.old_log_std, new_mean, log_std);
  out.clip_fraction = static_cast<double>(clipped) / B;
  return out;
}

PpoStats Ppo::Update() {
  const int total = rollout_.step * num_envs_;
  if (total == 0) throw std::logic_error("Ppo::Update: the rollout is empty");
  const int mb = std::max(1, total / config_.mini_batches);
  std::vector<int> indices(static_cast<std::size_t>(total));
  PpoStats stats;
  int updates = 0;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    std::iota(indices.begin(), indices.end(), 0);
    for (int i = total - 1; i > 0; --i)  // Fisher-Yates with our own stream
      std::swap(indices[static_cast<std::size_t>(i)],
                indices[static_cast<std::size_t>(rng_.UniformInt(0, i))]);
    for (int start = 0; start + mb <= total; start += mb) {
      const MiniBatch batch =
          Gather(std::span<const int>(indices).subspan(static_cast<std::size_t>(start), static_cast<std::size_t>(mb)));
      PpoLoss loss = EvaluateLoss(batch);
      if (comm_ && comm_->distributed()) {
        // the mean gradient and KL over the ranks' mini-batches (equal sizes)
        std::vector<float> flat;
        for (const auto* g : {&loss.actor_grad, &loss.critic_grad, &loss.log_std_grad})
          flat.insert(flat.end(), g->begin(), g->end());
        comm_->Sum(flat);
        const float inv = 1.0f / static_cast<float>(comm_->size());
        std::size_t at = 0;
        for (auto* g : {&loss.actor_grad, &loss.critic_grad, &loss.log_std_grad})
          for (float& v : *g) v = flat[at++] * inv;
        comm_->Sum(std::span<double>(&loss.kl, 1));
        loss.kl /= comm_->size();
      }
      if (!std::isfinite(loss.total) || !AllFinite(loss.actor_grad) ||
          !AllFinite(loss.critic_grad) || !AllFinite(loss.log_std_grad))
        throw NonFiniteError(!std::isfinite(loss.total) ? "the PPO loss is not finite"
                                                        : "a PPO gradient is not finite");
      if (schedule_ == LrSchedule::kAdaptive) lr_ = AdaptLearningRate(lr_, loss.kl, config_);

      // one gradient-norm clip over all parameters
      double norm2 = 0.0;
      for (const auto* g : {&loss.actor_grad, &loss.critic_grad, &loss.log_std_grad})
        for (float v : *g) norm2 += static_cast<double>(v) * v;
      const double norm = std::sqrt(norm2);
      if (norm > config_.max_grad_norm) {
        const float scale = static_cast<float>(config_.max_grad_norm / (norm + 1e-6));
        for (auto* g : {&loss.actor_grad, &loss.critic_grad, &loss.log_std_grad})
          for (float& v : *g) v *= scale;
      }
      const float lr = static_cast<float>(lr_);
      actor_adam_.Step(model_.actor.params(), loss.actor_grad, lr);
      critic_adam_.Step(model_.critic.params(), loss.critic_grad, lr);
      std_adam_.Step(std::span<float>(model_.log_std.data(), static_cast<std::size_t>(model_.log_std.size())),
                     loss.log_std_grad, lr);
      const float max_log_std = static_cast<float>(std::log(max_noise_std_));
      model_.log_std = model_.log_std.array().min(max_log_std);
      if (config_.min_noise_std > 0.0)
        model_.log_std = model_.log_std.array().max(static_cast<float>(std::log(config_.min_noise_std)));
      if (!model_.log_std.allFinite()) throw NonFiniteError("the action std became non-finite");

      stats.surrogate += loss.surrogate;
      stats.value_loss += loss.value;
      stats.symmetry += loss.symmetry;
      stats.entropy += loss.entropy;
      stats.kl += loss.kl;
      stats.clip_fraction += loss.clip_fraction;
      stats.grad_norm += norm;
      ++updates;
    }
  }
  const double u = std::max(1, updates);
  stats.surrogate /= u;
  stats.value_loss /= u;
  stats.symmetry /= u;
  stats.entropy /= u;
  stats.kl /= u;
  stats.clip_fraction /= u;
  stats.grad_norm /= u;
  stats.learning_rate = lr_;
  stats.mean_std = model_.log_std.array().exp().mean();
  rollout_.step = 0;
  return stats;
}

}  // namespace rl
