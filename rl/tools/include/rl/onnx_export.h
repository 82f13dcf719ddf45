// ONNX export of a policy's actor, the format robots deploy with. The observation normalizer
// is folded into the first layer, so the model maps raw observations to action means.
#pragma once

#include <string>

#include "rl/policy.h"

namespace rl {

/// ONNX opset the exported model uses.
inline constexpr int kOnnxOpset = 13;

/// Writes `policy`'s actor as an ONNX model (atomically: temporary file, then rename): input
/// "obs" float [batch, num_obs], output "actions" float [batch, num_actions], one Gemm per
/// layer with Elu (alpha 1) between them, the normalizer folded into the first Gemm
/// (W' = W diag(1/s), b' = b - W' mean, s = sqrt(var + Normalizer::kEps)). Metadata: stunt, stunt_file,
/// iterations, env_steps. Throws std::runtime_error naming `path` when it cannot be written
/// or the model fails the ONNX checker.
void ExportOnnx(const Policy& policy, const std::string& path);

}  // namespace rl
