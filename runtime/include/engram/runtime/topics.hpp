#pragma once
// Every topic of the system, declared once: its name, its sample type and
// the QoS preset its writers use, and who writes and reads it (the picture
// in docs/architecture.md is generated from these). Open a writer or
// reader with one of these (Writer<T>::open(p, topics::kFrame, ...)); a
// topic of another type does not compile. A reader that wants less than the
// writer offers (best effort of a reliable topic, say) names the preset
// itself: open(p, topics::kActuatorState.name, QosPreset::Status, ...).
#include "engram/runtime/dds.hpp"
#include "engram/runtime/msgs.hpp"

namespace engram::rt::topics {

// Programs: the five components (camera clustering planner actuator, the
// operator's console), web, ros2_bridge and demo_operator. engram-record
// reads every topic and is left out.
inline constexpr Topic<msg::Frame> kFrame{"camera/frame", QosPreset::Frames, "camera ros2_bridge", "clustering web"};
inline constexpr Topic<msg::SimPose> kSimPose{"sim/pose", QosPreset::Status, "actuator", "camera demo_operator"};
inline constexpr Topic<msg::Percept> kPercept{"memory/percept", QosPreset::Commands, "clustering", "planner console web"};
inline constexpr Topic<msg::GoalNode> kGoalNode{"memory/goal_node", QosPreset::Latched, "clustering",
                                                "planner console web demo_operator"};
inline constexpr Topic<msg::NodeMerge> kMerge{"memory/merge", QosPreset::Journal, "clustering", "planner"};  // a restarted planner gets the merges it missed
inline constexpr Topic<msg::MemoryInfo> kMemoryInfo{"memory/info", QosPreset::Latched, "clustering", "planner"};
inline constexpr Topic<msg::MemoryView> kMemoryView{"memory/view", QosPreset::Status, "clustering", "web"};
inline constexpr Topic<msg::ActionCommand> kCommand{"planner/command", QosPreset::Commands, "planner",
                                                    "actuator console web ros2_bridge demo_operator"};
inline constexpr Topic<msg::HelpRequest> kHelp{"planner/help", QosPreset::Events, "planner", "console web demo_operator"};
inline constexpr Topic<msg::PlanView> kPlan{"planner/plan", QosPreset::Status, "planner", "console web"};
inline constexpr Topic<msg::ActuatorState> kActuatorState{"actuator/state", QosPreset::Commands, "actuator",
                                                          "clustering planner console ros2_bridge"};
inline constexpr Topic<msg::Goal> kGoal{"hri/goal", QosPreset::Latched, "console web demo_operator", "clustering"};
inline constexpr Topic<msg::ModeRequest> kMode{"hri/mode", QosPreset::Latched, "console web demo_operator", "clustering planner"};
inline constexpr Topic<msg::Override> kOverride{"hri/override", QosPreset::Operator, "console web demo_operator", "planner"};
inline constexpr Topic<msg::Locate> kLocate{"hri/locate", QosPreset::Commands, "console web", "planner"};
// A file between robots, through the console (engram-console map copy).
inline constexpr Topic<msg::FileRequest> kFileRequest{"hri/file_request", QosPreset::Commands, "console", "clustering planner"};
inline constexpr Topic<msg::FileChunk> kMemoryFile{"memory/file", QosPreset::Events, "clustering", "console"};
inline constexpr Topic<msg::FileChunk> kPlannerFile{"planner/file", QosPreset::Events, "planner", "console"};
inline constexpr Topic<msg::FileChunk> kFileIn{"hri/file", QosPreset::Events, "console", "clustering planner"};
inline constexpr Topic<msg::FileStatus> kMemoryFileStatus{"memory/file_status", QosPreset::Latched, "clustering", "console"};
inline constexpr Topic<msg::FileStatus> kPlannerFileStatus{"planner/file_status", QosPreset::Latched, "planner", "console"};

/// Every topic above, for tools that list them (engram-topology). A topic
/// left out of this list fails engram-topology --check.
struct TopicInfo {
  const char* name;
  const char* type;  // the msg:: type's name
  QosPreset qos;
  const char* writers;
  const char* readers;
};
template <class T>
constexpr TopicInfo info(const char* type, const Topic<T>& t) {
  return {t.name, type, t.qos, t.writers, t.readers};
}
inline constexpr TopicInfo kAll[] = {
    info("Frame", kFrame),           info("SimPose", kSimPose),         info("Percept", kPercept),
    info("GoalNode", kGoalNode),     info("NodeMerge", kMerge),         info("MemoryInfo", kMemoryInfo),
    info("MemoryView", kMemoryView), info("ActionCommand", kCommand),   info("HelpRequest", kHelp),
    info("PlanView", kPlan),         info("ActuatorState", kActuatorState), info("Goal", kGoal),
    info("ModeRequest", kMode),      info("Override", kOverride),       info("Locate", kLocate),
    info("FileRequest", kFileRequest), info("FileChunk", kMemoryFile),  info("FileChunk", kPlannerFile),
    info("FileChunk", kFileIn),      info("FileStatus", kMemoryFileStatus), info("FileStatus", kPlannerFileStatus),
};
/// health/NAME, one per component (Status).
inline constexpr const char* kHealthPrefix = "health/";

}  // namespace engram::rt::topics
