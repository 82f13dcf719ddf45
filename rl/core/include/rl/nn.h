// Small neural-network pieces for PPO on a CPU, in float32 on Eigen: an MLP with ELU
// hidden layers and hand-written backpropagation, orthogonal initialisation, a diagonal
// Gaussian head, an empirical observation normalizer, and Adam. Batches are matrices with
// one sample per column.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "rl/distributed.h"
#include "rl/random.h"

namespace rl {

using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;  ///< column-major
using VecF = Eigen::VectorXf;

/// Activations an MLP keeps from Forward for Backward.
struct MlpCache {
  std::vector<MatF> inputs;  ///< input of each layer (layer 0: the batch itself)
  std::vector<MatF> pre;     ///< pre-activation of each hidden layer
};

/// Linear - ELU - ... - Linear. All parameters live in one flat vector: for each layer its
/// weights (out x in, column-major), then its bias.
class Mlp {
 public:
  Mlp() = default;
  /// sizes = [inputs, hidden..., outputs]; throws std::invalid_argument on < 2 entries or
  /// a size < 1.
  explicit Mlp(std::vector<int> sizes);

  int num_inputs() const { return sizes_.front(); }
  int num_outputs() const { return sizes_.back(); }
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  const std::vector<int>& sizes() const { return sizes_; }
  int num_params() const { return static_cast<int>(params_.size()); }
  std::span<float> params() { return params_; }
  std::span<const float> params() const { return params_; }

  /// Weights of layer l (sizes[l+1] x sizes[l]) and its bias.
  Eigen::Map<MatF> weight(int l);
  Eigen::Map<const MatF> weight(int l) const;
  Eigen::Map<VecF> bias(int l);
  Eigen::Map<const VecF> bias(int l) const;

  /// Orthogonal weights (scaled by `hidden_gain`, the last layer by `output_gain`), zero
  /// biases, as rsl_rl's actor-critic initialises.
  void InitOrthogonal(Rng& rng, float hidden_gain, float output_gain);

  /// y = f(x) for a batch (num_inputs x B); fills `cache` when given.
  void Forward(const MatF& x, MatF& y, MlpCache* cache = nullptr) const;
  /// Backpropagates dL/dy (num_outputs x B) through the cached forward pass: adds dL/dparams
  /// to `grad` (num_params) and writes dL/dx when `dx` is given.
  void Backward(const MlpCache& cache, const MatF& dy, std::span<float> grad,
                MatF* dx = nullptr) const;

 private:
  std::vector<int> sizes_;
  std::vector<float> params_;
  std::vector<int> offsets_;  // start of layer l's weights; its bias follows them
};

/// Elementwise ELU (alpha = 1) of a batch, and its derivative from the pre-activation.
MatF EluOf(const MatF& z);
MatF EluGradOf(const MatF& z);

/// Log-density of a diagonal Gaussian for each column: actions, means (k x B), log std (k).
VecF GaussianLogProb(const MatF& actions, const MatF& mean, const VecF& log_std);
/// Entropy of the diagonal Gaussian (the same for every sample).
float GaussianEntropy(const VecF& log_std);

/// Running mean and variance of observations (Chan's parallel update), applied as
/// (x - mean) / sqrt(var + eps) with no clipping, so that it folds into a linear layer.
/// eps bounds the amplification of features that rarely change (the mode flag, held
/// commands) to 100x, as rsl_rl's std + 0.01 does.
class Normalizer {
 public:
  Normalizer() = default;
  explicit Normalizer(int size);
  int size() const { return static_cast<int>(mean_.size()); }
  /// Adds a batch (size x B) to the statistics.
  void Update(const MatF& x);
  /// Adds the union of every rank's batch (data-parallel training): the same statistics on
  /// every rank, as one process would have from all the columns. Update(x) for one rank.
  void Update(const MatF& x, const Communicator& comm);
  /// Normalizes a batch in place.
  void Apply(MatF& x) const;
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& var() const { return var_; }
  double count() const { return count_; }
  /// Sets the statistics (loading a checkpoint).
  void Set(const Eigen::VectorXd& mean, const Eigen::VectorXd& var, double count);
  static constexpr double kEps = 1e-4;

 private:
  void Merge(const Eigen::VectorXd& batch_mean, const Eigen::VectorXd& batch_var, double n);
  Eigen::VectorXd mean_, var_;
  double count_ = 0.0;
};

/// Adam over one flat parameter vector.
class Adam {
 public:
  Adam() = default;
  explicit Adam(int size, float beta1 = 0.9f, float beta2 = 0.999f, float eps = 1e-8f);
  /// params -= lr * m_hat / (sqrt(v_hat) + eps) with the moments updated from `grad`.
  void Step(std::span<float> params, std::span<const float> grad, float lr);
  std::span<const float> m() const { return m_; }
  std::span<const float> v() const { return v_; }
  std::int64_t steps() const { return t_; }
  /// Restores the moments and step count (loading a checkpoint).
  void Set(std::span<const float> m, std::span<const float> v, std::int64_t steps);

 private:
  std::vector<float> m_, v_;
  std::int64_t t_ = 0;
  float beta1_ = 0.9f, beta2_ = 0.999f, eps_ = 1e-8f;
};

}  // namespace rl
