#pragma once
// engram-record's topics and recording (record_session.cpp). Not real-time
// safe: a tool.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "engram/runtime/dds_env.hpp"

namespace engram::record {

/// A topic engram-record knows: its type support and its MCAP schema.
struct TopicSpec {
  std::string topic;
  std::function<eprosima::fastdds::dds::TopicDataType*()> make_type;
  std::string schema_name, schema_encoding;
  const char* schema_text;
};

/// Every topic engram publishes, rt/cmd_vel, and rt/<ros_image> if given.
std::vector<TopicSpec> known_topics(const std::string& ros_image);

/// Which robots to record: every one (channels named ROBOT/topic, robots
/// that come later too), or one: `name`, else the one on the domain.
struct RobotsToRecord {
  bool all = false;
  std::string name;
};

/// Records `topics` to the MCAP file `out` until `stop` is set or `seconds`
/// pass (0: until stopped), then prints what it wrote. The exit code.
int record_topics(const std::vector<TopicSpec>& topics, const std::string& out, double seconds, const rt::DdsEnv& env,
                  const RobotsToRecord& which, std::atomic<bool>& stop);

}  // namespace engram::record
