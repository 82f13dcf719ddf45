// rl/nn and rl/ppo with numbers: finite-difference checks of every MLP layer, the Gaussian
// log-prob and entropy and each PPO loss term; the clipped surrogate, clipped value loss and
// clip fraction by hand; GAE with a termination and a time-out; the adaptive learning rate;
// the KL, the observation normalizer and Adam against closed forms; determinism per seed and
// whatever the thread count; the NaN guard's messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "rl/nn.h"
#include "rl/ppo.h"
#include "rl/random.h"

namespace rl {
namespace {

// ---- helpers ---------------------------------------------------------------------------------

MatF RandomMat(Rng& rng, int rows, int cols, double sigma = 1.0) {
  MatF m(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) m(r, c) = static_cast<float>(rng.Normal(sigma));
  return m;
}

void Randomize(std::span<float> v, Rng& rng, double sigma) {
  for (float& x : v) x = static_cast<float>(rng.Normal(sigma));
}

// Central difference of f with respect to one float, in double. The slope is taken over the
// perturbation the float really got (x +- h rounded to float), not over the nominal 2h.
double CentralDifference(float& x, double h, const std::function<double()>& f) {
  const float x0 = x;
  x = static_cast<float>(static_cast<double>(x0) + h);
  const double xp = x;
  const double fp = f();
  x = static_cast<float>(static_cast<double>(x0) - h);
  const double xm = x;
  const double fm = f();
  x = x0;
  return (fp - fm) / (xp - xm);
}

struct GradCheck {
  int checked = 0;
  int failed = 0;
  double max_fd = 0.0;     // largest |finite difference| of the group
  double worst_rel = 0.0;  // largest |analytic - fd| / |fd| over entries with |fd| > 1% of max
};

// Checks analytic[i] against central differences of f for i in [begin, end) of `params`.
// An entry passes when |analytic - fd| <= rtol |fd| + 0.1 rtol max|fd| (+1e-9): relative,
// with a floor at a tenth of the tolerance of the group's largest entry for entries that are
// nearly zero (float rounding in f is about 1e-7 |f| / h there).
GradCheck CheckGradient(std::span<float> params, std::span<const float> analytic, int begin,
                        int end, double h, double rtol, const std::function<double()>& f,
                        const std::string& what) {
  GradCheck out;
  std::vector<double> fd;
  for (int i = begin; i < end; ++i) fd.push_back(CentralDifference(params[i], h, f));
  for (double d : fd) out.max_fd = std::max(out.max_fd, std::abs(d));
  std::ostringstream failures;
  for (int i = begin; i < end; ++i) {
    const double num = fd[static_cast<std::size_t>(i - begin)];
    const double ana = analytic[static_cast<std::size_t>(i)];
    const double err = std::abs(ana - num);
    const double tol = rtol * std::abs(num) + 0.1 * rtol * out.max_fd + 1e-9;
    if (std::abs(num) > 0.01 * out.max_fd && out.max_fd > 0.0)
      out.worst_rel = std::max(out.worst_rel, err / std::abs(num));
    ++out.checked;
    if (err > tol) {
      ++out.failed;
      if (out.failed <= 5)
        failures << "\n  " << what << "[" << i << "]: analytic " << ana << ", finite difference "
                 << num << " (tolerance " << tol << ")";
    }
  }
  EXPECT_EQ(out.failed, 0) << what << ": " << out.failed << " of " << out.checked
                           << " entries disagree" << failures.str();
  return out;
}

// The same over every layer of an MLP, weights and biases as separate groups (each with its
// own scale), so every layer is covered and named. Returns the totals.
GradCheck CheckMlpGradient(Mlp& net, std::span<const float> analytic, double h, double rtol,
                           const std::function<double()>& f, const std::string& what) {
  GradCheck total;
  const float* base = net.params().data();
  for (int l = 0; l < net.num_layers(); ++l) {
    const int w0 = static_cast<int>(net.weight(l).data() - base);
    const int b0 = static_cast<int>(net.bias(l).data() - base);
    const int b1 = b0 + static_cast<int>(net.bias(l).size());
    EXPECT_EQ(b0, w0 + static_cast<int>(net.weight(l).size())) << "bias follows weights";
    for (const auto& [from, to, kind] :
         {std::tuple{w0, b0, "weight"}, std::tuple{b0, b1, "bias"}}) {
      const GradCheck g = CheckGradient(net.params(), analytic, from, to, h, rtol, f,
                                        what + " layer " + std::to_string(l) + " " + kind);
      total.checked += g.checked;
      total.failed += g.failed;
      total.max_fd = std::max(total.max_fd, g.max_fd);
      total.worst_rel = std::max(total.worst_rel, g.worst_rel);
    }
  }
  return total;
}

double MaxAbs(std::span<const float> v) {
  double m = 0.0;
  for (float x : v) m = std::max(m, static_cast<double>(std::abs(x)));
  return m;
}

// ---- Mlp -------------------------------------------------------------------------------------

// A double-precision reference of Linear - ELU - ... - Linear from the flat parameters.
Eigen::MatrixXd ReferenceForward(const Mlp& net, const MatF& x) {
  Eigen::MatrixXd a = x.cast<double>();
  for (int l = 0; l < net.num_layers(); ++l) {
    Eigen::MatrixXd z = net.weight(l).cast<double>() * a;
    z.colwise() += net.bias(l).cast<double>();
    if (l + 1 == net.num_layers()) return z;
    a = z.unaryExpr([](double v) { return v > 0.0 ? v : std::expm1(v); });
  }
  return a;
}

TEST(MlpTest, ForwardMatchesDoubleReference) {
  Rng rng(3);
  Mlp net({5, 7, 6, 3});
  EXPECT_EQ(net.num_params(), 7 * 5 + 7 + 6 * 7 + 6 + 3 * 6 + 3);
  Randomize(net.params(), rng, 0.6);
  const MatF x = RandomMat(rng, 5, 9);
  MatF y;
  net.Forward(x, y);
  const Eigen::MatrixXd ref = ReferenceForward(net, x);
  ASSERT_EQ(y.rows(), 3);
  ASSERT_EQ(y.cols(), 9);
  EXPECT_LT((y.cast<double>() - ref).cwiseAbs().maxCoeff(),
            1e-5 * (1.0 + ref.cwiseAbs().maxCoeff()));
}

// L = sum(w .* y) for a fixed random w, so dL/dy = w.
TEST(MlpTest, BackwardMatchesFiniteDifferences) {
  Rng rng(5);
  Mlp net({5, 7, 6, 3});
  Randomize(net.params(), rng, 0.6);
  MatF x = RandomMat(rng, 5, 8);
  const MatF w = RandomMat(rng, 3, 8);
  const auto loss = [&] {
    MatF y;
    net.Forward(x, y);
    return (y.cast<double>().array() * w.cast<double>().array()).sum();
  };
  MlpCache cache;
  MatF y, dx;
  net.Forward(x, y, &cache);
  std::vector<float> grad(static_cast<std::size_t>(net.num_params()), 0.0f);
  net.Backward(cache, w, grad, &dx);

  const GradCheck params = CheckMlpGradient(net, grad, 1e-2, 1e-2, loss, "dL/dparams");
  EXPECT_EQ(params.checked, net.num_params());
  EXPECT_GT(params.max_fd, 0.1);
  EXPECT_LT(params.worst_rel, 1e-2);

  ASSERT_EQ(dx.rows(), 5);
  ASSERT_EQ(dx.cols(), 8);
  const GradCheck inputs =
      CheckGradient(std::span<float>(x.data(), 40), std::span<const float>(dx.data(), 40), 0, 40,
                    1e-2, 1e-2, loss, "dL/dx");
  EXPECT_EQ(inputs.checked, 40);
  EXPECT_GT(inputs.max_fd, 0.1);

  // Backward adds to the gradient it is given, and dx is optional
  std::vector<float> twice = grad;
  net.Backward(cache, w, twice);
  for (std::size_t i = 0; i < grad.size(); ++i)
    EXPECT_NEAR(twice[i], 2.0f * grad[i], 1e-6 * (1.0 + std::abs(grad[i]))) << i;
}

// Eigen's kernels peel loops by a pointer's alignment, which changes the rounding: results
// must not depend on where the caller's gradient buffer (a std::span) lies in memory, or the
// same seed would not give the same weights from run to run.
TEST(MlpTest, BackwardDoesNotDependOnTheGradientBufferAddress) {
  Rng rng(7);
  Mlp net({5, 16, 12, 3});
  Randomize(net.params(), rng, 0.5);
  const MatF x = RandomMat(rng, 5, 6), dy = RandomMat(rng, 3, 6);
  MlpCache cache;
  MatF y;
  net.Forward(x, y, &cache);
  const int n = net.num_params();
  // one 64-byte aligned block, the gradient placed at every float offset within 32 bytes
  std::vector<float> block(static_cast<std::size_t>(n + 32));
  float* aligned = block.data();
  while (reinterpret_cast<std::uintptr_t>(aligned) % 64 != 0) ++aligned;
  std::vector<float> first;
  for (int offset = 0; offset < 8; ++offset) {
    std::span<float> grad(aligned + offset, static_cast<std::size_t>(n));
    std::fill(grad.begin(), grad.end(), 0.0f);
    net.Backward(cache, dy, grad);
    if (offset == 0) first.assign(grad.begin(), grad.end());
    int differ = 0;
    for (int i = 0; i < n; ++i)
      differ += grad[static_cast<std::size_t>(i)] != first[static_cast<std::size_t>(i)];
    EXPECT_EQ(differ, 0) << "gradient at a " << 4 * offset << "-byte offset";
  }
}

TEST(MlpTest, OrthogonalInitHasOrthonormalRowsOrColumnsTimesGain) {
  Rng rng(9);
  Mlp net({5, 7, 6, 3});
  net.InitOrthogonal(rng, std::sqrt(2.0f), 0.01f);
  for (int l = 0; l < net.num_layers(); ++l) {
    const Eigen::MatrixXd wt = net.weight(l).cast<double>();
    const double gain = l + 1 == net.num_layers() ? 0.01 : std::sqrt(2.0);
    // a tall matrix has orthonormal columns, a wide one orthonormal rows
    const Eigen::MatrixXd gram = wt.rows() >= wt.cols() ? Eigen::MatrixXd(wt.transpose() * wt)
                                                        : Eigen::MatrixXd(wt * wt.transpose());
    const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(gram.rows(), gram.cols());
    EXPECT_LT((gram / (gain * gain) - eye).cwiseAbs().maxCoeff(), 1e-5) << "layer " << l;
    EXPECT_EQ(net.bias(l).cwiseAbs().maxCoeff(), 0.0f) << "layer " << l;
  }
}

// ---- Gaussian log-prob and entropy -----------------------------------------------------------

TEST(GaussianTest, LogProbValueAndGradientsMatchClosedForm) {
  Rng rng(13);
  const int k = 3, b = 10;
  const MatF actions = RandomMat(rng, k, b);
  MatF mean = RandomMat(rng, k, b, 0.5);
  VecF log_std(k);
  log_std << -0.4f, 0.1f, 0.5f;
  const VecF c = RandomMat(rng, b, 1);  // L = sum_j c_j log p_j

  // value: -sum log std - k/2 log(2 pi) - 1/2 sum z^2, in double
  const VecF logp = GaussianLogProb(actions, mean, log_std);
  ASSERT_EQ(logp.size(), b);
  for (int j = 0; j < b; ++j) {
    double expected = -0.5 * k * std::log(2.0 * std::numbers::pi);
    for (int i = 0; i < k; ++i) {
      const double z = (actions(i, j) - mean(i, j)) / std::exp(static_cast<double>(log_std(i)));
      expected += -static_cast<double>(log_std(i)) - 0.5 * z * z;
    }
    EXPECT_NEAR(logp(j), expected, 1e-5 * (1.0 + std::abs(expected))) << j;
  }

  // analytic gradients: dL/dmu = c (a - mu) / var, dL/dlog_std = sum_j c_j (z^2 - 1)
  std::vector<float> dmean(static_cast<std::size_t>(k * b)),
      dlog_std(static_cast<std::size_t>(k), 0.0f);
  for (int j = 0; j < b; ++j)
    for (int i = 0; i < k; ++i) {
      const double s = std::exp(static_cast<double>(log_std(i)));
      const double z = (actions(i, j) - mean(i, j)) / s;
      dmean[static_cast<std::size_t>(j * k + i)] = static_cast<float>(c(j) * z / s);
      dlog_std[static_cast<std::size_t>(i)] += static_cast<float>(c(j) * (z * z - 1.0));
    }
  const auto loss = [&] {
    return GaussianLogProb(actions, mean, log_std).cast<double>().dot(c.cast<double>());
  };
  const GradCheck gm = CheckGradient(std::span<float>(mean.data(), static_cast<std::size_t>(k * b)),
                                     dmean, 0, k * b, 1e-3, 1e-2, loss, "dlogp/dmean");
  const GradCheck gs = CheckGradient(std::span<float>(log_std.data(), static_cast<std::size_t>(k)),
                                     dlog_std, 0, k, 1e-3, 1e-2, loss, "dlogp/dlog_std");
  EXPECT_EQ(gm.checked + gs.checked, 33);
  EXPECT_GT(gm.max_fd, 0.1);
  EXPECT_GT(gs.max_fd, 0.1);
}

TEST(GaussianTest, EntropyIsClosedFormWithUnitSlope) {
  VecF log_std(4);
  log_std << -1.0f, -0.2f, 0.3f, 0.9f;
  // sum(log std) + k/2 (1 + log 2 pi) = 0 + 2 (1 + 1.8378770664) = 5.6757541328
  EXPECT_NEAR(GaussianEntropy(log_std), 5.6757541328, 1e-5);
  const std::vector<float> ones(4, 1.0f);
  const auto entropy = [&] { return static_cast<double>(GaussianEntropy(log_std)); };
  const GradCheck g = CheckGradient(std::span<float>(log_std.data(), 4), ones, 0, 4, 1e-2, 1e-3,
                                    entropy, "dH/dlog_std");
  EXPECT_EQ(g.checked, 4);
}

// ---- PPO loss terms --------------------------------------------------------------------------

constexpr int kObs = 5, kPriv = 2, kAct = 3;

PpoConfig TinyConfig() {
  PpoConfig c;
  c.actor_hidden = {8, 6};
  c.critic_hidden = {8, 6};
  c.steps_per_env = 3;
  c.epochs = 1;
  c.mini_batches = 1;
  c.clip = 0.2;
  c.schedule = LrSchedule::kFixed;
  c.normalize_observations = false;
  c.normalize_advantages = false;
  return c;
}

// Parameters of a useful scale (the orthogonal init's 0.01 output gain would leave the
// earlier actor layers with gradients too small to check well).
void RandomizeModel(Ppo& ppo, std::uint64_t seed) {
  Rng rng(seed);
  Randomize(ppo.model().actor.params(), rng, 0.5);
  Randomize(ppo.model().critic.params(), rng, 0.5);
  ppo.model().log_std << -0.3f, 0.1f, 0.35f;
}

// Ratios and value offsets per sample, chosen >= 0.1 away from the clip kinks at 0.8 and
// 1.2 (and |v - old| >= 0.05 from 0.2), with advantage signs that make some clipped samples
// active (the unclipped branch is the max) and others flat.
constexpr int kBatch = 12;
constexpr double kRatio[kBatch] = {0.55, 0.7, 0.9, 1.0, 1.1, 1.35, 1.6, 0.95, 1.05, 0.6, 1.3, 1.45};
constexpr double kAdvSign[kBatch] = {1, -1, 1, -1, 1, 1, -1, -1, 1, -1, 1, -1};
// old_value = v - d, returns = v + e
constexpr double kValueD[kBatch] = {0.1, -0.1,  0.35, 0.35, -0.45, -0.5,
                                    0.6, -0.15, 0.3,  -0.3, 0.05,  -0.25};
constexpr double kValueE[kBatch] = {0.8,  -0.6, 0.7,  -0.9, -0.8, 0.9,
                                    0.05, 0.4,  -0.4, -0.3, -1.1, 1.0};

MiniBatch MakeBatch(const Ppo& ppo, std::uint64_t seed, bool with_advantages) {
  Rng rng(seed);
  const ActorCritic& m = ppo.model();
  MiniBatch b;
  b.obs = RandomMat(rng, kObs, kBatch);
  b.critic_obs.resize(kObs + kPriv, kBatch);
  b.critic_obs.topRows(kObs) = b.obs;
  b.critic_obs.bottomRows(kPriv) = RandomMat(rng, kPriv, kBatch);
  MatF mean, value;
  m.actor.Forward(b.obs, mean);
  m.critic.Forward(b.critic_obs, value);
  const VecF std_dev = m.log_std.array().exp();
  b.actions = mean + (RandomMat(rng, kAct, kBatch).array().colwise() * std_dev.array()).matrix();
  b.old_mean = mean + RandomMat(rng, kAct, kBatch, 0.05);
  b.old_log_std = m.log_std.array() + 0.05f;
  const VecF logp = GaussianLogProb(b.actions, mean, m.log_std);
  b.old_log_prob.resize(kBatch);
  b.old_value.resize(kBatch);
  b.advantages.resize(kBatch);
  b.returns.resize(kBatch);
  for (int j = 0; j < kBatch; ++j) {
    b.old_log_prob(j) = logp(j) - static_cast<float>(std::log(kRatio[j]));
    b.advantages(j) =
        with_advantages ? static_cast<float>(kAdvSign[j] * rng.Uniform(0.5, 1.5)) : 0.0f;
    b.old_value(j) = value(0, j) - static_cast<float>(kValueD[j]);
    b.returns(j) = value(0, j) + static_cast<float>(kValueE[j]);
  }
  return b;
}

struct LossChecks {
  GradCheck actor, critic, log_std;
};

LossChecks CheckLossGradients(Ppo& ppo, const MiniBatch& batch, const std::string& what) {
  const PpoLoss loss = ppo.EvaluateLoss(batch);
  const auto f = [&] { return ppo.LossValue(batch); };
  constexpr double kH = 2e-3, kRtol = 1e-2;
  LossChecks out;
  out.actor = CheckMlpGradient(ppo.model().actor, loss.actor_grad, kH, kRtol, f, what + " actor");
  out.critic =
      CheckMlpGradient(ppo.model().critic, loss.critic_grad, kH, kRtol, f, what + " critic");
  out.log_std = CheckGradient(std::span<float>(ppo.model().log_std.data(), kAct), loss.log_std_grad,
                              0, kAct, kH, kRtol, f, what + " log_std");
  EXPECT_GE(out.actor.checked, 30);
  EXPECT_GE(out.critic.checked, 30);
  return out;
}

TEST(PpoLossTest, SurrogateGradientMatchesFiniteDifferences) {
  PpoConfig c = TinyConfig();
  c.value_coef = 0.0;
  c.entropy_coef = 0.0;
  Ppo ppo(4, kObs, kPriv, kAct, c, 1, 1);
  RandomizeModel(ppo, 21);
  const MiniBatch batch = MakeBatch(ppo, 22, true);
  const PpoLoss loss = ppo.EvaluateLoss(batch);
  // 0.55, 0.7, 1.35, 1.6, 0.6, 1.3 and 1.45 are outside [0.8, 1.2]
  EXPECT_NEAR(loss.clip_fraction, 7.0 / 12.0, 1e-12);
  const LossChecks g = CheckLossGradients(ppo, batch, "surrogate");
  EXPECT_GT(g.actor.max_fd, 1e-2);
  EXPECT_GT(g.log_std.max_fd, 1e-2);
  EXPECT_EQ(MaxAbs(loss.critic_grad), 0.0);
  EXPECT_EQ(g.critic.max_fd, 0.0);
  EXPECT_NEAR(loss.total, loss.surrogate, 1e-12);
}

TEST(PpoLossTest, ValueGradientMatchesFiniteDifferencesClippedAndNot) {
  for (const bool clipped : {true, false}) {
    SCOPED_TRACE(clipped ? "clipped value loss" : "plain value loss");
    PpoConfig c = TinyConfig();
    c.value_coef = 1.0;
    c.entropy_coef = 0.0;
    c.clipped_value_loss = clipped;
    Ppo ppo(4, kObs, kPriv, kAct, c, 1, 1);
    RandomizeModel(ppo, 31);
    const MiniBatch batch = MakeBatch(ppo, 32, false);
    const PpoLoss loss = ppo.EvaluateLoss(batch);
    const LossChecks g = CheckLossGradients(ppo, batch, clipped ? "clipped value" : "value");
    EXPECT_GT(g.critic.max_fd, 1e-2);
    EXPECT_EQ(MaxAbs(loss.actor_grad), 0.0);
    EXPECT_EQ(MaxAbs(loss.log_std_grad), 0.0);
    EXPECT_EQ(g.actor.max_fd, 0.0);
    EXPECT_NEAR(loss.total, loss.value, 1e-12);
  }
}

TEST(PpoLossTest, EntropyGradientIsMinusCoefficient) {
  PpoConfig c = TinyConfig();
  c.value_coef = 0.0;
  c.entropy_coef = 0.5;
  Ppo ppo(4, kObs, kPriv, kAct, c, 1, 1);
  RandomizeModel(ppo, 41);
  const MiniBatch batch = MakeBatch(ppo, 42, false);
  const PpoLoss loss = ppo.EvaluateLoss(batch);
  const LossChecks g = CheckLossGradients(ppo, batch, "entropy");
  for (int k = 0; k < kAct; ++k)
    EXPECT_FLOAT_EQ(loss.log_std_grad[static_cast<std::size_t>(k)], -0.5f);
  EXPECT_EQ(MaxAbs(loss.actor_grad), 0.0);
  EXPECT_EQ(MaxAbs(loss.critic_grad), 0.0);
  // -0.5 (sum log std + 3/2 (1 + log 2 pi)) with log std (-0.3, 0.1, 0.35)
  EXPECT_NEAR(loss.total, -0.5 * (0.15 + 1.5 * (1.0 + std::log(2.0 * std::numbers::pi))), 1e-6);
  EXPECT_GT(g.log_std.max_fd, 0.4);
}

TEST(PpoLossTest, AllTermsTogetherMatchFiniteDifferences) {
  PpoConfig c = TinyConfig();
  c.value_coef = 0.7;
  c.entropy_coef = 0.01;
  Ppo ppo(4, kObs, kPriv, kAct, c, 1, 1);
  RandomizeModel(ppo, 51);
  const MiniBatch batch = MakeBatch(ppo, 52, true);
  const PpoLoss loss = ppo.EvaluateLoss(batch);
  EXPECT_NEAR(loss.total, loss.surrogate + 0.7 * loss.value - 0.01 * loss.entropy, 1e-9);
  const LossChecks g = CheckLossGradients(ppo, batch, "total");
  EXPECT_GT(g.actor.max_fd, 1e-2);
  EXPECT_GT(g.critic.max_fd, 1e-2);
}

// The symmetry loss (ppo.symmetry_coef, ours): c mean_j w_j |mu(s'_j) - S mu(s_j)|^2 over the
// mirrored observations; its value by hand and its gradient through both actor passes by
// finite differences, with some samples gated out (weight 0).
TEST(PpoLossTest, SymmetryLossByHandAndItsGradientMatchesFiniteDifferences) {
  PpoConfig c = TinyConfig();
  c.value_coef = 0.0;
  c.entropy_coef = 0.0;
  c.symmetry_coef = 0.8;
  Ppo ppo(4, kObs, kPriv, kAct, c, 1, 1);
  MirrorSymmetry sym;
  sym.obs_sign.assign(kObs, 1.0f);
  sym.obs_sign[1] = -1.0f;
  sym.action_sign = {1.0f, -1.0f, 1.0f};
  ppo.SetSymmetry(sym);
  RandomizeModel(ppo, 61);
  MiniBatch batch = MakeBatch(ppo, 62, false);  // no advantages: the surrogate is 0
  batch.mirror_obs = batch.obs;
  batch.mirror_obs.row(1) *= -1.0f;
  batch.mirror_weight = VecF::Ones(kBatch);
  for (int j = 0; j < kBatch; j += 3) batch.mirror_weight(j) = 0.0f;
  MatF mean, mirror_mean;
  ppo.model().actor.Forward(batch.obs, mean);
  ppo.model().actor.Forward(batch.mirror_obs, mirror_mean);
  double by_hand = 0.0;
  for (int j = 0; j < kBatch; ++j)
    for (int k = 0; k < kAct; ++k) {
      const double d = mirror_mean(k, j) - sym.action_sign[static_cast<std::size_t>(k)] * mean(k, j);
      by_hand += batch.mirror_weight(j) * d * d / kBatch;
    }
  const PpoLoss loss = ppo.EvaluateLoss(batch);
  EXPECT_NEAR(loss.symmetry, by_hand, 1e-5 * by_hand);
  EXPECT_NEAR(loss.total, 0.8 * by_hand, 1e-5 * by_hand);
  EXPECT_GT(by_hand, 1e-2);  // the random actor is far from symmetric
  const LossChecks g = CheckLossGradients(ppo, batch, "symmetry");
  EXPECT_GT(g.actor.max_fd, 1e-2);
  EXPECT_EQ(MaxAbs(loss.critic_grad), 0.0);
}

// The mirrored observations Gather builds are those of the raw observations, normalized by
// the same normalizer: x'_n = S x_n + (S - 1) mean / sd; the gate keeps driving samples only.
TEST(PpoUpdateTest, GatherMirrorsRawObservationsThroughTheNormalizer) {
  PpoConfig c = TinyConfig();
  c.normalize_observations = true;
  c.symmetry_coef = 1.0;
  c.steps_per_env = 1;
  constexpr int kEnvs = 4;
  Ppo ppo(kEnvs, kObs, kPriv, kAct, c, 1, 1);
  MirrorSymmetry sym;
  sym.obs_sign.assign(kObs, 1.0f);
  sym.obs_sign[2] = -1.0f;
  sym.action_sign.assign(kAct, 1.0f);
  sym.gate = 0;  // entry 0 is the mode: below 0.5 is symmetric
  ppo.SetSymmetry(sym);
  Rng rng(71);
  std::vector<float> obs(kEnvs * kObs), priv(kEnvs * kPriv), act(kEnvs * kAct);
  for (float& v : obs) v = static_cast<float>(rng.Uniform(-2.0, 3.0));
  for (float& v : priv) v = static_cast<float>(rng.Uniform(-1.0, 1.0));
  obs[0 * kObs] = 0.0f;  // envs 0 and 2 drive, 1 and 3 do a stunt
  obs[1 * kObs] = 1.0f;
  obs[2 * kObs] = 0.0f;
  obs[3 * kObs] = 1.0f;
  ppo.Act(obs, priv, act);
  const Normalizer& norm = ppo.model().actor_normalizer;
  const std::vector<int> all = {0, 1, 2, 3};
  const MiniBatch b = ppo.Gather(all);
  ASSERT_EQ(b.mirror_obs.cols(), kEnvs);
  for (int n = 0; n < kEnvs; ++n) {
    EXPECT_EQ(b.mirror_weight(n), n % 2 == 0 ? 1.0f : 0.0f);
    for (int i = 0; i < kObs; ++i) {
      const double raw = obs[static_cast<std::size_t>(n * kObs + i)] * (i == 2 ? -1.0 : 1.0);
      const double expected = (raw - norm.mean()(i)) / std::sqrt(norm.var()(i) + Normalizer::kEps);
      EXPECT_NEAR(b.mirror_obs(i, n), expected, 1e-4) << n << " " << i;
    }
  }
}

// The loss and its gradients are the same bits on every call, whatever the heap looks like
// (EvaluateLoss allocates its gradient vectors afresh each time).
TEST(PpoLossTest, EvaluateLossIsBitReproducible) {
  PpoConfig c = TinyConfig();
  c.entropy_coef = 0.01;
  Ppo ppo(4, kObs, kPriv, kAct, c, 1, 2);
  RandomizeModel(ppo, 55);
  const MiniBatch batch = MakeBatch(ppo, 56, true);
  const PpoLoss first = ppo.EvaluateLoss(batch);
  std::vector<std::vector<float>> pads;
  for (int k = 0; k < 12; ++k) {
    pads.emplace_back(static_cast<std::size_t>(1 + 3 * k));  // shifts later allocations
    const PpoLoss again = ppo.EvaluateLoss(batch);
    EXPECT_EQ(again.total, first.total) << k;
    EXPECT_EQ(again.kl, first.kl) << k;
    EXPECT_EQ(again.actor_grad, first.actor_grad) << k;
    EXPECT_EQ(again.critic_grad, first.critic_grad) << k;
    EXPECT_EQ(again.log_std_grad, first.log_std_grad) << k;
  }
}

// A 2-sample batch from the tiny networks with old log-probs set for the given ratios.
MiniBatch TwoSampleBatch(const Ppo& ppo, double r0, double r1, double a0, double a1) {
  Rng rng(61);
  MiniBatch b;
  b.obs = RandomMat(rng, kObs, 2);
  b.critic_obs = RandomMat(rng, kObs + kPriv, 2);
  MatF mean;
  ppo.model().actor.Forward(b.obs, mean);
  b.actions = mean + RandomMat(rng, kAct, 2, 0.5);
  b.old_mean = mean;
  b.old_log_std = ppo.model().log_std;
  const VecF logp = GaussianLogProb(b.actions, mean, ppo.model().log_std);
  b.old_log_prob.resize(2);
  b.old_log_prob << logp(0) - static_cast<float>(std::log(r0)),
      logp(1) - static_cast<float>(std::log(r1));
  b.advantages.resize(2);
  b.advantages << static_cast<float>(a0), static_cast<float>(a1);
  MatF value;
  ppo.model().critic.Forward(b.critic_obs, value);
  b.old_value = value.row(0).transpose();
  b.returns = b.old_value;
  return b;
}

TEST(PpoLossTest, ClippedSurrogateByHand) {
  PpoConfig c = TinyConfig();
  c.value_coef = 0.0;
  c.entropy_coef = 0.0;
  Ppo ppo(4, kObs, kPriv, kAct, c, 1, 1);
  RandomizeModel(ppo, 62);
  {
    // ratio 1.5, A = +1: max(-1.5, -1.2) = -1.2; ratio 0.5, A = -1: max(0.5, 0.8) = 0.8;
    // mean -0.2; both clipped and both on the flat branch, so no policy gradient
    const PpoLoss loss = ppo.EvaluateLoss(TwoSampleBatch(ppo, 1.5, 0.5, 1.0, -1.0));
    EXPECT_NEAR(loss.surrogate, -0.2, 1e-5);
    EXPECT_DOUBLE_EQ(loss.clip_fraction, 1.0);
    EXPECT_EQ(MaxAbs(loss.actor_grad), 0.0);
    EXPECT_EQ(MaxAbs(loss.log_std_grad), 0.0);
    EXPECT_NEAR(loss.kl, 0.0, 1e-6);  // old mean and std are the current ones
  }
  {
    // ratio 1.5, A = -1: max(1.5, 1.2) = 1.5 (clipped but active); ratio 1.1, A = +1:
    // inside, -1.1; mean 0.2; one of two clipped
    const PpoLoss loss = ppo.EvaluateLoss(TwoSampleBatch(ppo, 1.5, 1.1, -1.0, 1.0));
    EXPECT_NEAR(loss.surrogate, 0.2, 1e-5);
    EXPECT_DOUBLE_EQ(loss.clip_fraction, 0.5);
    EXPECT_GT(MaxAbs(loss.actor_grad), 1e-3);
  }
  {
    // below the range: ratio 0.7, A = +2: max(-1.4, -1.6) = -1.4 (active); ratio 0.95,
    // A = -2: 1.9; mean 0.25
    const PpoLoss loss = ppo.EvaluateLoss(TwoSampleBatch(ppo, 0.7, 0.95, 2.0, -2.0));
    EXPECT_NEAR(loss.surrogate, 0.25, 1e-5);
    EXPECT_DOUBLE_EQ(loss.clip_fraction, 0.5);
  }
}

TEST(PpoLossTest, ClippedValueLossByHand) {
  for (const bool clipped : {true, false}) {
    SCOPED_TRACE(clipped ? "clipped" : "plain");
    PpoConfig c = TinyConfig();
    c.value_coef = 0.5;
    c.entropy_coef = 0.0;
    c.clipped_value_loss = clipped;
    Ppo ppo(4, kObs, kPriv, kAct, c, 1, 1);
    RandomizeModel(ppo, 71);
    MiniBatch b = TwoSampleBatch(ppo, 1.0, 1.0, 0.0, 0.0);
    const VecF v = b.old_value;  // the current values
    // sample 0: old = v - 0.5, returns = v + 1: clipped value v - 0.3, (1.3)^2 = 1.69 beats
    // (v - R)^2 = 1. sample 1: old = v + 0.5, returns = v + 1: clipped v + 0.3, 0.49 < 1.
    b.old_value << v(0) - 0.5f, v(1) + 0.5f;
    b.returns << v(0) + 1.0f, v(1) + 1.0f;
    const PpoLoss loss = ppo.EvaluateLoss(b);
    const double expected = clipped ? (1.69 + 1.0) / 2.0 : 1.0;
    EXPECT_NEAR(loss.value, expected, 1e-5);
    EXPECT_NEAR(loss.total, 0.5 * expected, 1e-5);
    EXPECT_DOUBLE_EQ(loss.clip_fraction, 0.0);  // the ratio clip fraction, untouched here

    // the critic gradient is Backward of dL/dv = c_v 2 (v - R) / B on the active branch and
    // 0 on the clipped one: (0, -0.5) clipped, (-0.5, -0.5) plain
    MatF dv(1, 2);
    dv << (clipped ? 0.0f : -0.5f), -0.5f;
    MlpCache cache;
    MatF out;
    ppo.model().critic.Forward(b.critic_obs, out, &cache);
    std::vector<float> expected_grad(static_cast<std::size_t>(ppo.model().critic.num_params()),
                                     0.0f);
    ppo.model().critic.Backward(cache, dv, expected_grad);
    ASSERT_EQ(loss.critic_grad.size(), expected_grad.size());
    const double scale = MaxAbs(expected_grad);
    EXPECT_GT(scale, 1e-3);
    for (std::size_t i = 0; i < expected_grad.size(); ++i)
      EXPECT_NEAR(loss.critic_grad[i], expected_grad[i], 1e-4 * scale) << i;
  }
}

// ---- GAE and time-out bootstrapping ----------------------------------------------------------

TEST(GaeTest, HandComputedPlainAndTerminated) {
  // T = 3, N = 2, time-major (t * 2 + n). Env 0: no done. Env 1: terminated at t = 1.
  const std::vector<float> rewards = {1.0f, 0.5f, 2.0f, -1.0f, 3.0f, 2.0f};
  const std::vector<float> values = {0.5f, 1.0f, 1.0f, 2.0f, 1.5f, -0.5f};
  const std::vector<std::uint8_t> dones = {0, 0, 0, 1, 0, 0};
  const std::vector<float> last = {2.0f, 0.25f};
  std::vector<float> adv(6), ret(6);
  ComputeGae(3, 2, rewards, dones, values, last, 0.9, 0.8, adv, ret);
  // gamma lambda = 0.72. Env 0: delta = (3 + 0.9*2 - 1.5, 2 + 0.9*1.5 - 1, 1 + 0.9*1 - 0.5)
  // = (3.3, 2.35, 1.4) for t = 2, 1, 0; A2 = 3.3, A1 = 2.35 + 0.72*3.3 = 4.726,
  // A0 = 1.4 + 0.72*4.726 = 4.80272; returns A + V = 5.30272, 5.726, 4.8.
  // Env 1: A2 = 2 + 0.9*0.25 + 0.5 = 2.725; t = 1 is done: A1 = -1 - 2 = -3 (neither the
  // next value nor the next advantage); A0 = 0.5 + 0.9*2 - 1 + 0.72*(-3) = -0.86;
  // returns 0.14, -1, 2.225.
  const std::vector<double> expected_adv = {4.80272, -0.86, 4.726, -3.0, 3.3, 2.725};
  const std::vector<double> expected_ret = {5.30272, 0.14, 5.726, -1.0, 4.8, 2.225};
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_NEAR(adv[k], expected_adv[k], 1e-5) << k;
    EXPECT_NEAR(ret[k], expected_ret[k], 1e-5) << k;
  }
}

TEST(GaeTest, TimeOutBootstrapsThroughTheRewardTerminationDoesNot) {
  PpoConfig c = TinyConfig();
  c.gamma = 0.9;
  c.lambda = 0.8;
  c.steps_per_env = 3;
  const int n_env = 2;
  Ppo ppo(n_env, kObs, kPriv, kAct, c, 5, 1);
  RandomizeModel(ppo, 81);
  // VecEnv-shaped observations: (num_envs x num_obs) row-major, from a formula
  const auto obs_at = [&](int t) {
    std::vector<float> o(n_env * kObs);
    for (int n = 0; n < n_env; ++n)
      for (int i = 0; i < kObs; ++i)
        o[static_cast<std::size_t>(n * kObs + i)] =
            static_cast<float>(std::sin(0.7 * t + 1.3 * n + 0.9 * i));
    return o;
  };
  const auto priv_at = [&](int t) {
    std::vector<float> p(n_env * kPriv);
    for (int n = 0; n < n_env; ++n)
      for (int i = 0; i < kPriv; ++i)
        p[static_cast<std::size_t>(n * kPriv + i)] =
            static_cast<float>(std::cos(0.4 * t - n + 2.0 * i));
    return p;
  };
  // V of (obs, privileged) computed here, independently of Ppo's storage
  const auto values_at = [&](int t) {
    const std::vector<float> o = obs_at(t), p = priv_at(t);
    MatF x(kObs + kPriv, n_env);
    for (int n = 0; n < n_env; ++n) {
      for (int i = 0; i < kObs; ++i) x(i, n) = o[static_cast<std::size_t>(n * kObs + i)];
      for (int i = 0; i < kPriv; ++i) x(kObs + i, n) = p[static_cast<std::size_t>(n * kPriv + i)];
    }
    MatF v;
    ppo.model().critic.Forward(x, v);
    return std::vector<double>{v(0, 0), v(0, 1)};
  };
  // env 0 times out at t = 1, env 1 terminates at t = 1
  const float rewards[3][2] = {{1.0f, 0.5f}, {2.0f, -1.0f}, {3.0f, 2.0f}};
  const std::uint8_t dones[3][2] = {{0, 0}, {1, 1}, {0, 0}};
  const std::uint8_t time_outs[3][2] = {{0, 0}, {1, 0}, {0, 0}};
  std::vector<float> actions(n_env * kAct);
  std::vector<std::vector<double>> v;
  for (int t = 0; t < 3; ++t) {
    ppo.Act(obs_at(t), priv_at(t), actions);
    ppo.ProcessEnvStep(rewards[t], dones[t], time_outs[t]);
    v.push_back(values_at(t));
  }
  ASSERT_EQ(ppo.rollout().step, 3);
  for (int t = 0; t < 3; ++t)
    for (int n = 0; n < n_env; ++n)
      EXPECT_NEAR(ppo.rollout().values[static_cast<std::size_t>(t * n_env + n)], v[t][n], 1e-6);
  // the time-out step's reward gains gamma V(s); the terminated one's does not
  const std::span<const float> r = ppo.rollout().rewards;
  EXPECT_FLOAT_EQ(r[0], 1.0f);
  EXPECT_FLOAT_EQ(r[1], 0.5f);
  EXPECT_NEAR(r[2], 2.0 + 0.9 * v[1][0], 1e-6);
  EXPECT_GT(std::abs(v[1][0]), 0.05);  // so the bootstrap term is visible
  EXPECT_FLOAT_EQ(r[3], -1.0f);
  EXPECT_FLOAT_EQ(r[4], 3.0f);
  EXPECT_FLOAT_EQ(r[5], 2.0f);

  ppo.ComputeReturns(obs_at(3), priv_at(3));
  const std::vector<double> last = values_at(3);
  const double g = 0.9, gl = 0.72;
  // env 0: A2 = r2 + g Vlast - V2; A1 = (2 + g V1) - V1 (done: no next value, no carry);
  // A0 = 1 + g V1 - V0 + gl A1. Env 1 the same with the unbootstrapped -1.
  for (int n = 0; n < n_env; ++n) {
    const double a2 = rewards[2][n] + g * last[n] - v[2][n];
    const double a1 = rewards[1][n] + (n == 0 ? g * v[1][n] : 0.0) - v[1][n];
    const double a0 = rewards[0][n] + g * v[1][n] - v[0][n] + gl * a1;
    const double expected[3] = {a0, a1, a2};
    for (int t = 0; t < 3; ++t) {
      const auto k = static_cast<std::size_t>(t * n_env + n);
      EXPECT_NEAR(ppo.rollout().advantages[k], expected[t], 1e-5) << "t " << t << " env " << n;
      EXPECT_NEAR(ppo.rollout().returns[k], expected[t] + v[t][n], 1e-5) << "t " << t << " env " << n;
    }
  }
}

// The stored rollout is what the update starts from: with one epoch of one mini-batch the
// policy is still the one that acted, so every ratio is 1 (no clipping, KL 0), the surrogate is
// -mean(A), and the value is the stored one, so the value loss is mean((V - R)^2) = mean(A^2).
TEST(PpoUpdateTest, FirstMiniBatchSeesTheStoredRollout) {
  PpoConfig c = TinyConfig();
  c.steps_per_env = 4;
  c.normalize_observations = true;
  c.schedule = LrSchedule::kFixed;
  c.entropy_coef = 0.0;
  c.init_noise_std = 0.6;  // log std != 0, so a wrong std in the stored log-probs shows
  const int n_env = 5;
  Ppo ppo(n_env, kObs, kPriv, kAct, c, 17, 1);
  Rng rng(171);
  std::vector<float> obs(n_env * kObs), priv(n_env * kPriv), actions(n_env * kAct);
  std::vector<float> rewards(n_env);
  std::vector<std::uint8_t> dones(n_env, 0), time_outs(n_env, 0);
  for (int t = 0; t < c.steps_per_env; ++t) {
    for (float& o : obs) o = static_cast<float>(rng.Normal(2.0) + 1.0);
    for (float& p : priv) p = static_cast<float>(rng.Normal());
    ppo.Act(obs, priv, actions);
    for (float& r : rewards) r = static_cast<float>(rng.Normal());
    dones[1] = t == 1;
    ppo.ProcessEnvStep(rewards, dones, time_outs);
  }
  ppo.ComputeReturns(obs, priv);
  double mean_a = 0.0, mean_a2 = 0.0;
  const int total = n_env * c.steps_per_env;
  for (int k = 0; k < total; ++k) {
    const double a = ppo.rollout().advantages[static_cast<std::size_t>(k)];
    mean_a += a / total;
    mean_a2 += a * a / total;
  }
  const VecF log_std = ppo.model().log_std;
  const PpoStats stats = ppo.Update();
  EXPECT_EQ(stats.clip_fraction, 0.0);
  EXPECT_NEAR(stats.kl, 0.0, 1e-6);
  EXPECT_NEAR(stats.surrogate, -mean_a, 1e-5 * (1.0 + std::abs(mean_a)));
  EXPECT_NEAR(stats.value_loss, mean_a2, 1e-5 * (1.0 + mean_a2));
  EXPECT_NEAR(stats.entropy, GaussianEntropy(log_std), 1e-6);
  EXPECT_GT(mean_a2, 0.1);
}

// Advantage normalization, pooled and by mode, against the raw GAE advantages of the same
// rollout (the same seed with normalization off): (A - mean) / sd over every sample, or over
// the samples of each mode (observation entry 0 at or above 0.5: the second mode); a mode
// of one sample takes the pooled statistics. The mode entry is set in environments 1 and 3
// at every step, and in environment 4 at the last step only.
TEST(PpoUpdateTest, AdvantagesAreNormalizedPooledOrPerMode) {
  const int n_env = 5, steps = 4;
  auto rollout = [&](bool normalize, bool by_mode, bool one_stunt_sample) {
    PpoConfig c = TinyConfig();
    c.steps_per_env = steps;
    c.normalize_advantages = normalize;
    c.advantages_by_mode = by_mode;
    Ppo ppo(n_env, kObs, kPriv, kAct, c, 23, 1);
    ppo.SetModeEntry(0);
    Rng rng(231);
    std::vector<float> obs(n_env * kObs), priv(n_env * kPriv), actions(n_env * kAct);
    std::vector<float> rewards(n_env);
    std::vector<std::uint8_t> dones(n_env, 0), time_outs(n_env, 0);
    for (int t = 0; t < steps; ++t) {
      for (float& o : obs) o = static_cast<float>(rng.Normal());
      for (int n = 0; n < n_env; ++n) {
        const bool stunt = one_stunt_sample ? n == 4 && t == steps - 1 : n == 1 || n == 3;
        obs[static_cast<std::size_t>(n * kObs)] = stunt ? 1.0f : 0.0f;
      }
      for (float& p : priv) p = static_cast<float>(rng.Normal());
      ppo.Act(obs, priv, actions);
      for (int n = 0; n < n_env; ++n)  // the second mode pays ten times more
        rewards[static_cast<std::size_t>(n)] =
            static_cast<float>(rng.Normal()) * (obs[static_cast<std::size_t>(n * kObs)] > 0.5f ? 10.0f : 1.0f);
      ppo.ProcessEnvStep(rewards, dones, time_outs);
    }
    ppo.ComputeReturns(obs, priv);
    std::vector<float> a = ppo.rollout().advantages;
    std::vector<std::uint8_t> modes = ppo.rollout().modes;
    a.resize(n_env * steps), modes.resize(n_env * steps);
    return std::make_pair(a, modes);
  };
  // mean and sample standard deviation of the advantages of one mode (-1: of all)
  auto stats = [](const std::vector<float>& a, const std::vector<std::uint8_t>& m, int mode) {
    double s = 0.0, n = 0.0, q = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (mode < 0 || m[k] == mode) s += a[k], n += 1.0;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (mode < 0 || m[k] == mode) q += (a[k] - s / n) * (a[k] - s / n);
    return std::make_pair(s / n, std::sqrt(q / (n - 1.0)));
  };
  for (const bool one : {false, true}) {
    SCOPED_TRACE(one ? "one second-mode sample" : "two environments in the second mode");
    const auto [raw, modes] = rollout(false, false, one);
    int second = 0;
    for (std::size_t k = 0; k < modes.size(); ++k) {
      const std::size_t n = k % n_env, t = k / n_env;
      const bool stunt = one ? n == 4 && t == steps - 1 : n == 1 || n == 3;
      EXPECT_EQ(modes[k], stunt ? 1 : 0) << "sample " << k;
      second += modes[k];
    }
    EXPECT_EQ(second, one ? 1 : 2 * steps);
    const auto pooled = stats(raw, modes, -1);
    const auto [pooled_a, m1] = rollout(true, false, one);
    const auto [by_mode_a, m2] = rollout(true, true, one);
    for (std::size_t k = 0; k < raw.size(); ++k) {
      EXPECT_NEAR(pooled_a[k], (raw[k] - pooled.first) / pooled.second, 1e-5) << "sample " << k;
      const auto own = one && modes[k] == 1 ? pooled : stats(raw, modes, modes[k]);
      EXPECT_NEAR(by_mode_a[k], (raw[k] - own.first) / own.second, 1e-5) << "sample " << k;
    }
    // pooled, the second mode's tenfold rewards shrink the first mode's advantages; by mode,
    // they keep a standard deviation of 1
    if (!one) {
      EXPECT_LT(stats(pooled_a, modes, 0).second, 0.5);
      EXPECT_NEAR(stats(by_mode_a, modes, 0).second, 1.0, 1e-5);
    }
  }
  EXPECT_THROW(Ppo(n_env, kObs, kPriv, kAct, TinyConfig(), 1, 1).SetModeEntry(kObs), std::invalid_argument);
}

// One rollout of `steps` steps with zero rewards and no episode ends.
void ZeroRewardRollout(Ppo& ppo, const std::vector<float>& obs, const std::vector<float>& priv,
                       std::vector<float>& actions, int n_env, int steps) {
  const std::vector<float> rewards(static_cast<std::size_t>(n_env), 0.0f);
  const std::vector<std::uint8_t> zeros(static_cast<std::size_t>(n_env), 0);
  for (int t = 0; t < steps; ++t) {
    ppo.Act(obs, priv, actions);
    ppo.ProcessEnvStep(rewards, zeros, zeros);
  }
}

// With nothing to learn (zero rewards) a strong entropy bonus pushes every log std up by about
// lr per Adam step; ppo.max_noise_std stops it there, and an initial std above the bound is a
// configuration error naming both keys.
TEST(PpoUpdateTest, EntropyBonusRaisesTheStdUpToMaxNoiseStdOnly) {
  PpoConfig c = TinyConfig();
  c.entropy_coef = 1.0;
  c.learning_rate = 0.05;
  c.init_noise_std = 1.0;
  c.max_noise_std = 1.3;
  const int n_env = 3;
  Ppo ppo(n_env, kObs, kPriv, kAct, c, 5, 1);
  std::vector<float> obs(n_env * kObs, 0.2f), priv(n_env * kPriv, 0.1f), actions(n_env * kAct);
  for (int iteration = 0; iteration < 12; ++iteration) {
    ZeroRewardRollout(ppo, obs, priv, actions, n_env, c.steps_per_env);
    ppo.ComputeReturns(obs, priv);
    ppo.Update();
    if (iteration == 1) {  // two Adam steps of 0.05 each: not at the bound yet
      for (int k = 0; k < kAct; ++k) EXPECT_NEAR(ppo.model().log_std(k), 0.1, 0.02);
    }
  }
  for (int k = 0; k < kAct; ++k)
    EXPECT_FLOAT_EQ(ppo.model().log_std(k), static_cast<float>(std::log(1.3)));  // 12 x 0.05 > 0.26

  c.init_noise_std = 2.0;
  try {
    Ppo bad(n_env, kObs, kPriv, kAct, c, 5, 1);
    ADD_FAILURE() << "an initial std above max_noise_std was accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ppo.init_noise_std (2) must not exceed "
                                         "ppo.max_noise_std (1.3)"),
              std::string::npos)
        << e.what();
  }
}

// ppo.min_noise_std lifts a smaller std to the bound at the first update (no entropy bonus,
// nothing to learn: the std would stay put), and a bound above max_noise_std is refused.
TEST(PpoUpdateTest, MinNoiseStdLiftsTheStdAtTheFirstUpdate) {
  PpoConfig c = TinyConfig();
  c.entropy_coef = 0.0;
  c.init_noise_std = 0.1;
  c.min_noise_std = 0.4;
  const int n_env = 3;
  Ppo ppo(n_env, kObs, kPriv, kAct, c, 5, 1);
  std::vector<float> obs(n_env * kObs, 0.2f), priv(n_env * kPriv, 0.1f), actions(n_env * kAct);
  ZeroRewardRollout(ppo, obs, priv, actions, n_env, c.steps_per_env);
  for (int k = 0; k < kAct; ++k) EXPECT_FLOAT_EQ(ppo.model().log_std(k), static_cast<float>(std::log(0.1)));
  ppo.ComputeReturns(obs, priv);
  ppo.Update();
  for (int k = 0; k < kAct; ++k) EXPECT_FLOAT_EQ(ppo.model().log_std(k), static_cast<float>(std::log(0.4)));

  c.min_noise_std = 2.0;
  try {
    Ppo bad(n_env, kObs, kPriv, kAct, c, 5, 1);
    ADD_FAILURE() << "min_noise_std above max_noise_std was accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ppo.min_noise_std (2) must not exceed "
                                         "ppo.max_noise_std (1.5)"),
              std::string::npos)
        << e.what();
  }
}

// ---- adaptive learning rate and KL -----------------------------------------------------------

TEST(AdaptiveLrTest, UpDownUnchangedAndBounded) {
  PpoConfig c;  // desired KL 0.01, factor 1.5, bounds 1e-5 and 1e-2
  ASSERT_DOUBLE_EQ(c.desired_kl, 0.01);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, 0.001, c), 1.5e-3);  // kl < 0.005: up
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, 0.0049, c), 1.5e-3);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, 0.03, c), 1e-3 / 1.5);  // kl > 0.02: down
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, 0.0201, c), 1e-3 / 1.5);
  for (const double kl : {0.005, 0.008, 0.01, 0.015, 0.02})  // in between: unchanged
    EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, kl, c), 1e-3) << kl;
  // rsl_rl's rule only raises the rate for a positive KL
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, 0.0, c), 1e-3);
  // bounds
  EXPECT_DOUBLE_EQ(AdaptLearningRate(8e-3, 0.001, c), 1e-2);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-2, 0.001, c), 1e-2);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1.2e-5, 0.5, c), 1e-5);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-5, 0.5, c), 1e-5);
  // another factor and bounds from the config
  c.lr_factor = 2.0;
  c.lr_max = 3e-3;
  c.lr_min = 4e-4;
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, 0.001, c), 2e-3);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(2e-3, 0.001, c), 3e-3);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(1e-3, 0.05, c), 5e-4);
  EXPECT_DOUBLE_EQ(AdaptLearningRate(5e-4, 0.05, c), 4e-4);
}

TEST(KlTest, OneDimensionalClosedFormAndZeroForItself) {
  // KL(old || new) = log(s_new / s_old) + (s_old^2 + (mu_old - mu_new)^2) / (2 s_new^2) - 1/2
  MatF mean_old(1, 3), mean_new(1, 3);
  mean_old << 0.3f, -1.0f, 2.0f;
  mean_new << -0.2f, -1.0f, 2.4f;
  VecF ls_old(1), ls_new(1);
  ls_old << static_cast<float>(std::log(0.5));
  ls_new << static_cast<float>(std::log(0.8));
  double expected = 0.0;
  for (int j = 0; j < 3; ++j) {
    const double d = static_cast<double>(mean_old(0, j)) - mean_new(0, j);
    expected += std::log(0.8 / 0.5) + (0.25 + d * d) / (2.0 * 0.64) - 0.5;
  }
  expected /= 3.0;
  EXPECT_NEAR(MeanGaussianKl(mean_old, ls_old, mean_new, ls_new), expected, 1e-6);
  // the direction: KL(new || old) is a different number
  EXPECT_GT(std::abs(MeanGaussianKl(mean_new, ls_new, mean_old, ls_old) - expected), 0.05);

  Rng rng(91);
  const MatF m = RandomMat(rng, 4, 7);
  VecF ls(4);
  ls << -0.7f, 0.0f, 0.2f, 1.1f;
  EXPECT_NEAR(MeanGaussianKl(m, ls, m, ls), 0.0, 1e-6);
}

// ---- Normalizer and Adam ---------------------------------------------------------------------

TEST(NormalizerTest, RunningStatisticsEqualAllDataAtOnce) {
  Rng rng(101);
  const int rows = 4;
  const double mu[rows] = {0.0, 5.0, -3.0, 10.0}, sigma[rows] = {1.0, 0.1, 4.0, 2.0};
  std::vector<MatF> batches;
  for (const int cols : {7, 40, 1, 3, 25}) {  // including a batch of one (variance 0)
    MatF x(rows, cols);
    // each batch drifts, so the merge's between-batch term matters
    const double drift = static_cast<double>(batches.size());
    for (int cc = 0; cc < cols; ++cc)
      for (int r = 0; r < rows; ++r)
        x(r, cc) = static_cast<float>(mu[r] + drift + sigma[r] * rng.Normal());
    batches.push_back(x);
  }
  Normalizer norm(rows);
  EXPECT_EQ(norm.count(), 0.0);
  int total = 0;
  for (const MatF& b : batches) {
    norm.Update(b);
    total += static_cast<int>(b.cols());
  }
  MatF all(rows, total);
  for (int at = 0; const MatF& b : batches) {
    all.middleCols(at, b.cols()) = b;
    at += static_cast<int>(b.cols());
  }
  const Eigen::MatrixXd ad = all.cast<double>();
  const Eigen::VectorXd mean = ad.rowwise().mean();
  const Eigen::VectorXd var = (ad.colwise() - mean).array().square().rowwise().sum() / total;
  EXPECT_EQ(norm.count(), static_cast<double>(total));
  for (int r = 0; r < rows; ++r) {
    EXPECT_NEAR(norm.mean()(r), mean(r), 1e-9 * std::max(1.0, std::abs(mean(r)))) << r;
    EXPECT_NEAR(norm.var()(r), var(r), 1e-9 * var(r)) << r;
  }
  MatF z = all;
  norm.Apply(z);
  const Eigen::MatrixXd zd = z.cast<double>();
  const Eigen::VectorXd zmean = zd.rowwise().mean();
  const Eigen::VectorXd zvar = (zd.colwise() - zmean).array().square().rowwise().sum() / total;
  for (int r = 0; r < rows; ++r) {
    EXPECT_NEAR(zmean(r), 0.0, 1e-5) << r;
    EXPECT_NEAR(zvar(r), 1.0, 1e-4) << r;
  }
}

TEST(AdamTest, FirstStepMovesByLearningRateTimesSignAndSetRestores) {
  Rng rng(111);
  const int n = 50;
  std::vector<float> p(n), g(n), g2(n);
  for (int i = 0; i < n; ++i) {
    p[i] = static_cast<float>(rng.Normal());
    // magnitudes from 1e-3 to 1e2, both signs: the first bias-corrected step ignores them
    g[i] = static_cast<float>((i % 2 ? -1.0 : 1.0) * std::pow(10.0, rng.Uniform(-3.0, 2.0)));
    g2[i] = static_cast<float>(rng.Normal());
  }
  const float lr = 1e-2f;
  Adam adam(n);
  std::vector<float> q = p;
  adam.Step(q, g, lr);
  EXPECT_EQ(adam.steps(), 1);
  for (int i = 0; i < n; ++i) {
    const double moved = static_cast<double>(q[i]) - p[i];
    // exact up to float rounding of p (|p| < 4: half an ulp is below 2.4e-7)
    EXPECT_NEAR(moved, g[i] > 0 ? -lr : lr, 1e-6) << i;
    EXPECT_NEAR(adam.m()[i], 0.1 * g[i], 1e-6 * std::abs(g[i])) << i;
    EXPECT_NEAR(adam.v()[i], 1e-3 * g[i] * g[i], 1e-5 * g[i] * g[i]) << i;
  }

  // Set(): a fresh optimizer given the moments after step 1 takes the same second step
  const std::vector<float> m1(adam.m().begin(), adam.m().end()),
      v1(adam.v().begin(), adam.v().end());
  const std::vector<float> q1 = q;
  adam.Step(q, g2, lr);
  Adam restored(n);
  restored.Set(m1, v1, 1);
  std::vector<float> r = q1;
  restored.Step(r, g2, lr);
  EXPECT_EQ(restored.steps(), 2);
  EXPECT_EQ(r, q);
  EXPECT_TRUE(std::equal(restored.m().begin(), restored.m().end(), adam.m().begin()));
  EXPECT_TRUE(std::equal(restored.v().begin(), restored.v().end(), adam.v().begin()));
  // without the moments the second step differs (so the comparison above means something)
  Adam fresh(n);
  std::vector<float> s = q1;
  fresh.Step(s, g2, lr);
  EXPECT_NE(s, q);
  EXPECT_THROW(restored.Set(std::vector<float>(n - 1), v1, 1), std::invalid_argument);
}

// ---- determinism -----------------------------------------------------------------------------

struct RunResult {
  std::vector<float> actor, critic, log_std;
  double lr = 0.0;
};

// Two iterations on a fake rollout: observations and privileged inputs from a formula,
// rewards from a formula of the observations and the sampled actions, fixed done/time-out
// pattern; adaptive schedule and observation/advantage normalization on.
RunResult TwoIterations(std::uint64_t seed, int threads) {
  PpoConfig c;
  c.actor_hidden = {16, 12};
  c.critic_hidden = {16, 12};
  c.steps_per_env = 8;
  c.epochs = 3;
  c.mini_batches = 2;
  const int n_env = 6;
  Ppo ppo(n_env, kObs, kPriv, kAct, c, seed, threads);
  std::vector<float> obs(n_env * kObs), priv(n_env * kPriv), actions(n_env * kAct);
  std::vector<float> rewards(n_env);
  std::vector<std::uint8_t> dones(n_env), time_outs(n_env);
  const auto fill = [&](int step) {
    for (int n = 0; n < n_env; ++n) {
      for (int i = 0; i < kObs; ++i)
        obs[static_cast<std::size_t>(n * kObs + i)] =
            static_cast<float>(std::sin(0.37 * step + 0.91 * n + 1.3 * i) + 0.5 * i);
      for (int i = 0; i < kPriv; ++i)
        priv[static_cast<std::size_t>(n * kPriv + i)] =
            static_cast<float>(std::cos(0.23 * step * (i + 1) + n));
    }
  };
  int step = 0;
  for (int it = 0; it < 2; ++it) {
    for (int t = 0; t < c.steps_per_env; ++t, ++step) {
      fill(step);
      ppo.Act(obs, priv, actions);
      for (int n = 0; n < n_env; ++n) {
        double a2 = 0.0;
        for (int k = 0; k < kAct; ++k) {
          const double a = actions[static_cast<std::size_t>(n * kAct + k)];
          a2 += (a - 0.3 * obs[static_cast<std::size_t>(n * kObs + k)]) *
                (a - 0.3 * obs[static_cast<std::size_t>(n * kObs + k)]);
        }
        rewards[static_cast<std::size_t>(n)] = static_cast<float>(1.0 - 0.5 * a2);
        const bool done = (step + n) % 7 == 6;
        dones[static_cast<std::size_t>(n)] = done ? 1 : 0;
        time_outs[static_cast<std::size_t>(n)] = done && n % 2 == 0 ? 1 : 0;
      }
      ppo.ProcessEnvStep(rewards, dones, time_outs);
    }
    fill(step);
    ppo.ComputeReturns(obs, priv);
    ppo.Update();
  }
  RunResult r;
  r.actor.assign(ppo.model().actor.params().begin(), ppo.model().actor.params().end());
  r.critic.assign(ppo.model().critic.params().begin(), ppo.model().critic.params().end());
  r.log_std.assign(ppo.model().log_std.data(), ppo.model().log_std.data() + kAct);
  r.lr = ppo.learning_rate();
  return r;
}

double MaxDiff(const std::vector<float>& a, const std::vector<float>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max(m, std::abs(static_cast<double>(a[i]) - b[i]));
  return m;
}

TEST(DeterminismTest, SameSeedSameWeightsOtherSeedDiffers) {
  const RunResult a = TwoIterations(7, 1), b = TwoIterations(7, 1), c = TwoIterations(8, 1);
  EXPECT_EQ(a.actor, b.actor);
  EXPECT_EQ(a.critic, b.critic);
  EXPECT_EQ(a.log_std, b.log_std);
  EXPECT_EQ(a.lr, b.lr);
  // another seed: other initial weights and other sampled actions
  EXPECT_GT(MaxDiff(a.actor, c.actor), 1e-3);
  EXPECT_GT(MaxDiff(a.critic, c.critic), 1e-3);
  // the run did train: the weights moved away from a fresh network's
  PpoConfig fresh_config;
  fresh_config.actor_hidden = {16, 12};
  fresh_config.critic_hidden = {16, 12};
  Ppo fresh(6, kObs, kPriv, kAct, fresh_config, 7, 1);
  const std::vector<float> init(fresh.model().actor.params().begin(),
                                fresh.model().actor.params().end());
  EXPECT_GT(MaxDiff(a.actor, init), 1e-3);
}

TEST(DeterminismTest, OneAndTwoThreadsAgreeBitForBit) {
  // the networks run on fixed blocks of samples whatever the thread count, and the blocks'
  // sums are taken in block order: 1 and 2 threads give the same bits
  const RunResult one = TwoIterations(7, 1), two = TwoIterations(7, 2), again = TwoIterations(7, 2);
  EXPECT_EQ(one.actor, two.actor);
  EXPECT_EQ(one.critic, two.critic);
  EXPECT_EQ(one.log_std, two.log_std);
  EXPECT_EQ(one.lr, two.lr);
  EXPECT_EQ(two.actor, again.actor);
  EXPECT_EQ(two.critic, again.critic);
}

// ---- NaN guard -------------------------------------------------------------------------------

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const NonFiniteError& e) {
    return e.what();
  }
  return "(no NonFiniteError)";
}

TEST(NonFiniteTest, NanObservationStopsActWithAMessage) {
  PpoConfig c = TinyConfig();
  c.normalize_observations = true;
  Ppo ppo(2, kObs, kPriv, kAct, c, 3, 1);
  std::vector<float> obs(2 * kObs, 0.5f), priv(2 * kPriv, 0.1f), actions(2 * kAct);
  obs[3] = std::numeric_limits<float>::quiet_NaN();
  const std::string msg = ErrorOf([&] { ppo.Act(obs, priv, actions); });
  EXPECT_NE(msg.find("action"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
  // the mechanism: the normalizer took the NaN in
  EXPECT_TRUE(std::isnan(ppo.model().actor_normalizer.mean()(3)));
}

TEST(NonFiniteTest, InfiniteStdStopsActNamingTheStd) {
  Ppo ppo(2, kObs, kPriv, kAct, TinyConfig(), 3, 1);
  ppo.model().log_std(1) = std::numeric_limits<float>::infinity();
  std::vector<float> obs(2 * kObs, 0.5f), priv(2 * kPriv, 0.1f), actions(2 * kAct);
  const std::string msg = ErrorOf([&] { ppo.Act(obs, priv, actions); });
  EXPECT_NE(msg.find("std"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
}

TEST(NonFiniteTest, NanWeightStopsUpdateNamingTheLoss) {
  PpoConfig c = TinyConfig();
  c.steps_per_env = 2;
  Ppo ppo(2, kObs, kPriv, kAct, c, 3, 1);
  std::vector<float> obs(2 * kObs, 0.5f), priv(2 * kPriv, 0.1f), actions(2 * kAct);
  const std::vector<float> rewards = {1.0f, 0.0f};
  const std::vector<std::uint8_t> zeros = {0, 0};
  for (int t = 0; t < 2; ++t) {
    ppo.Act(obs, priv, actions);
    ppo.ProcessEnvStep(rewards, zeros, zeros);
  }
  ppo.ComputeReturns(obs, priv);
  const std::vector<float> before(ppo.model().actor.params().begin(),
                                  ppo.model().actor.params().end());
  ppo.model().critic.params()[0] = std::numeric_limits<float>::quiet_NaN();
  const std::string msg = ErrorOf([&] { ppo.Update(); });
  EXPECT_NE(msg.find("loss"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
  // nothing was stepped with the poisoned gradient
  EXPECT_TRUE(std::equal(before.begin(), before.end(), ppo.model().actor.params().begin()));
}

}  // namespace
}  // namespace rl
