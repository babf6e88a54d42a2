// DDS samples: arbitrary bytes deserialised through the generated type
// support (as a reader on a shared network would receive them: a length that
// lies, an unknown enum value, a NaN distance, an impossible size), then the
// topic's validator; a sample it accepts goes on to what the component does
// with it first. The first byte picks the topic type.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "engram/clustering/features.hpp"
#include "engram/components/messages.hpp"
#include "engram/runtime/msgs.hpp"

using namespace engram;

namespace {
constexpr std::uint32_t kNodes = 512;

// Through the type support the readers register (rt::TopicTraits).
template <class T>
bool deserialize(const std::uint8_t* d, std::size_t n, T& sample) {
  typename rt::TopicTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(n));
  if (n) std::memcpy(payload.data, d, n);
  payload.length = static_cast<std::uint32_t>(n);
  return type.deserialize(&payload, &sample);
}

bool pixel_format(msg::Encoding e, clustering::PixelFormat& f) {
  switch (e) {
    case msg::GRAY8: f = clustering::PixelFormat::Gray8; return true;
    case msg::RGB8: f = clustering::PixelFormat::Rgb8; return true;
    case msg::YUYV: f = clustering::PixelFormat::Yuyv; return true;
  }
  return false;
}

void features_of(const std::vector<std::uint8_t>& bytes, std::uint32_t w, std::uint32_t h, msg::Encoding e) {
  static clustering::FeatureExtractor fx(clustering::FeatureConfig{});
  static std::vector<float> out(static_cast<std::size_t>(fx.dims()));
  clustering::PixelFormat f;
  if (!pixel_format(e, f)) __builtin_trap();  // the validator let an unknown encoding through
  // A validated image may still be refused (odd YUYV width), never misread.
  (void)fx.extract(bytes.data(), bytes.size(), static_cast<int>(w), static_cast<int>(h), f, out.data());
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t sel = data[0] % 10;
  const std::uint8_t* d = data + 1;
  const std::size_t n = size - 1;
  switch (sel) {
    case 0: {
      msg::Frame f;
      if (deserialize<msg::Frame>(d, n, f) && components::frame_ok(f))
        features_of(f.data(), f.width(), f.height(), f.encoding());
      break;
    }
    case 1: {
      msg::Goal g;
      if (deserialize<msg::Goal>(d, n, g) && components::goal_ok(g, kNodes) && g.kind() == msg::GOAL_IMAGE)
        features_of(g.image(), g.width(), g.height(), g.encoding());
      break;
    }
    case 2: {
      msg::Percept p;
      if (deserialize<msg::Percept>(d, n, p)) (void)components::percept_ok(p, kNodes);
      break;
    }
    case 3: {
      msg::GoalNode g;
      if (deserialize<msg::GoalNode>(d, n, g)) (void)components::goal_node_ok(g, kNodes);
      break;
    }
    case 4: {
      msg::NodeMerge m;
      if (deserialize<msg::NodeMerge>(d, n, m)) (void)components::merge_ok(m, kNodes);
      break;
    }
    case 5: {
      msg::Override o;
      if (deserialize<msg::Override>(d, n, o)) (void)components::override_ok(o);
      break;
    }
    case 6: {
      msg::ModeRequest r;
      if (deserialize<msg::ModeRequest>(d, n, r)) (void)components::mode_ok(r);
      break;
    }
    case 7: {
      msg::ActionCommand c;
      if (deserialize<msg::ActionCommand>(d, n, c)) (void)components::command_ok(c);
      break;
    }
    case 8: {
      msg::Locate l;
      if (deserialize<msg::Locate>(d, n, l)) (void)components::locate_ok(l, kNodes);
      break;
    }
    default: {
      msg::ActuatorState s;
      if (deserialize<msg::ActuatorState>(d, n, s)) (void)components::actuator_state_ok(s);
      break;
    }
  }
  return 0;
}
