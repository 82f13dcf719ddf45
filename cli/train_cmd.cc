// umv train: PPO training of one stunt's policy (driving mode plus stunt mode), with a
// progress line, a JSON-lines log, atomic checkpoints, Ctrl-C / SIGTERM checkpointing and
// bit-exact --resume.
#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/fields.h"
#include "common/output.h"
#include "rl/runner.h"
#include "umv_model/params.h"

namespace {

namespace fs = std::filesystem;

// set by SIGINT/SIGTERM; the runner checks it after each iteration (a signal handler can
// only reach a lock-free global)
std::atomic<bool> g_stop_requested{false};
extern "C" void RequestStop(int) { g_stop_requested = true; }

struct TrainOptions {
  std::string stunt, out, config = "configs/train.yaml", params, resume, init_from, baseline;
  double interval = 0.0;
  int envs = 0, iterations = 0, seed = -1, threads = 0, checkpoint_every = 0;
  double time_budget = -1.0;
  bool driving_only = false;
};

std::string Duration(double s) {
  if (s < 0 || !std::isfinite(s)) return "?";
  const long t = static_cast<long>(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

// the options that cannot go together, refused with the fix
void CheckTrainOptions(const TrainOptions& o) {
  const bool resuming = !o.resume.empty();
  const std::string dir = resuming ? o.resume : o.out;
  if (resuming && (!o.stunt.empty() || !o.out.empty()))
    throw common::ConfigError("umv train: --resume DIR continues a run; do not give --stunt or --out");
  if (!resuming && (o.stunt.empty() || o.out.empty()))
    throw common::ConfigError("umv train: give --stunt FILE and --out DIR (or --resume DIR)");
  if (resuming && !o.init_from.empty())
    throw common::ConfigError("umv train: --init-from starts a new run; a resumed run (--resume " +
                              o.resume + ") already has its networks");
  if (resuming && (!o.baseline.empty() || o.interval > 0.0))
    throw common::ConfigError("umv train --resume " + o.resume +
                              ": the method is the run's own; do not give --baseline or --interval");
  if (o.interval > 0.0 && o.baseline.empty())
    throw common::ConfigError("umv train: --interval is the baseline's; add --baseline wasabi");
  if (resuming && (o.seed >= 0 || o.envs > 0 || o.driving_only))
    throw common::ConfigError("umv train --resume " + dir +
                              ": --seed, --envs and --driving-only are the run's own (see " + dir +
                              "/config.yaml); only --iterations, --time-budget, --threads and "
                              "--checkpoint-every can change");
}

// what the run is: a new one from the options, or the one saved in DIR; then the command
// line's overrides of the common knobs
struct RunSetup {
  rl::TrainConfig config;
  std::string stunt, params_file;
};
RunSetup SetUpRun(const TrainOptions& o, const std::string& dir, bool resuming, bool writer) {
  RunSetup s{{}, o.stunt, o.params};
  if (resuming) {
    const std::string run = common::ReadFile(dir + "/run.json", "the run description",
                                             "is " + dir + " a run directory of umv train?",
                                             common::kTextFileLimit);
    const auto j = nlohmann::json::parse(run, nullptr, false);
    if (j.is_discarded() || !j.contains("stunt"))
      throw common::ConfigError(dir + "/run.json: not a run description (expected {\"stunt\": ...})");
    s.stunt = j["stunt"].get<std::string>();
    s.params_file = j.value("params", std::string());
    if (!fs::exists(dir + "/checkpoint.bin"))
      throw common::ConfigError(dir + ": no checkpoint yet (the run stopped before its first); "
                                "start it again with umv train --stunt " + s.stunt +
                                " --config " + dir + "/config.yaml --out " + dir);
    s.config = rl::LoadTrainConfig(dir + "/config.yaml");
  } else {
    // data-parallel: rank 0 alone checks and writes the run's files
    if (writer) common::CheckWritableFolder(dir, "umv train --out");
    if (writer && fs::exists(dir + "/checkpoint.bin"))
      throw common::ConfigError(dir + ": already holds a run; continue it with --resume " + dir +
                                " or choose another --out");
    s.config = rl::LoadTrainConfig(o.config);
    // a run stopped before its first checkpoint left nothing to resume: it starts afresh
    if (writer && fs::exists(dir + "/log.jsonl")) {
      fmt::print("{}: a run stopped before its first checkpoint; starting afresh\n", dir);
      fs::remove(dir + "/log.jsonl");
    }
  }
  rl::TrainOverrides over;
  over.envs = o.envs;
  over.iterations = o.iterations;
  over.seed = o.seed;
  over.threads = o.threads;
  over.checkpoint_every = o.checkpoint_every;
  over.time_budget_s = o.time_budget;
  over.driving_only = o.driving_only;
  over.baseline = !o.baseline.empty();  // wasabi, the one --baseline allows
  over.interval_s = o.interval;
  rl::ApplyOverrides(over, s.config);
  return s;
}

// the live line of an iteration: progress, speed, ETA, return, tracking, the stunt's success,
// the curriculum's level (the phase) and, for the baseline, its critic
std::string ProgressLine(const rl::IterationLog& it, const rl::RunnerConfig& r, double remaining,
                         bool critic, bool tty) {
  return fmt::format("{}it {}/{} {}| {:.1f}k steps/s | ETA {} | return {:.2f} | len {:.0f} | v err "
                   "{:.2f} w err {:.2f} | stunt {:.0f}% ({}/{}){} | lr {:.1e}{}",
                   tty ? "\r" : "", it.iteration, r.iterations,
                   it.driving_phase ? "driving phase " : "", it.steps_per_s / 1e3,
                   Duration(remaining), it.mean_return, it.mean_length, it.speed_error,
                   it.yaw_rate_error, 100.0 * it.stunt_success_rate, it.stunts_succeeded,
                   it.stunts_triggered,
                   (it.curriculum_level < 1.0 ? fmt::format(" | level {:.4g}", it.curriculum_level)
                                               : std::string()) +
                       (it.curriculum_eval ? fmt::format(" | eval {:.0f}%", 100.0 * *it.curriculum_eval)
                                           : std::string()) +
                       (critic ? fmt::format(" | style {:+.3f} D {:+.2f}/{:+.2f}",
                                                      it.style_reward, it.critic.d_reference,
                                                      it.critic.d_policy)
                                        : std::string()),
                   it.ppo.learning_rate, tty ? "   " : "\n");
}

void RunTrain(const TrainOptions& o) {
  CheckTrainOptions(o);
  const bool resuming = !o.resume.empty();
  const bool writer = rl::Communicator::World().rank() == 0;
  const std::string dir = resuming ? o.resume : o.out;
  auto [config, stunt, params_file] = SetUpRun(o, dir, resuming, writer);
  const auto& r = config.runner;
  const umv::UmvParams params = umv::LoadParamsOrDefaults(params_file);

  rl::OnPolicyRunner runner(config, stunt, params, dir);
  if (resuming) {
    runner.Resume();
    fmt::print("resumed {} at iteration {} ({} env steps)\n", dir, runner.iteration(),
               runner.env_steps());
  } else {
    if (!o.init_from.empty()) {
      runner.InitFrom(o.init_from + "/checkpoint.bin");
      fmt::print("networks and normalizers from {}/checkpoint.bin\n", o.init_from);
    }
    nlohmann::json run = {{"stunt", stunt}, {"params", params_file}, {"init_from", o.init_from}};
    if (writer) common::WriteFileAtomic(dir + "/run.json", run.dump(2) + "\n");
  }
  const int ranks = rl::Communicator::World().size();
  if (ranks > 1)
    fmt::print("data-parallel over {} MPI ranks: {} envs each, {} in all\n", ranks, r.num_envs,
               ranks * r.num_envs);
  fmt::print("training {} on {} envs, {} threads, {} iterations of {} steps; log {}/log.jsonl\n",
             runner.ExportPolicy().stunt, r.num_envs, r.threads, r.iterations,
             config.ppo.steps_per_env, dir);

  std::signal(SIGINT, RequestStop);
  std::signal(SIGTERM, RequestStop);
  const bool tty = isatty(STDOUT_FILENO) != 0;
  double rate = 0.0;  // smoothed env steps/s for the ETA
  try {
    runner.Learn(&g_stop_requested, [&](const rl::IterationLog& it) {
      rate = rate == 0.0 ? it.steps_per_s : 0.9 * rate + 0.1 * it.steps_per_s;
      const double remaining = static_cast<double>(r.iterations - it.iteration) *
                               config.ppo.steps_per_env * r.num_envs / rate;
      fmt::print("{}", ProgressLine(it, r, remaining, runner.critic() != nullptr, tty));
      std::fflush(stdout);
    });
  } catch (const rl::NonFiniteError& e) {
    const std::string last =
        runner.last_checkpoint() < 0
            ? "there is no checkpoint yet; start again with a lower ppo.learning_rate"
            : "the last good checkpoint is " + dir + "/checkpoint.bin (iteration " +
                  std::to_string(runner.last_checkpoint()) +
                  "); lower ppo.learning_rate or check the task config, then --resume " + dir;
    throw std::runtime_error(std::string(e.what()) + " at iteration " +
                             std::to_string(runner.iteration() + 1) +
                             "; nothing was written for it: " + last);
  }
  if (tty) fmt::print("\n");
  if (g_stop_requested)
    fmt::print("stopped at iteration {}: checkpoint written; continue with umv train --resume {}\n",
               runner.iteration(), dir);
  else
    fmt::print("done: {} iterations, {} env steps; policy {}/policy.bin\n", runner.iteration(),
               runner.env_steps(), dir);
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  auto* cmd = app.add_subcommand(
      "train", "Train one stunt's policy (driving and stunt mode) with PPO; Ctrl-C checkpoints");
  cmd->add_option("--stunt", o->stunt, "stunt file, e.g. stunts/minihop.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "run directory to create (config, log, checkpoint, policy)");
  cmd->add_option("--resume", o->resume, "continue the run in this directory, bit for bit")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--init-from", o->init_from,
                  "start the networks from this run directory's checkpoint (same network sizes); "
                  "fine-tuning, or one stunt from another one's run (LargeHop from MiniHop)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--config", o->config, "training configuration (task, ppo, runner)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--params", o->params, "UMV parameter file; default: built in")
      ->check(CLI::ExistingFile);
  cmd->add_option("--envs", o->envs, "override runner.num_envs")->check(CLI::Range(1, 65536));
  cmd->add_option("--iterations", o->iterations, "override runner.iterations (with --resume: "
                                                 "the new total)")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed", o->seed, "override runner.seed")->check(CLI::Range(0, 2147483647));
  cmd->add_option("--threads", o->threads, "override runner.threads")->check(CLI::Range(1, 256));
  cmd->add_option("--checkpoint-every", o->checkpoint_every, "override runner.checkpoint_every")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--time-budget", o->time_budget,
                  "override runner.time_budget_s: stop with a checkpoint after this many seconds")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_flag("--driving-only", o->driving_only, "never trigger the stunt (driving mode only)");
  cmd->add_option("--baseline", o->baseline,
                  "train the WASABI-style time-indexed baseline instead of LineRides "
                  "(sets task.method)")
      ->check(CLI::IsMember({"wasabi"}));
  cmd->add_option("--interval", o->interval,
                  "with --baseline: seconds between reference waypoints (task.wasabi.interval_s; "
                  "sets the average speed)")
      ->check(CLI::Range(0.005, 10.0));
  cmd->callback([o] { RunTrain(*o); });
}
