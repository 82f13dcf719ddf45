// umv export: converts a policy file for deployment. Formats: --onnx (the only one for now).
// The work runs in the subcommand's CLI11 callback, inside app.parse(); a bad policy file
// throws common::ConfigError, which main maps to exit code 2.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>

#include "common/fields.h"
#include "rl/onnx_export.h"
#include "rl/policy.h"

namespace {

struct ExportOptions {
  std::string policy;
  std::string out;
  bool onnx = false;
};

void RunExport(const ExportOptions& o) {
  std::error_code ec;
  if (o.out == o.policy || std::filesystem::equivalent(o.policy, o.out, ec))
    throw common::ConfigError("umv export: " + o.out +
                              " is the policy file itself; give the ONNX file another name, "
                              "e.g. policy.onnx");
  const rl::Policy policy = rl::LoadPolicy(o.policy);
  rl::ExportOnnx(policy, o.out);
  fmt::print(
      "{}: ONNX opset {}, obs [batch, {}] -> actions [batch, {}], {} layers, {} "
      "(iteration {}), normalizer folded in\n",
      o.out, rl::kOnnxOpset, policy.num_obs(), policy.num_actions(), policy.actor.num_layers(),
      policy.stunt.empty() ? "no stunt" : policy.stunt, policy.iterations);
}

}  // namespace

/// Registers `umv export --onnx POLICY OUT.onnx` on `app`.
void AddExportCommand(CLI::App& app) {
  auto opts = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Convert a policy file for deployment (ONNX: normalizer folded into the actor)");
  cmd->add_option("POLICY", opts->policy, "policy file written by umv train")->required();
  cmd->add_option("OUT", opts->out, "output file, e.g. minihop.onnx")->required();
  cmd->add_flag("--onnx", opts->onnx,
                "write an ONNX model (opset 13): input obs [batch, num_obs], output actions "
                "[batch, num_actions]; required, the only format for now")
      ->required();
  cmd->callback([opts] { RunExport(*opts); });
}
