#include "service/server.h"

#include <fmt/core.h>
#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <stdexcept>
#include <thread>

namespace service {

namespace {
using Clock = std::chrono::steady_clock;

template <class Entity>
Entity* Check(Entity* e, const std::string& what) {
  if (e == nullptr) throw std::runtime_error("Fast DDS could not create the " + what);
  return e;
}
}  // namespace

struct Server::Impl {
  Impl(Deployment& d, const ServerConfig& c)
      : deployment(d), config(c), participant(c.transport, "umv serve") {
    participant.RegisterTypes();
    publisher = Check(participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "publisher");
    subscriber = Check(participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "subscriber");
    drive_reader =
        Check(subscriber->create_datareader(participant.GetTopic(kDriveTopic, kDriveType),
                                            CommandReaderQos(kDriveDepth)),
              std::string(kDriveTopic) + " reader");
    stunt_reader =
        Check(subscriber->create_datareader(participant.GetTopic(kStuntTopic, kStuntType),
                                            CommandReaderQos(kStuntDepth)),
              std::string(kStuntTopic) + " reader");
    state_writer = Check(publisher->create_datawriter(participant.GetTopic(kStateTopic, kStateType),
                                                      StateWriterQos()),
                         std::string(kStateTopic) + " writer");
    result_writer = Check(publisher->create_datawriter(
                              participant.GetTopic(kResultTopic, kResultType), ResultWriterQos()),
                          std::string(kResultTopic) + " writer");
    status_writer = Check(publisher->create_datawriter(
                              participant.GetTopic(kStatusTopic, kStatusType), StatusWriterQos()),
                          std::string(kStatusTopic) + " writer");
  }

  void PublishStatus(linerides::StatusKind kind, linerides::CommandKind command,
                     const std::string& client_id, const std::string& request_id,
                     std::uint64_t command_seq, const std::string& reason) {
    linerides::ServiceStatus s;
    s.status_seq(status_seq++);
    s.sim_time(deployment.sim_time());
    s.kind(kind);
    s.command(command);
    s.client_id(client_id);
    s.request_id(request_id);
    s.command_seq(command_seq);
    s.reason(reason);
    s.stunts(deployment.stunt_names());
    s.limits(deployment.limits());
    s.counters(deployment.health());
    status_writer->write(&s);
  }

  void PublishResult(const linerides::StuntResult& r) {
    linerides::StuntResult copy = r;  // write() takes a non-const pointer
    result_writer->write(&copy);
    ++deployment.health().results_published();
  }

  using Say = std::function<void(const std::string&)>;

  // the commands that arrived since the last step; a refused one never stops the loop
  void TakeCommands(const Say& say) {
    linerides::DriveCommand drive;
    linerides::StuntCommand stunt;
    fdds::SampleInfo info;
    while (drive_reader->take_next_sample(&drive, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (const auto why = deployment.Drive(drive)) {
        PublishStatus(linerides::STATUS_REJECTED, linerides::COMMAND_DRIVE, drive.client_id(), "",
                      drive.seq(), *why);
        say(fmt::format("drive command {} of '{}' refused: {}", drive.seq(), drive.client_id(),
                        *why));
      }
    }
    while (stunt_reader->take_next_sample(&stunt, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (const auto why = deployment.Stunt(stunt)) {
        PublishStatus(linerides::STATUS_REJECTED, linerides::COMMAND_STUNT, stunt.client_id(),
                      stunt.request_id(), 0, *why);
        say(fmt::format("stunt '{}' (request {}) refused: {}", stunt.stunt(), stunt.request_id(),
                        *why));
      } else {
        PublishStatus(linerides::STATUS_ACCEPTED, linerides::COMMAND_STUNT, stunt.client_id(),
                      stunt.request_id(), 0, "stunt " + stunt.stunt() + " triggered");
        say(fmt::format("stunt '{}' (request {}) triggered", stunt.stunt(), stunt.request_id()));
      }
    }
  }

  // what one policy step produced: the state, a result, a reset
  void PublishStep(const StepOutput& out, const Say& say) {
    linerides::RobotState state;
    deployment.FillState(state);
    state_writer->write(&state);
    if (out.result) {
      PublishResult(*out.result);
      say(fmt::format(
          "result of {} (request {}): {}{}", out.result->stunt(), out.result->request_id(),
          out.result->success() ? "success" : "failed: ", out.result->failure_reason()));
    }
    if (out.reset_reason) {
      PublishStatus(linerides::STATUS_ROBOT_RESET, linerides::COMMAND_NONE, "", "", 0,
                    *out.reset_reason);
      say(*out.reset_reason);
    }
  }

  Deployment& deployment;
  ServerConfig config;
  Participant participant;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  fdds::DataReader* drive_reader = nullptr;
  fdds::DataReader* stunt_reader = nullptr;
  fdds::DataWriter* state_writer = nullptr;
  fdds::DataWriter* result_writer = nullptr;
  fdds::DataWriter* status_writer = nullptr;
  std::uint64_t status_seq = 0;
};

Server::Server(Deployment& deployment, const ServerConfig& config)
    : impl_(std::make_unique<Impl>(deployment, config)) {}

Server::~Server() = default;

void Server::Run(const std::atomic<bool>& stop,
                 const std::function<void(const std::string&)>& log) {
  Impl& m = *impl_;
  Deployment& d = m.deployment;
  auto say = [&](const std::string& line) {
    if (log) log(fmt::format("t {:.2f} s: {}", d.sim_time(), line));
  };
  const auto step_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(d.dt() / m.config.time_scale));
  const auto heartbeat_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(m.config.heartbeat_s));
  Clock::time_point next = Clock::now();
  Clock::time_point last_heartbeat = next;
  double last_heartbeat_sim = d.sim_time();
  m.PublishStatus(linerides::STATUS_HEARTBEAT, linerides::COMMAND_NONE, "", "", 0, "serving");
  while (!stop.load()) {
    m.TakeCommands(say);
    const StepOutput out = d.Step();
    if (out.pushed) say(fmt::format("the scheduled push: {} m/s sideways and up", *out.pushed));
    m.PublishStep(out, say);

    // health once a second, then wait for the next step's time
    const Clock::time_point now = Clock::now();
    if (now - last_heartbeat >= heartbeat_period) {
      const double wall = std::chrono::duration<double>(now - last_heartbeat).count();
      d.health().real_time_factor((d.sim_time() - last_heartbeat_sim) / wall);
      m.PublishStatus(linerides::STATUS_HEARTBEAT, linerides::COMMAND_NONE, "", "", 0, "serving");
      last_heartbeat = now;
      last_heartbeat_sim = d.sim_time();
    }
    if (!m.config.fast) {
      next += step_period;
      if (now > next + std::chrono::milliseconds(100)) next = now;  // fell behind: no burst
      std::this_thread::sleep_until(next);
    }
  }
  // a stunt still running gets its one result too
  if (const auto aborted = d.AbortStunt("service_stopped")) {
    m.PublishResult(*aborted);
    say(fmt::format("result of {} (request {}): failed: service_stopped", aborted->stunt(),
                    aborted->request_id()));
  }
  m.PublishStatus(linerides::STATUS_STOPPING, linerides::COMMAND_NONE, "", "", 0, "shutting down");
  // let reliable readers have the last status and results before the participant goes
  const eprosima::fastrtps::Duration_t wait(0, 500'000'000);
  m.status_writer->wait_for_acknowledgments(wait);
  m.result_writer->wait_for_acknowledgments(wait);
}

struct StopOnSignals::Impl {
  sigset_t set{}, old{};
  std::atomic<bool> done{false};
  std::thread watcher;
};

StopOnSignals::StopOnSignals(std::atomic<bool>& stop) : impl_(std::make_unique<Impl>()) {
  sigemptyset(&impl_->set);
  sigaddset(&impl_->set, SIGINT);
  sigaddset(&impl_->set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &impl_->set, &impl_->old);
  impl_->watcher = std::thread([this, &stop] {
    const timespec poll{0, 100'000'000};
    while (!impl_->done.load()) {
      const int s = sigtimedwait(&impl_->set, nullptr, &poll);
      if (s > 0) {
        signal_.store(s);
        stop.store(true);
      }
    }
  });
}

StopOnSignals::~StopOnSignals() {
  impl_->done.store(true);
  impl_->watcher.join();
  pthread_sigmask(SIG_SETMASK, &impl_->old, nullptr);
}

}  // namespace service
