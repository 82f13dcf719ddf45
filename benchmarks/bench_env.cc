// Environment throughput of the LineRides task on the UMV: VecEnv steps/s for 256
// environments on 2 threads with a fixed random policy, beside the raw physics ceiling
// measured in the same run (2 threads stepping bare UMV physics, divided by the physics
// steps of one env step). BM_VecEnvStep reports their quotient as `ceiling_fraction` and
// the resident memory per environment as `bytes_per_env`.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "rl/guideline.h"
#include "rl/random.h"
#include "rl/robots/umv_robot.h"
#include "rl/tasks/lineride.h"
#include "rl/thread_pool.h"
#include "rl/vec_env.h"

#ifndef UMV_SOURCE_DIR
#define UMV_SOURCE_DIR "."
#endif

namespace {

constexpr int kNumEnvs = 256;
constexpr int kThreads = 2;

// physics steps per second of 2 threads on bare UMVs, set by BM_UmvPhysicsCeiling
std::atomic<double> g_physics_rate{0.0};

// heap bytes in use (glibc), so that memory freed by earlier cases does not hide growth
double HeapBytes() { return static_cast<double>(mallinfo2().uordblks); }

// the same random policy for both cases: uniform actions in [-1, 1], 64 steps drawn ahead
std::vector<std::vector<float>> RandomActions() {
  rl::Rng rng(7);
  std::vector<std::vector<float>> actions(64, std::vector<float>(kNumEnvs * 4));
  for (auto& step : actions)
    for (auto& a : step) a = static_cast<float>(rng.Uniform(-1.0, 1.0));
  return actions;
}

// bare physics under the same policy: kNumEnvs UMVs whose targets are the task's action
// mapping of the random actions, each world `decimation` steps in a row as one env step
// does, restored when it falls; kThreads threads
void BM_UmvPhysicsCeiling(benchmark::State& state) {
  const rl::TaskConfig config;
  std::vector<std::unique_ptr<umv::UmvSim>> sims;
  for (int i = 0; i < kNumEnvs; ++i) sims.push_back(std::make_unique<umv::UmvSim>(umv::UmvParams{}));
  const umv::UmvState start = sims[0]->Snapshot();
  const umv::Action nominal = sims[0]->NominalAction(0.0);
  const int decimation = sims[0]->params().sim.decimation;
  const auto actions = RandomActions();
  rl::ThreadPool pool(kThreads);
  std::int64_t steps = 0;
  std::size_t k = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const auto& step = actions[k++ % actions.size()];
    pool.ParallelFor(kNumEnvs, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) {
        auto& sim = *sims[static_cast<std::size_t>(i)];
        umv::Action target = nominal;
        for (std::size_t j = 0; j < 4; ++j)
          target[j] += config.actions.scale[j] * step[static_cast<std::size_t>(i) * 4 + j];
        sim.SetAction(target);
        for (int n = 0; n < decimation; ++n) (void)sim.PhysicsStep();
        if (sim.BodyTouchedGround()) sim.Restore(start);
      }
    });
    steps += static_cast<std::int64_t>(kNumEnvs) * decimation;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  g_physics_rate = static_cast<double>(steps) / seconds;
  state.SetItemsProcessed(steps);
}
BENCHMARK(BM_UmvPhysicsCeiling)->UseRealTime()->Unit(benchmark::kMillisecond);

// the task: kNumEnvs LineRides environments (MiniHop) on kThreads threads, random actions
void BM_VecEnvStep(benchmark::State& state) {
  const auto stunt = std::make_shared<const rl::StuntSpec>(
      rl::LoadStunt(std::string(UMV_SOURCE_DIR) + "/stunts/minihop.yaml"));
  const rl::TaskConfig config;
  const double before = HeapBytes();
  rl::VecEnv envs(
      kNumEnvs,
      [&](int) -> std::unique_ptr<rl::Env> {
        return std::make_unique<rl::LineRideEnv>(
            std::make_unique<rl::UmvRobot>(umv::UmvParams{}), stunt, config);
      },
      kThreads, 42);
  const double bytes_per_env = (HeapBytes() - before) / kNumEnvs;

  const auto actions = RandomActions();
  std::int64_t steps = 0;
  std::size_t k = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    envs.Step(actions[k++ % actions.size()]);
    steps += kNumEnvs;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double env_rate = static_cast<double>(steps) / seconds;
  state.SetItemsProcessed(steps);
  state.counters["env_steps_per_s"] = env_rate;
  state.counters["bytes_per_env"] = bytes_per_env;
  const int decimation = umv::UmvParams{}.sim.decimation;
  if (g_physics_rate > 0) {
    const double ceiling = g_physics_rate / decimation;  // env steps/s if physics were all
    state.counters["ceiling_env_steps_per_s"] = ceiling;
    state.counters["ceiling_fraction"] = env_rate / ceiling;
  }
}
BENCHMARK(BM_VecEnvStep)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
