// The LineRides stunt-mode logic on base positions and orientations in the trigger frame,
// with no physics in it: guideline tracking with the margin, traveled-distance early
// termination, position- and sequence-based key orientations, and the evaluation metrics.
// What it computes: docs/training.md ("The task", "Reward terms").
#pragma once

#include <string>
#include <string_view>

#include "rl/binary_io.h"
#include "rl/guideline.h"
#include "rl/robot.h"

namespace rl {

/// Why a stunt failed.
enum class StuntFailure {
  kNone,
  kMissedWaypoint,      ///< d_t > d_i while p_i (the goal) was not reached
  kKeyOrientation,      ///< a position-based key orientation missed its threshold
  kSequenceDiverged,    ///< a sequence-based target's theta grew past the tolerance
  kSequenceIncomplete,  ///< the sequence's end waypoint came before all its targets
  kFall,                ///< the robot fell
  kTimeout,             ///< the stunt took longer than the task allows
  kEpisodeEnd,          ///< the episode ended during the stunt
  kBlowUp,              ///< the simulation blew up
  kOffReference,        ///< the baseline: farther than the margin from its time-indexed target
  kFellAfterFinish,     ///< fell within episode.settle_s of the last waypoint (ours)
};
std::string_view StuntFailureName(StuntFailure f);

/// Measurements of one stunt attempt, for evaluation.
struct StuntMetrics {
  double duration = 0.0;          ///< since the trigger [s]
  double apex_height = 0.0;       ///< max base rise above the trigger point [m]
  double airborne_length = 0.0;   ///< longest horizontal distance with no ground contact [m]
  double airborne_time = 0.0;     ///< longest time with no ground contact [s]
  double pitch_at_15cm_deg = 0.0; ///< nose-up pitch when the rise falls through 0.15 m
  bool pitch_at_15cm_valid = false;
  double mean_distance = 0.0;     ///< mean distance of the base to the dense guideline [m]
  double max_distance = 0.0;      ///< [m]
  double traveled = 0.0;          ///< path length of the base, d_t [m]
  int waypoints_reached = 0;
  int waypoints_total = 0;
  int key_orientations_met = 0;
  double final_yaw_deg = 0.0;     ///< heading change since the trigger, unwrapped (a U-turn left is +180, two turns +720) [deg]
  /// The largest |rotation| about the body's lateral (y) axis since the attempt's first
  /// update (one policy step after the trigger), summed step by step: 360 for a full flip,
  /// 0 for a flat turn [deg].
  double pitch_rotation_deg = 0.0;
  // the driven (rear) wheel's sideways slip while it touches the ground
  double rear_slip_max = 0.0;           ///< peak |lateral contact-point speed| [m/s]
  double rear_slip_distance = 0.0;      ///< its integral: how far the tyre slid sideways [m]
  double rear_slip_angle_max_deg = 0.0; ///< peak atan(|lateral| / |forward|) above 0.3 m/s [deg]
};

/// StuntMetrics field by field: the struct has padding (after its bool and its last int),
/// which a byte copy would write as whatever the memory held.
void PutMetrics(BinaryWriter& out, const StuntMetrics& m);
StuntMetrics GetMetrics(BinaryReader& in);

/// What one policy step of stunt mode produced. Rewards are the raw terms (no weights).
struct StuntStep {
  double line = 0.0;              ///< -(|x_t - p_goal| - |x_{t-1} - p_goal|) [m]
  double key_orientation = 0.0;   ///< sum of exp(-theta) of the key orientations met now
  double sequence = 0.0;          ///< -(theta_t - theta_{t-1}) toward the sequence target
  int waypoints_reached = 0;      ///< reached during this step
  int key_orientations_met = 0;   ///< position-based ones met during this step
  bool finished = false;          ///< the last waypoint was reached: success
  StuntFailure failure = StuntFailure::kNone;
  int failed_waypoint = -1;       ///< 0-based, for kMissedWaypoint
  int failed_key = -1;            ///< 0-based index into key_orientations
  double failed_theta = 0.0;      ///< [rad]
};

/// Tracks one stunt from its trigger, on a StuntSpec it does not own: the spec must outlive
/// the tracker (or its next SetSpec).
class StuntTracker {
 public:
  explicit StuntTracker(const StuntSpec& spec);

  /// Starts a stunt at the trigger point. (A stunt file's key orientations begin with a
  /// position-based one, so no orientation is tracked before the first waypoint.)
  void Start();
  /// One policy step later: base position x (x_stunt) and orientation in the trigger frame,
  /// whether the robot is airborne, and the policy step dt [s].
  StuntStep Update(const Vec3& x, const Quat& orientation, bool airborne, double dt);
  /// The driven wheel's contact over the last policy step dt [s] (slip metrics); no-op while
  /// inactive.
  void AddDriveWheelSlip(const WheelSlip& rear, double dt);
  /// Ends the attempt from outside (fall, time-out, blow-up); metrics() stay readable.
  void Abort();
  /// Tracks `spec` from the next Start (between attempts only: throws while active).
  void SetSpec(const StuntSpec& spec);

  bool active() const { return active_; }
  int goal() const { return goal_; }                     ///< index of p_goal (0-based)
  double traveled() const { return traveled_; }          ///< d_t [m]
  const Vec3& position() const { return x_prev_; }       ///< last x_stunt [m]
  /// Distance still allowed before the traveled-distance termination [m].
  double distance_budget() const;
  /// theta of the active sequence target, or 0 [rad].
  double sequence_theta() const { return in_sequence() ? theta_prev_ : 0.0; }
  /// A sequence-based key orientation is being tracked (its position key was met).
  bool in_sequence() const;
  const StuntMetrics& metrics() const { return metrics_; }
  const StuntSpec& spec() const { return *spec_; }

  /// Everything that changes during an attempt, for checkpoints.
  void SaveState(BinaryWriter& out) const;
  void LoadState(BinaryReader& in);

 private:
  void EnterSequenceTarget(const Quat& q);
  void ResolveWaypoint(int waypoint, const Quat& q, StuntStep& out);
  void UpdateMetrics(const Vec3& x, const Quat& q, bool airborne, double dt);
  void Fail(StuntStep& out, StuntFailure f);
  void End();

  const StuntSpec* spec_;
  bool active_ = false;
  int goal_ = 0;
  double goal_distance_ = 0.0;   // |x_{t-1} - p_goal|
  double traveled_ = 0.0;
  Vec3 x_prev_ = Vec3::Zero();
  std::size_t key_cursor_ = 0;   // next unresolved key orientation
  double theta_prev_ = 0.0, theta_min_ = 0.0;
  // metrics bookkeeping
  StuntMetrics metrics_;
  double distance_sum_ = 0.0;
  int distance_count_ = 0;
  std::size_t nearest_ = 0;      // dense-curve index nearest to the base last step
  bool was_airborne_ = false;
  double z_prev_ = 0.0;
  Vec3 takeoff_ = Vec3::Zero();
  double takeoff_time_ = 0.0;
  Quat q_prev_ = Quat::Identity();  // last step's orientation, for the pitch rotation
  bool q_prev_valid_ = false;       // false before the first update of an attempt
  double pitch_rotation_ = 0.0;     // signed, summed [rad]
};

}  // namespace rl
