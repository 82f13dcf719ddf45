// In-process evaluation of a policy on its stunt, the way the paper scores it: each episode
// drives on random commands and triggers the stunt a fixed number of times (3), with a
// driving interval before each trigger; the episode's score is how many succeeded.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "rl/config.h"
#include "rl/guideline.h"
#include "rl/policy.h"
#include "rl/recording.h"
#include "umv_model/params.h"

namespace rl {

struct EvalConfig {
  int episodes = 50;             ///< episodes to run
  int stunts_per_episode = 3;    ///< triggers per episode (the paper: 3 consecutive)
  std::uint64_t seed = 1000;     ///< use seeds not used in training
  bool randomize = true;         ///< domain randomization on
  int threads = 2;
  double max_episode_s = 60.0;   ///< safety cap per episode [s]
  int trajectories = 0;          ///< keep the base paths of the first N attempts (reports)
  bool record = false;           ///< record every episode (EvalResult::recording)
  /// Curriculum level the stunt runs at (StuntAtLevel with the policy's curriculum, and its
  /// assist): 1 = the stunt file, lower to see how a run fares where its training stands.
  double level = 1.0;
};

/// The base path of one attempt in the trigger frame, one point per policy step.
struct StuntTrajectory {
  int episode = 0, attempt = 0;
  bool success = false;
  std::vector<Vec3> points;
};

/// Means are over the attempts they apply to; counts are totals.
struct EvalResult {
  double level = 1.0;            ///< the curriculum level it ran at (EvalConfig::level)
  std::uint64_t seed = 0;        ///< the evaluation seed (EvalConfig::seed)
  bool randomized = true;        ///< domain randomization was on (EvalConfig::randomize)
  int episodes = 0;
  int attempts = 0;              ///< stunts triggered
  int successes = 0;
  double success_rate = 0.0;
  std::array<int, 4> score_histogram{};  ///< episodes with 0, 1, 2, 3 successes
  double mean_score = 0.0;
  // of the successful attempts
  double mean_apex_height = 0.0;       ///< [m]
  double mean_airborne_length = 0.0;   ///< [m]
  double mean_duration = 0.0;          ///< [s]
  double mean_guideline_distance = 0.0, max_guideline_distance = 0.0;  ///< [m]
  double mean_final_yaw_deg = 0.0;     ///< heading change at the end (turns) [deg]
  double mean_pitch_rotation_deg = 0.0;  ///< rotation about the body's lateral axis (flips) [deg]
  /// The driven (rear) wheel's sideways slip (drifts): peak speed [m/s], the distance it slid
  /// sideways [m] and the peak slip angle [deg] per attempt
  double mean_rear_slip_max = 0.0, mean_rear_slip_distance = 0.0,
         mean_rear_slip_angle_max_deg = 0.0;
  /// Of the failed attempts with an end event (how far a stunt not yet learned gets): count,
  /// apex [m], heading change [deg] and pitch rotation [deg] up to the failure.
  int failed_measured = 0;
  double failed_mean_apex_height = 0.0, failed_mean_final_yaw_deg = 0.0,
         failed_mean_pitch_rotation_deg = 0.0;
  int pitch_samples = 0;               ///< attempts whose rise fell through 0.15 m
  double mean_pitch_at_15cm_deg = 0.0, min_pitch_at_15cm_deg = 0.0, max_pitch_at_15cm_deg = 0.0;
  // driving
  double mean_speed_error = 0.0;       ///< |v - v_cmd| over driving steps [m/s]
  double mean_yaw_rate_error = 0.0;    ///< [rad/s]
  int falls = 0;
  std::map<std::string, int> failures; ///< by reason (StuntFailureName)
  /// Failed attempts by the waypoint they were heading for (1-based, as in stunt files).
  std::map<int, int> failures_by_waypoint;
  /// The first EvalConfig::trajectories attempts, in episode order (not in the JSON).
  std::vector<StuntTrajectory> trajectories;
  /// Every episode, when EvalConfig::record (source left empty for the caller).
  Recording recording;
  /// JSON text of the result (the keys of this struct, snake_case), with the policy file,
  /// the stunt's name and the stunt file it ran on ("stunt_file", StuntSpec::source).
  std::string ToJson(const std::string& policy, const StuntSpec& stunt) const;
};

/// Runs `config.episodes` episodes of `policy` on `stunt` (the policy's mean action). An
/// episode ends after its last stunt has ended and one more driving interval, on any
/// termination (the remaining stunts count as failed), or at the cap. Results depend only
/// on the seed, not on the thread count. Under mpirun (rl/distributed.h) the episodes are
/// spread over the ranks and gathered on rank 0, whose result is the single-process one
/// exactly; the other ranks return an empty result.
EvalResult Evaluate(const Policy& policy, const StuntSpec& stunt, const TaskConfig& task,
                    const umv::UmvParams& params, const EvalConfig& config);

/// One leg of the driving sequence: hold a command for a while.
struct DrivingLeg {
  std::string name;        ///< e.g. "track-stand"
  double seconds = 5.0;    ///< [s]
  double speed = 0.0;      ///< [m/s]
  double yaw_rate = 0.0;   ///< [rad/s]
  std::array<double, 2> posture{0.5, 0.5};  ///< [rad]
};

/// The built-in 50 s driving test: cruise, accelerate, turn both ways, track-stand (v = 0),
/// drive backward (straight and turning), change the boing posture.
std::vector<DrivingLeg> DefaultDrivingSequence();

/// Command tracking over one leg, averaged over episodes; errors are means of |x - x_cmd|
/// over the leg's settled part (after kDrivingSettleS).
struct DrivingLegResult {
  DrivingLeg leg;
  double speed_error = 0.0;     ///< [m/s]
  double yaw_rate_error = 0.0;  ///< [rad/s]
  double posture_error = 0.0;   ///< mean over both boing joints [rad]
  double mean_speed = 0.0;      ///< measured forward speed, signed (backing up < 0) [m/s]
  double mean_yaw_rate = 0.0;   ///< measured yaw rate, signed (left > 0) [rad/s]
  /// How far the actor's rear-wheel target moves per m/s of speed command, all else held, on
  /// the states the leg visits (1: the command goes straight through to the wheel) [-]
  double rear_wheel_gain = 0.0;
  int falls = 0;                ///< episodes that fell during this leg (they end there)
};
inline constexpr double kDrivingSettleS = 1.0;  ///< transient left out after a command change [s]

struct DrivingEvalResult {
  int episodes = 0;
  std::uint64_t seed = 0;       ///< the evaluation seed (EvalConfig::seed)
  int falls = 0;                ///< episodes that ended in a fall (or a blow-up): the legs' sum
  double seconds = 0.0;         ///< length of the sequence [s]
  double mean_speed_error = 0.0, mean_yaw_rate_error = 0.0, mean_posture_error = 0.0;
  double rear_wheel_gain = 0.0;  ///< over every leg (DrivingLegResult::rear_wheel_gain)
  std::vector<DrivingLegResult> legs;
  std::string ToJson(const std::string& policy) const;
};

/// Drives `config.episodes` episodes through `sequence` in driving mode (the stunt is never
/// triggered; `stunt` only builds the task), with domain randomization as configured.
/// Thread-count independent, and spread over MPI ranks, like Evaluate.
DrivingEvalResult EvaluateDriving(const Policy& policy, const StuntSpec& stunt,
                                  const TaskConfig& task, const umv::UmvParams& params,
                                  const EvalConfig& config,
                                  const std::vector<DrivingLeg>& sequence);

}  // namespace rl
