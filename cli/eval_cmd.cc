// umv eval: in-process evaluation of a policy on its stunt, 3 consecutive stunts per
// episode as in the paper, printed and optionally written as JSON.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <memory>

#include "common/fields.h"
#include "common/output.h"
#include "rl/distributed.h"
#include "rl/evaluation.h"
#include "rl/runner.h"

namespace {

struct EvalOptions {
  std::string policy, stunt, json, params, record, task_override;
  rl::EvalConfig config;
  bool no_randomization = false;
  bool driving = false;
};

void PrintDriving(const EvalOptions& o, const rl::DrivingEvalResult& r) {
  fmt::print("{}: driving test, {} episodes of {:.0f} s, falls {}\n", o.policy, r.episodes,
             r.seconds, r.falls);
  fmt::print("  tracking error (mean |measured - command| after {:.0f} s of each leg): speed "
             "{:.3f} m/s, yaw rate {:.3f} rad/s, boing {:.3f} rad\n",
             rl::kDrivingSettleS, r.mean_speed_error, r.mean_yaw_rate_error,
             r.mean_posture_error);
  fmt::print("  rear-wheel gain (actor's wheel target per m/s of speed command, 1 = direct): "
             "{:.2f}\n", r.rear_wheel_gain);
  fmt::print("  {:<24} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>6} {:>5}\n", "leg", "v_cmd",
             "v_mean", "v_err", "w_cmd", "w_mean", "w_err", "rho_err", "gain", "falls");
  for (const rl::DrivingLegResult& l : r.legs)
    fmt::print("  {:<24} {:>7.2f} {:>7.2f} {:>7.3f} {:>7.2f} {:>7.2f} {:>7.3f} {:>7.3f} {:>6.2f} {:>5}\n",
               l.leg.name, l.leg.speed, l.mean_speed, l.speed_error, l.leg.yaw_rate,
               l.mean_yaw_rate, l.yaw_rate_error, l.posture_error, l.rear_wheel_gain, l.falls);
}

void RunEval(const EvalOptions& o) {
  const rl::Policy policy = rl::LoadPolicy(o.policy);
  const std::string stunt_file = o.stunt.empty() ? policy.stunt_file : o.stunt;
  if (stunt_file.empty())
    throw common::ConfigError(o.policy + ": names no stunt file; give --stunt FILE");
  const rl::StuntSpec stunt = rl::LoadStunt(stunt_file);
  // the task as the policy was trained on it, or with the override's keys over it
  rl::TaskConfig task = rl::PolicyTask(policy, o.policy);
  if (!o.task_override.empty()) task = rl::OverrideTask(task, o.task_override);
  const umv::UmvParams params = umv::LoadParamsOrDefaults(o.params);
  rl::EvalConfig config = o.config;
  config.randomize = !o.no_randomization;
  config.record = !o.record.empty();
  if (o.driving && config.record)
    throw common::ConfigError("umv eval: --record works with stunt evaluations, not --driving");
  if (!o.json.empty()) common::CheckWritableFile(o.json, "umv eval --json");
  if (config.record) common::CheckWritableFile(o.record, "umv eval --record");
  if (o.driving) {
    const rl::DrivingEvalResult d =
        rl::EvaluateDriving(policy, stunt, task, params, config, rl::DefaultDrivingSequence());
    if (rl::Communicator::World().rank() != 0) return;  // under mpirun: rank 0 has the result
    PrintDriving(o, d);
    if (!o.json.empty()) {
      common::WriteFileAtomic(o.json, d.ToJson(o.policy));
      fmt::print("written {}\n", o.json);
    }
    return;
  }
  const rl::EvalResult r = rl::Evaluate(policy, stunt, task, params, config);
  if (rl::Communicator::World().rank() != 0) return;  // under mpirun: rank 0 has the result

  fmt::print("{} on {}{}: {} episodes, {} stunts triggered\n", o.policy, stunt.name,
             config.level < 1.0 ? fmt::format(" at curriculum level {:.4g}", config.level) : "",
             r.episodes, r.attempts);
  fmt::print("  success rate {:.1f}% ({} of {}), mean score {:.2f} of {}; scores 0/1/2/3: "
             "{}/{}/{}/{}\n",
             100.0 * r.success_rate, r.successes, r.attempts, r.mean_score,
             config.stunts_per_episode, r.score_histogram[0], r.score_histogram[1],
             r.score_histogram[2], r.score_histogram[3]);
  if (r.successes > 0) {
    fmt::print("  successful stunts: apex {:.3f} m, airborne {:.3f} m, {:.2f} s, guideline "
               "distance mean {:.3f} m max {:.3f} m\n",
               r.mean_apex_height, r.mean_airborne_length, r.mean_duration,
               r.mean_guideline_distance, r.max_guideline_distance);
    fmt::print("  heading change {:.1f} deg, pitch rotation {:.1f} deg; rear wheel sideways "
               "slip: peak {:.2f} m/s, slid {:.3f} m, slip angle peak {:.1f} deg\n",
               r.mean_final_yaw_deg, r.mean_pitch_rotation_deg, r.mean_rear_slip_max,
               r.mean_rear_slip_distance, r.mean_rear_slip_angle_max_deg);
  }
  if (r.failed_measured > 0)
    fmt::print("  failed stunts ({}) up to the failure: apex {:.3f} m, heading change {:.1f} deg, "
               "pitch rotation {:.1f} deg\n",
               r.failed_measured, r.failed_mean_apex_height, r.failed_mean_final_yaw_deg,
               r.failed_mean_pitch_rotation_deg);
  if (r.pitch_samples > 0)
    fmt::print("  pitch at 15 cm before landing: mean {:.1f} deg (min {:.1f}, max {:.1f}, {} "
               "stunts)\n",
               r.mean_pitch_at_15cm_deg, r.min_pitch_at_15cm_deg, r.max_pitch_at_15cm_deg,
               r.pitch_samples);
  fmt::print("  driving: speed error {:.3f} m/s, yaw-rate error {:.3f} rad/s, falls {}\n",
             r.mean_speed_error, r.mean_yaw_rate_error, r.falls);
  for (const auto& [reason, n] : r.failures) fmt::print("  failed: {} x{}\n", reason, n);
  if (!r.failures_by_waypoint.empty()) {
    fmt::print("  failed heading for waypoint:");
    for (const auto& [w, n] : r.failures_by_waypoint) fmt::print(" {} x{}", w, n);
    fmt::print("\n");
  }
  if (!o.json.empty()) {
    common::WriteFileAtomic(o.json, r.ToJson(o.policy, stunt));
    fmt::print("written {}\n", o.json);
  }
  if (config.record) {
    rl::Recording rec = r.recording;
    rec.source = o.policy;
    rl::WriteRecording(o.record, rec);
    fmt::print("written {} ({} episodes; umv replay {} --out replay.html)\n", o.record,
               rec.episodes.size(), o.record);
  }
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  auto* cmd = app.add_subcommand(
      "eval", "Evaluate a policy: 3 consecutive stunts per episode, driving between them");
  cmd->add_option("--policy", o->policy, "policy file (policy.bin of a run)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--stunt", o->stunt, "stunt file; default: the one the policy was trained on")
      ->check(CLI::ExistingFile);
  cmd->add_option("--episodes", o->config.episodes, "episodes")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--stunts-per-episode", o->config.stunts_per_episode, "triggers per episode")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--seed", o->config.seed, "evaluation seed (use one not used in training)")
      ->capture_default_str();
  cmd->add_option("--threads", o->config.threads, "worker threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--params", o->params, "UMV parameter file; default: built in")
      ->check(CLI::ExistingFile);
  cmd->add_option("--level", o->config.level,
                  "curriculum level to run the stunt at, with the policy's curriculum settings "
                  "(the training log's 'level'); 1 = the stunt file")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  cmd->add_flag("--no-randomization", o->no_randomization, "evaluate without domain randomization");
  cmd->add_option("--task-override", o->task_override,
                  "YAML file whose task: keys replace the policy's own (an ablation: one "
                  "randomization row off, another floor, another delay unit)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--driving", o->driving,
                "run the 50 s driving test instead (cruise, accelerate, turns, track-stand, "
                "backward, boing posture; the stunt is never triggered)");
  cmd->add_option("--json", o->json, "write the results as JSON to this file");
  cmd->add_option("--record", o->record,
                  "record every episode (body poses, joints, mode, waypoints, stunt events) to "
                  "this file, for umv replay (JSON lines, see rl/recording.h)");
  cmd->callback([o] { RunEval(*o); });
}
