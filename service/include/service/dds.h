// What the service and its clients share on the DDS side: topic names, the QoS of each
// topic, and a participant with the project's default transport (UDPv4 on loopback with
// unicast discovery), a network-wide one, or an XML profile. service/README.md documents
// all of it for programs written against another DDS implementation.
#pragma once

#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <memory>
#include <string>

#include "service/security.h"

namespace service {

/// Fast DDS's DDS namespace. (Not `dds`: the headers declare a global `namespace dds`.)
namespace fdds = eprosima::fastdds::dds;

/// Topic names (also in service/README.md).
inline constexpr const char* kDriveTopic = "linerides/drive";    ///< linerides::DriveCommand
inline constexpr const char* kStuntTopic = "linerides/stunt";    ///< linerides::StuntCommand
inline constexpr const char* kStateTopic = "linerides/state";    ///< linerides::RobotState
inline constexpr const char* kResultTopic = "linerides/result";  ///< linerides::StuntResult
inline constexpr const char* kStatusTopic = "linerides/status";  ///< linerides::ServiceStatus

/// History depths (KEEP_LAST) of the topics.
inline constexpr int kDriveDepth = 256;  ///< commands read per policy step, at most
inline constexpr int kStuntDepth = 64;
inline constexpr int kStateDepth = 1;      ///< writer; readers choose their own
inline constexpr int kResultDepth = 1000;  ///< results a late-joining reader can still get
inline constexpr int kStatusDepth = 256;

/// Where a participant talks.
struct TransportOptions {
  int domain = 0;           ///< DDS domain id (0..232)
  bool network = false;     ///< Fast DDS's built-in transports: every interface, multicast
                            ///< discovery, shared memory between local Fast DDS processes
  std::string profile_xml;  ///< an XML profiles file whose default participant profile is used
                            ///< (transports, discovery); overrides `network`
  int participant_id = -1;  ///< RTPS participant id (ports); -1: the lowest free one
  SecurityOptions security; ///< DDS-Security (service/security.h); off when its dir is empty
};

/// The participant QoS of `options`: by default UDPv4 restricted to 127.0.0.1, unicast
/// discovery through the initial peer 127.0.0.1 (participant ids 0..kMaxLocalPeers-1
/// probed), no shared memory, no multicast needed. Throws std::runtime_error for an XML
/// file Fast DDS cannot load.
fdds::DomainParticipantQos ParticipantQos(const TransportOptions& options, const std::string& name);
/// Participant ids probed on 127.0.0.1 by the default transport.
inline constexpr std::uint32_t kMaxLocalPeers = 32;

/// A domain participant that deletes its entities and itself when destroyed.
class Participant {
 public:
  /// Throws std::runtime_error naming the domain when Fast DDS cannot create it.
  Participant(const TransportOptions& options, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  fdds::DomainParticipant* get() const { return participant_; }
  fdds::DomainParticipant* operator->() const { return participant_; }
  /// Registers the five linerides types under their IDL names (linerides::DriveCommand, ...).
  void RegisterTypes();
  /// The topic `name` of type `type_name` (created once, then found).
  fdds::Topic* GetTopic(const std::string& name, const std::string& type_name);

 private:
  fdds::DomainParticipant* participant_ = nullptr;
};

/// Type names as on the wire.
inline constexpr const char* kDriveType = "linerides::DriveCommand";
inline constexpr const char* kStuntType = "linerides::StuntCommand";
inline constexpr const char* kStateType = "linerides::RobotState";
inline constexpr const char* kResultType = "linerides::StuntResult";
inline constexpr const char* kStatusType = "linerides::ServiceStatus";

// QoS of each topic. Writers and readers of one topic are compatible by construction.
/// Commands: reliable, volatile, keep-last kDriveDepth / kStuntDepth, 10 ms heartbeats.
fdds::DataWriterQos CommandWriterQos(int depth);
fdds::DataReaderQos CommandReaderQos(int depth);
/// State: best effort, volatile, keep-last (the writer keeps 1).
fdds::DataWriterQos StateWriterQos();
fdds::DataReaderQos StateReaderQos(int depth);
/// Results: reliable, transient-local, keep-last kResultDepth (late joiners get them).
fdds::DataWriterQos ResultWriterQos();
fdds::DataReaderQos ResultReaderQos();
/// Status: reliable, volatile, keep-last kStatusDepth.
fdds::DataWriterQos StatusWriterQos();
fdds::DataReaderQos StatusReaderQos();

}  // namespace service
