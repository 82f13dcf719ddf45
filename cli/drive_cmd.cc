// umv drive: a terminal joystick for umv serve. Keys change speed, turning and boing height,
// digits trigger stunts; a live status line shows the state and the last result. A gamepad
// on /dev/input/js* (Linux joystick API) drives too when present.
#include <fcntl.h>
#include <fmt/core.h>
#include <linux/joystick.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "security_options.h"
#include "common/fields.h"
#include "service/client.h"

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kSpeedStep = 0.1;  // per key press [m/s]
constexpr double kYawStep = 0.1;    // [rad/s]
constexpr double kRhoStep = 0.05;   // [rad]
constexpr double kDeadZone = 0.1;   // of a gamepad axis [-]

struct DriveOptions {
  service::ClientConfig client;
  std::string joystick = "auto";  // a /dev/input/js* path, "auto" or "none"
};

// raw keys without echo for as long as it lives
class RawTerminal {
 public:
  RawTerminal() {
    tcgetattr(STDIN_FILENO, &saved_);
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO | ISIG));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    tcsetattr(STDIN_FILENO, TCSANOW, &raw);
  }
  ~RawTerminal() { tcsetattr(STDIN_FILENO, TCSANOW, &saved_); }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

 private:
  termios saved_{};
};

// a gamepad through the Linux joystick API, read without blocking
class Gamepad {
 public:
  explicit Gamepad(const std::string& path) : fd_(open(path.c_str(), O_RDONLY | O_NONBLOCK)) {}
  ~Gamepad() {
    if (fd_ >= 0) close(fd_);
  }
  Gamepad(const Gamepad&) = delete;
  Gamepad& operator=(const Gamepad&) = delete;
  bool ok() const { return fd_ >= 0; }
  // axes in [-1, 1]; buttons pressed since the last call
  bool Poll(std::array<double, 8>& axes, std::vector<int>& pressed) {
    bool moved = false;
    js_event e{};
    while (fd_ >= 0 && read(fd_, &e, sizeof(e)) == static_cast<ssize_t>(sizeof(e))) {
      const auto type = e.type & ~JS_EVENT_INIT;
      if (type == JS_EVENT_AXIS && e.number < axes.size()) {
        const double v = e.value / 32767.0;
        axes[e.number] = std::abs(v) < kDeadZone ? 0.0 : v;
        moved = true;
      } else if (type == JS_EVENT_BUTTON && e.value == 1 && !(e.type & JS_EVENT_INIT)) {
        pressed.push_back(e.number);
      }
    }
    return moved;
  }

 private:
  int fd_;
};

std::optional<std::string> FindGamepad(const std::string& option) {
  if (option == "none") return std::nullopt;
  if (option != "auto") return option;
  for (int i = 0; i < 4; ++i) {
    const std::string p = "/dev/input/js" + std::to_string(i);
    if (std::filesystem::exists(p)) return p;
  }
  return std::nullopt;
}

// the terminal's width in columns (80 when it does not say)
std::size_t TerminalColumns() {
  winsize w{};
  if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 1) return w.ws_col;
  return 80;
}

// what the driver has asked for, and what to show
struct DriveState {
  double speed = 0.0, yaw = 0.0, rho = 0.0;
  std::string last_result = "no result yet", last_note;
  bool quit = false, changed = true;
};

void SendStunt(service::ServiceClient& client, const std::string& name, DriveState& d) {
  client.SendStunt(name);
  d.last_note = "sent " + name;
}

// the keys waiting on standard input (arrows come as ESC [ A..D), within 50 ms
void ReadKeys(service::ServiceClient& client, const std::vector<std::string>& stunts,
              DriveState& d) {
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (poll(&p, 1, 50) <= 0) return;
  char buf[64];
  const ssize_t n = read(STDIN_FILENO, buf, sizeof(buf));
  for (ssize_t i = 0; i < n; ++i) {
    char k = buf[i];
    if (k == 27 && i + 2 < n && buf[i + 1] == '[') {
      k = "wsda"[std::clamp(buf[i + 2] - 'A', 0, 3)];
      i += 2;
    }
    d.changed = d.changed || (k != 0 && std::strchr("wsadrf ", k) != nullptr);
    switch (k) {
      case 'w':
        d.speed += kSpeedStep;
        break;
      case 's':
        d.speed -= kSpeedStep;
        break;
      case 'a':
        d.yaw += kYawStep;
        break;
      case 'd':
        d.yaw -= kYawStep;
        break;
      case 'r':
        d.rho += kRhoStep;
        break;
      case 'f':
        d.rho -= kRhoStep;
        break;
      case ' ':
        d.speed = d.yaw = 0.0;
        break;
      case 'q':
      case 3:
      case 4:
        d.quit = true;
        break;
      default:
        if (k >= '1' && k <= '9' && static_cast<std::size_t>(k - '1') < stunts.size())
          SendStunt(client, stunts[static_cast<std::size_t>(k - '1')], d);
    }
  }
}

// the gamepad's sticks set the command, its buttons trigger stunts
void ReadGamepad(Gamepad& pad, std::array<double, 8>& axes, const linerides::CommandLimits& lim,
                 service::ServiceClient& client, const std::vector<std::string>& stunts,
                 DriveState& d) {
  std::vector<int> pressed;
  if (pad.Poll(axes, pressed)) {
    d.speed = axes[1] < 0 ? -axes[1] * lim.speed_max() : axes[1] * lim.speed_min();
    d.yaw = -axes[0] * lim.yaw_rate_max();
    d.rho = lim.rho_min() + 0.5 * (1.0 - axes[4]) * (lim.rho_max() - lim.rho_min());
    d.changed = true;
  }
  for (int b : pressed)
    if (static_cast<std::size_t>(b) < stunts.size())
      SendStunt(client, stunts[static_cast<std::size_t>(b)], d);
}

// the results and notices that came back
void TakeEvents(service::ServiceClient& client, DriveState& d) {
  for (const service::ServiceEvent& e : client.TakeEvents()) {
    if (e.kind == service::ServiceEvent::Kind::kResult) {
      const auto& r = e.result;
      d.last_result = r.success() ? fmt::format("{} success: apex {:.2f} m, {:.2f} m long",
                                                r.stunt(), r.apex_height(), r.airborne_length())
                                  : fmt::format("{} failed: {}", r.stunt(), r.failure_reason());
    } else if (e.status.kind() == linerides::STATUS_REJECTED ||
               e.status.kind() == linerides::STATUS_ROBOT_RESET) {
      d.last_note = e.status.reason();
    } else if (e.status.kind() == linerides::STATUS_STOPPING) {
      d.last_note = "the service stopped";
    }
  }
}

// one line redrawn in place, as wide as the terminal allows: the parts in this order, each
// whole or not at all (a longer line would wrap and scroll at every redraw)
std::string StatusLine(const DriveState& d, const std::optional<linerides::RobotState>& s,
                       std::size_t width) {
  const std::string mode = !s ? "no state"
                           : s->mode() == linerides::MODE_STUNT
                               ? fmt::format("{} wp {}/{}", s->active_stunt(),
                                             s->waypoint_index(), s->waypoint_total())
                               : "driving";
  const std::vector<std::string> parts = {
      fmt::format("t {:.1f}", s ? s->sim_time() : 0.0),
      fmt::format("cmd v {:+.1f} w {:+.1f} rho {:.2f}", d.speed, d.yaw, d.rho),
      fmt::format("v {:+.2f} w {:+.2f} z {:.2f}", s ? service::ForwardSpeed(*s) : 0.0,
                  s ? s->angular_velocity()[2] : 0.0, s ? s->position()[2] : 0.0),
      d.last_result, mode, d.last_note};
  std::string line = parts.front().substr(0, width);  // the time, cut only in a tiny terminal
  for (std::size_t k = 1; k < parts.size(); ++k) {
    if (parts[k].empty()) continue;
    if (line.size() + 3 + parts[k].size() > width) break;
    line += " | " + parts[k];
  }
  return line;
}

// waits for umv serve's first heartbeat; throws when none comes
linerides::ServiceStatus Connect(service::ServiceClient& client, int domain) {
  fmt::print("umv drive: waiting for umv serve on DDS domain {} ...\n", domain);
  std::fflush(stdout);
  if (!client.WaitForService(std::chrono::seconds(10)) ||
      !client.WaitFor([&] { return client.last_heartbeat().has_value(); }, std::chrono::seconds(3)))
    throw std::runtime_error(fmt::format(
        "no umv serve answered on DDS domain {} within 10 s: start it or give the same --domain",
        domain));
  return *client.last_heartbeat();
}

void RunDrive(const DriveOptions& o) {
  if (!isatty(STDIN_FILENO))
    throw common::ConfigError(
        "umv drive: standard input is not a terminal; use umv client for scripted commands");
  service::ServiceClient client(o.client);
  const linerides::ServiceStatus hello = Connect(client, o.client.transport.domain);
  const linerides::CommandLimits& lim = hello.limits();
  const std::vector<std::string> stunts = hello.stunts();

  std::unique_ptr<Gamepad> pad;
  if (const auto path = FindGamepad(o.joystick)) {
    pad = std::make_unique<Gamepad>(*path);
    fmt::print("gamepad: {}{}\n", *path, pad->ok() ? "" : " (cannot open it; keys only)");
  }
  fmt::print("keys: w/s or up/down speed, a/d or left/right turn, r/f boing up/down, space stop,");
  for (std::size_t i = 0; i < stunts.size() && i < 9; ++i) fmt::print(" {} {}", i + 1, stunts[i]);
  fmt::print(", q quit\n");
  if (pad && pad->ok())
    fmt::print("gamepad: left stick speed and turn, right stick boing, buttons 1..{} stunts\n",
               std::min<std::size_t>(stunts.size(), 9));

  RawTerminal raw;
  DriveState d;
  d.rho = 0.5 * (lim.rho_min() + lim.rho_max());
  std::array<double, 8> axes{};
  while (!d.quit) {
    ReadKeys(client, stunts, d);
    if (pad && pad->ok()) ReadGamepad(*pad, axes, lim, client, stunts, d);
    d.speed = std::clamp(d.speed, lim.speed_min(), lim.speed_max());
    d.yaw = std::clamp(d.yaw, lim.yaw_rate_min(), lim.yaw_rate_max());
    d.rho = std::clamp(d.rho, lim.rho_min(), lim.rho_max());
    if (d.changed) client.SendDrive(d.speed, d.yaw, d.rho, d.rho);
    d.changed = false;
    TakeEvents(client, d);
    fmt::print("\r\033[K{}", StatusLine(d, client.last_state(), TerminalColumns() - 1));
    std::fflush(stdout);
  }
  client.SendDrive(0.0, 0.0, d.rho, d.rho);  // leave the robot standing
  fmt::print("\n");
}

}  // namespace

void AddDriveCommand(CLI::App& app) {
  auto o = std::make_shared<DriveOptions>();
  auto* cmd = app.add_subcommand("drive", "Drive umv serve from the terminal (or a gamepad)");
  cmd->add_option("--domain", o->client.transport.domain, "DDS domain id of the service")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  AddSecurityOptions(cmd, o->client.transport.security, false);
  cmd->add_flag("--network", o->client.transport.network, "use every network interface");
  cmd->add_option("--profile", o->client.transport.profile_xml, "Fast DDS XML profiles file")
      ->check(CLI::ExistingFile);
  cmd->add_option("--joystick", o->joystick,
                  "gamepad device (/dev/input/jsN), 'auto' (the first present) or 'none'")
      ->capture_default_str();
  cmd->callback([o] { RunDrive(*o); });
}
