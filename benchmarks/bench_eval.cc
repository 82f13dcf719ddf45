// Evaluation throughput (umv eval, umv report): stunt attempts per minute of one policy on
// 2 threads, 3 consecutive stunts per episode with driving between them, domain
// randomization on, for the shipped LineRides MiniHop policy and a shipped WASABI-style
// baseline beside it in the same run. The floor is 1000 attempts per minute.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "rl/evaluation.h"
#include "rl/runner.h"

#ifndef UMV_SOURCE_DIR
#define UMV_SOURCE_DIR "."
#endif

namespace {

void Evaluate(benchmark::State& state, const std::string& relative) {
  const std::string path = std::string(UMV_SOURCE_DIR) + "/" + relative;
  if (!std::filesystem::exists(path)) {
    state.SkipWithError((path + " is not there").c_str());
    return;
  }
  const rl::Policy policy = rl::LoadPolicy(path);
  const rl::StuntSpec stunt = rl::LoadStunt(std::string(UMV_SOURCE_DIR) + "/" + policy.stunt_file);
  const rl::TaskConfig task = rl::PolicyTask(policy, path);
  rl::EvalConfig config;
  config.episodes = 20;
  config.threads = 2;
  std::int64_t attempts = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const rl::EvalResult r = rl::Evaluate(policy, stunt, task, umv::UmvParams{}, config);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    attempts += r.attempts;
    benchmark::DoNotOptimize(r.success_rate);
  }
  state.counters["attempts_per_min"] = 60.0 * static_cast<double>(attempts) / seconds;
}

void BM_EvaluateLineRides(benchmark::State& state) { Evaluate(state, "policies/minihop/policy.bin"); }
void BM_EvaluateBaseline(benchmark::State& state) {
  Evaluate(state, "policies/baselines/wasabi_minihop_0.06/policy.bin");
}
BENCHMARK(BM_EvaluateLineRides)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EvaluateBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
