#include "rl/evaluation.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "common/fields.h"
#include "rl/binary_io.h"
#include "rl/distributed.h"
#include "rl/random.h"
#include "rl/robots/registry.h"
#include "rl/tasks/lineride.h"
#include "rl/thread_pool.h"

namespace rl {
namespace {

// what one episode produced
struct EpisodeOutcome {
  std::vector<StuntEvent> ends;  // kSucceeded / kFailed events
  int successes = 0;
  int attempts = 0;
  bool fell = false;
  EpisodeStats stats;
  std::vector<StuntTrajectory> paths;  // when config.trajectories > 0
  RecordedEpisode recorded;            // when config.record
};

EpisodeOutcome RunEpisode(const Policy& policy, const std::shared_ptr<const StuntSpec>& stunt,
                          const TaskConfig& task, const umv::UmvParams& params,
                          const EvalConfig& config, std::uint64_t seed) {
  LineRideOptions options;
  options.auto_trigger = false;  // the evaluation triggers
  options.time_limit = false;
  options.randomize = config.randomize;
  options.record_events = true;
  LineRideEnv env(MakeRobot(params), stunt, task, options);
  env.SetDifficulty(config.level);
  env.Reset(seed);
  Rng rng(DeriveSeed(seed, 0xE7A1));
  EnvActor actor;
  EpisodeOutcome out;
  EpisodeRecorder recorder;
  if (config.record) recorder.Begin(env, 0, seed);
  double next_trigger = rng.Uniform(task.episode.switch_s.min, task.episode.switch_s.max);
  double end_time = config.max_episode_s;
  while (env.time() < end_time) {
    const std::size_t events_before = env.events().size();
    // ask for a stunt after each driving interval (it starts once the trigger gate lets
    // it), until the episode's stunts are used up
    if (env.mode() == Mode::kDriving && out.attempts < config.stunts_per_episode &&
        env.time() >= next_trigger && !env.stunt_requested())
      env.RequestStunt();
    const std::span<const float> action = actor.Act(policy, env);
    const Mode before = env.mode();
    const bool record = config.trajectories > 0 && before == Mode::kStunt;
    if (record && out.paths.size() < static_cast<std::size_t>(out.attempts))
      out.paths.push_back({0, out.attempts - 1, false, {env.StuntPosition()}});  // the trigger
    const EnvStep s = env.Step(action);
    if (before == Mode::kDriving && env.mode() == Mode::kStunt) ++out.attempts;  // it started
    if (record) out.paths.back().points.push_back(env.StuntPosition());
    if (config.record)
      recorder.Step(env, std::span<const StuntEvent>(env.events()).subspan(events_before));
    if (s.terminated) break;
    if (before == Mode::kStunt && env.mode() == Mode::kDriving) {
      // a stunt ended well: drive a new interval, and after the last one, once more
      next_trigger = env.time() + rng.Uniform(task.episode.switch_s.min, task.episode.switch_s.max);
      if (out.attempts == config.stunts_per_episode) end_time = std::min(end_time, next_trigger);
    }
  }
  for (const StuntEvent& e : env.events())
    if (e.type == StuntEvent::Type::kSucceeded || e.type == StuntEvent::Type::kFailed)
      out.ends.push_back(e);
  for (const StuntEvent& e : out.ends)
    if (e.type == StuntEvent::Type::kSucceeded) {
      ++out.successes;
      if (static_cast<std::size_t>(e.attempt) < out.paths.size())
        out.paths[static_cast<std::size_t>(e.attempt)].success = true;
    }
  out.stats = env.episode();
  out.fell = out.stats.falls > 0;
  if (config.record)
    out.recorded = recorder.Finish(out.fell ? "fell" : env.time() >= end_time ? "done" : "terminated");
  return out;
}

// the sums of one episode of the driving test, per leg: |speed error|, |yaw-rate error|,
// |posture error|, steps, signed speed error, signed yaw-rate error, rear-wheel gain
using LegSums = std::array<double, 7>;

// How far the actor's rear-wheel target moves per m/s of speed command at the observation
// `obs`, all else held: the central difference over +-0.5 m/s of the command, in m/s of the
// wheel's rim speed (1 = the command passed straight through) [-].
double RearWheelGain(const Policy& policy, std::span<const float> obs, int speed_cmd,
                     double action_scale, double wheel_radius) {
  constexpr float kDv = 0.5f;
  MatF x(policy.num_obs(), 2), a;
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < policy.num_obs(); ++i) x(i, c) = obs[static_cast<std::size_t>(i)];
    x(speed_cmd, c) += c == 0 ? -kDv : kDv;
  }
  policy.Act(x, a);
  const int rear = policy.num_actions() - 1;
  return static_cast<double>(a(rear, 1) - a(rear, 0)) / (2.0 * kDv) * action_scale * wheel_radius;
}
struct DrivingOutcome {
  int fell_leg = -1;  // the leg it fell in, -1 if it did not
  std::vector<LegSums> legs;
};

DrivingOutcome RunDrivingEpisode(const Policy& policy, const std::shared_ptr<const StuntSpec>& stunt,
                                 const TaskConfig& task, const umv::UmvParams& params,
                                 const EvalConfig& config, const std::vector<DrivingLeg>& sequence,
                                 std::uint64_t seed) {
  LineRideOptions options;
  options.auto_trigger = false;
  options.auto_commands = false;
  options.time_limit = false;
  options.randomize = config.randomize;
  LineRideEnv env(MakeRobot(params), stunt, task, options);
  env.Reset(seed);
  EnvActor actor;
  DrivingOutcome out;
  out.legs.assign(sequence.size(), LegSums{});
  const double dt = env.robot().policy_dt();
  for (std::size_t l = 0; l < sequence.size() && out.fell_leg < 0; ++l) {
    const DrivingLeg& leg = sequence[l];
    env.SetCommand(DrivingCommand{leg.speed, leg.yaw_rate, leg.posture});
    const int steps = static_cast<int>(std::lround(leg.seconds / dt));
    for (int i = 0; i < steps; ++i) {
      const bool counted = (i + 1) * dt > kDrivingSettleS;
      const std::span<const float> action = actor.Act(policy, env);
      // on the observation the action was taken on
      // (the feed-forward passes the command straight through: gain 1 on top of the actor's)
      const double gain = counted ? RearWheelGain(policy, actor.obs(), env.obs_layout().speed_cmd,
                                                  task.actions.scale[3],
                                                  params.geometry.wheel_radius) +
                                        (task.actions.command_feedforward ? 1.0 : 0.0)
                                  : 0.0;
      if (env.Step(action).terminated) {
        out.fell_leg = static_cast<int>(l);
        break;
      }
      if (!counted) continue;
      const DrivingTracking& t = env.last_tracking();
      auto& sums = out.legs[l];
      sums[0] += std::abs(t.speed_error);
      sums[1] += std::abs(t.yaw_rate_error);
      sums[2] += 0.5 * (std::abs(t.posture_error[0]) + std::abs(t.posture_error[1]));
      sums[3] += 1.0;
      sums[4] += t.speed_error;
      sums[5] += t.yaw_rate_error;
      sums[6] += gain;
    }
  }
  return out;
}

// Runs episode e of [0, n) for this rank's share (every size-th from its rank; all of them in
// one process) over the threads. Data-parallel, the outcomes are gathered on rank 0
// (serialized by put / get), which then holds all n; the other ranks hold their own only.
template <class Outcome, class RunOne, class PutOne, class GetOne>
void RunEpisodes(int n, int threads, std::vector<Outcome>& outcomes, const RunOne& run, const PutOne& put,
                 const GetOne& get) {
  const Communicator& comm = Communicator::World();
  std::vector<int> mine;
  for (int e = comm.rank(); e < n; e += comm.size()) mine.push_back(e);
  ThreadPool pool(threads);
  pool.ParallelFor(static_cast<int>(mine.size()), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const int e = mine[static_cast<std::size_t>(i)];
      outcomes[static_cast<std::size_t>(e)] = run(e);
    }
  });
  if (!comm.distributed()) return;
  BinaryWriter w;
  w.Put<int>(static_cast<int>(mine.size()));
  for (int e : mine) {
    w.Put<int>(e);
    put(w, outcomes[static_cast<std::size_t>(e)]);
  }
  const std::vector<std::string> parts = comm.GatherToRoot(w.data());
  for (std::size_t r = 1; r < parts.size(); ++r) {
    BinaryReader rd(parts[r]);
    const int count = rd.Get<int>();
    for (int k = 0; k < count; ++k) {
      const int e = rd.Get<int>();
      outcomes[static_cast<std::size_t>(e)] = get(rd);
    }
  }
}

void PutOutcome(BinaryWriter& w, const EpisodeOutcome& o) {
  w.PutVector(o.ends);
  w.Put(o.successes);
  w.Put(o.attempts);
  w.Put(o.fell);
  const EpisodeStats& s = o.stats;
  w.Put(s.total_return);
  w.Put(s.length);
  w.PutVector(s.term_sums);
  w.Put(s.stunts_triggered);
  w.Put(s.stunts_succeeded);
  w.Put(s.falls);
  w.Put(s.time_out);
  w.Put(s.driving_steps);
  w.Put(s.speed_error_sum);
  w.Put(s.yaw_rate_error_sum);
  w.Put<std::uint64_t>(o.paths.size());
  for (const StuntTrajectory& t : o.paths) {
    w.Put(t.episode);
    w.Put(t.attempt);
    w.Put(t.success);
    w.Put<std::uint64_t>(t.points.size());
    for (const Vec3& p : t.points) w.PutArray(p.data(), 3);
  }
}

EpisodeOutcome GetOutcome(BinaryReader& r) {
  EpisodeOutcome o;
  o.ends = r.GetVector<StuntEvent>();
  o.successes = r.Get<int>();
  o.attempts = r.Get<int>();
  o.fell = r.Get<bool>();
  EpisodeStats& s = o.stats;
  s.total_return = r.Get<double>();
  s.length = r.Get<int>();
  s.term_sums = r.GetVector<double>();
  s.stunts_triggered = r.Get<int>();
  s.stunts_succeeded = r.Get<int>();
  s.falls = r.Get<int>();
  s.time_out = r.Get<bool>();
  s.driving_steps = r.Get<int>();
  s.speed_error_sum = r.Get<double>();
  s.yaw_rate_error_sum = r.Get<double>();
  const auto paths = r.Get<std::uint64_t>();
  for (std::uint64_t k = 0; k < paths; ++k) {
    StuntTrajectory t;
    t.episode = r.Get<int>();
    t.attempt = r.Get<int>();
    t.success = r.Get<bool>();
    const auto n = r.Get<std::uint64_t>();
    for (std::uint64_t i = 0; i < n; ++i) {
      Vec3 p;
      r.GetArray(p.data(), 3);
      t.points.push_back(p);
    }
    o.paths.push_back(std::move(t));
  }
  return o;
}

// one stunt's end into the sums: its failure by reason and waypoint, or its metrics
void AddStuntEnd(const StuntSpec& stunt, const StuntEvent& e, EvalResult& r) {
  if (e.type == StuntEvent::Type::kFailed) {
    ++r.failures[std::string(StuntFailureName(e.failure))];
    // the goal of the moment (the key's waypoint for a key-orientation failure)
    const int goal = e.failure == StuntFailure::kKeyOrientation
                         ? stunt.key_orientations[static_cast<std::size_t>(e.key)].waypoint
                         : e.waypoint;
    if (goal >= 0) ++r.failures_by_waypoint[goal + 1];
    ++r.failed_measured;
    r.failed_mean_apex_height += e.metrics.apex_height;
    r.failed_mean_final_yaw_deg += e.metrics.final_yaw_deg;
    r.failed_mean_pitch_rotation_deg += e.metrics.pitch_rotation_deg;
    return;
  }
  const StuntMetrics& m = e.metrics;
  r.mean_apex_height += m.apex_height;
  r.mean_airborne_length += m.airborne_length;
  r.mean_duration += m.duration;
  r.mean_guideline_distance += m.mean_distance;
  r.mean_final_yaw_deg += m.final_yaw_deg;
  r.mean_pitch_rotation_deg += m.pitch_rotation_deg;
  r.mean_rear_slip_max += m.rear_slip_max;
  r.mean_rear_slip_distance += m.rear_slip_distance;
  r.mean_rear_slip_angle_max_deg += m.rear_slip_angle_max_deg;
  r.max_guideline_distance = std::max(r.max_guideline_distance, m.max_distance);
  if (m.pitch_at_15cm_valid) {
    r.min_pitch_at_15cm_deg =
        r.pitch_samples == 0 ? m.pitch_at_15cm_deg : std::min(r.min_pitch_at_15cm_deg, m.pitch_at_15cm_deg);
    r.max_pitch_at_15cm_deg =
        r.pitch_samples == 0 ? m.pitch_at_15cm_deg : std::max(r.max_pitch_at_15cm_deg, m.pitch_at_15cm_deg);
    r.mean_pitch_at_15cm_deg += m.pitch_at_15cm_deg;
    ++r.pitch_samples;
  }
}

// sums to means
void FinishMeans(int driving_steps, double speed_error, double yaw_error, EvalResult& r) {
  if (r.successes > 0)
    for (double* mean : {&r.mean_apex_height, &r.mean_airborne_length, &r.mean_duration,
                         &r.mean_guideline_distance, &r.mean_final_yaw_deg,
                         &r.mean_pitch_rotation_deg, &r.mean_rear_slip_max,
                         &r.mean_rear_slip_distance, &r.mean_rear_slip_angle_max_deg})
      *mean /= r.successes;
  if (r.failed_measured > 0)
    for (double* mean : {&r.failed_mean_apex_height, &r.failed_mean_final_yaw_deg,
                         &r.failed_mean_pitch_rotation_deg})
      *mean /= r.failed_measured;
  if (r.pitch_samples > 0) r.mean_pitch_at_15cm_deg /= r.pitch_samples;
  r.success_rate = r.attempts > 0 ? static_cast<double>(r.successes) / r.attempts : 0.0;
  r.mean_score = static_cast<double>(r.successes) / std::max(1, r.episodes);
  if (driving_steps > 0) {
    r.mean_speed_error = speed_error / driving_steps;
    r.mean_yaw_rate_error = yaw_error / driving_steps;
  }
}

}  // namespace

std::vector<DrivingLeg> DefaultDrivingSequence() {
  return {
      {"cruise", 5.0, 1.0, 0.0, {0.5, 0.5}},
      {"accelerate", 5.0, 2.0, 0.0, {0.5, 0.5}},
      {"turn left", 5.0, 1.5, 1.0, {0.5, 0.5}},
      {"turn right", 5.0, 1.5, -1.0, {0.5, 0.5}},
      {"track-stand", 5.0, 0.0, 0.0, {0.5, 0.5}},
      {"backward", 5.0, -0.8, 0.0, {0.5, 0.5}},
      {"backward turning", 5.0, -0.5, 0.5, {0.5, 0.5}},
      {"slow, boing low", 5.0, 0.5, 0.0, {0.06, 0.06}},
      {"fast sharp turn", 5.0, 2.0, -1.5, {1.0, 1.0}},
      {"track-stand, boing high", 5.0, 0.0, 0.0, {1.0, 1.0}},
  };
}

DrivingEvalResult EvaluateDriving(const Policy& policy, const StuntSpec& stunt,
                                  const TaskConfig& task, const umv::UmvParams& params,
                                  const EvalConfig& config,
                                  const std::vector<DrivingLeg>& sequence) {
  const auto spec = std::make_shared<const StuntSpec>(stunt);
  std::vector<DrivingOutcome> outcomes(static_cast<std::size_t>(config.episodes));
  RunEpisodes(
      config.episodes, config.threads, outcomes,
      [&](int e) {
        return RunDrivingEpisode(policy, spec, task, params, config, sequence,
                                 DeriveSeed(config.seed, static_cast<std::uint64_t>(e)));
      },
      [](BinaryWriter& w, const DrivingOutcome& o) {
        w.Put(o.fell_leg);
        w.PutVector(o.legs);
      },
      [](BinaryReader& r) {
        DrivingOutcome o;
        o.fell_leg = r.Get<int>();
        o.legs = r.GetVector<LegSums>();
        return o;
      });
  if (Communicator::World().rank() != 0) return {};  // rank 0 gathered every episode
  DrivingEvalResult r;
  r.episodes = config.episodes;
  r.seed = config.seed;
  LegSums total{};
  for (std::size_t l = 0; l < sequence.size(); ++l) {
    DrivingLegResult leg;
    leg.leg = sequence[l];
    LegSums sums{};
    for (const DrivingOutcome& o : outcomes) {
      for (std::size_t k = 0; k < sums.size(); ++k) sums[k] += o.legs[l][k];
      if (o.fell_leg == static_cast<int>(l)) ++leg.falls;
    }
    for (std::size_t k = 0; k < sums.size(); ++k) total[k] += sums[k];
    if (sums[3] > 0) {
      leg.speed_error = sums[0] / sums[3];
      leg.yaw_rate_error = sums[1] / sums[3];
      leg.posture_error = sums[2] / sums[3];
      leg.mean_speed = sequence[l].speed + sums[4] / sums[3];
      leg.mean_yaw_rate = sequence[l].yaw_rate + sums[5] / sums[3];
      leg.rear_wheel_gain = sums[6] / sums[3];
    }
    r.falls += leg.falls;
    r.legs.push_back(leg);
    r.seconds += sequence[l].seconds;
  }
  if (total[3] > 0) {
    r.mean_speed_error = total[0] / total[3];
    r.mean_yaw_rate_error = total[1] / total[3];
    r.mean_posture_error = total[2] / total[3];
    r.rear_wheel_gain = total[6] / total[3];
  }
  return r;
}

std::string DrivingEvalResult::ToJson(const std::string& policy) const {
  nlohmann::json j;
  j["policy"] = policy;
  j["episodes"] = episodes;
  j["seed"] = seed;
  j["falls"] = falls;
  j["seconds"] = seconds;
  j["settle_s"] = kDrivingSettleS;
  j["mean_speed_error"] = mean_speed_error;
  j["mean_yaw_rate_error"] = mean_yaw_rate_error;
  j["mean_posture_error"] = mean_posture_error;
  j["rear_wheel_gain"] = rear_wheel_gain;
  for (const DrivingLegResult& l : legs)
    j["legs"].push_back({{"name", l.leg.name},
                         {"seconds", l.leg.seconds},
                         {"speed_cmd", l.leg.speed},
                         {"yaw_rate_cmd", l.leg.yaw_rate},
                         {"posture_cmd", l.leg.posture},
                         {"speed_error", l.speed_error},
                         {"speed_mean", l.mean_speed},
                         {"yaw_rate_error", l.yaw_rate_error},
                         {"yaw_rate_mean", l.mean_yaw_rate},
                         {"rear_wheel_gain", l.rear_wheel_gain},
                         {"posture_error", l.posture_error},
                         {"falls", l.falls}});
  return j.dump(2) + "\n";
}

EvalResult Evaluate(const Policy& policy, const StuntSpec& stunt, const TaskConfig& task,
                    const umv::UmvParams& params, const EvalConfig& config) {
  const auto spec = std::make_shared<const StuntSpec>(stunt);
  std::vector<EpisodeOutcome> outcomes(static_cast<std::size_t>(config.episodes));
  if (config.record && Communicator::World().distributed())
    throw common::ConfigError("umv eval --record: recordings are made single-process; run it "
                              "without mpirun");
  RunEpisodes(
      config.episodes, config.threads, outcomes,
      [&](int e) {
        return RunEpisode(policy, spec, task, params, config, DeriveSeed(config.seed, static_cast<std::uint64_t>(e)));
      },
      PutOutcome, GetOutcome);
  if (Communicator::World().rank() != 0) return {};  // rank 0 gathered every episode

  // aggregate in episode order
  EvalResult r;
  r.level = config.level;
  r.seed = config.seed;
  r.randomized = config.randomize;
  r.episodes = config.episodes;
  int driving_steps = 0;
  double speed_error = 0.0, yaw_error = 0.0;
  for (std::size_t k = 0; k < outcomes.size(); ++k)
    for (const StuntTrajectory& t : outcomes[k].paths)
      if (r.trajectories.size() < static_cast<std::size_t>(config.trajectories)) {
        r.trajectories.push_back(t);
        r.trajectories.back().episode = static_cast<int>(k);
      }
  if (config.record) {
    const std::unique_ptr<Robot> robot = MakeRobot(params);
    r.recording.policy_dt = robot->policy_dt();
    r.recording.bodies = robot->BodyShapes();
    r.recording.joints = robot->JointNames();
    for (std::size_t k = 0; k < outcomes.size(); ++k) {
      r.recording.episodes.push_back(std::move(outcomes[k].recorded));
      r.recording.episodes.back().index = static_cast<int>(k);
    }
  }
  for (const EpisodeOutcome& o : outcomes) {
    r.attempts += o.attempts;
    r.successes += o.successes;
    ++r.score_histogram[static_cast<std::size_t>(std::min(o.successes, 3))];
    r.falls += o.stats.falls;
    driving_steps += o.stats.driving_steps;
    speed_error += o.stats.speed_error_sum;
    yaw_error += o.stats.yaw_rate_error_sum;
    for (const StuntEvent& e : o.ends) AddStuntEnd(stunt, e, r);
    const int ended = static_cast<int>(o.ends.size());
    // attempts cut short by a termination have no end event of their own
    if (o.attempts > ended) r.failures["episode_terminated"] += o.attempts - ended;
  }
  FinishMeans(driving_steps, speed_error, yaw_error, r);
  return r;
}

std::string EvalResult::ToJson(const std::string& policy, const StuntSpec& stunt) const {
  nlohmann::json j;
  j["policy"] = policy;
  j["stunt"] = stunt.name;
  j["stunt_file"] = stunt.source;
  j["level"] = level;
  j["seed"] = seed;
  j["randomized"] = randomized;
  j["episodes"] = episodes;
  j["attempts"] = attempts;
  j["successes"] = successes;
  j["success_rate"] = success_rate;
  j["score_histogram"] = score_histogram;
  j["mean_score"] = mean_score;
  j["mean_apex_height"] = mean_apex_height;
  j["mean_airborne_length"] = mean_airborne_length;
  j["mean_duration"] = mean_duration;
  j["mean_guideline_distance"] = mean_guideline_distance;
  j["max_guideline_distance"] = max_guideline_distance;
  j["mean_final_yaw_deg"] = mean_final_yaw_deg;
  j["mean_pitch_rotation_deg"] = mean_pitch_rotation_deg;
  j["mean_rear_slip_max"] = mean_rear_slip_max;
  j["mean_rear_slip_distance"] = mean_rear_slip_distance;
  j["mean_rear_slip_angle_max_deg"] = mean_rear_slip_angle_max_deg;
  j["failed_measured"] = failed_measured;
  j["failed_mean_apex_height"] = failed_mean_apex_height;
  j["failed_mean_final_yaw_deg"] = failed_mean_final_yaw_deg;
  j["failed_mean_pitch_rotation_deg"] = failed_mean_pitch_rotation_deg;
  j["pitch_samples"] = pitch_samples;
  j["mean_pitch_at_15cm_deg"] = mean_pitch_at_15cm_deg;
  j["min_pitch_at_15cm_deg"] = min_pitch_at_15cm_deg;
  j["max_pitch_at_15cm_deg"] = max_pitch_at_15cm_deg;
  j["mean_speed_error"] = mean_speed_error;
  j["mean_yaw_rate_error"] = mean_yaw_rate_error;
  j["falls"] = falls;
  j["failures"] = failures;
  nlohmann::json by_waypoint = nlohmann::json::object();
  for (const auto& [w, n] : failures_by_waypoint) by_waypoint[std::to_string(w)] = n;
  j["failures_by_waypoint"] = by_waypoint;
  return j.dump(2) + "\n";
}

}  // namespace rl
