// `umv serve`: the Deployment behind DDS. One thread runs the loop: take the commands that
// arrived, answer each with a status when refused (stunts: accepted too), step the policy,
// publish the state, the result of a stunt that ended and a status after a reset; a
// heartbeat status once a second. Paced at real time (or a multiple of it), or as fast as
// the CPU allows.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "service/dds.h"
#include "service/deployment.h"

namespace service {

/// How the service runs.
struct ServerConfig {
  TransportOptions transport;      ///< domain, transport; participant_id 0 by default (below)
  double time_scale = 1.0;         ///< simulated seconds per wall second (1: real time)
  bool fast = false;               ///< no pacing: as fast as the CPU allows (tests, batch use)
  double heartbeat_s = 1.0;        ///< wall time between heartbeat statuses [s]
};

/// The DDS side of the service: a participant, readers of the two command topics, writers
/// of state, results and status. Not copyable; Run() on one thread.
class Server {
 public:
  /// Creates the participant and endpoints; throws std::runtime_error when DDS cannot.
  Server(Deployment& deployment, const ServerConfig& config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Runs until `stop` becomes true, then publishes a STOPPING status. `log` gets one line
  /// per notable event (reset, refused command, result); may be empty.
  void Run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Blocks SIGINT and SIGTERM in the calling thread (call before any other thread starts,
/// so that DDS's threads inherit the mask) and sets `stop` from a watcher thread when one
/// arrives. Restores the mask when destroyed.
class StopOnSignals {
 public:
  explicit StopOnSignals(std::atomic<bool>& stop);
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  /// The signal that arrived, or 0.
  int signal() const { return signal_.load(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<int> signal_{0};
};

}  // namespace service
