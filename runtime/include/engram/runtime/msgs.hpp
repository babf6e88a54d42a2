#pragma once
// The generated topic types and the traits the DDS layer needs for each.
#include "engram/msg/engram.h"
#include "engram/msg/engramPubSubTypes.h"

namespace engram::rt {

template <typename T>
struct TopicTraits;  // PubSubType for T

#define ENGRAM_TOPIC_TYPE(T)                   \
  template <>                                  \
  struct TopicTraits<::engram::msg::T> {       \
    using PubSubType = ::engram::msg::T##PubSubType; \
  };
ENGRAM_TOPIC_TYPE(SimPose)
ENGRAM_TOPIC_TYPE(Frame)
ENGRAM_TOPIC_TYPE(Percept)
ENGRAM_TOPIC_TYPE(GoalNode)
ENGRAM_TOPIC_TYPE(NodeMerge)
ENGRAM_TOPIC_TYPE(MemoryView)
ENGRAM_TOPIC_TYPE(Goal)
ENGRAM_TOPIC_TYPE(Override)
ENGRAM_TOPIC_TYPE(ModeRequest)
ENGRAM_TOPIC_TYPE(ActionCommand)
ENGRAM_TOPIC_TYPE(HelpRequest)
ENGRAM_TOPIC_TYPE(PlanView)
ENGRAM_TOPIC_TYPE(ActuatorState)
ENGRAM_TOPIC_TYPE(Health)
ENGRAM_TOPIC_TYPE(Locate)
#undef ENGRAM_TOPIC_TYPE

}  // namespace engram::rt
