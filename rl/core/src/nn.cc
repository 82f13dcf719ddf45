#include "rl/nn.h"

#include <Eigen/QR>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rl {

// branch-free forms that Eigen vectorizes (its select() does not, and a scalar expm1 per
// element cost more than the matrix products): elu(z) = max(z, 0) + exp(min(z, 0)) - 1,
// elu'(z) = exp(min(z, 0)). The exponent is floored at kEluFloor: below it exp(z) < 1e-13
// changes nothing, and letting it reach 1e-38 made the backward pass run on denormal
// floats, ten times slower.
constexpr float kEluFloor = -30.0f;

MatF EluOf(const MatF& z) {
  return (z.array().max(0.0f) + z.array().min(0.0f).max(kEluFloor).exp() - 1.0f).matrix();
}

MatF EluGradOf(const MatF& z) { return z.array().min(0.0f).max(kEluFloor).exp().matrix(); }

Mlp::Mlp(std::vector<int> sizes) : sizes_(std::move(sizes)) {
  if (sizes_.size() < 2) throw std::invalid_argument("Mlp: needs at least input and output sizes");
  int total = 0;
  for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
    if (sizes_[l] < 1 || sizes_[l + 1] < 1)
      throw std::invalid_argument("Mlp: layer sizes must be >= 1");
    offsets_.push_back(total);
    total += sizes_[l + 1] * sizes_[l] + sizes_[l + 1];
  }
  params_.assign(static_cast<std::size_t>(total), 0.0f);
}

Eigen::Map<MatF> Mlp::weight(int l) {
  const auto k = static_cast<std::size_t>(l);
  return {params_.data() + offsets_[k], sizes_[k + 1], sizes_[k]};
}
Eigen::Map<const MatF> Mlp::weight(int l) const {
  const auto k = static_cast<std::size_t>(l);
  return {params_.data() + offsets_[k], sizes_[k + 1], sizes_[k]};
}
Eigen::Map<VecF> Mlp::bias(int l) {
  const auto k = static_cast<std::size_t>(l);
  return {params_.data() + offsets_[k] + sizes_[k + 1] * sizes_[k], sizes_[k + 1]};
}
Eigen::Map<const VecF> Mlp::bias(int l) const {
  const auto k = static_cast<std::size_t>(l);
  return {params_.data() + offsets_[k] + sizes_[k + 1] * sizes_[k], sizes_[k + 1]};
}

void Mlp::InitOrthogonal(Rng& rng, float hidden_gain, float output_gain) {
  for (int l = 0; l < num_layers(); ++l) {
    const int rows = sizes_[static_cast<std::size_t>(l) + 1], cols = sizes_[static_cast<std::size_t>(l)];
    // QR of a Gaussian matrix, with the sign fix that makes Q uniformly distributed
    const int n = std::max(rows, cols);
    Eigen::MatrixXd g(n, n);
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < n; ++r) g(r, c) = rng.Normal();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    Eigen::MatrixXd q = qr.householderQ();
    const Eigen::MatrixXd rmat = qr.matrixQR().triangularView<Eigen::Upper>();
    for (int c = 0; c < n; ++c)
      if (rmat(c, c) < 0) q.col(c) = -q.col(c);
    const float gain = l + 1 == num_layers() ? output_gain : hidden_gain;
    weight(l) = (gain * q.topLeftCorner(rows, cols)).cast<float>();
    bias(l).setZero();
  }
}

void Mlp::Forward(const MatF& x, MatF& y, MlpCache* cache) const {
  if (x.rows() != num_inputs())
    throw std::invalid_argument("Mlp::Forward: input has " + std::to_string(x.rows()) +
                                " rows, the network takes " + std::to_string(num_inputs()));
  if (cache != nullptr) {
    cache->inputs.resize(static_cast<std::size_t>(num_layers()));
    cache->pre.resize(static_cast<std::size_t>(num_layers() - 1));
  }
  MatF a = x;
  for (int l = 0; l < num_layers(); ++l) {
    const auto k = static_cast<std::size_t>(l);
    // products only on Eigen-allocated (aligned) matrices: on a map of the flat vector,
    // Eigen's kernels peel by the address's alignment and the rounding would then depend
    // on where the heap put the parameters
    const MatF w = weight(l);
    MatF z = w * a;
    z.colwise() += bias(l);
    if (cache != nullptr) cache->inputs[k] = std::move(a);
    if (l + 1 == num_layers()) {
      y = std::move(z);
      return;
    }
    a = EluOf(z);
    if (cache != nullptr) cache->pre[k] = std::move(z);
  }
}

void Mlp::Backward(const MlpCache& cache, const MatF& dy, std::span<float> grad, MatF* dx) const {
  if (static_cast<int>(grad.size()) != num_params())
    throw std::invalid_argument("Mlp::Backward: gradient size does not match the parameters");
  MatF delta = dy;  // dL/dz of the current layer
  for (int l = num_layers() - 1; l >= 0; --l) {
    const auto k = static_cast<std::size_t>(l);
    const MatF& input = cache.inputs[k];
    const int rows = sizes_[k + 1], cols = sizes_[k];
    Eigen::Map<MatF> dw(grad.data() + offsets_[k], rows, cols);
    Eigen::Map<VecF> db(grad.data() + offsets_[k] + rows * cols, rows);
    // products into aligned temporaries, then plain additions (see Forward)
    const MatF dw_layer = delta * input.transpose();
    const VecF db_layer = delta.rowwise().sum();
    dw += dw_layer;
    db += db_layer;
    if (l == 0 && dx == nullptr) break;
    const MatF w = weight(l);
    MatF da = w.transpose() * delta;
    if (l == 0) {
      *dx = std::move(da);
      break;
    }
    delta = da.cwiseProduct(EluGradOf(cache.pre[k - 1]));
  }
}

VecF GaussianLogProb(const MatF& actions, const MatF& mean, const VecF& log_std) {
  const VecF inv_std = (-log_std.array()).exp();
  const float constant =
      -log_std.sum() - 0.5f * static_cast<float>(log_std.size()) * std::log(2.0f * std::numbers::pi_v<float>);
  const MatF z = (actions - mean).array().colwise() * inv_std.array();
  VecF out = -0.5f * z.array().square().colwise().sum().transpose();
  out.array() += constant;
  return out;
}

float GaussianEntropy(const VecF& log_std) {
  return log_std.sum() + static_cast<float>(log_std.size()) *
                             (0.5f + 0.5f * std::log(2.0f * std::numbers::pi_v<float>));
}

Normalizer::Normalizer(int size) : mean_(Eigen::VectorXd::Zero(size)), var_(Eigen::VectorXd::Ones(size)) {}

void Normalizer::Update(const MatF& x) {
  if (x.cols() == 0) return;
  const double n = static_cast<double>(x.cols());
  const Eigen::MatrixXd xd = x.cast<double>();
  const Eigen::VectorXd batch_mean = xd.rowwise().mean();
  const Eigen::VectorXd batch_var =
      (xd.colwise() - batch_mean).array().square().rowwise().sum() / n;
  Merge(batch_mean, batch_var, n);
}

void Normalizer::Update(const MatF& x, const Communicator& comm) {
  if (!comm.distributed()) return Update(x);
  // two passes over the union of the ranks' columns, as Update does over one batch
  const Eigen::MatrixXd xd = x.cast<double>();
  Eigen::VectorXd sum(xd.rows() + 1);
  sum.head(xd.rows()) = xd.rowwise().sum();
  sum(xd.rows()) = static_cast<double>(xd.cols());
  comm.Sum(std::span<double>(sum.data(), static_cast<std::size_t>(sum.size())));
  const double n = sum(xd.rows());
  if (n == 0.0) return;
  const Eigen::VectorXd batch_mean = sum.head(xd.rows()) / n;
  Eigen::VectorXd sq = (xd.colwise() - batch_mean).array().square().rowwise().sum();
  comm.Sum(std::span<double>(sq.data(), static_cast<std::size_t>(sq.size())));
  Merge(batch_mean, sq / n, n);
}

void Normalizer::Merge(const Eigen::VectorXd& batch_mean, const Eigen::VectorXd& batch_var, double n) {
  if (count_ == 0.0) {
    mean_ = batch_mean;
    var_ = batch_var;
    count_ = n;
    return;
  }
  // Chan et al.: merge two (mean, var, count) summaries
  const double total = count_ + n;
  const Eigen::VectorXd delta = batch_mean - mean_;
  mean_ += delta * (n / total);
  var_ = (var_ * count_ + batch_var * n + delta.array().square().matrix() * (count_ * n / total)) /
         total;
  count_ = total;
}

void Normalizer::Apply(MatF& x) const {
  const VecF m = mean_.cast<float>();
  const VecF inv = (var_.array() + kEps).rsqrt().cast<float>();
  x = (x.colwise() - m).array().colwise() * inv.array();
}

void Normalizer::Set(const Eigen::VectorXd& mean, const Eigen::VectorXd& var, double count) {
  if (mean.size() != var.size())
    throw std::invalid_argument("Normalizer::Set: mean and variance sizes differ");
  mean_ = mean;
  var_ = var;
  count_ = count;
}

Adam::Adam(int size, float beta1, float beta2, float eps)
    : m_(static_cast<std::size_t>(size), 0.0f),
      v_(static_cast<std::size_t>(size), 0.0f),
      beta1_(beta1),
      beta2_(beta2),
      eps_(eps) {}

void Adam::Step(std::span<float> params, std::span<const float> grad, float lr) {
  if (params.size() != m_.size() || grad.size() != m_.size())
    throw std::invalid_argument("Adam::Step: parameter and gradient sizes must match the optimizer");
  ++t_;
  const float c1 = 1.0f - std::pow(beta1_, static_cast<float>(t_));
  const float c2 = 1.0f - std::pow(beta2_, static_cast<float>(t_));
  for (std::size_t i = 0; i < params.size(); ++i) {
    m_[i] = beta1_ * m_[i] + (1.0f - beta1_) * grad[i];
    v_[i] = beta2_ * v_[i] + (1.0f - beta2_) * grad[i] * grad[i];
    params[i] -= lr * (m_[i] / c1) / (std::sqrt(v_[i] / c2) + eps_);
  }
}

void Adam::Set(std::span<const float> m, std::span<const float> v, std::int64_t steps) {
  if (m.size() != m_.size() || v.size() != v_.size())
    throw std::invalid_argument("Adam::Set: moment sizes do not match the optimizer");
  std::copy(m.begin(), m.end(), m_.begin());
  std::copy(v.begin(), v.end(), v_.begin());
  t_ = steps;
}

}  // namespace rl
