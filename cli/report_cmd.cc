// umv report: evaluates LineRides and WASABI-style baseline policies on one stunt with the
// same seeds and writes DIR/report.html (self-contained, SVG figures), report.json and
// report.csv.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>

#include "common/fields.h"
#include "common/output.h"
#include "rl/distributed.h"
#include "rl/report.h"
#include "rl/runner.h"

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::string stunt, out, params;
  std::vector<std::string> policies, names;
  rl::EvalConfig config;
  std::string command;
};

void RunReport(const ReportOptions& o) {
  if (!o.names.empty() && o.names.size() != o.policies.size())
    throw common::ConfigError(fmt::format("umv report: --names has {} entries for {} --policies; "
                                          "give one name per policy or none",
                                          o.names.size(), o.policies.size()));
  rl::Report report;
  report.stunt = rl::LoadStunt(o.stunt);
  report.config = o.config;
  report.command = o.command;
  const umv::UmvParams params = umv::LoadParamsOrDefaults(o.params);
  common::CheckWritableFolder(o.out, "umv report --out");
  fs::create_directories(o.out);
  for (std::size_t i = 0; i < o.policies.size(); ++i) {
    const std::string& path = o.policies[i];
    const rl::Policy policy = rl::LoadPolicy(path);
    if (policy.stunt != report.stunt.name)
      throw common::ConfigError(fmt::format("umv report: {} was trained on {}, not on {} ({}); "
                                            "give policies of the report's stunt",
                                            path, policy.stunt, report.stunt.name, o.stunt));
    const rl::TaskConfig task = rl::PolicyTask(policy, path);
    rl::ReportEntry e;
    e.policy = path;
    e.method = rl::kTaskMethodNames[static_cast<std::size_t>(task.method)];
    e.interval = rl::IsBaseline(task) ? task.wasabi.interval_s : 0.0;
    e.name = !o.names.empty()        ? o.names[i]
             : rl::IsBaseline(task) ? fmt::format("WASABI {:g} s", e.interval)
                                    : "LineRides";
    const auto t0 = std::chrono::steady_clock::now();
    e.eval = rl::Evaluate(policy, report.stunt, task, params, o.config);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    e.curve = rl::TrainingCurve((fs::path(path).parent_path() / "log.jsonl").string());
    fmt::print("{:<40} success {:5.1f}% ({}/{}), mean score {:.2f}; {:.1f} s, {:.0f} attempts/min\n",
               path, 100.0 * e.eval.success_rate, e.eval.successes, e.eval.attempts,
               e.eval.mean_score, s, 60.0 * e.eval.attempts / std::max(s, 1e-9));
    report.entries.push_back(std::move(e));
  }
  // automatic names that collide (two LineRides policies) get their run directory
  for (rl::ReportEntry& e : report.entries) {
    if (!o.names.empty()) break;
    const auto same = std::count_if(report.entries.begin(), report.entries.end(),
                                    [&](const rl::ReportEntry& x) { return x.name.starts_with(e.name); });
    if (same > 1) e.name += " (" + fs::path(e.policy).parent_path().filename().string() + ")";
  }
  if (rl::Communicator::World().rank() != 0) return;  // under mpirun: rank 0 has the results
  common::WriteFileAtomic(o.out + "/report.json", rl::ReportJson(report));
  common::WriteFileAtomic(o.out + "/report.csv", rl::ReportCsv(report));
  common::WriteFileAtomic(o.out + "/report.html", rl::ReportHtml(report));
  fmt::print("written {0}/report.html, {0}/report.json, {0}/report.csv\n", o.out);
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  o->config.trajectories = 8;
  auto* cmd = app.add_subcommand(
      "report", "Compare LineRides and WASABI-style baseline policies on one stunt (HTML, JSON, CSV)");
  cmd->add_option("--stunt", o->stunt, "stunt file, e.g. stunts/minihop.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--policies", o->policies, "policy files (LineRides and baselines)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--names", o->names, "names for the figures, one per policy");
  cmd->add_option("--out", o->out, "report directory (created)")->required();
  cmd->add_option("--episodes", o->config.episodes, "episodes per policy")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->config.seed, "evaluation seed, the same for every policy")
      ->capture_default_str();
  cmd->add_option("--threads", o->config.threads, "worker threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--trajectories", o->config.trajectories, "attempts drawn per policy")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--params", o->params, "UMV parameter file; default: built in")
      ->check(CLI::ExistingFile);
  cmd->callback([o] {
    // the command as a user would type it again, for the report's header
    std::string line = "umv report --stunt " + o->stunt + " --policies";
    for (const auto& p : o->policies) line += " " + p;
    if (!o->names.empty()) {
      line += " --names";
      for (const auto& n : o->names) line += " '" + n + "'";
    }
    line += fmt::format(" --episodes {} --seed {} --out {}", o->config.episodes, o->config.seed, o->out);
    o->command = line;
    RunReport(*o);
  });
}
