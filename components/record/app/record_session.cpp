// engram-record's recording: best-effort readers that keep each sample's
// CDR bytes, written to MCAP (see record_main.cpp for the whole story).
#include <fmt/core.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "engram/runtime/paths.hpp"
#include "engram/record/mcap_writer.hpp"
#include "engram/record/schemas.hpp"
#include "engram/ros2/msg/ros2PubSubTypes.h"
#include "engram/runtime/clock.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/msgs.hpp"
#include "engram/version.hpp"
#include "engram/runtime/topics.hpp"

#include "record_session.hpp"

using namespace engram;
namespace fdds = eprosima::fastdds::dds;

namespace engram::record {
namespace {



struct RawSample {
  std::vector<std::uint8_t> bytes;
};

// The generated type support's name and keys, but the sample kept as the
// bytes that arrived (encapsulation header included: MCAP's "cdr").
template <typename Generated>
class CaptureType final : public Generated {
 public:
  void* createData() override { return new RawSample(); }
  void deleteData(void* d) override { delete static_cast<RawSample*>(d); }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* p, void* d) override {
    static_cast<RawSample*>(d)->bytes.assign(p->data, p->data + p->length);
    return true;
  }
};


template <typename G>
std::function<fdds::TopicDataType*()> capture() {
  return [] { return new CaptureType<G>(); };
}

}  // namespace

std::vector<TopicSpec> known_topics(const std::string& ros_image) {
  const char* idl = record::kEngramIdl;
  auto e = [&](const char* topic, std::function<fdds::TopicDataType*()> t, const char* type) {
    return TopicSpec{topic, std::move(t), std::string("engram::msg::") + type, "omgidl", idl};
  };
  std::vector<TopicSpec> v = {
      e(rt::topics::kFrame.name, capture<msg::FramePubSubType>(), "Frame"),
      e(rt::topics::kPercept.name, capture<msg::PerceptPubSubType>(), "Percept"),
      e(rt::topics::kMerge.name, capture<msg::NodeMergePubSubType>(), "NodeMerge"),
      e(rt::topics::kMemoryInfo.name, capture<msg::MemoryInfoPubSubType>(), "MemoryInfo"),
      e(rt::topics::kGoalNode.name, capture<msg::GoalNodePubSubType>(), "GoalNode"),
      e(rt::topics::kMemoryView.name, capture<msg::MemoryViewPubSubType>(), "MemoryView"),
      e(rt::topics::kCommand.name, capture<msg::ActionCommandPubSubType>(), "ActionCommand"),
      e(rt::topics::kHelp.name, capture<msg::HelpRequestPubSubType>(), "HelpRequest"),
      e(rt::topics::kPlan.name, capture<msg::PlanViewPubSubType>(), "PlanView"),
      e(rt::topics::kActuatorState.name, capture<msg::ActuatorStatePubSubType>(), "ActuatorState"),
      e(rt::topics::kGoal.name, capture<msg::GoalPubSubType>(), "Goal"),
      e(rt::topics::kOverride.name, capture<msg::OverridePubSubType>(), "Override"),
      e(rt::topics::kMode.name, capture<msg::ModeRequestPubSubType>(), "ModeRequest"),
      e(rt::topics::kLocate.name, capture<msg::LocatePubSubType>(), "Locate"),
      e(rt::topics::kSimPose.name, capture<msg::SimPosePubSubType>(), "SimPose"),
  };
  for (const char* c : {"camera", "clustering", "planner", "actuator", "ros2_bridge"})
    v.push_back(TopicSpec{std::string("health/") + c, capture<msg::HealthPubSubType>(), "engram::msg::Health", "omgidl", idl});
  v.push_back(TopicSpec{"rt/cmd_vel", capture<geometry_msgs::msg::TwistPubSubType>(), "geometry_msgs/msg/Twist", "ros2msg",
                        record::kRos2Twist});
  if (!ros_image.empty())
    v.push_back(TopicSpec{"rt/" + ros_image, capture<sensor_msgs::msg::ImagePubSubType>(), "sensor_msgs/msg/Image", "ros2msg",
                          record::kRos2Image});
  return v;
}

namespace {

class Recorder final : public fdds::DataReaderListener {
 public:
  Recorder(record::McapWriter& w, std::mutex& m, std::uint16_t channel, std::atomic<bool>& stop)
      : w_(w), m_(m), channel_(channel), stop_(stop) {}
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto now = static_cast<std::uint64_t>(rt::realtime_ns());
      const auto pub = static_cast<std::uint64_t>(info.source_timestamp.to_ns());
      std::lock_guard<std::mutex> lock(m_);
      if (auto st = w_.write(channel_, now, pub, sample_.bytes.data(), sample_.bytes.size()); !st && !failed_.exchange(true)) {
        fmt::print(stderr, "engram-record: {}\n", st.error().message);
        stop_.store(true);
      }
    }
  }
  fdds::DataReader* reader = nullptr;
  fdds::Topic* topic = nullptr;

 private:
  record::McapWriter& w_;
  std::mutex& m_;
  std::uint16_t channel_;
  std::atomic<bool>& stop_;
  RawSample sample_;
  std::atomic<bool> failed_{false};
};

}  // namespace

int record_topics(const std::vector<TopicSpec>& chosen, const std::string& out, double seconds, const rt::DdsEnv& env,
                  std::atomic<bool>& stop) {
  record::McapWriter writer;
  if (auto st = writer.open(out, fmt::format("engram-record {}", kVersion)); !st) {
    fmt::print(stderr, "engram-record: {}\n", st.error().message);
    return 1;
  }
  std::mutex mutex;
  std::vector<std::unique_ptr<Recorder>> recorders;
  int rc = 0;
  const auto t0 = std::chrono::steady_clock::now();
  {
    auto p = rt::Participant::create(env.profile_file, "engram_local", "engram-record", env.domain,
                                     rt::security_from_env(env, "observer"));
    if (!p) {
      fmt::print(stderr, "engram-record: {}\n", p.error().message);
      return 1;
    }
    fdds::DomainParticipant* part = p->raw();
    fdds::Subscriber* sub = part->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 32;
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    q.data_sharing().off();  // as engram's own readers (rt::reader_qos)
    std::map<std::string, std::uint16_t> schema_ids;
    for (const TopicSpec& s : chosen) {
      fdds::TypeSupport ts(s.make_type());
      const std::string type_name = ts.get_type_name();
      if (part->find_type(type_name).empty() && ts.register_type(part) != ReturnCode_t::RETCODE_OK) {
        fmt::print(stderr, "engram-record: cannot register {}\n", type_name);
        rc = 1;
        break;
      }
      std::uint16_t schema;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!schema_ids.count(s.schema_name)) schema_ids[s.schema_name] = writer.add_schema(s.schema_name, s.schema_encoding, s.schema_text);
        schema = schema_ids[s.schema_name];
      }
      std::uint16_t channel;
      {
        std::lock_guard<std::mutex> lock(mutex);
        channel = writer.add_channel(schema, s.topic, "cdr", {{"dds_type", type_name}});
      }
      auto r = std::make_unique<Recorder>(writer, mutex, channel, stop);
      r->topic = part->create_topic(s.topic, type_name, fdds::TOPIC_QOS_DEFAULT);
      r->reader = r->topic ? sub->create_datareader(r->topic, q, r.get()) : nullptr;
      if (!r->reader) {
        fmt::print(stderr, "engram-record: cannot read {}\n", s.topic);
        rc = 1;
        break;
      }
      recorders.push_back(std::move(r));
    }
    fmt::print(stderr, "engram-record: recording {} topics to {}\n", recorders.size(), out);
    auto last_flush = std::chrono::steady_clock::now();
    while (rc == 0 && !stop.load() && (seconds <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds))) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (std::chrono::steady_clock::now() - last_flush > std::chrono::seconds(1)) {
        std::lock_guard<std::mutex> lock(mutex);
        if (auto st = writer.flush(); !st) {
          fmt::print(stderr, "engram-record: {}\n", st.error().message);
          rc = 1;
        }
        last_flush = std::chrono::steady_clock::now();
      }
    }
    for (auto& r : recorders) {
      r->reader->set_listener(nullptr);
      sub->delete_datareader(r->reader);
      part->delete_topic(r->topic);
    }
    part->delete_subscriber(sub);
  }
  std::lock_guard<std::mutex> lock(mutex);
  if (auto st = writer.close(); !st) {
    fmt::print(stderr, "engram-record: {}\n", st.error().message);
    rc = 1;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
  fmt::print("engram-record: {} messages, {:.2f} MB in {:.1f} s ({:.2f} MB/s), CPU {:.0f}% of a core, to {}\n", writer.messages(),
             static_cast<double>(writer.bytes_written()) / 1e6, secs, static_cast<double>(writer.bytes_written()) / 1e6 / secs,
             100.0 * cpu / secs, out);
  return rc;
}

}  // namespace engram::record
