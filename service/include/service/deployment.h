// The simulation behind `umv serve`, with no DDS in it: the UMV on the LineRides task in
// deployment mode, one policy per stunt, driving commands checked against the policies'
// training ranges, stunt requests, one result per accepted stunt, and resets after a fall,
// a blow-up or a failed stunt. The DDS layer (service/server.h) feeds it commands and
// publishes what Step() returns; the IDL structs are used as plain data here.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "linerides.h"
#include "rl/config.h"
#include "rl/guideline.h"
#include "rl/policy.h"
#include "rl/recording.h"
#include "rl/tasks/lineride.h"

namespace service {

/// A policy with the stunt it was trained on.
struct StuntPolicy {
  std::string path;  ///< the policy file
  rl::Policy policy;
  std::shared_ptr<const rl::StuntSpec> stunt;
  std::string stunt_file;  ///< the stunt file actually loaded
  std::string key;         ///< lowercase file stem, e.g. "minihop"
  rl::TaskConfig task;     ///< the task it was trained on (parsed once from its configuration)
};

/// Loads a policy and the stunt file it names. Throws common::ConfigError naming the file
/// and the fix.
StuntPolicy LoadStuntPolicy(const std::string& path);

/// How the deployment runs.
struct DeploymentConfig {
  std::string params_path;  ///< UMV parameter file; empty: the built-in defaults
  bool randomize = false;   ///< domain randomization (pushes, noise, physics scales)
  std::uint64_t seed = 1;   ///< seeds the robot's resets (start heading and speed)
  /// Record every episode (between resets) to this file (rl/recording.h); empty: none. The
  /// file appears when CloseRecording() runs; until then it grows as "<record>.part".
  std::string record;
  /// A scheduled push: the base is pushed sideways and up by push_speed [m/s] at simulated
  /// time push_at [s] (< 0: never), once; a robustness check (10000 m/s makes the
  /// simulation blow up, and the service reset the robot).
  double push_at = -1.0;
  double push_speed = 1.0;
};

/// What one policy step produced besides the state.
struct StepOutput {
  std::optional<linerides::StuntResult> result;  ///< a stunt ended (exactly once per accepted)
  std::optional<std::string> reset_reason;       ///< the robot was reset, and why
  std::optional<double> pushed;                  ///< the scheduled push came, this size [m/s]
};

/// The robot, its policies and the stunt in progress. Not thread-safe: one thread owns it.
class Deployment {
 public:
  /// `policies` must hold at least one, with distinct stunts and the same action mapping;
  /// throws common::ConfigError otherwise. The first policy drives until a stunt is chosen.
  Deployment(std::vector<StuntPolicy> policies, const DeploymentConfig& config);

  /// Checks and applies a driving command. Returns the reason it was refused (NaN or
  /// infinite, or outside limits()), or nothing when it was applied.
  std::optional<std::string> Drive(const linerides::DriveCommand& command);
  /// Starts a stunt now. Returns the reason it was refused (unknown stunt, a stunt already
  /// running, empty request id), or nothing when it was accepted: then exactly one result
  /// with this request id comes out of a later Step().
  std::optional<std::string> Stunt(const linerides::StuntCommand& command);
  /// One policy step (robot dt, 0.02 s).
  StepOutput Step();
  /// Ends the running stunt without finishing it (the service stops): its one result, with
  /// `reason` as the failure reason; nothing when no stunt runs.
  std::optional<linerides::StuntResult> AbortStunt(const std::string& reason);

  /// Ends the recording (config.record): the episode in progress, the end line, the rename.
  /// Does nothing without one, or a second time.
  void CloseRecording();

  /// The current state for the state topic.
  void FillState(linerides::RobotState& state) const;
  /// Counters for the status topic (real_time_factor is left to the caller).
  const linerides::Health& health() const { return health_; }
  linerides::Health& health() { return health_; }
  /// Accepted driving command ranges (the intersection of the policies' training ranges).
  const linerides::CommandLimits& limits() const { return limits_; }
  /// Stunt names (as in their files, e.g. "MiniHop"), in policy order.
  std::vector<std::string> stunt_names() const;
  double sim_time() const { return sim_time_; }
  double dt() const { return dt_; }

 private:
  struct PendingStunt {
    linerides::StuntCommand command;
    std::string stunt;  // display name
    double trigger_time = 0.0;
  };
  int FindStunt(const std::string& name) const;
  void ResetRobot(const std::string& reason);
  linerides::StuntResult MakeResult(const rl::StuntEvent* end, const std::string& reason) const;

  std::vector<StuntPolicy> policies_;
  DeploymentConfig config_;
  std::unique_ptr<rl::LineRideEnv> env_;
  linerides::CommandLimits limits_;
  linerides::Health health_;
  int active_ = 0;                       // index of the policy that drives
  std::optional<PendingStunt> pending_;  // the accepted stunt that has no result yet
  linerides::DriveCommand command_;      // the command in effect
  double sim_time_ = 0.0;                // since construction, across resets [s]
  double dt_ = 0.02;
  std::uint32_t episode_ = 0;
  rl::EnvActor actor_;  // observation and action buffers
  std::unique_ptr<rl::RecordingWriter> recording_;  // config.record
  rl::EpisodeRecorder recorder_;
};

/// Lowercase ASCII copy.
std::string Lowercase(std::string s);

}  // namespace service
