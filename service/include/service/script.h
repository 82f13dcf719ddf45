// `umv client` scripts: one command a line,
//   drive V W [RHO1 RHO2] for SECONDS   speed [m/s], yaw rate [rad/s], boing targets [rad],
//                                       for SECONDS of simulated time; then a JSON line of
//                                       the measured speed and yaw rate ("type": "drive")
//   stunt NAME                          trigger a stunt (file name, case-insensitive)
//   wait result [TIMEOUT]               wait (wall seconds, default 60) for the result of the
//                                       oldest accepted stunt not yet waited for
// '#' starts a comment. Numbers are read as written, "nan" and "inf" included: the client
// checks the syntax, the service checks the values.
#pragma once

#include <array>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "service/client.h"

namespace service {

/// A malformed script line; what() names the origin, the line and the fix.
class ScriptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScriptCommand {
  enum class Kind { kDrive, kStunt, kWaitResult };
  Kind kind = Kind::kDrive;
  double speed = 0.0;                        ///< kDrive [m/s]
  double yaw_rate = 0.0;                     ///< kDrive [rad/s]
  std::optional<std::array<double, 2>> rho;  ///< kDrive; unset: the previous line's (0.5 0.5)
  double seconds = 0.0;                      ///< kDrive: simulated time [s]
  std::string stunt;                         ///< kStunt
  double timeout_s = 60.0;                   ///< kWaitResult: wall time [s]
  int line = 0;                              ///< 1-based line number
};

/// Parses one line; nothing for a blank or comment line. Throws ScriptError.
std::optional<ScriptCommand> ParseScriptLine(const std::string& text, int line,
                                             const std::string& origin);

struct ScriptOptions {
  bool all = false;                ///< print every status and result, not only this client's
  bool heartbeats = false;         ///< print heartbeat statuses too
  double answer_timeout_s = 10.0;  ///< wall time to wait for the service's answer [s]
};

/// Parses a whole script (a file: checked before anything is sent). Throws ScriptError at
/// the first malformed line.
std::vector<ScriptCommand> ParseScript(std::istream& in, const std::string& origin);

/// A drive line's states are measured after this long (or half the line, if shorter) [s]:
/// the transient after a command change is left out, as in umv eval --driving.
inline constexpr double kDriveSettleS = 1.0;

/// Exit codes of RunScript and RunCommands (those of the umv CLI).
inline constexpr int kScriptOk = 0;
inline constexpr int kScriptFailed = 1;    ///< a wait timed out, or nothing to wait for
inline constexpr int kScriptBadInput = 2;  ///< a malformed line

/// Runs parsed commands against a connected client, printing JSON lines to `out` and
/// errors to `err`; `origin` names the script in messages.
int RunCommands(ServiceClient& client, const std::vector<ScriptCommand>& commands,
                const std::string& origin, const ScriptOptions& options, std::ostream& out,
                std::ostream& err);
/// The same for lines run as they are read (standard input): a malformed one is reported,
/// skipped, and makes the exit code kScriptBadInput.
int RunScript(ServiceClient& client, std::istream& in, const std::string& origin,
              const ScriptOptions& options, std::ostream& out, std::ostream& err);

}  // namespace service
