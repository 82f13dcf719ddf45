#include "rl/tasks/stunt_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rl {
namespace {

constexpr double kPitchProbeHeight = 0.15;  // the paper's "pitch at 15 cm" [m]
constexpr std::size_t kNearestWindow = 40;  // dense samples searched each way per step
constexpr double kSlipAngleMinSpeed = 0.3;  // slip angles below this wheel speed are noise [m/s]

// distance from x to segment [a, b]
double SegmentDistance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0 ? std::clamp((x - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - x).norm();
}

}  // namespace

std::string_view StuntFailureName(StuntFailure f) {
  switch (f) {
    case StuntFailure::kNone: return "none";
    case StuntFailure::kMissedWaypoint: return "missed_waypoint";
    case StuntFailure::kKeyOrientation: return "key_orientation";
    case StuntFailure::kSequenceDiverged: return "sequence_diverged";
    case StuntFailure::kSequenceIncomplete: return "sequence_incomplete";
    case StuntFailure::kFall: return "fall";
    case StuntFailure::kTimeout: return "timeout";
    case StuntFailure::kEpisodeEnd: return "episode_end";
    case StuntFailure::kBlowUp: return "blow_up";
    case StuntFailure::kOffReference: return "off_reference";
    case StuntFailure::kFellAfterFinish: return "fell_after_finish";
  }
  return "unknown";
}

StuntTracker::StuntTracker(const StuntSpec& spec) : spec_(&spec) { SetSpec(spec); }

void StuntTracker::SetSpec(const StuntSpec& spec) {
  if (active_) throw std::logic_error("StuntTracker::SetSpec: a stunt is running");
  if (spec.waypoints.empty())
    throw std::invalid_argument("StuntTracker: stunt '" + spec.name + "' has no waypoints");
  spec_ = &spec;
}

void StuntTracker::Start() {
  active_ = true;
  goal_ = 0;
  x_prev_ = Vec3::Zero();
  goal_distance_ = spec_->waypoints[0].p.norm();
  traveled_ = 0.0;
  key_cursor_ = 0;
  metrics_ = StuntMetrics{};
  metrics_.waypoints_total = static_cast<int>(spec_->waypoints.size());
  distance_sum_ = 0.0;
  distance_count_ = 0;
  nearest_ = 0;
  was_airborne_ = false;
  z_prev_ = 0.0;
  q_prev_valid_ = false;
  pitch_rotation_ = 0.0;
}

bool StuntTracker::in_sequence() const {
  return key_cursor_ < spec_->key_orientations.size() &&
         spec_->key_orientations[key_cursor_].kind == KeyOrientationKind::kSequence;
}

double StuntTracker::distance_budget() const {
  return spec_->waypoints[static_cast<std::size_t>(goal_)].d - traveled_;
}

void StuntTracker::Fail(StuntStep& out, StuntFailure f) {
  out.failure = f;
  End();
}

// ends the attempt; a flight still going counts up to now
void StuntTracker::End() {
  if (active_ && was_airborne_) {
    metrics_.airborne_length = std::max(metrics_.airborne_length, (x_prev_ - takeoff_).head<2>().norm());
    metrics_.airborne_time = std::max(metrics_.airborne_time, metrics_.duration - takeoff_time_);
  }
  active_ = false;
}

// on entering a sequence target: theta starts at the distance to it
void StuntTracker::EnterSequenceTarget(const Quat& q) {
  if (in_sequence()) {
    theta_prev_ = OrientationDistance(q, spec_->key_orientations[key_cursor_].q);
    theta_min_ = theta_prev_;
  }
}

// waypoint `waypoint` was just reached: resolve the position-based key orientations on it
void StuntTracker::ResolveWaypoint(int waypoint, const Quat& q, StuntStep& out) {
  const auto& keys = spec_->key_orientations;
  // a sequence still running when its closing key's waypoint comes is incomplete (the
  // parser puts a position-based key after every sequence)
  if (in_sequence()) {
    std::size_t k = key_cursor_;
    while (k < keys.size() && keys[k].kind == KeyOrientationKind::kSequence) ++k;
    if (k < keys.size() && keys[k].waypoint <= waypoint) {
      out.failed_key = static_cast<int>(key_cursor_);
      out.failed_theta = theta_prev_;
      Fail(out, StuntFailure::kSequenceIncomplete);
    }
    return;
  }
  while (key_cursor_ < keys.size() && keys[key_cursor_].kind == KeyOrientationKind::kPosition &&
         keys[key_cursor_].waypoint == waypoint) {
    const KeyOrientation& key = keys[key_cursor_];
    const double theta = OrientationDistance(q, key.q);
    if (theta > key.threshold) {
      out.failed_key = static_cast<int>(key_cursor_);
      out.failed_theta = theta;
      Fail(out, StuntFailure::kKeyOrientation);
      return;
    }
    out.key_orientation += std::exp(-theta);
    ++out.key_orientations_met;
    ++metrics_.key_orientations_met;
    ++key_cursor_;
    EnterSequenceTarget(q);
  }
}

StuntStep StuntTracker::Update(const Vec3& x, const Quat& q, bool airborne, double dt) {
  StuntStep out;
  if (!active_) return out;
  const auto& wps = spec_->waypoints;
  const int last = static_cast<int>(wps.size()) - 1;

  // line reward toward the goal of the start of the step, and the traveled distance
  const double distance = (x - wps[static_cast<std::size_t>(goal_)].p).norm();
  out.line = -(distance - goal_distance_);
  goal_distance_ = distance;
  traveled_ += (x - x_prev_).norm();
  x_prev_ = x;
  UpdateMetrics(x, q, airborne, dt);

  // sequence-based key orientation: progress toward the active target
  if (in_sequence()) {
    const auto& key = spec_->key_orientations[key_cursor_];
    const double theta = OrientationDistance(q, key.q);
    out.sequence = -(theta - theta_prev_);
    theta_prev_ = theta;
    theta_min_ = std::min(theta_min_, theta);
    if (theta > theta_min_ + key.tolerance) {
      out.failed_key = static_cast<int>(key_cursor_);
      out.failed_theta = theta;
      Fail(out, StuntFailure::kSequenceDiverged);
      return out;
    }
    if (theta < key.advance) {
      ++key_cursor_;
      EnterSequenceTarget(q);
    }
  }

  // the goal advances while the base is inside the margin of it
  while (active_ && goal_distance_ < spec_->margin) {
    ++out.waypoints_reached;
    ++metrics_.waypoints_reached;
    ResolveWaypoint(goal_, q, out);
    if (!active_) return out;
    if (goal_ == last) {
      out.finished = true;
      End();
      return out;
    }
    ++goal_;
    goal_distance_ = (x - wps[static_cast<std::size_t>(goal_)].p).norm();
  }

  // traveled-distance termination: past d_goal without having reached p_goal
  if (traveled_ > wps[static_cast<std::size_t>(goal_)].d) {
    out.failed_waypoint = goal_;
    Fail(out, StuntFailure::kMissedWaypoint);
  }
  return out;
}

void StuntTracker::Abort() { End(); }

void StuntTracker::AddDriveWheelSlip(const WheelSlip& rear, double dt) {
  if (!active_ || !rear.in_contact) return;
  StuntMetrics& m = metrics_;
  const double lateral = std::abs(rear.lateral);
  m.rear_slip_max = std::max(m.rear_slip_max, lateral);
  m.rear_slip_distance += lateral * dt;
  if (std::hypot(rear.lateral, rear.forward) > kSlipAngleMinSpeed)
    m.rear_slip_angle_max_deg =
        std::max(m.rear_slip_angle_max_deg,
                 std::atan2(lateral, std::abs(rear.forward)) * 180.0 / std::numbers::pi);
}

void StuntTracker::UpdateMetrics(const Vec3& x, const Quat& q, bool airborne, double dt) {
  StuntMetrics& m = metrics_;
  m.duration += dt;
  m.traveled = traveled_;
  const Vec3 rpy = RollPitchYawDegFromQuat(q);
  // the heading change, unwrapped: each step's change taken modulo 180 degrees, as the yaw
  // of the body's x axis jumps by 180 when a flip takes the axis through the vertical
  double turn = std::remainder(rpy.z() - m.final_yaw_deg, 360.0);
  if (std::abs(turn) > 90.0) turn = std::remainder(turn + 180.0, 360.0);
  m.final_yaw_deg += turn;

  // pitch when the rise falls through 15 cm after an apex above it
  if (!m.pitch_at_15cm_valid && z_prev_ >= kPitchProbeHeight && x.z() < kPitchProbeHeight) {
    m.pitch_at_15cm_deg = rpy.y();
    m.pitch_at_15cm_valid = true;
  }
  m.apex_height = std::max(m.apex_height, x.z());

  // rotation about the body's y axis: each step's rotation in the body frame (Eigen gives
  // the angle in [0, pi]) projected on it, summed
  if (q_prev_valid_) {
    const Eigen::AngleAxisd step(q_prev_.conjugate() * q);
    pitch_rotation_ += step.angle() * step.axis().y();
  }
  q_prev_ = q;
  q_prev_valid_ = true;
  m.pitch_rotation_deg =
      std::max(m.pitch_rotation_deg, std::abs(pitch_rotation_) * 180.0 / std::numbers::pi);
  z_prev_ = x.z();

  // the longest flight: from the last contact to the next one
  if (airborne && !was_airborne_) {
    takeoff_ = x;
    takeoff_time_ = m.duration;
  }
  if (!airborne && was_airborne_) {
    m.airborne_length = std::max(m.airborne_length, (x - takeoff_).head<2>().norm());
    m.airborne_time = std::max(m.airborne_time, m.duration - takeoff_time_);
  }
  was_airborne_ = airborne;

  // distance to the dense guideline, searched near last step's nearest sample
  const auto& pts = spec_->dense.points;
  if (pts.size() >= 2) {
    const std::size_t lo = nearest_ > kNearestWindow ? nearest_ - kNearestWindow : 0;
    const std::size_t hi = std::min(pts.size() - 2, nearest_ + kNearestWindow);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = lo; i <= hi; ++i) {
      const double d = SegmentDistance(x, pts[i], pts[i + 1]);
      if (d < best) {
        best = d;
        nearest_ = i;
      }
    }
    distance_sum_ += best;
    ++distance_count_;
    m.mean_distance = distance_sum_ / distance_count_;
    m.max_distance = std::max(m.max_distance, best);
  }
}

void PutMetrics(BinaryWriter& out, const StuntMetrics& m) {
  for (double v : {m.duration, m.apex_height, m.airborne_length, m.airborne_time,
                   m.pitch_at_15cm_deg})
    out.Put(v);
  out.Put(m.pitch_at_15cm_valid);
  for (double v : {m.mean_distance, m.max_distance, m.traveled}) out.Put(v);
  for (int v : {m.waypoints_reached, m.waypoints_total, m.key_orientations_met}) out.Put(v);
  for (double v : {m.final_yaw_deg, m.pitch_rotation_deg, m.rear_slip_max, m.rear_slip_distance,
                   m.rear_slip_angle_max_deg})
    out.Put(v);
}

StuntMetrics GetMetrics(BinaryReader& in) {
  StuntMetrics m;
  for (double* v : {&m.duration, &m.apex_height, &m.airborne_length, &m.airborne_time,
                    &m.pitch_at_15cm_deg})
    *v = in.Get<double>();
  m.pitch_at_15cm_valid = in.Get<bool>();
  for (double* v : {&m.mean_distance, &m.max_distance, &m.traveled}) *v = in.Get<double>();
  for (int* v : {&m.waypoints_reached, &m.waypoints_total, &m.key_orientations_met})
    *v = in.Get<int>();
  for (double* v : {&m.final_yaw_deg, &m.pitch_rotation_deg, &m.rear_slip_max,
                    &m.rear_slip_distance, &m.rear_slip_angle_max_deg})
    *v = in.Get<double>();
  return m;
}

void StuntTracker::SaveState(BinaryWriter& out) const {
  out.Put(active_);
  out.Put(goal_);
  out.Put(goal_distance_);
  out.Put(traveled_);
  out.PutArray(x_prev_.data(), 3);
  out.Put<std::uint64_t>(key_cursor_);
  out.Put(theta_prev_);
  out.Put(theta_min_);
  PutMetrics(out, metrics_);
  out.Put(distance_sum_);
  out.Put(distance_count_);
  out.Put<std::uint64_t>(nearest_);
  out.Put(was_airborne_);
  out.Put(z_prev_);
  out.PutArray(takeoff_.data(), 3);
  out.Put(takeoff_time_);
  out.PutArray(q_prev_.coeffs().data(), 4);
  out.Put(q_prev_valid_);
  out.Put(pitch_rotation_);
}

void StuntTracker::LoadState(BinaryReader& in) {
  active_ = in.Get<bool>();
  goal_ = in.Get<int>();
  goal_distance_ = in.Get<double>();
  traveled_ = in.Get<double>();
  in.GetArray(x_prev_.data(), 3);
  key_cursor_ = in.Get<std::uint64_t>();
  theta_prev_ = in.Get<double>();
  theta_min_ = in.Get<double>();
  metrics_ = GetMetrics(in);
  distance_sum_ = in.Get<double>();
  distance_count_ = in.Get<int>();
  nearest_ = in.Get<std::uint64_t>();
  was_airborne_ = in.Get<bool>();
  z_prev_ = in.Get<double>();
  in.GetArray(takeoff_.data(), 3);
  takeoff_time_ = in.Get<double>();
  in.GetArray(q_prev_.coeffs().data(), 4);
  q_prev_valid_ = in.Get<bool>();
  pitch_rotation_ = in.Get<double>();
}

}  // namespace rl
