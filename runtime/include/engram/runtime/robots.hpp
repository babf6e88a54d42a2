#pragma once
// Robots on a DDS domain. A robot's components name their participants
// "ROBOT/PROGRAM" and put their topics in the DDS partition ROBOT, so two
// robots on one domain never match; a tool finds the robots from those
// names (participant discovery) and speaks to the one it is given or finds.
// Not real-time safe.
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "engram/runtime/dds.hpp"

namespace engram::rt {

/// Not real-time safe. "ROBOT/PROGRAM", the participant name of a robot's component.
std::string robot_participant_name(const std::string& robot, const std::string& program);

/// A robot seen on the domain: its name and the programs of it that are up.
struct RobotSeen {
  std::string name;
  std::set<std::string> programs;
};

/// Not real-time safe. Hears participant discovery: give it to
/// Participant::create as the listener (it must outlive the participant),
/// then choose_robot and Participant::set_robot before making entities.
/// With security on, a robot is seen only by a participant that authenticates.
class RobotDirectory final : public dds::DomainParticipantListener {
 public:
  RobotDirectory() = default;
  RobotDirectory(const RobotDirectory&) = delete;
  RobotDirectory& operator=(const RobotDirectory&) = delete;
  /// The robots seen now, by name.
  std::vector<RobotSeen> robots() const;
  /// Waits until `name` is seen (it is not empty), or until some robot has
  /// been seen for `settle_ns` (it is empty), or `timeout_ns` passes; then robots().
  std::vector<RobotSeen> wait(const std::string& name, std::int64_t timeout_ns, std::int64_t settle_ns = 300'000'000) const;

  void on_participant_discovery(dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

 private:
  std::vector<RobotSeen> robots_locked() const;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<std::string, std::pair<std::string, std::string>> seen_;  // participant GUID prefix -> (robot, program)
  std::map<std::string, std::int64_t> first_seen_ns_;                 // robot -> when first seen
};

/// What choose_robot decided.
struct RobotChoice {
  std::string name;
  std::string note;  // for stderr when not empty (a name taken without finding it)
};

/// Not real-time safe. The robot a tool speaks to. `given` (--robot,
/// robot.name or ENGRAM_ROBOT) is checked (robot_name_problem); with
/// `must_be_up` it must be seen within `timeout_ns`, else an error (code 2)
/// naming the robots that are. Given none: the one robot seen; several: an
/// error (code 2) listing them; none: this host's name, with a note.
Result<RobotChoice> choose_robot(const RobotDirectory& dir, const std::string& given, bool must_be_up,
                                 std::int64_t timeout_ns, int domain);

/// Not real-time safe. A long-running tool's participant (named `program`)
/// in its robot's partition: `given` (robot.name, --robot or ENGRAM_ROBOT;
/// it need not be up yet), else the one robot on the domain (choose_robot,
/// waiting up to 2 s). A note goes to stderr after "PROGRAM: ".
Result<Participant> tool_participant(const std::string& xml_file, const std::string& profile, const std::string& program,
                                     int domain, const SecurityConfig& security, const std::string& given);

/// Not real-time safe. "A (camera, planner), B (...)" for messages.
std::string describe_robots(const std::vector<RobotSeen>& robots);

}  // namespace engram::rt
