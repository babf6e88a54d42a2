#include "engram/runtime/dds.hpp"

#include <fmt/core.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/rtps/attributes/PropertyPolicy.h>
#include <fastdds/dds/log/Log.hpp>
#include <cstdlib>
#include <map>
#include <set>

namespace engram::rt {

bool fault_silent_open(const std::string& topic) {
  const char* spec = std::getenv("ENGRAM_FAULT_SILENT");
  if (!spec || !*spec) return false;
  static std::mutex m;
  static std::map<std::string, int> opened;  // per topic, opens so far in this process
  int silent_opens = 0;
  const std::string all = spec;
  for (std::size_t at = 0; at <= all.size();) {
    std::size_t end = all.find(',', at);
    if (end == std::string::npos) end = all.size();
    const std::string item = all.substr(at, end - at);
    const std::size_t colon = item.rfind(':');
    const std::string name = colon == std::string::npos ? item : item.substr(0, colon);
    if (name == topic) silent_opens = colon == std::string::npos ? 1 : std::atoi(item.c_str() + colon + 1);
    at = end + 1;
  }
  if (silent_opens <= 0) return false;
  std::lock_guard<std::mutex> lock(m);
  return opened[topic]++ < silent_opens;
}

dds::DataWriterQos writer_qos(QosPreset p) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  switch (p) {
    case QosPreset::Frames:
    case QosPreset::Status:
      q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      break;
    case QosPreset::Commands:
    case QosPreset::Operator:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 8;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      if (p == QosPreset::Operator) q.lifespan().duration = eprosima::fastrtps::Duration_t(0, 500'000'000);
      break;
    case QosPreset::Events:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 256;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      break;
    case QosPreset::Journal:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = kJournalDepth;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      // The default limits (400 samples per instance) are below this depth.
      q.resource_limits().max_samples = kJournalDepth;
      q.resource_limits().max_samples_per_instance = kJournalDepth;
      break;
    case QosPreset::Latched:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      break;
  }
  if (q.reliability().kind == dds::RELIABLE_RELIABILITY_QOS) {
    // A reader that missed a sample holds everything after it until the gap
    // is repaired, and the default heartbeat comes only every 3 s.
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  }
  // Preallocate with room to grow: sequences are bounded but sized per sample.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.data_sharing().off();  // why: writer_qos() in dds.hpp
  return q;
}

dds::DataReaderQos reader_qos(QosPreset p) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  const dds::DataWriterQos w = writer_qos(p);
  q.reliability().kind = w.reliability().kind;
  q.history() = w.history();
  q.durability().kind = w.durability().kind;
  if (q.history().depth > q.resource_limits().max_samples_per_instance) {
    q.resource_limits().max_samples = q.history().depth;
    q.resource_limits().max_samples_per_instance = q.history().depth;
  }
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.data_sharing().off();
  return q;
}

ParticipantState::~ParticipantState() {
  if (participant) {
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
}

Result<Participant> Participant::create(const std::string& xml_file, const std::string& profile,
                                        const std::string& name, int domain, const SecurityConfig& security,
                                        const std::string& robot, dds::DomainParticipantListener* listener) {
  static std::mutex load_mutex;
  static std::set<std::string> loaded;
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (const char* level = std::getenv("ENGRAM_DDS_LOG"); level && *level) {
    // Fast DDS's own log (stderr): errors only unless asked; its warnings
    // name SHM ports marked dead, pools overtaken, QoS mismatches.
    using eprosima::fastdds::dds::Log;
    const std::string l = level;
    if (l == "error") Log::SetVerbosity(Log::Error);
    else if (l == "warning") Log::SetVerbosity(Log::Warning);
    else if (l == "info") Log::SetVerbosity(Log::Info);
    else return make_error(fmt::format("ENGRAM_DDS_LOG is '{}': use error, warning or info", l));
  }
  auto st = std::make_shared<ParticipantState>();
  if (security.enabled()) {
    if (auto ok = check_security(security); !ok) return ok.error();
  }
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  if (!xml_file.empty()) {
    std::lock_guard<std::mutex> lock(load_mutex);
    if (!loaded.count(xml_file)) {
      if (std::FILE* f = std::fopen(xml_file.c_str(), "rb")) std::fclose(f);
      else return make_error(fmt::format("DDS profile file {} cannot be read", xml_file));
      if (factory->load_XML_profiles_file(xml_file) != ReturnCode_t::RETCODE_OK) {
        return make_error(fmt::format("DDS profile file {} is not a valid Fast DDS XML profile", xml_file));
      }
      loaded.insert(xml_file);
    }
    if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      return make_error(fmt::format("DDS profile '{}' not found in {}", profile, xml_file));
    }
  }
  qos.name(name);
  if (security.enabled()) {
    // Set in code, after the profile: Fast DDS 2.9 expands no variables in
    // XML, and a property lost on the way would start an open participant.
    const auto props = security_properties(security_files(security));
    for (const auto& [k, v] : props) {
      bool replaced = false;
      for (auto& p : qos.properties().properties()) {
        if (p.name() == k) {
          p.value() = v;
          replaced = true;
        }
      }
      if (!replaced) qos.properties().properties().emplace_back(k, v);
    }
    for (const auto& [k, v] : props) {
      const std::string* got = eprosima::fastrtps::rtps::PropertyPolicyHelper::find_property(qos.properties(), k);
      if (!got || *got != v) return make_error(fmt::format("security: property {} did not reach the participant", k));
    }
  }
  st->participant = factory->create_participant(static_cast<dds::DomainId_t>(domain), qos, listener,
                                                listener ? dds::StatusMask::none() : dds::StatusMask::all());
  if (!st->participant && security.enabled()) {
    return make_error(fmt::format("cannot create the secure DDS participant '{}' (identity '{}' in {}): Fast DDS refused "
                                  "the files that engram's own checks accepted; see its log above",
                                  name, security.identity, security.dir));
  }
  if (!st->participant) return make_error(fmt::format("cannot create DDS participant (profile '{}')", profile));
  if (security.enabled()) st->identity = security.identity;
  st->robot = robot;
  Participant p;
  p.state_ = std::move(st);
  p.state_->publisher = p.state_->participant->create_publisher(p.publisher_qos());
  p.state_->subscriber = p.state_->participant->create_subscriber(p.subscriber_qos());
  if (!p.state_->publisher || !p.state_->subscriber)
    return make_error(fmt::format("cannot create the DDS publisher/subscriber (partition '{}')", robot));
  return p;
}

dds::DomainParticipant* Participant::raw() const { return state_ ? state_->participant : nullptr; }

const std::string& Participant::robot() const {
  static const std::string none;
  return state_ ? state_->robot : none;
}

Status Participant::set_robot(const std::string& robot) {
  if (!state_) return make_error("participant not created");
  state_->robot = robot;
  if (state_->publisher->set_qos(publisher_qos()) != ReturnCode_t::RETCODE_OK ||
      state_->subscriber->set_qos(subscriber_qos()) != ReturnCode_t::RETCODE_OK)
    return make_error(fmt::format("cannot move the DDS publisher/subscriber to partition '{}'", robot));
  return {};
}

dds::PublisherQos Participant::publisher_qos() const {
  dds::PublisherQos q = dds::PUBLISHER_QOS_DEFAULT;
  if (!robot().empty()) q.partition().push_back(robot().c_str());
  return q;
}

dds::SubscriberQos Participant::subscriber_qos() const {
  dds::SubscriberQos q = dds::SUBSCRIBER_QOS_DEFAULT;
  if (!robot().empty()) q.partition().push_back(robot().c_str());
  return q;
}

Result<dds::Topic*> Participant::topic_impl(const std::string& name, dds::TypeSupport type) {
  if (!state_) return make_error("participant not created");
  std::lock_guard<std::mutex> lock(state_->mutex);
  auto* part = state_->participant;
  const std::string type_name = type.get_type_name();
  if (!part->find_type(type_name).empty()) {
    // registered already
  } else if (type.register_type(part) != ReturnCode_t::RETCODE_OK) {
    return make_error("cannot register DDS type " + type_name);
  }
  if (auto* d = part->lookup_topicdescription(name)) {
    auto* t = dynamic_cast<dds::Topic*>(d);
    if (!t || t->get_type_name() != type_name) {
      return make_error(fmt::format("topic {} already exists with another type", name));
    }
    return t;
  }
  auto* t = part->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (!t) return make_error("cannot create DDS topic " + name);
  return t;
}

}  // namespace engram::rt
