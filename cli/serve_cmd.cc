// umv serve: the DDS evaluation service (service/README.md): one policy per stunt, the UMV
// in deployment mode, driving and stunt commands in; states, results and statuses out.
#include <fmt/core.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <memory>

#include "security_options.h"
#include "service/deployment.h"
#include "service/server.h"

namespace {

struct ServeOptions {
  std::vector<std::string> policies;
  service::DeploymentConfig deployment;
  service::ServerConfig server;
  bool quiet = false;
};

void Say(const std::string& line) {
  fmt::print("{}\n", line);
  std::fflush(stdout);
}

void RunServe(const ServeOptions& o) {
  // signals first: Fast DDS's threads inherit the blocked mask, the watcher gets them
  std::atomic<bool> stop{false};
  service::StopOnSignals signals(stop);

  std::vector<service::StuntPolicy> policies;
  for (const std::string& path : o.policies)
    policies.push_back(service::LoadStuntPolicy(path));
  std::string stunts;
  for (const auto& p : policies)
    stunts +=
        fmt::format("{}{} ({} from {})", stunts.empty() ? "" : ", ", p.key, p.stunt->name, p.path);
  service::Deployment deployment(std::move(policies), o.deployment);
  service::Server server(deployment, o.server);
  const auto& l = deployment.limits();
  Say(fmt::format("umv serve: domain {}, {}; stunts: {}", o.server.transport.domain,
                  !o.server.transport.profile_xml.empty()
                      ? "XML profile " + o.server.transport.profile_xml
                  : o.server.transport.network ? "network transports (all interfaces)"
                                               : "UDPv4 on 127.0.0.1",
                  stunts));
  if ((o.server.transport.network || !o.server.transport.profile_xml.empty()) &&
      !o.server.transport.security.enabled())
    Say("umv serve: WARNING: serving beyond loopback without DDS-Security: anyone on the network "
        "can drive the robot and trigger stunts (umv security init DIR --clients NAME, then "
        "--security DIR)");
  else if (o.server.transport.security.enabled())
    Say("umv serve: DDS-Security on (" + o.server.transport.security.dir + ", as " +
        o.server.transport.security.name + "): authenticated, access-controlled, encrypted");
  Say(fmt::format(
      "umv serve: driving commands accepted in speed [{}, {}] m/s, yaw rate [{}, {}] "
      "rad/s, boing [{}, {}] rad; {}; ready",
      l.speed_min(), l.speed_max(), l.yaw_rate_min(), l.yaw_rate_max(), l.rho_min(), l.rho_max(),
      o.server.fast ? std::string("as fast as possible")
                    : fmt::format("{}x real time ({:.0f} states/s)", o.server.time_scale,
                                  o.server.time_scale / deployment.dt())));
  server.Run(stop, o.quiet ? std::function<void(const std::string&)>() : Say);
  deployment.CloseRecording();
  if (!o.deployment.record.empty()) Say("umv serve: recording written to " + o.deployment.record);
  const auto& h = deployment.health();
  Say(fmt::format(
      "umv serve: stopped by {} after {} steps ({:.2f} s simulated): {} results, {} "
      "resets, {} refused commands",
      signals.signal() == SIGINT ? "SIGINT" : "SIGTERM", h.steps(), deployment.sim_time(),
      h.results_published(), h.resets(), h.drive_rejected() + h.stunts_rejected()));
}

}  // namespace

void AddServeCommand(CLI::App& app) {
  auto o = std::make_shared<ServeOptions>();
  o->server.transport.participant_id = 0;
  auto* cmd = app.add_subcommand(
      "serve",
      "Run policies as a DDS service: drive and trigger stunts from other programs "
      "(service/README.md)");
  cmd->add_option("--policy", o->policies,
                  "policy file, one per stunt (repeat); the first drives until a stunt is chosen")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--domain", o->server.transport.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  AddSecurityOptions(cmd, o->server.transport.security, true);
  cmd->add_flag("--network", o->server.transport.network,
                "use every network interface (Fast DDS's default transports, multicast "
                "discovery) instead of UDP on 127.0.0.1");
  cmd->add_option("--profile", o->server.transport.profile_xml,
                  "Fast DDS XML profiles file: its default participant profile sets transports "
                  "and discovery")
      ->check(CLI::ExistingFile);
  cmd->add_option("--participant-id", o->server.transport.participant_id,
                  "RTPS participant id (sets the ports); -1: the lowest free one")
      ->check(CLI::Range(-1, 119))
      ->capture_default_str();
  cmd->add_flag("--fast", o->server.fast,
                "no pacing: simulate as fast as the CPU allows (tests, batch evaluation)");
  cmd->add_option("--time-scale", o->server.time_scale,
                  "simulated seconds per wall second (1: real time, 50 Hz states)")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  cmd->add_option("--params", o->deployment.params_path, "UMV parameter file; default: built in")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--randomize", o->deployment.randomize,
                "domain randomization as in training (pushes, sensor noise, physics scales)");
  cmd->add_option("--seed", o->deployment.seed, "seed of the robot's resets")
      ->capture_default_str();
  cmd->add_option("--push-at", o->deployment.push_at,
                  "push the robot sideways and up at this simulated time [s], once (a "
                  "robustness check)");
  cmd->add_option("--push-speed", o->deployment.push_speed,
                  "the push's size [m/s] (10000 makes the simulation blow up: then the robot "
                  "is reset)")
      ->check(CLI::Range(-1e6, 1e6))
      ->capture_default_str();
  cmd->add_option("--record", o->deployment.record,
                  "record every episode (between resets) to this file for umv replay; written "
                  "when the service stops (as FILE.part until then)");
  cmd->add_flag("--quiet", o->quiet, "do not print a line per event");
  cmd->callback([o] { RunServe(*o); });
}
