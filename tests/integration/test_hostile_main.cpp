// engram-test-hostile SECONDS: what anyone on the robot's network can send,
// for the fault-injection test. For SECONDS it writes, at about 100 Hz per
// topic, samples of impossible values through the typed API (a frame of
// 100000 x 1, an action and a mode out of range, a percept with a NaN
// distance) and payloads of damaged bytes under engram's type names (an
// encapsulation that is not CDR, a length that lies). Domain from
// ENGRAM_DOMAIN. Exits 0 when done, 1 if DDS would not start.
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/version.hpp"
#include "engram/runtime/topics.hpp"
#include "../support/raw_type.hpp"

using namespace engram;
namespace fdds = eprosima::fastdds::dds;

namespace {
using engram::test::RawType;

template <typename T, typename Generated>
struct RawWriter {
  RawType<Generated>* type = nullptr;
  fdds::Topic* topic = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DomainParticipant* part = nullptr;
  bool open(rt::Participant& p, const std::string& name, const fdds::DataWriterQos& qos) {
    part = p.raw();
    type = new RawType<Generated>();
    fdds::TypeSupport ts(type);
    if (ts.register_type(part) != ReturnCode_t::RETCODE_OK) return false;
    topic = part->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    pub = topic ? part->create_publisher(p.publisher_qos()) : nullptr;
    writer = pub ? pub->create_datawriter(topic, qos) : nullptr;
    return writer != nullptr;
  }
  void write(const std::vector<std::uint8_t>& b) {
    T dummy;
    type->bytes = b;
    writer->write(&dummy);
  }
  void close() {
    if (pub && writer) pub->delete_datawriter(writer);
    if (part && pub) part->delete_publisher(pub);
    if (part && topic) part->delete_topic(topic);
  }
};
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
  const rt::DdsEnv env = rt::dds_env_or_exit("engram-test-hostile");
  const int domain = env.domain;
  const std::string profile = std::string(kSourceDir) + "/config/dds/local.xml";
  // In the robot's partition: a hostile participant knows the robot's name.
  const std::string robot = rt::own_robot_name(env);
  auto typed = rt::Participant::create(profile, "engram_local", "hostile-typed", domain, {}, robot);
  auto raw = rt::Participant::create(profile, "engram_local", "hostile-raw", domain, {}, robot);
  if (!typed || !raw) {
    fmt::print(stderr, "engram-test-hostile: {}\n", !typed ? typed.error().message : raw.error().message);
    return 1;
  }
  std::uint64_t sent = 0;
  {
    rt::Writer<msg::Frame> frames;
    rt::Writer<msg::ActionCommand> commands;
    rt::Writer<msg::ModeRequest> modes;
    rt::Writer<msg::Percept> percepts;
    if (!frames.open(*typed, rt::topics::kFrame) ||
        !commands.open(*typed, rt::topics::kCommand) ||
        !modes.open(*typed, rt::topics::kMode) ||
        !percepts.open(*typed, rt::topics::kPercept)) {
      fmt::print(stderr, "engram-test-hostile: cannot open the typed writers\n");
      return 1;
    }
    RawWriter<msg::Frame, msg::FramePubSubType> raw_frames;
    RawWriter<msg::ActionCommand, msg::ActionCommandPubSubType> raw_commands;
    if (!raw_frames.open(*raw, rt::topics::kFrame.name, frames.raw()->get_qos()) ||
        !raw_commands.open(*raw, rt::topics::kCommand.name, commands.raw()->get_qos())) {
      fmt::print(stderr, "engram-test-hostile: cannot open the raw writers\n");
      return 1;
    }
    msg::Frame f;
    f.width(100000);
    f.height(1);
    f.encoding(msg::GRAY8);
    f.data(std::vector<std::uint8_t>(16, 0));
    msg::ActionCommand c;
    c.action(static_cast<msg::Action>(99));
    msg::ModeRequest m;
    m.mode(static_cast<msg::Mode>(42));
    msg::Percept p;
    p.node(1);
    p.distance(std::numeric_limits<float>::quiet_NaN());
    // CDR little-endian header, then a sequence length of 4 GB with 8 bytes behind it.
    const std::vector<std::uint8_t> lying = {0x00, 0x01, 0x00, 0x00, 1, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0,
                                             0,    0,    0,    0,    1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0xff,
                                             0xff, 0xff, 0xff, 1,    2, 3, 4, 5, 6, 7, 8};
    const std::vector<std::uint8_t> not_cdr = {0x09, 0x07, 0x00, 0x00, 1, 2, 3, 4, 5, 6, 7, 8};
    // Each typed writer first waits (up to 10 s) for a reader: on a loaded
    // machine discovery can take longer than the sending itself.
    const auto wait_until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    auto matched = [](fdds::DataWriter* w) {
      fdds::PublicationMatchedStatus st;
      return w && w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK && st.current_count > 0;
    };
    while (!(matched(frames.raw()) && matched(commands.raw()) && matched(percepts.raw())) &&
           std::chrono::steady_clock::now() < wait_until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    fmt::print("engram-test-hostile: readers matched: frames {}, commands {}, percepts {}\n", matched(frames.raw()),
               matched(commands.raw()), matched(percepts.raw()));
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    std::uint64_t i = 0;
    while (std::chrono::steady_clock::now() < end) {
      f.seq(++i);
      c.decision_seq(i);
      m.seq(i);
      p.frame_seq(i);
      frames.write(f);
      commands.write(c);
      modes.write(m);
      percepts.write(p);
      raw_frames.write(i % 2 ? lying : not_cdr);
      raw_commands.write(i % 2 ? not_cdr : lying);
      sent += 6;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    raw_frames.close();
    raw_commands.close();
  }
  fmt::print("engram-test-hostile: sent {} bad samples\n", sent);
  return 0;
}
