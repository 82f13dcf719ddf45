// The WASABI-style baseline (docs/training.md, "The WASABI-style baseline"; Li et al. 2023): the
// stunt's guideline as a time-indexed reference, the base-state features its critic
// compares, and the Wasserstein critic with a gradient penalty on reference samples.
// The task side (tracking reward, termination) lives in LineRideEnv with task.method
// "wasabi"; the runner mixes the critic's style reward into the rewards.
#pragma once

#include <span>
#include <vector>

#include "rl/guideline.h"
#include "rl/nn.h"

namespace rl {

/// Base-state features of one step, as the critic sees them: base linear velocity (3) and
/// angular velocity (3) in the base frame, gravity direction in the base frame (3), and
/// the base height above the trigger point (1). (The paper's "base height" up to a
/// constant on flat ground.) A transition is two consecutive ones (20 numbers).
struct StyleState {
  static constexpr int kSize = 10;
  static constexpr int kTransition = 2 * kSize;
};

/// Writes the StyleState features of a base with orientation q, world linear velocity v
/// and angular velocity w, `rise` above the trigger point, into out (kSize).
void StyleFeatures(const Quat& q, const Vec3& v, const Vec3& w, double rise, std::span<float> out);

/// A stunt's waypoints taken as a time-indexed reference: the target moves along the
/// polyline from the trigger point through the waypoints at a constant speed, one
/// waypoint every `interval_s` (so the interval sets the average speed).
class TimeIndexedReference {
 public:
  /// Throws std::invalid_argument for a stunt without waypoints or interval_s <= 0.
  TimeIndexedReference(const StuntSpec& stunt, double interval_s);

  double interval() const { return interval_s_; }
  double speed() const { return speed_; }                ///< average speed [m/s]
  double duration() const { return length_ / speed_; }   ///< until the last waypoint [s]
  /// The target t seconds after the trigger (the last waypoint after duration()).
  Vec3 Target(double t) const;
  /// The reference's base orientation t seconds after the trigger: slerped by arc length
  /// between the trigger (identity), the position-based key orientations and the heading
  /// of the last segment at the end.
  Quat Orientation(double t) const;
  /// Reference transitions sampled every dt from the trigger to duration() (kTransition x M).
  MatF Transitions(double dt) const;

 private:
  double interval_s_, speed_ = 1.0, length_ = 0.0;
  std::vector<Vec3> points_;    // the trigger point, then the waypoints
  std::vector<double> arc_;     // arc length of each point along the polyline
  std::vector<double> anchor_s_;  // orientation anchors: arc length and orientation
  std::vector<Quat> anchor_q_;
  Vec3 PointAt(double s) const;
};

/// Sums of one critic loss evaluation.
struct CriticLoss {
  double total = 0.0;
  double wasserstein = 0.0;   ///< 0.5 (-mean D(reference) + mean D(policy))
  double penalty = 0.0;       ///< mean |dD/dx|^2 over the reference samples (unweighted)
  double d_reference = 0.0, d_policy = 0.0;  ///< mean outputs
};

/// The Wasserstein critic D: an ELU MLP from a transition (StyleState::kTransition) to a
/// scalar, high for the reference, low for the policy.
class WassersteinCritic {
 public:
  WassersteinCritic(int inputs, const std::vector<int>& hidden, Rng& rng);

  Mlp& mlp() { return mlp_; }
  const Mlp& mlp() const { return mlp_; }
  int num_params() const { return mlp_.num_params(); }

  /// D for each column of x (inputs x B).
  VecF Evaluate(const MatF& x) const;
  /// dD/dx for each column of x (inputs x B).
  MatF InputGradient(const MatF& x) const;
  /// The gradient penalty mean_j |dD/dx_j|^2 over the columns of x; adds `weight` times its
  /// gradient with respect to the parameters to `grad` (double backpropagation).
  double GradientPenalty(const MatF& x, double weight, std::span<float> grad) const;
  /// 0.5 (-mean D(reference) + mean D(policy)) + gp_weight * GradientPenalty(reference);
  /// writes its gradient with respect to the parameters into `grad` (num_params).
  CriticLoss Loss(const MatF& policy, const MatF& reference, double gp_weight,
                  std::span<float> grad) const;

 private:
  Mlp mlp_;
};

}  // namespace rl
