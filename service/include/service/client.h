// A client of `umv serve` over DDS: writers of driving and stunt commands, readers of state,
// results and status. Used by `umv client`, `umv drive`, the tests and the benchmark.
// Thread-safe: DDS threads store what arrives; callers wait on it.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "linerides.h"
#include "service/dds.h"

namespace service {

struct ClientConfig {
  TransportOptions transport;  ///< must reach the service's (same domain and transport)
  std::string client_id;       ///< sent in every command; empty: "<host>-<pid>-<random>"
  int state_depth = 64;        ///< state reader history (best effort, keep last)
};

/// Something from the service other than a state, in arrival order.
struct ServiceEvent {
  enum class Kind { kStatus, kResult };
  Kind kind = Kind::kStatus;
  linerides::ServiceStatus status;  ///< kStatus
  linerides::StuntResult result;    ///< kResult
};

/// The base's velocity along its heading in a published state, signed (backing up < 0) [m/s].
double ForwardSpeed(const linerides::RobotState& state);

class ServiceClient {
 public:
  using Clock = std::chrono::steady_clock;
  using StateCallback = std::function<void(const linerides::RobotState&, Clock::time_point)>;

  /// Creates the participant and endpoints; throws std::runtime_error when DDS cannot.
  explicit ServiceClient(const ClientConfig& config);
  ~ServiceClient();
  ServiceClient(const ServiceClient&) = delete;
  ServiceClient& operator=(const ServiceClient&) = delete;

  const std::string& client_id() const;
  /// Waits until both command writers matched the service's readers, the result and status
  /// readers its writers, and a state or status of the service arrived (discovery complete
  /// both ways). False on timeout.
  bool WaitForService(Clock::duration timeout);
  /// False for an observer: with DDS-Security, access control refused its command writers;
  /// SendDrive and SendStunt then throw std::runtime_error.
  bool may_command() const;

  /// Sends a driving command with the next sequence number, which it returns.
  std::uint64_t SendDrive(double speed, double yaw_rate, double rho_upper, double rho_lower);
  /// Sends a stunt command with a fresh request id ("<client_id>-<n>"), which it returns.
  std::string SendStunt(const std::string& stunt);
  /// Sends a stunt command with the given request id (tests send bad ones).
  void SendStunt(const std::string& stunt, const std::string& request_id);

  /// Calls `callback` on a DDS thread for every state (with its arrival time). Set it
  /// before the states of interest arrive; keep it short. Returns once a call of the previous
  /// callback in progress has finished (OnState(nullptr): none runs afterwards).
  void OnState(StateCallback callback);
  /// Waits until `done()` holds, re-checking whenever something arrives. False on timeout.
  bool WaitFor(const std::function<bool()>& done, Clock::duration timeout);
  /// The result with this request id, waiting up to `timeout`.
  std::optional<linerides::StuntResult> WaitResult(const std::string& request_id,
                                                   Clock::duration timeout);
  /// The first status (not a heartbeat) for which `match` holds, waiting up to `timeout`.
  std::optional<linerides::ServiceStatus> WaitStatus(
      const std::function<bool(const linerides::ServiceStatus&)>& match, Clock::duration timeout);

  /// Statuses and results not yet taken, heartbeats included, oldest first (at most 10000
  /// are kept).
  std::vector<ServiceEvent> TakeEvents();
  /// Every result received (late joiners get the service's last 1000), oldest first.
  std::vector<linerides::StuntResult> results() const;
  /// Every status received except heartbeats, oldest first (the last 10000).
  std::vector<linerides::ServiceStatus> statuses() const;
  std::optional<linerides::ServiceStatus> last_heartbeat() const;
  std::optional<linerides::RobotState> last_state() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace service
