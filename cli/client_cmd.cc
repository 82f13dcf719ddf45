// umv client: scripted commands to `umv serve` from a file or standard input, one a line
// (service/script.h), printing statuses and results as JSON lines for other tools.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>

#include "security_options.h"
#include "common/fields.h"
#include "service/client.h"
#include "service/script.h"

namespace {

struct ClientOptions {
  service::ClientConfig client;
  service::ScriptOptions script;
  std::string script_path = "-";
  double connect_timeout_s = 10.0;
};

int RunClient(const ClientOptions& o) {
  // a file is checked whole before anything is sent (and before connecting)
  const bool from_file = o.script_path != "-";
  std::vector<service::ScriptCommand> commands;
  if (from_file) {
    common::CheckRegularFile(o.script_path, "the script file",
                             "one command per line, see service/README.md",
                             common::kTextFileLimit);
    std::ifstream in(o.script_path);
    if (!in) throw common::ConfigError(o.script_path + ": cannot open the script file");
    try {
      commands = service::ParseScript(in, o.script_path);
    } catch (const service::ScriptError& e) {
      fmt::print(stderr, "error: {} (nothing was sent)\n", e.what());
      return service::kScriptBadInput;
    }
  }
  service::ServiceClient client(o.client);
  if (!client.WaitForService(std::chrono::duration_cast<service::ServiceClient::Clock::duration>(
          std::chrono::duration<double>(o.connect_timeout_s)))) {
    fmt::print(stderr,
               "error: no umv serve answered on DDS domain {} within {} s: start it (umv serve "
               "--policy P --domain {}) or give the same --domain / --network / --profile\n",
               o.client.transport.domain, o.connect_timeout_s, o.client.transport.domain);
    return service::kScriptFailed;
  }
  return from_file ? service::RunCommands(client, commands, o.script_path, o.script, std::cout,
                                          std::cerr)
                   : service::RunScript(client, std::cin, "stdin", o.script, std::cout, std::cerr);
}

}  // namespace

void AddClientCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ClientOptions>();
  auto* cmd = app.add_subcommand(
      "client", "Send scripted commands to umv serve; print statuses and results as JSON lines");
  cmd->add_option("SCRIPT", o->script_path,
                  "script file, one command a line: 'drive V W [RHO1 RHO2] for SECONDS', "
                  "'stunt NAME', 'wait result [TIMEOUT]'; '-' (default): standard input")
      ->capture_default_str();
  cmd->add_option("--domain", o->client.transport.domain, "DDS domain id of the service")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  AddSecurityOptions(cmd, o->client.transport.security, false);
  cmd->add_flag("--network", o->client.transport.network,
                "use every network interface (as umv serve --network)");
  cmd->add_option("--profile", o->client.transport.profile_xml, "Fast DDS XML profiles file")
      ->check(CLI::ExistingFile);
  cmd->add_option("--client-id", o->client.client_id,
                  "id sent with every command; default: host-pid-random")
      ->check(CLI::Validator(
          [](const std::string& id) {
            // it travels in every command, status and result, and names the participant
            const bool printable = std::all_of(id.begin(), id.end(), [](unsigned char c) {
              return c >= 0x20 && c < 0x7f;
            });
            return id.size() <= 64 && printable
                       ? std::string()
                       : "at most 64 printable ASCII characters, got " +
                             std::to_string(id.size()) + " bytes";
          },
          "ID"));
  cmd->add_flag("--all", o->script.all, "print every client's statuses and results");
  cmd->add_flag("--heartbeats", o->script.heartbeats, "print the heartbeat statuses too");
  cmd->add_option("--connect-timeout", o->connect_timeout_s, "wait this long for the service [s]")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->add_option("--answer-timeout", o->script.answer_timeout_s,
                  "wait this long for the service's answer to a command [s]")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->callback([o, &exit_code] { exit_code = RunClient(*o); });
}
