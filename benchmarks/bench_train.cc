// Training throughput of `umv train` at the default configuration (configs/train.yaml) on
// 2 threads: env steps/s with the PPO update included (`env_steps_per_s`), the share of an
// iteration spent in the update (`update_fraction`), and the env-only rate of the same
// environments stepped by a fixed random policy in the same run (`env_only_steps_per_s`).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "rl/random.h"
#include "rl/runner.h"

#ifndef UMV_SOURCE_DIR
#define UMV_SOURCE_DIR "."
#endif

namespace {

rl::TrainConfig DefaultConfig() {
  rl::TrainConfig c = rl::LoadTrainConfig(std::string(UMV_SOURCE_DIR) + "/configs/train.yaml");
  c.runner.threads = 2;
  return c;
}

// state.range(0): 1 = configs/train.yaml as it is; 0 = the same without the symmetry loss
// (ppo.symmetry_coef 0), for its cost side by side
void BM_TrainIteration(benchmark::State& state) {
  rl::TrainConfig config = DefaultConfig();
  if (state.range(0) == 0) config.ppo.symmetry_coef = 0.0;
  const auto dir = std::filesystem::temp_directory_path() / "umv_bench_train";
  std::filesystem::remove_all(dir);
  rl::OnPolicyRunner runner(config, std::string(UMV_SOURCE_DIR) + "/stunts/minihop.yaml",
                            umv::UmvParams{}, dir.string());
  double collect = 0.0, update = 0.0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const rl::IterationLog it = runner.RunIteration();
    collect += it.collect_s;
    update += it.update_s;
    steps += static_cast<std::int64_t>(config.ppo.steps_per_env) * config.runner.num_envs;
  }
  state.SetItemsProcessed(steps);
  state.counters["env_steps_per_s"] = static_cast<double>(steps) / (collect + update);
  state.counters["update_fraction"] = update / (collect + update);

  // the same environments without the policy: a fixed random action per step
  rl::VecEnv& envs = runner.envs();
  rl::Rng rng(3);
  std::vector<float> actions(static_cast<std::size_t>(envs.num_envs() * envs.num_actions()));
  const int env_steps = 50;
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < env_steps; ++s) {
    for (float& a : actions) a = static_cast<float>(rng.Uniform(-1.0, 1.0));
    envs.Step(actions);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.counters["env_only_steps_per_s"] = env_steps * envs.num_envs() / seconds;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_TrainIteration)
    ->ArgName("symmetry")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(8);

}  // namespace

BENCHMARK_MAIN();
