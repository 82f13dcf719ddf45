#include "rl/wasabi.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rl {

void StyleFeatures(const Quat& q, const Vec3& v, const Vec3& w, double rise, std::span<float> out) {
  const Eigen::Matrix3d Rt = q.toRotationMatrix().transpose();
  const Vec3 vb = Rt * v, wb = Rt * w, g = Rt * Vec3(0, 0, -1);
  for (int i = 0; i < 3; ++i) {
    out[static_cast<std::size_t>(i)] = static_cast<float>(vb[i]);
    out[static_cast<std::size_t>(3 + i)] = static_cast<float>(wb[i]);
    out[static_cast<std::size_t>(6 + i)] = static_cast<float>(g[i]);
  }
  out[9] = static_cast<float>(rise);
}

TimeIndexedReference::TimeIndexedReference(const StuntSpec& stunt, double interval_s)
    : interval_s_(interval_s) {
  if (stunt.waypoints.empty())
    throw std::invalid_argument("TimeIndexedReference: the stunt has no waypoints");
  if (!(interval_s > 0.0))
    throw std::invalid_argument("TimeIndexedReference: task.wasabi.interval_s must be > 0");
  // the trigger point, then every waypoint (a first waypoint at the trigger point is one)
  points_.push_back(Vec3::Zero());
  arc_.push_back(0.0);
  std::vector<int> point_of(stunt.waypoints.size());
  for (std::size_t i = 0; i < stunt.waypoints.size(); ++i) {
    const Vec3& p = stunt.waypoints[i].p;
    const double step = (p - points_.back()).norm();
    if (step > 1e-9) {
      points_.push_back(p);
      arc_.push_back(arc_.back() + step);
    }
    point_of[i] = static_cast<int>(points_.size()) - 1;
  }
  length_ = arc_.back();
  const int intervals = static_cast<int>(points_.size()) - 1;
  speed_ = intervals > 0 ? length_ / (intervals * interval_s_) : 1.0;
  if (intervals == 0) length_ = 0.0;

  // orientation anchors: the trigger, the position-based key orientations, the end heading
  anchor_s_.push_back(0.0);
  anchor_q_.push_back(Quat::Identity());
  bool keyed_end = false;
  for (const KeyOrientation& k : stunt.key_orientations) {
    if (k.kind != KeyOrientationKind::kPosition) continue;
    const double s = arc_[static_cast<std::size_t>(point_of[static_cast<std::size_t>(k.waypoint)])];
    if (s <= anchor_s_.back()) continue;
    anchor_s_.push_back(s);
    anchor_q_.push_back(k.q);
    keyed_end = keyed_end || k.waypoint + 1 == static_cast<int>(stunt.waypoints.size());
  }
  if (!keyed_end && length_ > anchor_s_.back()) {
    Vec3 d = Vec3::Zero();
    for (std::size_t i = points_.size() - 1; i > 0 && d.head<2>().norm() < 1e-9; --i)
      d = points_[i] - points_[i - 1];
    const double yaw = d.head<2>().norm() < 1e-9 ? 0.0 : std::atan2(d.y(), d.x());
    anchor_s_.push_back(length_);
    anchor_q_.push_back(Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())));
  }
}

Vec3 TimeIndexedReference::PointAt(double s) const {
  if (s <= 0.0 || points_.size() == 1) return points_.front();
  if (s >= length_) return points_.back();
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  const std::size_t i = static_cast<std::size_t>(it - arc_.begin());  // arc_[i-1] <= s < arc_[i]
  const double u = (s - arc_[i - 1]) / (arc_[i] - arc_[i - 1]);
  return points_[i - 1] + u * (points_[i] - points_[i - 1]);
}

Vec3 TimeIndexedReference::Target(double t) const { return PointAt(speed_ * std::max(t, 0.0)); }

Quat TimeIndexedReference::Orientation(double t) const {
  const double s = std::clamp(speed_ * t, 0.0, length_);
  if (s >= anchor_s_.back()) return anchor_q_.back();
  const auto it = std::upper_bound(anchor_s_.begin(), anchor_s_.end(), s);
  const std::size_t i = static_cast<std::size_t>(it - anchor_s_.begin());
  const double u = (s - anchor_s_[i - 1]) / (anchor_s_[i] - anchor_s_[i - 1]);
  return anchor_q_[i - 1].slerp(u, anchor_q_[i]);
}

MatF TimeIndexedReference::Transitions(double dt) const {
  const int steps = std::max(1, static_cast<int>(std::floor(duration() / dt)));
  std::vector<float> state(static_cast<std::size_t>(StyleState::kSize) * (steps + 1));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    // central differences of the time-indexed position and orientation
    const Vec3 v = (Target(t + dt) - Target(t - dt)) / (2.0 * dt);
    const Quat q = Orientation(t);
    const Eigen::AngleAxisd turn(Orientation(t + dt) * Orientation(t - dt).inverse());
    const Vec3 w = turn.axis() * turn.angle() / (2.0 * dt);
    StyleFeatures(q, v, w, Target(t).z(),
                  std::span<float>(state).subspan(static_cast<std::size_t>(k) * StyleState::kSize,
                                                  StyleState::kSize));
  }
  MatF out(StyleState::kTransition, steps);
  const Eigen::Map<const MatF> s(state.data(), StyleState::kSize, steps + 1);
  for (int k = 0; k < steps; ++k) {
    out.col(k).head(StyleState::kSize) = s.col(k);
    out.col(k).tail(StyleState::kSize) = s.col(k + 1);
  }
  return out;
}

WassersteinCritic::WassersteinCritic(int inputs, const std::vector<int>& hidden, Rng& rng) {
  std::vector<int> sizes{inputs};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(1);
  mlp_ = Mlp(sizes);
  mlp_.InitOrthogonal(rng, std::sqrt(2.0f), 1.0f);
}

VecF WassersteinCritic::Evaluate(const MatF& x) const {
  MatF y;
  mlp_.Forward(x, y);
  return y.row(0).transpose();
}

MatF WassersteinCritic::InputGradient(const MatF& x) const {
  MlpCache cache;
  MatF y, dx;
  mlp_.Forward(x, y, &cache);
  std::vector<float> unused(static_cast<std::size_t>(mlp_.num_params()));
  mlp_.Backward(cache, MatF::Ones(1, x.cols()), unused, &dx);
  return dx;
}

// Layers l = 0..L-1, hidden ones with ELU: z_l = W_l a_l + b_l, a_{l+1} = elu(z_l), D = W_{L-1}
// a_{L-1} + b_{L-1}. The input gradient runs backward: e_{L-1} = W_{L-1}^T, delta_l = e_{l+1} .*
// elu'(z_l), e_l = W_l^T delta_l, g = e_0. P = mean_j |g_j|^2 is then differentiated with respect
// to every W_l and b_l by reversing that backward pass (which needs elu'') and then the forward
// pass.
double WassersteinCritic::GradientPenalty(const MatF& x, double weight, std::span<float> grad) const {
  const int L = mlp_.num_layers();
  const int B = static_cast<int>(x.cols());
  MlpCache cache;
  MatF y;
  mlp_.Forward(x, y, &cache);  // cache.inputs[l] = a_l, cache.pre[l] = z_l (hidden l)

  // backward pass for the input gradient, keeping e_l and elu'(z_l)
  std::vector<MatF> e(static_cast<std::size_t>(L)), d1(static_cast<std::size_t>(L - 1));
  e[static_cast<std::size_t>(L - 1)] =
      mlp_.weight(L - 1).transpose().replicate(1, B);  // dD/da_{L-1}
  for (int l = L - 2; l >= 0; --l) {
    const auto k = static_cast<std::size_t>(l);
    d1[k] = EluGradOf(cache.pre[k]);
    const MatF delta = e[k + 1].cwiseProduct(d1[k]);
    e[k] = mlp_.weight(l).transpose() * delta;
  }
  const MatF& g = e[0];
  const double penalty = static_cast<double>(g.squaredNorm()) / B;

  // offsets of each layer's parameters in the flat vector (weights, then bias)
  std::vector<std::size_t> offset(static_cast<std::size_t>(L));
  std::size_t at = 0;
  for (int l = 0; l < L; ++l) {
    offset[static_cast<std::size_t>(l)] = at;
    at += static_cast<std::size_t>(mlp_.sizes()[static_cast<std::size_t>(l) + 1]) *
              static_cast<std::size_t>(mlp_.sizes()[static_cast<std::size_t>(l)]) +
          static_cast<std::size_t>(mlp_.sizes()[static_cast<std::size_t>(l) + 1]);
  }
  auto wgrad = [&](int l) {
    const int out = mlp_.sizes()[static_cast<std::size_t>(l) + 1];
    const int in = mlp_.sizes()[static_cast<std::size_t>(l)];
    return Eigen::Map<MatF>(grad.data() + offset[static_cast<std::size_t>(l)], out, in);
  };
  auto bgrad = [&](int l) {
    const int out = mlp_.sizes()[static_cast<std::size_t>(l) + 1];
    const int in = mlp_.sizes()[static_cast<std::size_t>(l)];
    return Eigen::Map<VecF>(grad.data() + offset[static_cast<std::size_t>(l)] +
                                static_cast<std::size_t>(out) * static_cast<std::size_t>(in),
                            out);
  };

  // reverse of the backward pass: from e_0 up to e_{L-1}, collecting dP/dz_l directly
  const float scale = static_cast<float>(weight);
  MatF e_bar = (2.0f / static_cast<float>(B)) * g;  // dP/de_0
  std::vector<MatF> z_bar(static_cast<std::size_t>(L - 1));
  for (int l = 0; l <= L - 2; ++l) {
    const auto k = static_cast<std::size_t>(l);
    const MatF delta = e[k + 1].cwiseProduct(d1[k]);
    wgrad(l).noalias() += scale * (delta * e_bar.transpose());  // e_l = W_l^T delta_l
    const MatF delta_bar = mlp_.weight(l) * e_bar;
    // elu''(z) = e^z for z < 0, else 0; elu'(z) already holds e^z there
    const MatF d2 = (cache.pre[k].array() < 0.0f).select(d1[k], MatF::Zero(d1[k].rows(), B));
    z_bar[k] = delta_bar.cwiseProduct(e[k + 1]).cwiseProduct(d2);
    e_bar = delta_bar.cwiseProduct(d1[k]);  // dP/de_{l+1}
  }
  wgrad(L - 1).noalias() += scale * e_bar.rowwise().sum().transpose();  // e_{L-1} = W_{L-1}^T

  // reverse of the forward pass: z_l = W_l a_l + b_l, a_l = elu(z_{l-1})
  for (int l = L - 2; l >= 0; --l) {
    const auto k = static_cast<std::size_t>(l);
    wgrad(l).noalias() += scale * (z_bar[k] * cache.inputs[k].transpose());
    bgrad(l).noalias() += scale * z_bar[k].rowwise().sum();
    if (l > 0) z_bar[k - 1] += (mlp_.weight(l).transpose() * z_bar[k]).cwiseProduct(d1[k - 1]);
  }
  return penalty;
}

CriticLoss WassersteinCritic::Loss(const MatF& policy, const MatF& reference, double gp_weight,
                                   std::span<float> grad) const {
  if (policy.cols() == 0 || reference.cols() == 0)
    throw std::invalid_argument("WassersteinCritic::Loss: empty batch");
  std::fill(grad.begin(), grad.end(), 0.0f);
  CriticLoss out;
  MlpCache cp, cr;
  MatF yp, yr;
  mlp_.Forward(policy, yp, &cp);
  mlp_.Forward(reference, yr, &cr);
  out.d_policy = static_cast<double>(yp.mean());
  out.d_reference = static_cast<double>(yr.mean());
  out.wasserstein = 0.5 * (-out.d_reference + out.d_policy);
  mlp_.Backward(cp, MatF::Constant(1, policy.cols(), 0.5f / static_cast<float>(policy.cols())), grad);
  mlp_.Backward(cr, MatF::Constant(1, reference.cols(), -0.5f / static_cast<float>(reference.cols())),
                grad);
  out.penalty = GradientPenalty(reference, gp_weight, grad);
  out.total = out.wasserstein + gp_weight * out.penalty;
  return out;
}

}  // namespace rl
