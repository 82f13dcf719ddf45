#include "service/client.h"


#include <fmt/core.h>
#include <unistd.h>

#include <cmath>
#include <condition_variable>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

namespace service {
namespace {

constexpr std::size_t kMaxKept = 10000;

// calls a function when data arrives
class Listener final : public fdds::DataReaderListener {
 public:
  explicit Listener(std::function<void(fdds::DataReader*)> f) : f_(std::move(f)) {}
  void on_data_available(fdds::DataReader* reader) override { f_(reader); }

 private:
  std::function<void(fdds::DataReader*)> f_;
};

std::string DefaultClientId() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0) host[0] = '\0';
  std::random_device rd;
  return fmt::format("{}-{}-{:08x}", host, getpid(), rd());
}

template <class T>
void PushBounded(std::deque<T>& q, T v) {
  q.push_back(std::move(v));
  if (q.size() > kMaxKept) q.pop_front();
}

}  // namespace

struct ServiceClient::Impl {
  explicit Impl(const ClientConfig& c)
      : client_id(c.client_id.empty() ? DefaultClientId() : c.client_id),
        state_listener([this](fdds::DataReader* r) { OnStates(r); }),
        result_listener([this](fdds::DataReader* r) { OnResults(r); }),
        status_listener([this](fdds::DataReader* r) { OnStatuses(r); }),
        participant(c.transport, "umv client " + client_id) {
    participant.RegisterTypes();
    auto* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (pub == nullptr || sub == nullptr)
      throw std::runtime_error("Fast DDS could not create a publisher or subscriber");
    drive_writer = pub->create_datawriter(participant.GetTopic(kDriveTopic, kDriveType),
                                          CommandWriterQos(kDriveDepth));
    stunt_writer = pub->create_datawriter(participant.GetTopic(kStuntTopic, kStuntType),
                                          CommandWriterQos(kStuntDepth));
    state_reader = sub->create_datareader(participant.GetTopic(kStateTopic, kStateType),
                                                StateReaderQos(c.state_depth), &state_listener);
    result_reader = sub->create_datareader(participant.GetTopic(kResultTopic, kResultType),
                                                 ResultReaderQos(), &result_listener);
    status_reader = sub->create_datareader(participant.GetTopic(kStatusTopic, kStatusType),
                                                 StatusReaderQos(), &status_listener);
    if (!state_reader || !result_reader || !status_reader)
      throw std::runtime_error("Fast DDS could not create the client's readers" +
                               std::string(c.transport.security.enabled()
                                               ? " (does the identity '" + c.transport.security.name +
                                                     "' have a grant to read?)"
                                               : ""));
    if (!drive_writer || !stunt_writer) {
      // access control refused the writers: an observer, who may only watch
      if (!c.transport.security.enabled())
        throw std::runtime_error("Fast DDS could not create the client's writers");
      if (drive_writer) pub->delete_datawriter(drive_writer);
      if (stunt_writer) pub->delete_datawriter(stunt_writer);
      drive_writer = stunt_writer = nullptr;
      observer = c.transport.security.name;
    }
  }

  void CheckMayCommand() const {
    if (!observer.empty())
      throw std::runtime_error("identity '" + observer +
                               "' may not command the service (DDS access control refused its "
                               "writers: an observer); use a client identity");
  }

  void Changed() {
    ++generation;
    cv.notify_all();
  }

  void OnStates(fdds::DataReader* r) {
    linerides::RobotState s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const Clock::time_point now = Clock::now();
      {
        std::lock_guard lock(mutex);
        state = s;
        Changed();
      }
      std::lock_guard lock(callback_mutex);  // OnState waits for a call in progress
      if (state_callback) state_callback(s, now);
    }
  }

  void OnResults(fdds::DataReader* r) {
    linerides::StuntResult s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex);
      PushBounded(result_log, s);
      ServiceEvent e;
      e.kind = ServiceEvent::Kind::kResult;
      e.result = s;
      PushBounded(events, std::move(e));
      Changed();
    }
  }

  void OnStatuses(fdds::DataReader* r) {
    linerides::ServiceStatus s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex);
      if (s.kind() == linerides::STATUS_HEARTBEAT)
        heartbeat = s;
      else
        PushBounded(status_log, s);
      ServiceEvent e;
      e.kind = ServiceEvent::Kind::kStatus;
      e.status = s;
      PushBounded(events, std::move(e));
      Changed();
    }
  }

  const std::string client_id;
  std::uint64_t next_seq = 1;
  std::uint64_t next_request = 1;

  mutable std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t generation = 0;
  std::optional<linerides::RobotState> state;
  std::optional<linerides::ServiceStatus> heartbeat;
  std::deque<linerides::StuntResult> result_log;
  std::deque<linerides::ServiceStatus> status_log;
  std::deque<ServiceEvent> events;
  std::mutex callback_mutex;  // held while state_callback runs (not `mutex`: it may call us)
  StateCallback state_callback;

  // listeners outlive the participant (declared before it: destroyed after it)
  Listener state_listener, result_listener, status_listener;
  Participant participant;
  std::string observer;  // the identity when access control allows reading only
  fdds::DataWriter* drive_writer = nullptr;
  fdds::DataWriter* stunt_writer = nullptr;
  fdds::DataReader* state_reader = nullptr;
  fdds::DataReader* result_reader = nullptr;
  fdds::DataReader* status_reader = nullptr;
};

ServiceClient::ServiceClient(const ClientConfig& config) : impl_(std::make_unique<Impl>(config)) {}
ServiceClient::~ServiceClient() = default;

const std::string& ServiceClient::client_id() const { return impl_->client_id; }
bool ServiceClient::may_command() const { return impl_->observer.empty(); }

bool ServiceClient::WaitForService(Clock::duration timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  for (;;) {
    // commands reach the service, its statuses and results reach us, and something came
    fdds::PublicationMatchedStatus drive{}, stunt{};
    if (impl_->observer.empty()) {
      impl_->drive_writer->get_publication_matched_status(drive);
      impl_->stunt_writer->get_publication_matched_status(stunt);
    } else {
      drive.current_count = stunt.current_count = 1;  // an observer sends nothing
    }
    fdds::SubscriptionMatchedStatus result{}, status{};
    impl_->result_reader->get_subscription_matched_status(result);
    impl_->status_reader->get_subscription_matched_status(status);
    bool heard = false;
    {
      std::lock_guard lock(impl_->mutex);
      heard = impl_->state.has_value() || impl_->heartbeat.has_value();
    }
    if (drive.current_count > 0 && stunt.current_count > 0 && result.current_count > 0 &&
        status.current_count > 0 && heard)
      return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::uint64_t ServiceClient::SendDrive(double speed, double yaw_rate, double rho_upper,
                                       double rho_lower) {
  impl_->CheckMayCommand();
  linerides::DriveCommand c;
  c.client_id(impl_->client_id);
  c.speed(speed);
  c.yaw_rate(yaw_rate);
  c.rho_upper(rho_upper);
  c.rho_lower(rho_lower);
  {
    std::lock_guard lock(impl_->mutex);
    c.seq(impl_->next_seq++);
  }
  impl_->drive_writer->write(&c);
  return c.seq();
}

std::string ServiceClient::SendStunt(const std::string& stunt) {
  std::string id;
  {
    std::lock_guard lock(impl_->mutex);
    id = fmt::format("{}-{}", impl_->client_id, impl_->next_request++);
  }
  SendStunt(stunt, id);
  return id;
}

void ServiceClient::SendStunt(const std::string& stunt, const std::string& request_id) {
  impl_->CheckMayCommand();
  linerides::StuntCommand c;
  c.client_id(impl_->client_id);
  c.request_id(request_id);
  c.stunt(stunt);
  impl_->stunt_writer->write(&c);
}

void ServiceClient::OnState(StateCallback callback) {
  std::lock_guard lock(impl_->callback_mutex);
  impl_->state_callback = std::move(callback);
}

bool ServiceClient::WaitFor(const std::function<bool()>& done, Clock::duration timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  for (;;) {
    std::uint64_t seen = 0;
    {
      std::lock_guard lock(impl_->mutex);
      seen = impl_->generation;
    }
    if (done()) return true;
    std::unique_lock lock(impl_->mutex);
    if (Clock::now() >= deadline) return false;
    impl_->cv.wait_until(lock, deadline, [&] { return impl_->generation != seen; });
  }
}

std::optional<linerides::StuntResult> ServiceClient::WaitResult(const std::string& request_id,
                                                                Clock::duration timeout) {
  std::optional<linerides::StuntResult> found;
  WaitFor(
      [&] {
        std::lock_guard lock(impl_->mutex);
        for (const auto& r : impl_->result_log)
          if (r.request_id() == request_id) found = r;
        return found.has_value();
      },
      timeout);
  return found;
}

std::optional<linerides::ServiceStatus> ServiceClient::WaitStatus(
    const std::function<bool(const linerides::ServiceStatus&)>& match, Clock::duration timeout) {
  std::optional<linerides::ServiceStatus> found;
  WaitFor(
      [&] {
        std::lock_guard lock(impl_->mutex);
        for (const auto& s : impl_->status_log)
          if (match(s)) {
            found = s;
            return true;
          }
        return false;
      },
      timeout);
  return found;
}

std::vector<ServiceEvent> ServiceClient::TakeEvents() {
  std::lock_guard lock(impl_->mutex);
  std::vector<ServiceEvent> out(impl_->events.begin(), impl_->events.end());
  impl_->events.clear();
  return out;
}

std::vector<linerides::StuntResult> ServiceClient::results() const {
  std::lock_guard lock(impl_->mutex);
  return {impl_->result_log.begin(), impl_->result_log.end()};
}

std::vector<linerides::ServiceStatus> ServiceClient::statuses() const {
  std::lock_guard lock(impl_->mutex);
  return {impl_->status_log.begin(), impl_->status_log.end()};
}

std::optional<linerides::ServiceStatus> ServiceClient::last_heartbeat() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->heartbeat;
}

std::optional<linerides::RobotState> ServiceClient::last_state() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->state;
}

double ForwardSpeed(const linerides::RobotState& state) {
  const auto& q = state.orientation();  // w, x, y, z
  const double yaw =
      std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
  return state.linear_velocity()[0] * std::cos(yaw) + state.linear_velocity()[1] * std::sin(yaw);
}

}  // namespace service
