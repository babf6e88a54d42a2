#pragma once
// RawType<Generated>: a type support that puts arbitrary bytes on the wire
// under engram's type name, as anyone on a shared network can: whatever
// sample it is given, the payload is `bytes`. For the tests of damaged
// samples (test_dds, engram-test-hostile).
#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace engram::test {

template <typename Generated>
class RawType : public Generated {
 public:
  std::vector<std::uint8_t> bytes;
  bool serialize(void*, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    if (bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    return [n = bytes.size()] { return static_cast<std::uint32_t>(n); };
  }
};

}  // namespace engram::test
