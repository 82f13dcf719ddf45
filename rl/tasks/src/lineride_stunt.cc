// LineRideEnv, stunt mode: the trigger and its gate, the curriculum's stunt, an attempt's
// start, tracking and end (its result and events), and the WASABI-style baseline's stunt.
#include <algorithm>
#include <cmath>

#include "lineride_detail.h"
#include "rl/tasks/lineride.h"

namespace rl {

using namespace lineride_detail;  // NOLINT: this file's own helpers

bool LineRideEnv::SetStunt(std::shared_ptr<const StuntSpec> stunt) {
  if (mode_ == Mode::kStunt) return false;
  if (!stunt || stunt->waypoints.empty())
    throw std::invalid_argument("LineRideEnv::SetStunt: a stunt with waypoints is needed");
  stunt_ = std::move(stunt);
  ApplyLevel(level_);
  return true;
}

bool LineRideEnv::TriggerReady() const {
  const BaseState b = robot_->base();
  return TriggerAllowed(ForwardSpeed(b), b.angular_velocity.z());
}

bool LineRideEnv::TriggerAllowed(double forward_speed, double yaw_rate) const {
  const EpisodeConfig& e = config_.episode;
  return command_.speed >= e.trigger_min_speed && forward_speed >= e.trigger_min_speed &&
         std::abs(command_.yaw_rate) <= e.trigger_max_yaw_rate &&
         std::abs(yaw_rate) <= e.trigger_max_yaw_rate &&
         std::abs(forward_speed - command_.speed) <= e.trigger_speed_tolerance;
}

bool LineRideEnv::RequestStunt() {
  if (mode_ == Mode::kStunt || stunt_requested_) return false;
  stunt_requested_ = true;
  request_time_ = time_;
  const Range& approach = config_.episode.approach_speed;
  if (options_.auto_commands && approach.max > 0.0) {
    command_.speed = Sample(rng_, approach);
    command_.yaw_rate = 0.0;
    standing_ = false;
    // held until the stunt starts (the resampling timers wait for it)
    next_speed_ = next_yaw_rate_ = std::numeric_limits<double>::infinity();
  }
  return true;
}

bool LineRideEnv::TriggerStunt() {
  if (mode_ == Mode::kStunt) return false;
  StartStunt();
  return true;
}

void LineRideEnv::SetDifficulty(double level) {
  if (!(level > 0.0 && level <= 1.0))
    throw std::invalid_argument("LineRideEnv::SetDifficulty: level must be in (0, 1]");
  pending_level_ = level;
}

// the stunt at a curriculum level, for the tracker (which must not be running)
void LineRideEnv::ApplyLevel(double level) {
  level_ = level;
  assist_torque_ = config_.curriculum.assist_torque_start * CurriculumLeft(config_.curriculum, level);
  active_stunt_ = level == 1.0 ? stunt_
                               : std::make_shared<const StuntSpec>(
                                     StuntAtLevel(*stunt_, config_.curriculum, level));
  tracker_.SetSpec(*active_stunt_);
  if (baseline_)
    reference_ = std::make_unique<TimeIndexedReference>(*active_stunt_, config_.wasabi.interval_s);
}

void LineRideEnv::StartStunt() {
  if (settling_) ResolveSettling(false);  // triggered again before settle_s: it did not fall
  stunt_requested_ = false;
  if (pending_level_ != level_) ApplyLevel(pending_level_);
  const BaseState b = robot_->base();
  trigger_position_ = b.position;
  trigger_yaw_ = HeadingYaw(b.orientation);
  trigger_time_ = time_;
  mode_ = Mode::kStunt;
  result_recorded_ = false;
  if (baseline_) StyleFeatures(b.orientation, b.linear_velocity, b.angular_velocity, 0.0,
                               std::span<float>(style_).subspan(StyleState::kSize));
  tracker_.Start();
  ++stats_.stunts_triggered;
  if (options_.record_events) {
    StuntEvent e;
    e.type = StuntEvent::Type::kTriggered;
    e.time = time_;
    e.attempt = attempts_;
    events_.push_back(e);
  }
}

void LineRideEnv::EndStunt(bool success, StuntFailure failure, int waypoint, int key,
                           double theta) {
  if (!result_recorded_) RecordStuntEnd(success, failure, waypoint, key, theta);
  ReturnToDriving();
}

void LineRideEnv::RecordStuntEnd(bool success, StuntFailure failure, int waypoint, int key,
                                 double theta) {
  RecordResult(success, failure, waypoint, key, theta, tracker_.metrics());
  tracker_.Abort();
  result_recorded_ = true;
}

void LineRideEnv::RecordResult(bool success, StuntFailure failure, int waypoint, int key,
                               double theta, const StuntMetrics& metrics) {
  if (success) ++stats_.stunts_succeeded;
  if (options_.record_events) {
    StuntEvent e;
    e.type = success ? StuntEvent::Type::kSucceeded : StuntEvent::Type::kFailed;
    e.time = time_;
    e.attempt = attempts_;
    e.waypoint = waypoint;
    e.key = key;
    e.theta = theta;
    e.failure = failure;
    e.metrics = metrics;
    events_.push_back(e);
  }
  ++attempts_;
}

void LineRideEnv::FinishStunt() {
  settling_ = true;
  settle_until_ = time_ + config_.episode.settle_s;
  settle_metrics_ = tracker_.metrics();
  tracker_.Abort();
  ReturnToDriving();
  if (config_.episode.settle_s <= 0.0) ResolveSettling(false);  // counts at the last waypoint
}

void LineRideEnv::ResolveSettling(bool fell) {
  settling_ = false;
  if (!fell) terms_[kStuntSuccessTerm] = config_.rewards.stunt_success;
  RecordResult(!fell, fell ? StuntFailure::kFellAfterFinish : StuntFailure::kNone,
               fell ? static_cast<int>(active_stunt_->waypoints.size()) - 1 : -1, -1, 0.0,
               settle_metrics_);
}

void LineRideEnv::ReturnToDriving() {
  result_recorded_ = false;
  mode_ = Mode::kDriving;
  next_switch_ = time_ + Sample(rng_, config_.episode.switch_s);
  // an approach command held through the stunt gives way to sampled commands again
  if (options_.auto_commands && std::isinf(next_speed_)) next_speed_ = next_yaw_rate_ = time_;
}

void LineRideEnv::RecordProgress(const StuntStep& s) {
  if (!options_.record_events) return;
  for (int k = 0; k < s.waypoints_reached; ++k) {
    StuntEvent e;
    e.type = StuntEvent::Type::kWaypointReached;
    e.time = time_;
    e.attempt = attempts_;
    e.waypoint = tracker_.metrics().waypoints_reached - s.waypoints_reached + k + 1;
    events_.push_back(e);
  }
  for (int k = 0; k < s.key_orientations_met; ++k) {
    StuntEvent e;
    e.type = StuntEvent::Type::kKeyOrientationMet;
    e.time = time_;
    e.attempt = attempts_;
    e.key = tracker_.metrics().key_orientations_met - s.key_orientations_met + k;
    events_.push_back(e);
  }
}

StuntStep LineRideEnv::TrackStunt(const BaseState& b) {
  if (const Bicycle* bike = robot_->bicycle()) tracker_.AddDriveWheelSlip(bike->DriveWheelSlip(), dt_);
  return tracker_.Update(StuntPositionOf(b), StuntOrientationOf(b), robot_->Airborne(), dt_);
}

// The baseline's stunt mode: reward tracking the time-indexed target, judge the attempt with
// the same tracker as LineRides (its key-orientation rewards included) without letting it end
// the episode, and end the episode when the base is farther than the margin from the target
// or falls. Stunt mode lasts until the tracker finishes or the reference has ended (plus
// hold_s); a failed attempt keeps following the reference until then.
void LineRideEnv::StepBaselineStunt(const BaseState& b, EnvStep& out) {
  const auto& w = config_.rewards;
  const BaselineTaskConfig& c = config_.wasabi;
  const double t = time_ - trigger_time_;
  const Vec3 x = StuntPositionOf(b);
  const double err = (x - reference_->Target(t)).norm();
  terms_[kReferenceTrackingTerm] =
      c.tracking * std::exp(-err * err / (c.tracking_sigma * c.tracking_sigma)) * dt_;
  // the transition (last state, this state)
  std::copy_n(style_.begin() + StyleState::kSize, StyleState::kSize, style_.begin());
  StyleFeatures(b.orientation, b.linear_velocity, b.angular_velocity, x.z(),
                std::span<float>(style_).subspan(StyleState::kSize));
  style_valid_ = true;
  if (tracker_.active()) {
    const StuntStep s = TrackStunt(b);
    terms_[kKeyOrientationTerm] = w.key_orientation * s.key_orientation;
    terms_[kSequenceTerm] = w.sequence_orientation * s.sequence;
    RecordProgress(s);
    if (s.failure != StuntFailure::kNone) {
      RecordStuntEnd(false, s.failure, s.failed_waypoint, s.failed_key, s.failed_theta);
    } else if (s.finished) {
      FinishStunt();
      return;
    }
  }
  const int goal = tracker_.goal();
  if (robot_->BodyOnGround()) {
    ++stats_.falls;
    EndStunt(false, StuntFailure::kFall, goal, -1, 0.0);
    out.terminated = true;
  } else if (err > active_stunt_->margin) {
    EndStunt(false, StuntFailure::kOffReference, goal, -1, 0.0);
    out.terminated = true;
  } else if (t > reference_->duration() + c.hold_s || t > config_.episode.stunt_timeout_s) {
    EndStunt(false, StuntFailure::kTimeout, goal, -1, 0.0);  // a failure already recorded stays
  }
  if (out.terminated) style_valid_ = false;
}

bool LineRideEnv::StyleTransition(std::span<float> out) const {
  if (!style_valid_) return false;
  std::copy(style_.begin(), style_.end(), out.begin());
  return true;
}

Vec3 LineRideEnv::StuntPositionOf(const BaseState& b) const {
  const Eigen::AngleAxisd unyaw(-trigger_yaw_, Vec3::UnitZ());
  return unyaw * (b.position - trigger_position_);
}

Quat LineRideEnv::StuntOrientationOf(const BaseState& b) const {
  return Quat(Eigen::AngleAxisd(-trigger_yaw_, Vec3::UnitZ())) * b.orientation;
}

Vec3 LineRideEnv::StuntPosition() const { return StuntPositionOf(robot_->base()); }
Quat LineRideEnv::StuntOrientation() const { return StuntOrientationOf(robot_->base()); }

// stunt mode: the guideline, key orientations and their terminations
void LineRideEnv::StuntModeStep(const BaseState& b, EnvStep& out) {
  const auto& w = config_.rewards;
  const StuntStep s = TrackStunt(b);
  terms_[kLineTerm] = w.line * s.line;
  terms_[kKeyOrientationTerm] = w.key_orientation * s.key_orientation;
  terms_[kSequenceTerm] = w.sequence_orientation * s.sequence;
  RecordProgress(s);
  if (s.failure != StuntFailure::kNone) {
    EndStunt(false, s.failure, s.failed_waypoint, s.failed_key, s.failed_theta);
    out.terminated = true;
  } else if (s.finished) {
    FinishStunt();
  } else if (robot_->BodyOnGround()) {
    ++stats_.falls;
    EndStunt(false, StuntFailure::kFall, tracker_.goal(), -1, 0.0);
    out.terminated = true;
  } else if (time_ - trigger_time_ > config_.episode.stunt_timeout_s) {
    EndStunt(false, StuntFailure::kTimeout, tracker_.goal(), -1, 0.0);
    out.terminated = true;
  }
}

}  // namespace rl
