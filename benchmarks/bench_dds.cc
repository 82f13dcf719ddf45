// bench_dds: command-to-state latency and state throughput of `umv serve` over DDS on this
// machine. Starts the service (a separate process, UDPv4 on loopback), connects a client and
//   1. real time (50 Hz): sends driving commands at random moments and times each until the
//      first state that has it in effect (this includes waiting for the next 20 ms step);
//   2. --fast (no pacing): the same latency, dominated by DDS and one policy step, and the
//      states per second the client receives against those the service published;
// each with DDS-Security off and on (a folder made by umv security init, authentication,
// access control and AES-GCM encryption of everything), in the same run.
// Usage: bench_dds [--policy FILE] [--umv PATH] [--domain N] [--seconds S]
#include <fmt/core.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "service/client.h"
#include "service/process.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct Figures {
  std::size_t samples = 0;
  double median_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
  double states_per_s = 0.0;     // received by the client
  double published_per_s = 0.0;  // steps of the service over the same wall time
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

Figures Measure(const std::string& umv, const std::string& policy, int domain, bool fast,
                double seconds, const std::string& security) {
  std::vector<std::string> argv{
      umv, "serve", "--policy", policy, "--domain", std::to_string(domain), "--quiet"};
  if (fast) argv.push_back("--fast");
  if (!security.empty()) argv.insert(argv.end(), {"--security", security});
  service::ChildProcess serve(argv, "/tmp/bench_dds_serve.log");
  service::ClientConfig config;
  config.transport.domain = domain;
  config.state_depth = 256;
  if (!security.empty()) config.transport.security = {security, "bench"};
  service::ServiceClient client(config);
  if (!client.WaitForService(40s))
    throw std::runtime_error("no service (see /tmp/bench_dds_serve.log)");
  std::this_thread::sleep_for(500ms);  // past discovery

  std::mutex m;
  std::map<std::uint64_t, Clock::time_point> sent;
  std::vector<double> latencies_ms;
  std::uint64_t received = 0, first_step = 0, last_step = 0;
  client.OnState([&](const linerides::RobotState& s, Clock::time_point t) {
    std::lock_guard lock(m);
    if (received++ == 0) first_step = s.step();
    last_step = s.step();
    if (s.command_client_id() != client.client_id()) return;
    const auto it = sent.find(s.command_seq());
    if (it == sent.end()) return;
    latencies_ms.push_back(std::chrono::duration<double, std::milli>(t - it->second).count());
    sent.erase(sent.begin(), std::next(it));
  });
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pause_us(fast ? 500 : 20000, fast ? 2000 : 45000);
  const Clock::time_point t0 = Clock::now();
  std::uint64_t received0 = 0;
  {
    std::lock_guard lock(m);
    received0 = received;
    first_step = last_step;
  }
  for (int i = 0; Clock::now() - t0 < std::chrono::duration<double>(seconds); ++i) {
    const double v = i % 2 == 0 ? 0.8 : 1.0;
    {
      std::lock_guard lock(m);
      sent[client.SendDrive(v, 0.0, 0.5, 0.5)] = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::microseconds(pause_us(rng)));
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  client.OnState(nullptr);
  serve.Signal(SIGTERM);
  serve.Wait(10s);
  std::lock_guard lock(m);
  Figures f;
  f.samples = latencies_ms.size();
  f.median_ms = Quantile(latencies_ms, 0.5);
  f.p99_ms = Quantile(latencies_ms, 0.99);
  f.max_ms = Quantile(latencies_ms, 1.0);
  f.states_per_s = static_cast<double>(received - received0) / wall;
  f.published_per_s = static_cast<double>(last_step - first_step) / wall;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string umv = UMV_BINARY_PATH;
  std::string policy = UMV_SOURCE_DIR "/policies/minihop/policy.bin";
  int domain = 200;
  double seconds = 5.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--umv")
      umv = argv[i + 1];
    else if (a == "--policy")
      policy = argv[i + 1];
    else if (a == "--domain")
      domain = std::atoi(argv[i + 1]);
    else if (a == "--seconds")
      seconds = std::atof(argv[i + 1]);
    else {
      fmt::print(stderr,
                 "usage: bench_dds [--policy FILE] [--umv PATH] [--domain N] [--seconds S]\n");
      return 2;
    }
  }
  if (!std::filesystem::exists(policy)) {
    fmt::print(stderr, "error: {}: no such policy file (give --policy FILE)\n",
               policy);
    return 2;
  }
  // the service reads stunts/ relative to the repository root
  std::filesystem::current_path(UMV_SOURCE_DIR);
  try {
    fmt::print("bench_dds: umv serve over UDPv4 on 127.0.0.1, {} s per mode, policy {}\n", seconds,
               policy);
    const std::string pki = "/tmp/bench_dds_pki";
    if (std::system((umv + " security init " + pki + " --clients bench --force > /dev/null").c_str()) != 0)
      throw std::runtime_error("umv security init " + pki + " failed");
    fmt::print("{:<22} {:<9} {:>8} {:>12} {:>10} {:>10} {:>14} {:>16}\n", "mode", "security", "samples",
               "median [ms]", "p99 [ms]", "max [ms]", "states/s recv", "states/s publ");
    int d = domain;
    for (const bool fast : {false, true})
      for (const bool secure : {false, true}) {
        const Figures f = Measure(umv, policy, d++, fast, seconds, secure ? pki : "");
        fmt::print("{:<22} {:<9} {:>8} {:>12.3f} {:>10.3f} {:>10.3f} {:>14.0f} {:>16.0f}\n",
                   fast ? "fast (no pacing)" : "real time (50 Hz)", secure ? "on" : "off", f.samples,
                   f.median_ms, f.p99_ms, f.max_ms, f.states_per_s, f.published_per_s);
      }
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 0;
}
