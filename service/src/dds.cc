#include "service/dds.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <stdexcept>

#include "lineridesPubSubTypes.h"

namespace service {
namespace {

using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

// 10 ms heartbeats: reliable writers then keep up with bursts (service/README.md, "Why these QoS")
void FastHeartbeat(fdds::DataWriterQos& q) {
  q.reliable_writer_qos().times.heartbeatPeriod.seconds = 0;
  q.reliable_writer_qos().times.heartbeatPeriod.nanosec = 10'000'000;
}

fdds::DataWriterQos WriterQos(fdds::ReliabilityQosPolicyKind reliability,
                              fdds::DurabilityQosPolicyKind durability, int depth) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = reliability;
  q.durability().kind = durability;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  if (reliability == fdds::RELIABLE_RELIABILITY_QOS) FastHeartbeat(q);
  return q;
}

fdds::DataReaderQos ReaderQos(fdds::ReliabilityQosPolicyKind reliability,
                              fdds::DurabilityQosPolicyKind durability, int depth) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = reliability;
  q.durability().kind = durability;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  return q;
}

}  // namespace

fdds::DomainParticipantQos ParticipantQos(const TransportOptions& options,
                                          const std::string& name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (!options.profile_xml.empty()) {
    // an XML default profile applies only after load_profiles + get_default_participant_qos
    if (factory->load_XML_profiles_file(options.profile_xml) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error(options.profile_xml +
                               ": Fast DDS could not load this XML profiles file (see its "
                               "messages above); check the file against Fast DDS 2.9's schema");
    factory->load_profiles();
    factory->get_default_participant_qos(qos);
  } else {
    qos = fdds::PARTICIPANT_QOS_DEFAULT;
    if (!options.network) {
      // UDPv4 on loopback only, discovery by unicast to the initial peer 127.0.0.1
      qos.transport().use_builtin_transports = false;
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      udp->maxInitialPeersRange = kMaxLocalPeers;
      qos.transport().user_transports.push_back(udp);
      Locator_t peer;
      peer.kind = LOCATOR_KIND_UDPv4;
      IPLocator::setIPv4(peer, 127, 0, 0, 1);
      qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    }
  }
  if (options.participant_id >= 0) qos.wire_protocol().participant_id = options.participant_id;
  if (options.security.enabled())
    for (const auto& [key, value] : SecurityProperties(options.security))
      qos.properties().properties().emplace_back(key, value);
  qos.name(name);
  return qos;
}

Participant::Participant(const TransportOptions& options, const std::string& name) {
  if (options.domain < 0 || options.domain > 232)
    throw std::runtime_error("--domain " + std::to_string(options.domain) +
                             ": a DDS domain id is 0..232");
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(options.domain), ParticipantQos(options, name));
  if (participant_ == nullptr)
    throw std::runtime_error(
        "Fast DDS could not create a participant in domain " + std::to_string(options.domain) +
        (options.participant_id >= 0
             ? " with participant id " + std::to_string(options.participant_id) +
                   " (is another one using it? pick another with --participant-id)"
             : std::string(" (see Fast DDS's messages above)")));
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void Participant::RegisterTypes() {
  fdds::TypeSupport(new linerides::DriveCommandPubSubType()).register_type(participant_);
  fdds::TypeSupport(new linerides::StuntCommandPubSubType()).register_type(participant_);
  fdds::TypeSupport(new linerides::RobotStatePubSubType()).register_type(participant_);
  fdds::TypeSupport(new linerides::StuntResultPubSubType()).register_type(participant_);
  fdds::TypeSupport(new linerides::ServiceStatusPubSubType()).register_type(participant_);
}

fdds::Topic* Participant::GetTopic(const std::string& name, const std::string& type_name) {
  if (auto* found = participant_->lookup_topicdescription(name))
    return dynamic_cast<fdds::Topic*>(found);
  fdds::Topic* t = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("Fast DDS could not create topic " + name);
  return t;
}

fdds::DataWriterQos CommandWriterQos(int depth) {
  return WriterQos(fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, depth);
}
fdds::DataReaderQos CommandReaderQos(int depth) {
  return ReaderQos(fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, depth);
}
fdds::DataWriterQos StateWriterQos() {
  return WriterQos(fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, kStateDepth);
}
fdds::DataReaderQos StateReaderQos(int depth) {
  return ReaderQos(fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, depth);
}
fdds::DataWriterQos ResultWriterQos() {
  return WriterQos(fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS,
                   kResultDepth);
}
fdds::DataReaderQos ResultReaderQos() {
  return ReaderQos(fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS,
                   kResultDepth);
}
fdds::DataWriterQos StatusWriterQos() {
  return WriterQos(fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, kStatusDepth);
}
fdds::DataReaderQos StatusReaderQos() {
  return ReaderQos(fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, kStatusDepth);
}

}  // namespace service
