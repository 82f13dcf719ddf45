#include "service/script.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <istream>
#include <ostream>
#include <sstream>
#include <vector>

#include "service/json.h"

namespace service {
namespace {

using Clock = ServiceClient::Clock;

const char* const kUsage =
    "expected 'drive V W [RHO1 RHO2] for SECONDS', 'stunt NAME' or 'wait result [TIMEOUT]'";

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double Number(const std::string& token, const char* what, const std::string& where) {
  const char* begin = token.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0')
    throw ScriptError(fmt::format("{}: {}: expected a number, got \"{}\"", where, what, token));
  return v;
}

// runs one script against the client, keeping the order of what it prints
class Runner {
 public:
  Runner(ServiceClient& client, const ScriptOptions& options, std::ostream& out, std::ostream& err)
      : client_(client), options_(options), out_(out), err_(err) {}

  int Run(const ScriptCommand& c, const std::string& where) {
    switch (c.kind) {
      case ScriptCommand::Kind::kDrive:
        return Drive(c, where);
      case ScriptCommand::Kind::kStunt:
        return Stunt(c, where);
      case ScriptCommand::Kind::kWaitResult:
        return WaitResult(c, where);
    }
    return kScriptFailed;
  }

  // prints what arrived since the last call
  void Flush() {
    // results and statuses come on separate topics: print them in simulated-time order
    std::vector<ServiceEvent> events = client_.TakeEvents();
    auto time_of = [](const ServiceEvent& e) {
      return e.kind == ServiceEvent::Kind::kResult ? e.result.end_time() : e.status.sim_time();
    };
    std::stable_sort(
        events.begin(), events.end(),
        [&](const ServiceEvent& a, const ServiceEvent& b) { return time_of(a) < time_of(b); });
    for (const ServiceEvent& e : events) {
      if (e.kind == ServiceEvent::Kind::kResult) {
        if (options_.all || e.result.client_id() == client_.client_id())
          out_ << ToJson(e.result).dump() << "\n";
        continue;
      }
      const linerides::ServiceStatus& s = e.status;
      const bool mine = s.client_id() == client_.client_id();
      const bool global =
          s.kind() == linerides::STATUS_ROBOT_RESET || s.kind() == linerides::STATUS_STOPPING;
      const bool heartbeat = s.kind() == linerides::STATUS_HEARTBEAT;
      if (heartbeat ? options_.heartbeats : (options_.all || mine || global))
        out_ << ToJson(s).dump() << "\n";
    }
    out_.flush();
  }

  bool Wait(const std::function<bool()>& done, double seconds) {
    const Clock::time_point deadline = Clock::now() + Seconds(seconds);
    for (;;) {
      const bool ok = client_.WaitFor(done, std::min(Seconds(0.05), deadline - Clock::now()));
      Flush();
      if (ok) return true;
      if (Clock::now() >= deadline) return false;
    }
  }

 private:
  int Drive(const ScriptCommand& c, const std::string& where) {
    if (c.rho) rho_ = *c.rho;
    const std::uint64_t seq = client_.SendDrive(c.speed, c.yaw_rate, rho_[0], rho_[1]);
    // in effect (a state echoes it) or refused (a status says so)
    std::optional<double> t0;
    bool refused = false;
    const bool answered = Wait(
        [&] {
          const auto s = client_.last_state();
          if (s && s->command_client_id() == client_.client_id() && s->command_seq() >= seq) {
            t0 = s->sim_time();
            return true;
          }
          for (const auto& st : client_.statuses())
            if (st.kind() == linerides::STATUS_REJECTED &&
                st.command() == linerides::COMMAND_DRIVE && st.client_id() == client_.client_id() &&
                st.command_seq() == seq)
              refused = true;
          return refused;
        },
        options_.answer_timeout_s);
    if (!answered) {
      err_ << where << ": drive: no answer from the service within " << options_.answer_timeout_s
           << " s\n";
      return kScriptFailed;
    }
    if (refused) return kScriptOk;  // the status line says why
    // hold it for SECONDS of simulated time (wall time depends on the service's pacing),
    // measuring what the states say after the first second (or half the leg, if shorter)
    const double until = *t0 + c.seconds;
    const double settle = std::min(kDriveSettleS, 0.5 * c.seconds);
    LegTracking leg;
    std::uint64_t last_step = 0;
    if (!Wait(
            [&] {
              const auto s = client_.last_state();
              if (s && s->step() != last_step && s->sim_time() > *t0 + settle &&
                  s->sim_time() <= until + 1e-9) {
                last_step = s->step();
                leg.Add(ForwardSpeed(*s) - c.speed, s->angular_velocity()[2] - c.yaw_rate);
              }
              return s && s->sim_time() >= until - 1e-9;
            },
            2.0 * c.seconds + options_.answer_timeout_s)) {
      err_ << where << ": drive: the service's simulated time did not advance by " << c.seconds
           << " s in time\n";
      return kScriptFailed;
    }
    out_ << leg.ToJson(c, settle).dump() << "\n";
    out_.flush();
    return kScriptOk;
  }

  // how a drive line's command was followed, from the states sampled during it
  struct LegTracking {
    int states = 0;
    double speed = 0.0, yaw_rate = 0.0, abs_speed = 0.0, abs_yaw_rate = 0.0;  // error sums
    void Add(double dv, double dw) {
      ++states;
      speed += dv;
      yaw_rate += dw;
      abs_speed += std::abs(dv);
      abs_yaw_rate += std::abs(dw);
    }
    nlohmann::json ToJson(const ScriptCommand& c, double settle) const {
      const double n = std::max(states, 1);
      return {{"type", "drive"},           {"line", c.line},
              {"speed_cmd", c.speed},       {"yaw_rate_cmd", c.yaw_rate},
              {"seconds", c.seconds},       {"settle_s", settle},
              {"states", states},           {"speed_mean", c.speed + speed / n},
              {"yaw_rate_mean", c.yaw_rate + yaw_rate / n},
              {"speed_error", abs_speed / n}, {"yaw_rate_error", abs_yaw_rate / n}};
    }
  };

  int Stunt(const ScriptCommand& c, const std::string& where) {
    const std::string id = client_.SendStunt(c.stunt);
    std::optional<linerides::ServiceStatus> answer;
    const bool answered = Wait(
        [&] {
          for (const auto& st : client_.statuses())
            if (st.request_id() == id && (st.kind() == linerides::STATUS_ACCEPTED ||
                                          st.kind() == linerides::STATUS_REJECTED))
              answer = st;
          return answer.has_value();
        },
        options_.answer_timeout_s);
    if (!answered) {
      err_ << where << ": stunt " << c.stunt << ": no answer from the service within "
           << options_.answer_timeout_s << " s\n";
      return kScriptFailed;
    }
    if (answer->kind() == linerides::STATUS_ACCEPTED) pending_.push_back(id);
    return kScriptOk;
  }

  int WaitResult(const ScriptCommand& c, const std::string& where) {
    if (pending_.empty()) {
      err_ << where << ": wait result: no accepted stunt to wait for (was the stunt refused?)\n";
      return kScriptFailed;
    }
    const std::string id = pending_.front();
    pending_.pop_front();
    if (!Wait([&] { return client_.WaitResult(id, Clock::duration::zero()).has_value(); },
              c.timeout_s)) {
      err_ << where << ": wait result: no result for request " << id << " within " << c.timeout_s
           << " s\n";
      return kScriptFailed;
    }
    return kScriptOk;
  }

  ServiceClient& client_;
  const ScriptOptions& options_;
  std::ostream& out_;
  std::ostream& err_;
  std::array<double, 2> rho_{0.5, 0.5};
  std::deque<std::string> pending_;  // accepted stunts whose result was not waited for
};

}  // namespace

std::optional<ScriptCommand> ParseScriptLine(const std::string& text, int line,
                                             const std::string& origin) {
  const std::string where = fmt::format("{}:{}", origin, line);
  std::istringstream in(text.substr(0, text.find('#')));
  std::vector<std::string> t;
  for (std::string w; in >> w;) t.push_back(w);
  if (t.empty()) return std::nullopt;
  ScriptCommand c;
  c.line = line;
  if (t[0] == "drive") {
    // drive V W [RHO1 RHO2] for SECONDS
    if (!(t.size() == 5 || t.size() == 7) || t[t.size() - 2] != "for")
      throw ScriptError(
          fmt::format("{}: expected 'drive V W [RHO1 RHO2] for SECONDS', got \"{}\"", where, text));
    c.kind = ScriptCommand::Kind::kDrive;
    c.speed = Number(t[1], "drive V (speed, m/s)", where);
    c.yaw_rate = Number(t[2], "drive W (yaw rate, rad/s)", where);
    if (t.size() == 7)
      c.rho = std::array<double, 2>{Number(t[3], "drive RHO1 (upper-body, rad)", where),
                                    Number(t[4], "drive RHO2 (lower-body, rad)", where)};
    c.seconds = Number(t.back(), "drive ... for SECONDS", where);
    if (!std::isfinite(c.seconds) || c.seconds < 0.0 || c.seconds > 3600.0)
      throw ScriptError(
          fmt::format("{}: drive ... for SECONDS: expected 0 to 3600 s, got {}", where, t.back()));
    return c;
  }
  if (t[0] == "stunt") {
    if (t.size() != 2)
      throw ScriptError(
          fmt::format("{}: expected 'stunt NAME' (e.g. stunt minihop), got \"{}\"", where, text));
    c.kind = ScriptCommand::Kind::kStunt;
    c.stunt = t[1];
    return c;
  }
  if (t[0] == "wait") {
    if (t.size() < 2 || t.size() > 3 || t[1] != "result")
      throw ScriptError(
          fmt::format("{}: expected 'wait result [TIMEOUT]', got \"{}\"", where, text));
    c.kind = ScriptCommand::Kind::kWaitResult;
    if (t.size() == 3) {
      c.timeout_s = Number(t[2], "wait result TIMEOUT (s)", where);
      if (!std::isfinite(c.timeout_s) || c.timeout_s <= 0.0)
        throw ScriptError(
            fmt::format("{}: wait result TIMEOUT: expected a positive number of "
                        "seconds, got {}",
                        where, t[2]));
    }
    return c;
  }
  throw ScriptError(fmt::format("{}: unknown command \"{}\": {}", where, t[0], kUsage));
}

std::vector<ScriptCommand> ParseScript(std::istream& in, const std::string& origin) {
  std::vector<ScriptCommand> commands;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line)
    if (auto c = ParseScriptLine(text, line, origin)) commands.push_back(*c);
  return commands;
}

int RunCommands(ServiceClient& client, const std::vector<ScriptCommand>& commands,
                const std::string& origin, const ScriptOptions& options, std::ostream& out,
                std::ostream& err) {
  Runner runner(client, options, out, err);
  int code = kScriptOk;
  for (const ScriptCommand& c : commands) {
    const int r = runner.Run(c, fmt::format("{}:{}", origin, c.line));
    if (r != kScriptOk && code == kScriptOk) code = r;
  }
  runner.Flush();
  return code;
}

int RunScript(ServiceClient& client, std::istream& in, const std::string& origin,
              const ScriptOptions& options, std::ostream& out, std::ostream& err) {
  Runner runner(client, options, out, err);
  int code = kScriptOk;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    try {
      if (auto c = ParseScriptLine(text, line, origin)) {
        const int r = runner.Run(*c, fmt::format("{}:{}", origin, line));
        if (r != kScriptOk && code == kScriptOk) code = r;
      }
    } catch (const ScriptError& e) {
      err << "error: " << e.what() << " (line skipped)\n";
      code = kScriptBadInput;
    }
  }
  runner.Flush();
  return code;
}

}  // namespace service
