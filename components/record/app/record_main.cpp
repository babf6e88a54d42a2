// engram-record: records engram's topics (and ROS 2's rt/cmd_vel, rt/<image>)
// to an MCAP file that Foxglove and the mcap tools open: each sample's CDR
// bytes as they came off the wire, engram's types with their IDL as an
// "omgidl" schema, the ROS 2 types with "ros2msg" schemas.
//   engram-record --out FILE [--topics a,b,...] [--seconds S] [--ros2-image NAME]
//                 [--robot NAME | --all-robots]
// Default topics: everything engram publishes. Chunks are closed every
// second (or 1 MB), so a recorder that is killed keeps all but the last
// second. Readers are best effort (they match every writer and never slow
// one down); a sample the recorder cannot keep up with is lost, not queued.
// Security from ENGRAM_SECURITY_DIR / ENGRAM_IDENTITY (default observer),
// domain from ENGRAM_DOMAIN, profile from ENGRAM_DDS_PROFILE.
#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>

#include "engram/runtime/cli.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/paths.hpp"
#include "engram/version.hpp"
#include "record_session.hpp"

using namespace engram;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  std::string out, topics_arg, ros_image;
  record::RobotsToRecord which;
  double seconds = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        fmt::print(stderr, "engram-record: {} needs a value\n", a);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = value();
    else if (a == "--topics") topics_arg = value();
    else if (a == "--seconds") {
      const std::string v = value();
      const auto s = parse_number(v, 0, 1e9);
      if (!s) {
        fmt::print(stderr, "engram-record: --seconds needs a number of seconds, got '{}'\n", v);
        return 2;
      }
      seconds = *s;
    }
    else if (a == "--ros2-image") ros_image = value();
    else if (a == "--robot") which.name = value();
    else if (a == "--all-robots") which.all = true;
    else if (a == "--version") {
      fmt::print("engram-record {}\n", kVersion);
      return 0;
    } else {
      fmt::print(a == "--help" ? stdout : stderr,
                 "Usage: engram-record --out FILE.mcap [--topics a,b,...] [--seconds S] [--ros2-image NAME]\n"
                 "                     [--robot NAME | --all-robots]\n"
                 "Records engram's topics (default: all of them, and rt/cmd_vel) to MCAP until Ctrl-C or S seconds.\n"
                 "One robot: NAME (env ENGRAM_ROBOT), else the one on the domain; --all-robots: every robot, each\n"
                 "channel named ROBOT/topic.\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (out.empty()) {
    fmt::print(stderr, "engram-record: --out FILE.mcap is needed\n");
    return 2;
  }
  std::vector<record::TopicSpec> all = record::known_topics(ros_image), chosen;
  if (topics_arg.empty()) {
    chosen = all;
  } else {
    std::size_t at = 0;
    while (at <= topics_arg.size()) {
      const std::size_t c = std::min(topics_arg.find(',', at), topics_arg.size());
      const std::string name = topics_arg.substr(at, c - at);
      at = c + 1;
      auto it = std::find_if(all.begin(), all.end(), [&](const record::TopicSpec& s) { return s.topic == name; });
      if (it == all.end()) {
        fmt::print(stderr, "engram-record: unknown topic '{}' (known: camera/frame, memory/percept, planner/command, ...)\n", name);
        return 2;
      }
      chosen.push_back(*it);
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const rt::DdsEnv env = rt::dds_env_or_exit("engram-record");
  if (which.all && !which.name.empty()) {
    fmt::print(stderr, "engram-record: --robot and --all-robots: give one\n");
    return 2;
  }
  if (which.name.empty() && !which.all) which.name = env.robot;
  if (!which.all && !which.name.empty()) {
    if (const std::string why = rt::robot_name_problem(which.name); !why.empty()) {
      fmt::print(stderr, "engram-record: --robot: {}\n", why);
      return 2;
    }
  }
  return record::record_topics(chosen, out, seconds, env, which, g_stop);
}
