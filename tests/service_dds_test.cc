// The DDS evaluation service over real DDS: `umv serve` in its own process (posix_spawn),
// clients as Fast DDS participants in this process or `umv client` processes. Each test has
// its own DDS domain (from the process id) so that parallel CTest runs do not meet, and the
// service pins participant id 0 (service/README.md, "Transports"). Policy: the shipped policies/minihop/policy.bin;
// a missing file fails the tests.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "rl/recording.h"
#include "service/client.h"
#include "service/process.h"
#include "umv_cli.h"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using service::ServiceClient;
using Clock = std::chrono::steady_clock;

std::string PolicyPath() { return "policies/minihop/policy.bin"; }

// a domain per test: 8 per process, spread by the process id
int NextDomain() {
  static int next = 0;
  return 10 + static_cast<int>(getpid() % 27) * 8 + (next++ % 8);
}

// every line of `umv client`'s output, parsed (a line that is not JSON throws)
std::vector<nlohmann::json> JsonLines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

class ServiceTest : public ::testing::Test {
 protected:
  // starts umv serve with the MiniHop policy; `time_scale` 0: real time
  void Start(double time_scale, const std::vector<std::string>& extra = {}) {
    const char* bin = std::getenv("UMV_BINARY");
    ASSERT_NE(bin, nullptr) << "UMV_BINARY not set: run through ctest";
    ASSERT_TRUE(fs::exists(PolicyPath()))
        << PolicyPath() << " does not exist (run the tests from the repository root)";
    domain_ = NextDomain();
    log_ = (fs::temp_directory_path() /
            ("umv_serve_test_" + std::to_string(getpid()) + "_" + std::to_string(domain_) + ".log"))
               .string();
    std::vector<std::string> argv{bin,          "serve",    "--policy",
                                  PolicyPath(), "--domain", std::to_string(domain_)};
    if (time_scale > 0) {
      argv.push_back("--time-scale");
      argv.push_back(std::to_string(time_scale));
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    serve_ = std::make_unique<service::ChildProcess>(argv, log_);
  }

  std::unique_ptr<ServiceClient> Connect(const std::string& id = "") {
    service::ClientConfig c;
    c.transport.domain = domain_;
    c.client_id = id;
    auto client = std::make_unique<ServiceClient>(c);
    EXPECT_TRUE(client->WaitForService(15s)) << "no service on domain " << domain_ << "\n" << Log();
    return client;
  }

  // `umv client` on `text` (a script file) against this test's service
  umv_test::UmvRun RunScript(const std::string& text) const {
    const fs::path script = fs::temp_directory_path() / ("umv_script_" + std::to_string(getpid()) +
                                                         "_" + std::to_string(domain_) + ".txt");
    std::ofstream(script) << text;
    umv_test::UmvRun r =
        umv_test::RunUmv("client --domain " + std::to_string(domain_) + " " + script.string());
    fs::remove(script);
    return r;
  }

  std::string Log() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }

  // stops the service with `sig`; it must exit 0
  void Stop(int sig) {
    if (!serve_) return;
    ASSERT_TRUE(serve_->Running()) << "the service died:\n" << Log();
    serve_->Signal(sig);
    const auto code = serve_->Wait(10s);
    EXPECT_TRUE(code.has_value()) << "no exit 10 s after signal " << sig;
    EXPECT_EQ(code.value_or(-1), 0) << Log();
    serve_.reset();
  }

  void TearDown() override {
    Stop(SIGTERM);
    if (!HasFailure())
      fs::remove(log_);
    else
      std::cerr << "service log " << log_ << ":\n" << Log();
  }

  int domain_ = 0;
  std::string log_;
  std::unique_ptr<service::ChildProcess> serve_;
};

// statuses for this client's request / drive command
std::optional<linerides::ServiceStatus> StatusFor(ServiceClient& c, const std::string& request_id) {
  return c.WaitStatus([&](const auto& s) { return s.request_id() == request_id; }, 10s);
}
std::optional<linerides::ServiceStatus> DriveStatusFor(ServiceClient& c, std::uint64_t seq) {
  return c.WaitStatus(
      [&](const auto& s) {
        return s.command() == linerides::COMMAND_DRIVE && s.client_id() == c.client_id() &&
               s.command_seq() == seq;
      },
      10s);
}

// the state echoes this client's command `seq`
bool WaitCommandInEffect(ServiceClient& c, std::uint64_t seq) {
  return c.WaitFor(
      [&] {
        const auto s = c.last_state();
        return s && s->command_client_id() == c.client_id() && s->command_seq() >= seq;
      },
      10s);
}

// the first heartbeat published after simulated time `t`: its counters include everything
// the service did up to then
std::optional<linerides::ServiceStatus> HeartbeatAfter(ServiceClient& c, double t) {
  std::optional<linerides::ServiceStatus> h;
  c.WaitFor(
      [&] {
        h = c.last_heartbeat();
        return h && h->sim_time() > t;
      },
      10s);
  if (h && h->sim_time() > t) return h;
  return std::nullopt;
}

std::size_t CountResults(const ServiceClient& c, const std::string& request_id) {
  const auto r = c.results();
  return static_cast<std::size_t>(std::count_if(
      r.begin(), r.end(), [&](const auto& x) { return x.request_id() == request_id; }));
}

TEST_F(ServiceTest, MiniHopThroughUmvClientSucceedsOnce) {
  Start(20.0);
  const umv_test::UmvRun r = RunScript("# drive up to speed, hop, drive on\n"
                                       "drive 1.0 0 for 3\nstunt minihop\nwait result 30\ndrive 1.0 0 for 1\n");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::vector<nlohmann::json> results, accepted;
  for (const nlohmann::json& j : JsonLines(r.out)) {  // every line is JSON
    if (j["type"] == "result") results.push_back(j);
    if (j["type"] == "status" && j["kind"] == "accepted") accepted.push_back(j);
  }
  ASSERT_EQ(accepted.size(), 1u) << r.out;
  ASSERT_EQ(results.size(), 1u) << r.out;
  const nlohmann::json& res = results[0];
  EXPECT_EQ(res["request_id"], accepted[0]["request_id"]);
  EXPECT_EQ(res["stunt"], "MiniHop");
  EXPECT_EQ(res["success"], true) << res.dump();
  EXPECT_EQ(res["failure_reason"], "");
  EXPECT_EQ(res["waypoints_reached"], res["waypoints_total"]);
  EXPECT_GT(res["waypoints_total"].get<int>(), 1);
  EXPECT_GT(res["apex_height"].get<double>(), 0.1);
  EXPECT_GT(res["duration"].get<double>(), 0.1);
  EXPECT_GE(res["trigger_time"].get<double>(), 3.0);  // after the 3 s drive
}

// The robot obeys its driving commands over DDS: `umv client` measures, for each drive line,
// the speed and yaw rate in the states after its first second, and they must follow each
// command within the driving floors (0.25 m/s, 0.3 rad/s): riding, standing, backing up, and
// turning left and right alike.
TEST_F(ServiceTest, DrivingCommandsAreFollowedWithinTheFloors) {
  Start(10.0);
  const umv_test::UmvRun r = RunScript(
      "drive 1.0 0 for 2    # up to speed (not measured)\n"
      "drive 1.0 0 for 5\ndrive 0 0 for 5\ndrive -0.5 0 for 5\n"
      "drive 1.5 0 for 2    # up to speed again (not measured)\n"
      "drive 1.5 1 for 5\ndrive 1.5 -1 for 5\n");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::vector<nlohmann::json> legs;
  for (const nlohmann::json& j : JsonLines(r.out))
    if (j["type"] == "drive" && j["line"] != 1 && j["line"] != 5) legs.push_back(j);  // not the run-ups
  ASSERT_EQ(legs.size(), 5u) << r.out;
  for (const nlohmann::json& leg : legs) {
    SCOPED_TRACE(leg.dump());
    EXPECT_GT(leg["states"].get<int>(), 20);
    EXPECT_LT(leg["speed_error"].get<double>(), 0.25);
    EXPECT_LT(leg["yaw_rate_error"].get<double>(), 0.3);
  }
  // left and right alike: the two turns' yaw rates within 20% of each other
  const double left = legs[3]["yaw_rate_mean"].get<double>(), right = legs[4]["yaw_rate_mean"].get<double>();
  EXPECT_GT(left, 0.0);
  EXPECT_LT(right, 0.0);
  EXPECT_NEAR(left, -right, 0.2 * std::max(left, -right));
}

// The DriftTurn policy observes its heading, MiniHop's does not: one service runs both, and
// the MiniHop policy still hops on the leading 25 numbers of the heading observation.
TEST_F(ServiceTest, PoliciesWithAndWithoutTheHeadingServeSideBySide) {
  const std::string drift = "policies/driftturn/policy.bin";
  ASSERT_TRUE(fs::exists(drift)) << drift << " does not exist";
  Start(20.0, {"--policy", drift});
  const umv_test::UmvRun r = RunScript("drive 1.0 0 for 3\nstunt minihop\nwait result 30\n"
                                       "drive 1.0 0 for 2\nstunt driftturn\nwait result 30\n");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::vector<nlohmann::json> results;
  for (const nlohmann::json& j : JsonLines(r.out))
    if (j["type"] == "result") results.push_back(j);
  ASSERT_EQ(results.size(), 2u) << r.out;
  EXPECT_EQ(results[0]["stunt"], "MiniHop");
  EXPECT_EQ(results[0]["success"], true) << results[0].dump();
  EXPECT_GT(results[0]["apex_height"].get<double>(), 0.1);
  EXPECT_EQ(results[1]["stunt"], "DriftTurn");
  EXPECT_GT(results[1]["waypoints_reached"].get<int>(), 0) << results[1].dump();
}

TEST_F(ServiceTest, RecordsWhatItServed) {
  const std::string rec = (fs::temp_directory_path() /
                           ("umv_serve_rec_" + std::to_string(getpid()) + ".jsonl")).string();
  Start(20.0, {"--record", rec});
  auto c = Connect();
  ASSERT_TRUE(c);
  c->SendDrive(1.0, 0.0, 0.5, 0.5);
  std::this_thread::sleep_for(150ms);  // 3 s simulated at 20x
  const std::string id = c->SendStunt("minihop");
  const auto result = c->WaitResult(id, 30s);
  ASSERT_TRUE(result);
  Stop(SIGINT);
  EXPECT_FALSE(fs::exists(rec + ".part"));
  const rl::Recording r = rl::ReadRecording(rec);
  ASSERT_GE(r.episodes.size(), 1u);
  EXPECT_EQ(r.episodes.back().end_reason, "service stopped");
  // the stunt as the service judged it, at the time it reported
  std::vector<const rl::RecordedStunt*> stunts;
  for (const rl::RecordedEpisode& e : r.episodes)
    for (const rl::RecordedStunt& s : e.stunts) stunts.push_back(&s);
  ASSERT_EQ(stunts.size(), 1u);
  EXPECT_EQ(stunts[0]->name, "MiniHop");
  EXPECT_EQ(stunts[0]->result == "succeeded", result->success());
  if (r.episodes.size() == 1) {  // no reset: episode time is the service's time
    EXPECT_NEAR(stunts[0]->t_trigger, result->trigger_time(), 0.021);
  }
  EXPECT_EQ(static_cast<int>(stunts[0]->reached_t.size()), static_cast<int>(result->waypoints_reached()));
  // frames at the policy rate, one per step the service ran
  std::size_t frames = 0;
  for (const rl::RecordedEpisode& e : r.episodes) frames += e.frames.size();
  EXPECT_GT(frames, 150u);
  fs::remove(rec);
}

TEST_F(ServiceTest, StatesArriveAt50HzInRealTime) {
  Start(0.0);
  auto c = Connect();
  ASSERT_TRUE(c);
  std::mutex m;
  std::vector<std::pair<Clock::time_point, linerides::RobotState>> got;
  const Clock::time_point from = Clock::now() + 200ms;  // past discovery
  c->OnState([&](const linerides::RobotState& s, Clock::time_point t) {
    if (t < from) return;
    std::lock_guard lock(m);
    got.emplace_back(t, s);
  });
  std::this_thread::sleep_until(from + 3s);
  c->OnState(nullptr);
  std::lock_guard lock(m);
  ASSERT_GT(got.size(), 10u);
  const double wall = std::chrono::duration<double>(got.back().first - got.front().first).count();
  const double rate = static_cast<double>(got.size() - 1) / wall;
  EXPECT_NEAR(rate, 50.0, 5.0) << got.size() << " states in " << wall << " s";
  // one state per 0.02 s step, none lost on loopback
  const auto steps = got.back().second.step() - got.front().second.step();
  EXPECT_GE(got.size(), static_cast<std::size_t>(0.98 * static_cast<double>(steps + 1)));
  EXPECT_NEAR(got.back().second.sim_time() - got.front().second.sim_time(),
              0.02 * static_cast<double>(steps), 1e-6);
}

TEST_F(ServiceTest, EveryBadInputGetsAStatusAndTheServiceKeepsServing) {
  Start(5.0);
  auto c = Connect();
  ASSERT_TRUE(c);
  // driving commands: NaN, infinite, out of range -> refused, the one in effect stays
  const std::uint64_t good = c->SendDrive(0.8, 0.0, 0.5, 0.5);
  ASSERT_TRUE(WaitCommandInEffect(*c, good));
  const std::vector<std::pair<std::array<double, 4>, std::string>> bad{
      {{std::nan(""), 0.0, 0.5, 0.5}, "speed is nan"},
      {{1.0, INFINITY, 0.5, 0.5}, "yaw_rate is inf"},
      {{10.0, 0.0, 0.5, 0.5}, "speed 10 m/s is outside [-1, 2]"},
      {{1.0, 0.0, -1.0, 0.5}, "rho_upper -1 rad is outside [0.06, 1]"},
  };
  for (const auto& [v, why] : bad) {
    const std::uint64_t seq = c->SendDrive(v[0], v[1], v[2], v[3]);
    const auto s = DriveStatusFor(*c, seq);
    ASSERT_TRUE(s) << why;
    EXPECT_EQ(s->kind(), linerides::STATUS_REJECTED);
    EXPECT_TRUE(Contains(s->reason(), why)) << s->reason();
  }
  auto state = c->last_state();
  ASSERT_TRUE(state);
  EXPECT_EQ(state->command_seq(), good);
  EXPECT_DOUBLE_EQ(state->command_speed(), 0.8);

  // stunts: unknown name, empty request id
  c->SendStunt("backflip", "bad-1");
  auto s = StatusFor(*c, "bad-1");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->kind(), linerides::STATUS_REJECTED);
  EXPECT_TRUE(Contains(s->reason(), "unknown stunt 'backflip': this service runs minihop"))
      << s->reason();
  c->SendStunt("minihop", "");
  s = c->WaitStatus([](const auto& x) { return Contains(x.reason(), "request_id is empty"); }, 10s);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->kind(), linerides::STATUS_REJECTED);

  // a trigger while a stunt runs (case-insensitive name)
  const std::string first = c->SendStunt("MiniHop");
  const std::string second = c->SendStunt("minihop");
  s = StatusFor(*c, first);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->kind(), linerides::STATUS_ACCEPTED);
  s = StatusFor(*c, second);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->kind(), linerides::STATUS_REJECTED);
  EXPECT_TRUE(Contains(s->reason(), "is still running: wait for its result")) << s->reason();

  // still serving: the accepted stunt's result, once; a new command takes effect
  ASSERT_TRUE(c->WaitResult(first, 20s));
  const std::uint64_t after = c->SendDrive(1.0, 0.2, 0.4, 0.4);
  ASSERT_TRUE(WaitCommandInEffect(*c, after));
  const auto beat = HeartbeatAfter(*c, c->last_state()->sim_time());
  ASSERT_TRUE(beat);
  EXPECT_EQ(CountResults(*c, first), 1u);
  EXPECT_EQ(CountResults(*c, second), 0u);
  const auto h = beat->counters();
  EXPECT_EQ(h.results_published(), 1u);
  EXPECT_EQ(h.drive_rejected(), 4u);
  EXPECT_EQ(h.drive_accepted(), 2u);
  EXPECT_EQ(h.stunts_rejected(), 3u);
  EXPECT_EQ(h.stunts_accepted(), 1u);
}

TEST_F(ServiceTest, BlowUpResetsTheRobotAndSaysSo) {
  // 4 s after the start (connected by then), a push that blows the simulation up
  Start(10.0, {"--push-at", "40.0", "--push-speed", "1e4"});
  auto c = Connect();
  ASSERT_TRUE(c);
  ASSERT_TRUE(c->WaitFor([&] { return c->last_state().has_value(); }, 5s));
  ASSERT_LT(c->last_state()->sim_time(), 40.0) << "connected too late";
  const auto s =
      c->WaitStatus([](const auto& x) { return x.kind() == linerides::STATUS_ROBOT_RESET; }, 20s);
  ASSERT_TRUE(s) << Log();
  EXPECT_TRUE(Contains(s->reason(), "robot reset (reset 1)")) << s->reason();
  EXPECT_TRUE(Contains(s->reason(), "blow-up") || Contains(s->reason(), "fell")) << s->reason();
  EXPECT_EQ(s->counters().resets(), 1u);
  EXPECT_EQ(s->counters().blow_ups() + s->counters().falls(), 1u);
  // states go on from the reset robot
  ASSERT_TRUE(c->WaitFor(
      [&] {
        const auto st = c->last_state();
        return st && st->episode() == 1 && st->sim_time() > s->sim_time() + 0.5 &&
               std::isfinite(st->position()[2]) && std::abs(st->position()[2]) < 2.0;
      },
      10s));
}

TEST_F(ServiceTest, BurstOf1000CommandsAndTenClientsLoseNothing) {
  Start(20.0);
  auto c = Connect("burst");
  ASSERT_TRUE(c);
  // 1000 driving commands in one second, every 100th refused (NaN), twice; memory steady
  auto burst = [&](std::uint64_t& last) {
    const Clock::time_point t0 = Clock::now();
    for (int i = 0; i < 1000; ++i) {
      const double v = i % 100 == 99 ? std::nan("") : 0.5 + 0.001 * (i % 500);
      last = c->SendDrive(v, 0.0, 0.5, 0.5);
      std::this_thread::sleep_until(t0 + std::chrono::microseconds(1000 * (i + 1)));
    }
  };
  std::uint64_t last = 0;
  burst(last);
  // the last valid one (998th) is in effect, the NaN after it was refused
  ASSERT_TRUE(WaitCommandInEffect(*c, last - 1));
  ASSERT_TRUE(DriveStatusFor(*c, last));
  const long rss1 = serve_->ResidentKb();
  burst(last);
  ASSERT_TRUE(WaitCommandInEffect(*c, last - 1));
  const auto refused = DriveStatusFor(*c, last);
  ASSERT_TRUE(refused);
  const long rss2 = serve_->ResidentKb();
  EXPECT_GT(rss1, 0);
  EXPECT_LT(rss2 - rss1, 8 * 1024)
      << "resident memory grew from " << rss1 << " to " << rss2 << " kB";
  const auto beat = HeartbeatAfter(*c, refused->sim_time());  // the last command was taken
  ASSERT_TRUE(beat);
  EXPECT_EQ(beat->counters().drive_accepted(), 1980u);  // none lost
  EXPECT_EQ(beat->counters().drive_rejected(), 20u);
  const auto statuses = c->statuses();
  EXPECT_EQ(std::count_if(statuses.begin(), statuses.end(),
                          [](const auto& s) { return s.kind() == linerides::STATUS_REJECTED; }),
            20);
  const std::uint64_t drive = c->SendDrive(1.0, 0.0, 0.5, 0.5);
  ASSERT_TRUE(WaitCommandInEffect(*c, drive));

  // 10 clients at once, each until one of its stunts is accepted; a watcher sees them all
  auto watcher = Connect("watcher");
  std::vector<std::unique_ptr<ServiceClient>> clients;
  for (int i = 0; i < 10; ++i) clients.push_back(Connect("client" + std::to_string(i)));
  std::vector<std::string> accepted(10);
  std::vector<std::thread> threads;
  for (int i = 0; i < 10; ++i)
    threads.emplace_back([&, i] {
      ServiceClient& me = *clients[static_cast<std::size_t>(i)];
      const Clock::time_point deadline = Clock::now() + 60s;
      while (Clock::now() < deadline) {
        const std::string id = me.SendStunt("minihop");
        const auto s = StatusFor(me, id);
        if (!s) continue;
        if (s->kind() == linerides::STATUS_ACCEPTED) {
          accepted[static_cast<std::size_t>(i)] = id;
          me.WaitResult(id, 30s);
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5 + 3 * i));
      }
    });
  for (auto& t : threads) t.join();
  for (int i = 0; i < 10; ++i) {
    const std::string& id = accepted[static_cast<std::size_t>(i)];
    ASSERT_FALSE(id.empty()) << "client " << i << " never had a stunt accepted";
    EXPECT_EQ(CountResults(*clients[static_cast<std::size_t>(i)], id), 1u) << id;
    ASSERT_TRUE(watcher->WaitResult(id, 10s)) << id;
  }
  double last_end = 0.0;
  for (const auto& r : watcher->results()) last_end = std::max(last_end, r.end_time());
  const auto after_all = HeartbeatAfter(*watcher, last_end);
  ASSERT_TRUE(after_all);
  for (const std::string& id : accepted) EXPECT_EQ(CountResults(*watcher, id), 1u) << id;
  EXPECT_EQ(after_all->counters().stunts_accepted(), 10u);
  EXPECT_EQ(after_all->counters().results_published(), 10u);
  EXPECT_TRUE(serve_->Running());
}

TEST_F(ServiceTest, AClientLeavingMidStuntChangesNothing) {
  Start(2.0);
  auto watcher = Connect("watcher");
  ASSERT_TRUE(watcher);
  const std::uint64_t drive = watcher->SendDrive(1.0, 0.0, 0.5, 0.5);
  ASSERT_TRUE(WaitCommandInEffect(*watcher, drive));
  std::string id;
  {
    auto leaver = Connect("leaver");
    ASSERT_TRUE(leaver);
    id = leaver->SendStunt("minihop");
    const auto s = StatusFor(*leaver, id);
    ASSERT_TRUE(s);
    ASSERT_EQ(s->kind(), linerides::STATUS_ACCEPTED);
  }  // gone mid-stunt (a MiniHop takes about 0.7 s simulated, 0.35 s here)
  const auto r = watcher->WaitResult(id, 20s);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->client_id(), "leaver");
  // a client joining later still gets it (transient-local), and the service drives on
  auto late = Connect("late");
  ASSERT_TRUE(late);
  const auto again = late->WaitResult(id, 5s);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->success(), r->success());
  EXPECT_DOUBLE_EQ(again->end_time(), r->end_time());
  const std::uint64_t d2 = late->SendDrive(0.5, 0.0, 0.5, 0.5);
  EXPECT_TRUE(WaitCommandInEffect(*late, d2));
  EXPECT_EQ(CountResults(*watcher, id), 1u);
}

TEST_F(ServiceTest, SigintStopsCleanlyWithAStatusAndTheRunningStuntsResult) {
  Start(0.2);  // a MiniHop takes several wall seconds: it is still running at the signal
  auto c = Connect();
  ASSERT_TRUE(c);
  const std::string id = c->SendStunt("minihop");
  const auto accepted = StatusFor(*c, id);
  ASSERT_TRUE(accepted);
  ASSERT_EQ(accepted->kind(), linerides::STATUS_ACCEPTED);
  serve_->Signal(SIGINT);
  const auto s =
      c->WaitStatus([](const auto& x) { return x.kind() == linerides::STATUS_STOPPING; }, 10s);
  EXPECT_TRUE(s);
  // the accepted stunt still has its one result
  const auto r = c->WaitResult(id, 5s);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->success());
  EXPECT_EQ(r->failure_reason(), "service_stopped");
  EXPECT_EQ(CountResults(*c, id), 1u);
  const auto code = serve_->Wait(10s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0) << Log();
  EXPECT_TRUE(Contains(Log(), "stopped by SIGINT")) << Log();
  serve_.reset();
}

}  // namespace
