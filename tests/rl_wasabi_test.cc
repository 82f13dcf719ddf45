// The WASABI-style baseline's pieces: the Wasserstein critic's input gradient and its
// gradient penalty's parameter gradient against finite differences, the loss gradient,
// and the time-indexed reference against hand-computed points.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rl/wasabi.h"

namespace rl {
namespace {

MatF RandomBatch(int rows, int cols, Rng& rng) {
  MatF x(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) x(i, j) = static_cast<float>(rng.Uniform(-1.5, 1.5));
  return x;
}

// in double where it matters: float central differences with h = 1e-2 on a smooth ELU net
constexpr double kH = 1e-2;

TEST(WassersteinCritic, InputGradientMatchesFiniteDifferences) {
  Rng rng(3);
  WassersteinCritic critic(6, {16, 8}, rng);
  const MatF x = RandomBatch(6, 5, rng);
  const MatF g = critic.InputGradient(x);
  for (int j = 0; j < x.cols(); ++j)
    for (int i = 0; i < x.rows(); ++i) {
      MatF xp = x, xm = x;
      xp(i, j) += static_cast<float>(kH);
      xm(i, j) -= static_cast<float>(kH);
      const double fd = (critic.Evaluate(xp)(j) - critic.Evaluate(xm)(j)) / (2 * kH);
      EXPECT_NEAR(g(i, j), fd, 2e-3 + 2e-2 * std::abs(fd)) << "input " << i << " sample " << j;
    }
}

TEST(WassersteinCritic, GradientPenaltyParameterGradientMatchesFiniteDifferences) {
  Rng rng(5);
  WassersteinCritic critic(5, {12, 7}, rng);
  // push biases off zero so that both ELU branches (and elu'' != 0) are exercised
  for (float& p : critic.mlp().params()) p += static_cast<float>(rng.Uniform(-0.3, 0.3));
  const MatF x = RandomBatch(5, 9, rng);
  std::vector<float> grad(static_cast<std::size_t>(critic.num_params()), 0.0f);
  const double weight = 2.0;
  const double p0 = critic.GradientPenalty(x, weight, grad);
  EXPECT_GT(p0, 0.0);
  std::vector<float> unused(grad.size());
  int checked = 0, nonzero = 0;
  for (int k = 0; k < critic.num_params(); ++k) {
    auto params = critic.mlp().params();
    const float keep = params[static_cast<std::size_t>(k)];
    params[static_cast<std::size_t>(k)] = keep + static_cast<float>(kH);
    const double up = critic.GradientPenalty(x, 0.0, unused);
    params[static_cast<std::size_t>(k)] = keep - static_cast<float>(kH);
    const double down = critic.GradientPenalty(x, 0.0, unused);
    params[static_cast<std::size_t>(k)] = keep;
    const double fd = weight * (up - down) / (2 * kH);
    EXPECT_NEAR(grad[static_cast<std::size_t>(k)], fd, 2e-3 + 3e-2 * std::abs(fd)) << "parameter " << k;
    ++checked;
    if (std::abs(fd) > 1e-3) ++nonzero;
  }
  EXPECT_EQ(checked, critic.num_params());
  EXPECT_GT(nonzero, checked / 2);  // the check is not vacuous
}

TEST(WassersteinCritic, LossGradientMatchesFiniteDifferences) {
  Rng rng(11);
  WassersteinCritic critic(4, {10}, rng);
  const MatF policy = RandomBatch(4, 7, rng), reference = RandomBatch(4, 5, rng);
  std::vector<float> grad(static_cast<std::size_t>(critic.num_params()));
  const CriticLoss loss = critic.Loss(policy, reference, 5.0, grad);
  EXPECT_NEAR(loss.total, loss.wasserstein + 5.0 * loss.penalty, 1e-9);
  EXPECT_NEAR(loss.wasserstein, 0.5 * (loss.d_policy - loss.d_reference), 1e-9);
  std::vector<float> unused(grad.size());
  for (int k = 0; k < critic.num_params(); ++k) {
    auto params = critic.mlp().params();
    const float keep = params[static_cast<std::size_t>(k)];
    params[static_cast<std::size_t>(k)] = keep + static_cast<float>(kH);
    const double up = critic.Loss(policy, reference, 5.0, unused).total;
    params[static_cast<std::size_t>(k)] = keep - static_cast<float>(kH);
    const double down = critic.Loss(policy, reference, 5.0, unused).total;
    params[static_cast<std::size_t>(k)] = keep;
    const double fd = (up - down) / (2 * kH);
    EXPECT_NEAR(grad[static_cast<std::size_t>(k)], fd, 2e-3 + 3e-2 * std::abs(fd)) << "parameter " << k;
  }
}

TEST(WassersteinCritic, TrainingSeparatesReferenceFromPolicy) {
  // a few hundred Adam steps on two clouds: D(reference) ends above D(policy) and the
  // penalty keeps the reference's slope bounded
  Rng rng(2);
  WassersteinCritic critic(2, {16, 16}, rng);
  MatF reference = RandomBatch(2, 64, rng), policy = RandomBatch(2, 64, rng);
  reference.array() *= 0.2f;
  policy.row(0).array() += 2.0f;
  Adam adam(critic.num_params());
  std::vector<float> grad(static_cast<std::size_t>(critic.num_params()));
  CriticLoss loss;
  for (int i = 0; i < 300; ++i) {
    loss = critic.Loss(policy, reference, 5.0, grad);
    adam.Step(critic.mlp().params(), grad, 1e-3f);
  }
  EXPECT_GT(loss.d_reference - loss.d_policy, 0.3);
  EXPECT_LT(loss.penalty, 1.0);
}

StuntSpec StraightStunt() {
  // five waypoints 0.25 m apart along x, a 30 degree pitch key at the third
  StuntSpec s;
  s.name = "Straight";
  for (int i = 1; i <= 4; ++i) s.waypoints.push_back({Vec3(0.25 * i, 0, 0), 0.25 * i});
  KeyOrientation k;
  k.waypoint = 1;
  k.q = QuatFromRollPitchYawDeg(0, 30, 0);
  s.key_orientations.push_back(k);
  return s;
}

TEST(TimeIndexedReference, PointsAndSpeedFromTheInterval) {
  const TimeIndexedReference ref(StraightStunt(), 0.2);
  EXPECT_NEAR(ref.speed(), 0.25 / 0.2, 1e-12);  // one waypoint every 0.2 s
  EXPECT_NEAR(ref.duration(), 0.8, 1e-12);
  EXPECT_NEAR((ref.Target(0.0) - Vec3::Zero()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ref.Target(0.3) - Vec3(0.375, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ref.Target(5.0) - Vec3(1.0, 0, 0)).norm(), 0.0, 1e-12);  // waits at the end
  // orientation: identity at the trigger, the key at waypoint 2 (0.5 m, t = 0.4 s), half of
  // it at 0.2 s, back to the end heading (identity) at 0.8 s
  EXPECT_NEAR(OrientationDistance(ref.Orientation(0.4), QuatFromRollPitchYawDeg(0, 30, 0)), 0.0, 1e-9);
  EXPECT_NEAR(OrientationDistance(ref.Orientation(0.2), QuatFromRollPitchYawDeg(0, 15, 0)), 0.0, 1e-9);
  EXPECT_NEAR(OrientationDistance(ref.Orientation(0.8), Quat::Identity()), 0.0, 1e-9);
}

TEST(TimeIndexedReference, TransitionsCarryVelocityGravityAndPitchRate) {
  const TimeIndexedReference ref(StraightStunt(), 0.2);
  const double dt = 0.02;
  const MatF tr = ref.Transitions(dt);
  ASSERT_EQ(tr.rows(), StyleState::kTransition);
  ASSERT_EQ(tr.cols(), 40);  // 0.8 s / 0.02 s
  // at t = 0.1 s (column 5, first half): pitch 7.5 deg nose up, speed 1.25 m/s along world x,
  // pitching up at 30 deg / 0.4 s about -y
  const double pitch = 7.5 * std::numbers::pi / 180.0;
  const auto s = tr.col(5).head(StyleState::kSize);
  EXPECT_NEAR(s(0), 1.25 * std::cos(pitch), 1e-4);  // forward in the base frame
  EXPECT_NEAR(s(2), -1.25 * std::sin(pitch), 1e-4);  // nose up: the motion points below base x
  EXPECT_NEAR(s(4), -(30.0 * std::numbers::pi / 180.0) / 0.4, 1e-3);
  EXPECT_NEAR(s(6), -std::sin(pitch), 1e-5);  // gravity in the base frame
  EXPECT_NEAR(s(8), -std::cos(pitch), 1e-5);
  EXPECT_NEAR(s(9), 0.0, 1e-9);
  // consecutive columns share their state
  EXPECT_TRUE(tr.col(5).tail(StyleState::kSize).isApprox(tr.col(6).head(StyleState::kSize)));
}

TEST(TimeIndexedReference, BadInputsAreRefused) {
  EXPECT_THROW(TimeIndexedReference(StuntSpec{}, 0.1), std::invalid_argument);
  EXPECT_THROW(TimeIndexedReference(StraightStunt(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace rl
