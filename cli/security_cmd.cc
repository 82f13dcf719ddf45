// umv security init: the DDS-Security folder of the service and its clients.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <memory>

#include "service/security.h"

void AddSecurityCommand(CLI::App& app) {
  auto o = std::make_shared<service::SecurityInit>();
  auto* security = app.add_subcommand("security", "DDS-Security set-up of umv serve and its clients");
  security->require_subcommand(1);
  auto* init = security->add_subcommand(
      "init", "Make a CA, identities for the service and each client or observer, and signed "
              "governance and permissions (ECDSA P-256, openssl)");
  init->add_option("DIR", o->dir, "folder to write (keys mode 0600)")->required();
  init->add_option("--clients", o->clients, "names of clients: may drive, trigger stunts and read");
  init->add_option("--observers", o->observers, "names of observers: may only read states and results");
  init->add_option("--days", o->days, "certificate validity [days]")->check(CLI::Range(1, 36500))->capture_default_str();
  init->add_flag("--force", o->force, "replace existing keys (every identity of the folder changes)");
  init->callback([o] { service::InitSecurity(*o, [](const std::string& s) { fmt::print("{}\n", s); }); });
}
