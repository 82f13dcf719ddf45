// JSON lines of what the service publishes, as `umv client` prints them.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "linerides.h"

namespace service {

std::string_view StatusKindName(linerides::StatusKind kind);    ///< "heartbeat", "rejected", ...
std::string_view CommandKindName(linerides::CommandKind kind);  ///< "none", "drive", "stunt"

/// {"type": "status", "kind": ..., "command": ..., "reason": ..., "counters": {...}, ...}
nlohmann::json ToJson(const linerides::ServiceStatus& s);
/// {"type": "result", "stunt": ..., "success": ..., "failure_reason": ..., metrics ...}
nlohmann::json ToJson(const linerides::StuntResult& r);

}  // namespace service
