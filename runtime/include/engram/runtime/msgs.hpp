#pragma once
// The generated topic types and the traits the DDS layer needs for each.
#include "engram/msg/engram.h"
#include "engram/msg/engramPubSubTypes.h"

namespace engram::rt {

/// The generated type support with a deserialize that cannot throw. The
/// generated one catches only a payload that ends early; any other damage
/// (an encapsulation header that is not CDR, for one) throws fastcdr's
/// BadParamException out of DataReader::take_next_sample, on the listener
/// thread, and a single such sample from anyone on the network ended the
/// component (std::terminate). Here it is refused like a truncated one: the
/// take fails, the sample is dropped, the reader goes on.
/// (Found by tests/fuzz/fuzz_samples.)
template <typename Generated>
class SafePubSubType : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
};

template <typename T>
struct TopicTraits;  // PubSubType for T

#define ENGRAM_TOPIC_TYPE(T)                   \
  template <>                                  \
  struct TopicTraits<::engram::msg::T> {       \
    using PubSubType = SafePubSubType<::engram::msg::T##PubSubType>; \
  };
ENGRAM_TOPIC_TYPE(SimPose)
ENGRAM_TOPIC_TYPE(Frame)
ENGRAM_TOPIC_TYPE(Percept)
ENGRAM_TOPIC_TYPE(GoalNode)
ENGRAM_TOPIC_TYPE(NodeMerge)
ENGRAM_TOPIC_TYPE(MemoryInfo)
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
ENGRAM_TOPIC_TYPE(FileRequest)
ENGRAM_TOPIC_TYPE(FileChunk)
ENGRAM_TOPIC_TYPE(FileStatus)
#undef ENGRAM_TOPIC_TYPE

}  // namespace engram::rt
