// engram-record's recording: best-effort readers that keep each sample's
// CDR bytes, written to MCAP (see record_main.cpp for the whole story).
#include <fmt/core.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <functional>
#include <map>
#include <set>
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
#include "engram/runtime/robots.hpp"
#include "engram/runtime/security.hpp"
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
      // A map copied between robots (engram-console map copy), chunk by chunk.
      e(rt::topics::kFileRequest.name, capture<msg::FileRequestPubSubType>(), "FileRequest"),
      e(rt::topics::kMemoryFile.name, capture<msg::FileChunkPubSubType>(), "FileChunk"),
      e(rt::topics::kPlannerFile.name, capture<msg::FileChunkPubSubType>(), "FileChunk"),
      e(rt::topics::kFileIn.name, capture<msg::FileChunkPubSubType>(), "FileChunk"),
      e(rt::topics::kMemoryFileStatus.name, capture<msg::FileStatusPubSubType>(), "FileStatus"),
      e(rt::topics::kPlannerFileStatus.name, capture<msg::FileStatusPubSubType>(), "FileStatus"),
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

namespace {

// The readers of one recording: per robot a subscriber in its partition for
// engram's topics, and one in the default partition for ROS 2's.
class Session {
 public:
  Session(fdds::DomainParticipant* part, record::McapWriter& writer, std::mutex& mutex, std::atomic<bool>& stop,
          const std::vector<TopicSpec>& specs, bool robot_in_channel)
      : part_(part), writer_(writer), mutex_(mutex), stop_(stop), specs_(specs), robot_in_channel_(robot_in_channel) {}
  ~Session() {
    for (auto& r : recorders_) {
      r.recorder->reader->set_listener(nullptr);
      r.sub->delete_datareader(r.recorder->reader);
    }
    for (auto* s : subs_) part_->delete_subscriber(s);
    for (auto& [n, t] : topics_) part_->delete_topic(t);
  }

  /// Not real-time safe. Starts recording `robot`'s topics (and its ROS 2
  /// namespace's, and the root ROS 2 topics once). False with a message.
  bool add_robot(const std::string& robot, const fdds::DataReaderQos& q) {
    if (robots_.count(robot)) return true;
    robots_.insert(robot);
    fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
    sq.partition().push_back(robot.c_str());
    fdds::Subscriber* engram = part_->create_subscriber(sq);
    if (!engram) return say("cannot subscribe in partition " + robot);
    subs_.push_back(engram);
    if (!ros_) {
      ros_ = part_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
      if (!ros_) return say("cannot subscribe in the default partition");
      subs_.push_back(ros_);
    }
    for (const TopicSpec& s : specs_) {
      const bool ros = s.topic.rfind("rt/", 0) == 0;
      std::vector<std::pair<std::string, std::string>> names;  // DDS topic, channel
      if (!ros) {
        names.emplace_back(s.topic, robot_in_channel_ ? robot + "/" + s.topic : s.topic);
      } else {
        // ROS 2's rt/NAME in the robot's namespace (rt/ROBOT/NAME), and at the root once.
        const std::string ns = "rt/" + robot + "/" + s.topic.substr(3);
        names.emplace_back(ns, ns);
        if (!root_done_) names.emplace_back(s.topic, s.topic);
      }
      for (const auto& [topic, channel] : names)
        if (!read(s, topic, channel, ros ? ros_ : engram, q)) return false;
    }
    root_done_ = true;
    fmt::print(stderr, "engram-record: recording robot {} ({} channels in all)\n", robot, recorders_.size());
    return true;
  }
  std::size_t channels() const { return recorders_.size(); }

 private:
  bool say(const std::string& m) {
    fmt::print(stderr, "engram-record: {}\n", m);
    return false;
  }
  bool read(const TopicSpec& s, const std::string& topic_name, const std::string& channel_name, fdds::Subscriber* sub,
            const fdds::DataReaderQos& q) {
    fdds::TypeSupport ts(s.make_type());
    const std::string type_name = ts.get_type_name();
    if (part_->find_type(type_name).empty() && ts.register_type(part_) != ReturnCode_t::RETCODE_OK)
      return say("cannot register " + type_name);
    std::uint16_t channel;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!schema_ids_.count(s.schema_name))
        schema_ids_[s.schema_name] = writer_.add_schema(s.schema_name, s.schema_encoding, s.schema_text);
      channel = writer_.add_channel(schema_ids_[s.schema_name], channel_name, "cdr", {{"dds_type", type_name}});
    }
    fdds::Topic*& topic = topics_[topic_name];
    if (!topic) topic = part_->create_topic(topic_name, type_name, fdds::TOPIC_QOS_DEFAULT);
    auto r = std::make_unique<Recorder>(writer_, mutex_, channel, stop_);
    r->topic = topic;
    r->reader = topic ? sub->create_datareader(topic, q, r.get()) : nullptr;
    if (!r->reader) return say("cannot read " + topic_name);
    recorders_.push_back({sub, std::move(r)});
    return true;
  }

  struct Entry {
    fdds::Subscriber* sub;
    std::unique_ptr<Recorder> recorder;
  };
  fdds::DomainParticipant* part_;
  record::McapWriter& writer_;
  std::mutex& mutex_;
  std::atomic<bool>& stop_;
  const std::vector<TopicSpec>& specs_;
  bool robot_in_channel_;
  fdds::Subscriber* ros_ = nullptr;
  bool root_done_ = false;
  std::set<std::string> robots_;
  std::vector<fdds::Subscriber*> subs_;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, std::uint16_t> schema_ids_;
  std::vector<Entry> recorders_;
};

}  // namespace

int record_topics(const std::vector<TopicSpec>& chosen, const std::string& out, double seconds, const rt::DdsEnv& env,
                  const RobotsToRecord& which, std::atomic<bool>& stop) {
  record::McapWriter writer;
  if (auto st = writer.open(out, fmt::format("engram-record {}", kVersion)); !st) {
    fmt::print(stderr, "engram-record: {}\n", st.error().message);
    return 1;
  }
  std::mutex mutex;
  int rc = 0;
  const auto t0 = std::chrono::steady_clock::now();
  {
    rt::RobotDirectory dir;  // outlives the participant that reports to it
    auto p = rt::Participant::create(env.profile_file, "engram_local", "engram-record", env.domain,
                                     rt::security_from_env(env, "observer"), {}, &dir);
    if (!p) {
      fmt::print(stderr, "engram-record: {}\n", p.error().message);
      return 1;
    }
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 32;
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    q.data_sharing().off();  // as engram's own readers (rt::reader_qos)
    Session session(p->raw(), writer, mutex, stop, chosen, which.all);
    if (which.all) {
      // Every robot seen now, and each one that comes later.
      for (const auto& r : dir.wait({}, 2'000'000'000))
        if (!session.add_robot(r.name, q)) rc = 1;
      if (rc == 0 && session.channels() == 0) fmt::print(stderr, "engram-record: no robot yet; waiting for robots\n");
    } else {
      auto robot = rt::choose_robot(dir, which.name, false, 2'000'000'000, env.domain);
      if (!robot) {
        fmt::print(stderr, "engram-record: {}\n", robot.error().message);
        return 2;
      }
      if (!robot->note.empty()) fmt::print(stderr, "engram-record: {}\n", robot->note);
      if (!session.add_robot(robot->name, q)) rc = 1;
    }
    fmt::print(stderr, "engram-record: recording {} channels to {}\n", session.channels(), out);
    auto last_flush = std::chrono::steady_clock::now();
    while (rc == 0 && !stop.load() && (seconds <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds))) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (std::chrono::steady_clock::now() - last_flush > std::chrono::seconds(1)) {
        if (which.all)
          for (const auto& r : dir.robots())
            if (!session.add_robot(r.name, q)) rc = 1;
        std::lock_guard<std::mutex> lock(mutex);
        if (auto st = writer.flush(); !st) {
          fmt::print(stderr, "engram-record: {}\n", st.error().message);
          rc = 1;
        }
        last_flush = std::chrono::steady_clock::now();
      }
    }
    p->raw()->set_listener(nullptr);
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
