// Data-parallel PPO over MPI, run with `mpirun -np 2`: two ranks of N environments update
// like one process of 2N (the same networks, action std and observation statistics after a
// rollout and its update, to floating-point tolerance), and both ranks hold the same weights.
#include <gtest/gtest.h>

#include <cmath>

#include "rl/distributed.h"
#include "rl/ppo.h"

namespace rl {
namespace {

constexpr int kNo = 5, kNp = 3, kNa = 2, kN = 8, kT = 6;

// a deterministic synthetic rollout: observations, rewards and dones of global env g at step t
float ObsValue(int g, int t, int i) {
  return static_cast<float>(std::sin(1.3 * g + 0.7 * t + 0.9 * i) * (1.0 + 0.1 * i));
}
float Reward(int g, int t) { return static_cast<float>(std::cos(0.5 * g + 0.3 * t)); }
bool Done(int g, int t) { return t == 3 && g % 3 == 0; }

PpoConfig Config() {
  PpoConfig c;
  c.steps_per_env = kT;
  c.epochs = 2;
  c.mini_batches = 1;  // full batches: the same samples whatever the shuffle
  return c;
}

// runs one rollout of `envs` environments starting at global index `first` and its update
void RollOutAndUpdate(Ppo& ppo, int first, int envs) {
  std::vector<float> obs(static_cast<std::size_t>(envs * kNo)), priv(static_cast<std::size_t>(envs * kNp)),
      actions(static_cast<std::size_t>(envs * kNa)), rewards(static_cast<std::size_t>(envs));
  std::vector<std::uint8_t> dones(static_cast<std::size_t>(envs)), time_outs(static_cast<std::size_t>(envs), 0);
  auto fill = [&](int t) {
    for (int n = 0; n < envs; ++n) {
      for (int i = 0; i < kNo; ++i) obs[static_cast<std::size_t>(n * kNo + i)] = ObsValue(first + n, t, i);
      for (int i = 0; i < kNp; ++i) priv[static_cast<std::size_t>(n * kNp + i)] = ObsValue(first + n, t, 10 + i);
    }
  };
  for (int t = 0; t < kT; ++t) {
    fill(t);
    ppo.Act(obs, priv, actions);
    for (int n = 0; n < envs; ++n) {
      rewards[static_cast<std::size_t>(n)] = Reward(first + n, t) + 0.1f * actions[static_cast<std::size_t>(n * kNa)];
      dones[static_cast<std::size_t>(n)] = Done(first + n, t);
    }
    ppo.ProcessEnvStep(rewards, dones, time_outs);
  }
  fill(kT);
  ppo.ComputeReturns(obs, priv);
  ppo.Update();
}

double MaxDiff(std::span<const float> a, std::span<const float> b) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(static_cast<double>(a[k]) - b[k]));
  return m;
}

TEST(MpiPpoTest, TwoRanksUpdateLikeOneProcessWithAllTheEnvironments) {
  const Communicator& comm = Communicator::World();
  ASSERT_EQ(comm.size(), 2) << "run with mpirun -np 2";
  Ppo dist(kN, kNo, kNp, kNa, Config(), 5, 1);
  dist.SetDistributed(comm, comm.rank() * kN, 77);
  RollOutAndUpdate(dist, comm.rank() * kN, kN);

  // every rank holds the same weights: rank 0's minus rank 1's sums to zero
  std::vector<float> signed_params(dist.model().actor.params().begin(), dist.model().actor.params().end());
  for (float& v : signed_params) v *= comm.rank() == 0 ? 1.0f : -1.0f;
  comm.Sum(signed_params);
  for (float v : signed_params) ASSERT_NEAR(v, 0.0f, 1e-6f);

  if (comm.rank() != 0) return;
  // the reference: one process with both ranks' environments, the same per-environment noise
  const Communicator single;
  Ppo ref(2 * kN, kNo, kNp, kNa, Config(), 5, 1);
  ref.SetDistributed(single, 0, 77);
  RollOutAndUpdate(ref, 0, 2 * kN);
  const ActorCritic &a = dist.model(), &b = ref.model();
  // the update moved the weights, and both moved them the same way
  Ppo untouched(kN, kNo, kNp, kNa, Config(), 5, 1);
  EXPECT_GT(MaxDiff(a.actor.params(), untouched.model().actor.params()), 1e-4);
  EXPECT_LT(MaxDiff(a.actor.params(), b.actor.params()), 2e-5);
  EXPECT_LT(MaxDiff(a.critic.params(), b.critic.params()), 2e-5);
  EXPECT_LT(MaxDiff(std::span<const float>(a.log_std.data(), kNa), std::span<const float>(b.log_std.data(), kNa)), 2e-6);
  EXPECT_DOUBLE_EQ(a.actor_normalizer.count(), b.actor_normalizer.count());
  EXPECT_LT((a.actor_normalizer.mean() - b.actor_normalizer.mean()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.critic_normalizer.var() - b.critic_normalizer.var()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_DOUBLE_EQ(dist.learning_rate(), ref.learning_rate());
}

}  // namespace
}  // namespace rl

int main(int argc, char** argv) {
  rl::InitDistributed(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  if (rl::Communicator::World().rank() != 0)  // one report, from rank 0
    delete ::testing::UnitTest::GetInstance()->listeners().Release(
        ::testing::UnitTest::GetInstance()->listeners().default_result_printer());
  const int code = RUN_ALL_TESTS();
  rl::FinalizeDistributed();
  return code;
}
