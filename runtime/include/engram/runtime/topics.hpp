#pragma once
// Every topic of the system, declared once: its name, its sample type and
// the QoS preset its writers use (the README's picture of the processes and topics). Open a writer or
// reader with one of these (Writer<T>::open(p, topics::kFrame, ...)); a
// topic of another type does not compile. A reader that wants less than the
// writer offers (best effort of a reliable topic, say) names the preset
// itself: open(p, topics::kActuatorState.name, QosPreset::Status, ...).
#include "engram/runtime/dds.hpp"
#include "engram/runtime/msgs.hpp"

namespace engram::rt::topics {

inline constexpr Topic<msg::Frame> kFrame{"camera/frame", QosPreset::Frames};
inline constexpr Topic<msg::SimPose> kSimPose{"sim/pose", QosPreset::Status};
inline constexpr Topic<msg::Percept> kPercept{"memory/percept", QosPreset::Commands};
inline constexpr Topic<msg::GoalNode> kGoalNode{"memory/goal_node", QosPreset::Latched};
inline constexpr Topic<msg::NodeMerge> kMerge{"memory/merge", QosPreset::Journal};  // a restarted planner gets the merges it missed
inline constexpr Topic<msg::MemoryInfo> kMemoryInfo{"memory/info", QosPreset::Latched};
inline constexpr Topic<msg::MemoryView> kMemoryView{"memory/view", QosPreset::Status};
inline constexpr Topic<msg::ActionCommand> kCommand{"planner/command", QosPreset::Commands};
inline constexpr Topic<msg::HelpRequest> kHelp{"planner/help", QosPreset::Events};
inline constexpr Topic<msg::PlanView> kPlan{"planner/plan", QosPreset::Status};
inline constexpr Topic<msg::ActuatorState> kActuatorState{"actuator/state", QosPreset::Commands};
inline constexpr Topic<msg::Goal> kGoal{"hri/goal", QosPreset::Latched};
inline constexpr Topic<msg::ModeRequest> kMode{"hri/mode", QosPreset::Latched};
inline constexpr Topic<msg::Override> kOverride{"hri/override", QosPreset::Operator};
inline constexpr Topic<msg::Locate> kLocate{"hri/locate", QosPreset::Commands};
/// health/NAME, one per component (Status).
inline constexpr const char* kHealthPrefix = "health/";

}  // namespace engram::rt::topics
