// A child process for the tests and the benchmark: `umv serve` started with posix_spawn,
// stopped with a signal, its exit code and memory read back. Killed if still running when
// destroyed.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace service {

class ChildProcess {
 public:
  /// Starts `argv[0]` (a path) with `argv`; stdout and stderr go to `log_path` when it is
  /// not empty. Throws std::runtime_error when it cannot start.
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path = "");
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// True while it has not exited.
  bool Running();
  /// Sends `sig` (SIGTERM, SIGINT, ...).
  void Signal(int sig);
  /// Waits for the exit: its exit code, 128 + signal when killed, nothing on timeout.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  /// Resident memory [kB] from /proc/PID/status, 0 when unknown.
  long ResidentKb() const;

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

}  // namespace service
