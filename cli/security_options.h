// The --security DIR / --as NAME options of umv serve, client and drive.
#pragma once

#include <CLI/CLI.hpp>

#include "service/security.h"

inline void AddSecurityOptions(CLI::App* cmd, service::SecurityOptions& s, bool service) {
  cmd->add_option("--security", s.dir,
                  "DDS-Security: the folder of umv security init (authentication, access control, "
                  "encryption)")
      ->check(CLI::ExistingDirectory);
  if (service) {
    s.name = service::kServiceIdentity;
    cmd->add_option("--as", s.name, "identity in the folder")->capture_default_str();
  } else {
    cmd->add_option("--as", s.name, "identity in the folder (a name given to umv security init)");
  }
}
