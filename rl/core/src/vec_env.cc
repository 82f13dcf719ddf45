#include "rl/vec_env.h"

#include <stdexcept>

#include "rl/random.h"

namespace rl {

VecEnv::VecEnv(int num_envs, const Factory& make_env, int num_threads, std::uint64_t seed,
               int first_env)
    : pool_(num_threads), first_env_(first_env), seed_(seed) {
  if (num_envs < 1) throw std::invalid_argument("VecEnv: num_envs must be >= 1");
  envs_.resize(static_cast<std::size_t>(num_envs));
  // build in parallel: each world is independent
  pool_.ParallelFor(num_envs, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) envs_[static_cast<std::size_t>(i)] = make_env(i);
  });
  const Env& e = *envs_[0];
  num_obs_ = e.num_obs();
  num_privileged_ = e.num_privileged();
  num_actions_ = e.num_actions();
  num_style_ = e.num_style();
  const auto n = static_cast<std::size_t>(num_envs);
  episodes_.assign(n, 0);
  obs_.assign(n * static_cast<std::size_t>(num_obs_), 0.0f);
  privileged_.assign(n * static_cast<std::size_t>(num_privileged_), 0.0f);
  rewards_.assign(n, 0.0f);
  dones_.assign(n, 0);
  time_outs_.assign(n, 0);
  style_.assign(n * static_cast<std::size_t>(num_style_), 0.0f);
  style_valid_.assign(num_style_ > 0 ? n : 0, 0);
  done_stats_.resize(n);
  Reset();
}

void VecEnv::ObserveInto(std::size_t k) {
  const auto no = static_cast<std::size_t>(num_obs_);
  const auto np = static_cast<std::size_t>(num_privileged_);
  envs_[k]->Observe(std::span<float>(obs_).subspan(k * no, no),
                    std::span<float>(privileged_).subspan(k * np, np));
}

void VecEnv::ResetEnv(int i) {
  const auto k = static_cast<std::size_t>(i);
  envs_[k]->Reset(DeriveSeed(seed_, static_cast<std::size_t>(first_env_) + k, episodes_[k]++));
  ObserveInto(k);
}

void VecEnv::Reset() {
  pool_.ParallelFor(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) ResetEnv(i);
  });
  finished_.clear();
}

void VecEnv::Step(std::span<const float> actions) {
  const auto na = static_cast<std::size_t>(num_actions_);
  if (actions.size() != envs_.size() * na)
    throw std::invalid_argument("VecEnv::Step: expected " + std::to_string(envs_.size() * na) +
                                " actions (num_envs x num_actions), got " +
                                std::to_string(actions.size()));
  pool_.ParallelFor(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const EnvStep s = envs_[k]->Step(actions.subspan(k * na, na));
      rewards_[k] = s.reward;
      dones_[k] = s.done() ? 1 : 0;
      time_outs_[k] = s.time_out ? 1 : 0;
      if (num_style_ > 0) {
        const auto ns = static_cast<std::size_t>(num_style_);
        style_valid_[k] = envs_[k]->StyleTransition(std::span<float>(style_).subspan(k * ns, ns)) ? 1 : 0;
      }
      if (s.done()) {
        done_stats_[k] = envs_[k]->episode();
        ResetEnv(i);
      } else {
        ObserveInto(k);
      }
    }
  });
  // gather in environment order, on one thread: the same order whatever the threads
  finished_.clear();
  for (std::size_t k = 0; k < envs_.size(); ++k)
    if (dones_[k]) finished_.push_back(done_stats_[k]);
}

void VecEnv::SetDifficulty(double level) {
  for (const auto& e : envs_) e->SetDifficulty(level);
}

void VecEnv::SaveState(BinaryWriter& out) const {
  out.Put<std::uint64_t>(envs_.size());
  out.PutVector(episodes_);
  out.PutVector(obs_);
  out.PutVector(privileged_);
  for (const auto& e : envs_) e->SaveState(out);
}

void VecEnv::LoadState(BinaryReader& in) {
  const auto n = in.Get<std::uint64_t>();
  if (n != envs_.size())
    throw std::invalid_argument("VecEnv::LoadState: the state has " + std::to_string(n) +
                                " environments, this run " + std::to_string(envs_.size()));
  episodes_ = in.GetVector<std::uint64_t>();
  obs_ = in.GetVector<float>();
  privileged_ = in.GetVector<float>();
  for (auto& e : envs_) e->LoadState(in);
  finished_.clear();
}

}  // namespace rl
