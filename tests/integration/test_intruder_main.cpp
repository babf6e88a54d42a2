// engram-test-intruder: someone on the robot's network, for the security test.
//   engram-test-intruder [--seconds S]            join, read camera/frame, and write
//        planner/command (action back, decision_seq from kMarker up) and
//        hri/override (back) at 50 Hz each
//   engram-test-intruder --commands A,B,... [--gap S]  publish planner/command
//        with each action in turn, S s apart (a scripted planner), printing
//        "sent ACTION T_MS" for each
//   engram-test-intruder --observe [--seconds S] [--ready FILE [--match-timeout S]]
//        count actuator/state samples whose command_seq is a marked one (an
//        intruder's command applied) and planner/command samples of source
//        operator (an override obeyed), all planner/command samples, and
//        memory/percept samples; with --ready, first wait (up to the match
//        timeout, 20 s) until camera/frame, actuator/state, memory/percept
//        and planner/command each delivered a sample, then create FILE and
//        count for S s
// Security from ENGRAM_SECURITY_DIR / ENGRAM_IDENTITY (none when unset),
// domain from ENGRAM_DOMAIN, profile from ENGRAM_DDS_PROFILE. Prints one line
// of key=value; exits 0, or 1 when DDS would not start.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "engram/components/messages.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/msgs.hpp"
#include "engram/runtime/cli.hpp"
#include "engram/version.hpp"
#include "test_intruder.hpp"

using namespace engram;

int main(int argc, char** argv) {
  double seconds = 5;
  bool observe = false;
  std::string script;
  double gap = 0.5;
  intruder::ObserveOptions obs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--observe") observe = true;
    else if (a == "--seconds" && i + 1 < argc && parse_number(argv[i + 1], 0, 1e6)) seconds = *parse_number(argv[++i], 0, 1e6);
    else if (a == "--ready" && i + 1 < argc) obs.ready_file = argv[++i];
    else if (a == "--match-timeout" && i + 1 < argc && parse_number(argv[i + 1], 0, 1e6)) obs.match_timeout = *parse_number(argv[++i], 0, 1e6);
    else if (a == "--commands" && i + 1 < argc) script = argv[++i];
    else if (a == "--gap" && i + 1 < argc && parse_number(argv[i + 1], 0, 1e6)) gap = *parse_number(argv[++i], 0, 1e6);
    else {
      fmt::print(stderr, "usage: engram-test-intruder [--observe [--ready FILE] [--match-timeout S] | --commands A,B,...] [--seconds S] [--gap S]\n");
      return 2;
    }
  }
  const rt::DdsEnv env = rt::dds_env_or_exit("engram-test-intruder");
  int rc = 0;
  {
    // In the robot's partition: an intruder knows the robot's name.
    auto p = rt::Participant::create(env.profile_file, "engram_local", observe ? "observer" : "intruder", env.domain,
                                     rt::security_from_env(env, observe ? "observer" : "intruder"), rt::own_robot_name(env));
    if (!p) {
      fmt::print(stderr, "engram-test-intruder: {}\n", p.error().message);
      return 1;
    }
    rt::Reader<msg::Frame> frames;
    if (auto st = frames.open(*p, "camera/frame", rt::QosPreset::Frames, rt::Delivery::Latest); !st) {
      fmt::print("frames_reader=refused\n");
    }
    if (!script.empty()) rc = intruder::run_script(*p, script, gap);
    else if (observe) {
      obs.seconds = seconds;
      rc = intruder::run_observe(*p, frames, obs);
    }
    else rc = intruder::run_intrude(*p, frames, seconds);
  }  // DDS entities go before main returns
  return rc;
}
