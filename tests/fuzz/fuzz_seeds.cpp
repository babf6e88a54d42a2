// fuzz_seeds DIR: writes seed inputs that only the code can make (memory
// files of the current format, serialised DDS samples) under
// DIR/fuzz_memory_file and DIR/fuzz_samples. tests/fuzz/run.sh adds them to
// the committed corpora, so the seeds always match today's formats.
#include <fmt/core.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "engram/runtime/msgs.hpp"
#include "engram/runtime/persist.hpp"
#include "fuzz_common.hpp"

using namespace engram;
namespace fs = std::filesystem;

namespace {
void write(const fs::path& file, std::uint8_t selector, const char* data, std::size_t n) {
  std::ofstream out(file, std::ios::binary);
  out.put(static_cast<char>(selector));
  out.write(data, static_cast<std::streamsize>(n));
}

template <class PubSub, class T>
void sample(const fs::path& dir, const std::string& name, std::uint8_t selector, T& s) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&s)());
  if (!type.serialize(&s, &payload)) {
    fmt::print(stderr, "fuzz_seeds: cannot serialise {}\n", name);
    std::exit(1);
  }
  write(dir / name, selector, reinterpret_cast<const char*>(payload.data), payload.length);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    fmt::print(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path mem = fs::path(argv[1]) / "fuzz_memory_file", smp = fs::path(argv[1]) / "fuzz_samples";
  fs::create_directories(mem);
  fs::create_directories(smp);

  const float xs[5][fuzz::kDims] = {{0, 0, 0, 1, 1, 1}, {1, 0, 1, 0, 1, 0}, {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f},
                                    {0.9f, 0.1f, 0.2f, 0.3f, 0.8f, 0.7f}, {0, 1, 0, 1, 0, 1}};
  const clustering::ClustererKind kinds[3] = {clustering::ClustererKind::Bsoc, clustering::ClustererKind::Kohonen,
                                              clustering::ClustererKind::Touzet};
  for (int k = 0; k < 3; ++k) {
    auto c = fuzz::small_clusterer(kinds[k]);
    for (int r = 0; r < 8; ++r)
      for (const auto& x : xs) c->learn(x);
    const std::vector<char> p = c->serialize();
    write(mem / fmt::format("payload_{}", clustering::to_string(kinds[k])), static_cast<std::uint8_t>(fuzz::kBsocPayload + k),
          p.data(), p.size());
    if (kinds[k] == clustering::ClustererKind::Bsoc) {
      const std::string tmp = (mem / "container.tmp").string();
      if (!persist::save_atomic(tmp, "clusterer", p)) return 1;
      std::ifstream in(tmp, std::ios::binary);
      const std::vector<char> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      write(mem / "container_bsoc", fuzz::kFileContainer, file.data(), file.size());
      fs::remove(tmp);
    }
  }
  planner::MarkovChain chain(fuzz::small_chain());
  for (std::uint32_t i = 0; i + 1 < fuzz::kNodes; ++i) chain.record(i, i % 4, i + 1);
  chain.record(3, 1, 7);
  const std::vector<char> cp = chain.serialize();
  write(mem / "payload_chain", fuzz::kChainPayload, cp.data(), cp.size());

  msg::Frame f;
  f.seq(7);
  f.width(4);
  f.height(2);
  f.encoding(msg::RGB8);
  f.data(std::vector<std::uint8_t>(24, 100));
  sample<msg::FramePubSubType>(smp, "frame", 0, f);
  msg::Goal g;
  g.kind(msg::GOAL_IMAGE);
  g.width(2);
  g.height(2);
  g.encoding(msg::YUYV);
  g.image(std::vector<std::uint8_t>(8, 128));
  sample<msg::GoalPubSubType>(smp, "goal", 1, g);
  msg::Percept p;
  p.node(3);
  p.distance(0.5f);
  p.match_nodes({3, 9, 1});
  p.match_distances({0.5f, 0.75f, 2.0f});
  sample<msg::PerceptPubSubType>(smp, "percept", 2, p);
  msg::GoalNode gn;
  gn.valid(true);
  gn.node(5);
  sample<msg::GoalNodePubSubType>(smp, "goal_node", 3, gn);
  msg::NodeMerge nm;
  nm.kept(1);
  nm.removed(2);
  nm.moved(511);
  sample<msg::NodeMergePubSubType>(smp, "merge", 4, nm);
  msg::Override o;
  o.action(msg::ACTION_SPIN_LEFT);
  sample<msg::OverridePubSubType>(smp, "override", 5, o);
  msg::ModeRequest m;
  m.mode(msg::MODE_SEEK);
  sample<msg::ModeRequestPubSubType>(smp, "mode", 6, m);
  msg::ActionCommand c;
  c.action(msg::ACTION_FORWARD);
  c.decision_seq(12);
  sample<msg::ActionCommandPubSubType>(smp, "command", 7, c);
  msg::Locate l;
  l.node(4);
  sample<msg::LocatePubSubType>(smp, "locate", 8, l);
  msg::ActuatorState as;
  as.command_seq(12);
  as.done(true);
  as.has_odometry(true);
  as.odom_forward_m(0.5f);
  as.odom_turn_rad(0.0f);
  sample<msg::ActuatorStatePubSubType>(smp, "actuator_state", 9, as);
  fmt::print("fuzz_seeds: wrote seeds to {} and {}\n", mem.string(), smp.string());
  return 0;
}
