// engram-console's commands: each joins the robot's topics, does one thing and
// returns the exit code (0 done, 1 the robot did not answer, 2 a bad argument).
#include "console_commands.hpp"
#include "engram/runtime/cli.hpp"

#include <fmt/core.h>
#include <chrono>
#include <csignal>
#include <map>
#include <set>
#include <string_view>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cerrno>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>
#include "engram/runtime/paths.hpp"
#include "engram/components/goal_image.hpp"
#include "engram/planner/wire.hpp"
#include "engram/runtime/component.hpp"
#include "engram/version.hpp"
#include "engram/runtime/topics.hpp"
#include "engram/runtime/file_transfer.hpp"
#include "engram/runtime/link_health.hpp"

using namespace engram;
using Clock = std::chrono::steady_clock;

namespace engram::console {

const char* const kUsage =
    "Usage: engram-console COMMAND [options]\n"
    "  goal --image FILE | --node N | --here | --clear   show the robot where to go\n"
    "  override ACTION        replace the robot's next action (forward, spin_left, spin_right, back, stop)\n"
    "    --wait               wait until the actuator applied it; print the round trip\n"
    "  drive ACTION [--seconds S] [--rate HZ]   hold-to-move: overrides at HZ (20) for S s (or until Ctrl-C), then stop\n"
    "  locate --node N        tell the robot where it is (the answer to an 'ambiguous' help request)\n"
    "  mode idle|explore|seek|teleop [--learn on|off]\n"
    "  watch [--json] [--seconds S]   print help requests, goals reached, commands, health (--json: also when the actuator applied each command)\n"
    "  status [--json] [--timeout S]   one snapshot of every component's health, with the end-to-end and per-hop latency (exit 1 if one is missing)\n"
    "  robots [--json] [--timeout S]   the robots on the domain: components, health, mode, goal, last command\n"
    "  map copy --from A --to B   A's memory and chain (or map) to B, which starts again with them\n"
    "    [--chunks N] [--flip-byte N]   (tests: stop after N chunks; send one byte flipped)\n"
    "Options: --robot NAME (the robot to speak to; env ENGRAM_ROBOT; default: the one robot on the domain,\n"
    "  several: they are listed and the console exits 2), --profile FILE (Fast DDS XML), --domain N,\n"
    "  --security-dir DIR (DDS Security, from deploy/make-certs.sh; env ENGRAM_SECURITY_DIR),\n"
    "  --identity NAME (its identity in DIR; env ENGRAM_IDENTITY; default console)\n";

int usage_error(const std::string& msg) {
  fmt::print(stderr, "engram-console: {}\n{}", msg, kUsage);
  return 2;
}


std::uint64_t unique_seq() { return static_cast<std::uint64_t>(rt::realtime_ns()); }

// Waits until `expected` readers matched (hri/mode has two: clustering and
// planner; a sample written before one of them matched would never reach it
// once this short-lived process is gone). Under load discovery can take
// seconds, so waiting for a count to settle is not enough. After the
// expected count, or if it never comes (an older robot with fewer readers),
// it also waits until the count has stayed the same for half a second, for
// extra readers (a web console). False only when no reader matched at all.
template <typename W>
bool wait_matched(W& w, double seconds, int expected = 1) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end && w.matched() < expected) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (w.matched() == 0) return false;
  int last = w.matched();
  auto stable_since = Clock::now();
  const auto settle_end = Clock::now() + std::chrono::seconds(3);
  while (Clock::now() < settle_end && Clock::now() - stable_since < std::chrono::milliseconds(500)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const int now = w.matched();
    if (now != last) {
      last = now;
      stable_since = Clock::now();
    }
  }
  return true;
}

// Reliable writes: the reader may match us a little after we matched it, and
// a sample sent in between is only delivered once it has; so stay until
// every matched reader acknowledged, before the participant goes away.
template <typename W>
bool acknowledged(W& w) {
  return w.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)) == ReturnCode_t::RETCODE_OK;
}

// hri/override's writer, once the planner listens: 0, else 1 (it cannot be
// made) or kNobodyListening (said why).
int open_override_writer(rt::Participant& p, rt::Writer<msg::Override>& w) {
  if (auto st = w.open(p, rt::topics::kOverride); !st) {
    fmt::print(stderr, "engram-console: {}\n", st.error().message);
    return 1;
  }
  if (!wait_matched(w, kMatchWaitS)) {
    fmt::print(stderr, "engram-console: no engram-planner is listening on hri/override\n");
    return kNobodyListening;
  }
  return 0;
}

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_sig(int) { g_stop = 1; }

int cmd_goal(rt::Participant& p, const Opts& o) {
  msg::Goal g;
  g.goal_seq(unique_seq());
  if (o.kv.count("image")) {
    const std::string file = o.kv.at("image");
    auto img = components::load_goal_image(file);
    if (!img) {
      fmt::print(stderr, "engram-console: {}\n", img.error().message);
      return 2;
    }
    const cv::Mat& rgb = img.value();
    g.kind(msg::GOAL_IMAGE);
    g.width(static_cast<std::uint32_t>(rgb.cols));
    g.height(static_cast<std::uint32_t>(rgb.rows));
    g.encoding(msg::RGB8);
    g.image().assign(rgb.data, rgb.data + rgb.total() * 3);
  } else if (o.kv.count("node")) {
    try {
      const long n = std::stol(o.kv.at("node"));
      if (n < 0) throw std::out_of_range("negative");
      g.kind(msg::GOAL_NODE);
      g.node(static_cast<std::uint32_t>(n));
    } catch (const std::exception&) {
      return usage_error("--node needs a node number, got '" + o.kv.at("node") + "'");
    }
  } else if (o.kv.count("here")) {
    g.kind(msg::GOAL_CURRENT_VIEW);
  } else if (o.kv.count("clear")) {
    g.kind(msg::GOAL_CLEAR);
  } else {
    return usage_error("goal needs --image FILE, --node N, --here or --clear");
  }
  rt::Writer<msg::Goal> w;
  rt::Reader<msg::GoalNode> answers;
  if (auto st = w.open(p, rt::topics::kGoal); !st) return usage_error(st.error().message);
  if (auto st = answers.open(p, rt::topics::kGoalNode, rt::Delivery::Queue, 16); !st) return 1;
  if (!wait_matched(w, kMatchWaitS)) {
    fmt::print(stderr, "engram-console: no engram-clustering is listening on hri/goal (is the robot running?)\n");
    return kNobodyListening;
  }
  w.write(g);
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < end) {
    answers.wait(100'000'000);
    while (msg::GoalNode* a = answers.front()) {
      if (a->goal_seq() == g.goal_seq()) {
        if (!a->valid()) {
          fmt::print(g.kind() == msg::GOAL_CLEAR ? stdout : stderr, "{}\n",
                     g.kind() == msg::GOAL_CLEAR ? "goal cleared" : "the memory has no node for this goal (yet)");
          return g.kind() == msg::GOAL_CLEAR ? 0 : 1;
        }
        fmt::print("goal set: node {} (distance {:.3f}), goal {}\n", a->node(), a->distance(), a->goal_seq());
        return 0;
      }
      answers.pop();
    }
  }
  // Matched but silent, one way or the other (a secure link can start so):
  // the same goal again is harmless, so once more on a new
  // participant.
  fmt::print(stderr, "engram-console: the goal was sent but engram-clustering did not answer within 5 s\n");
  return kNobodyListening;
}

// One reliable command sample to engram-planner, acknowledged: 0, else 1
// or kNobodyListening (said why).
template <typename T>
int send_to_planner(rt::Participant& p, const rt::Topic<T>& topic, const T& sample) {
  rt::Writer<T> w;
  if (auto st = w.open(p, topic); !st) {
    fmt::print(stderr, "engram-console: {}\n", st.error().message);
    return 1;
  }
  if (!wait_matched(w, kMatchWaitS)) {
    fmt::print(stderr, "engram-console: no engram-planner is listening on {}\n", topic.name);
    return kNobodyListening;
  }
  w.write(sample);
  if (!acknowledged(w)) {
    fmt::print(stderr, "engram-console: engram-planner did not acknowledge {} within 5 s\n", topic.name);
    return 1;
  }
  return 0;
}

// A whole number or decimal in [lo, hi], all of `text`; nullopt otherwise.

// The value of a numeric option checked by check_numbers(), or `def`.
double num_arg(const Opts& o, const char* name, double def) {
  if (!o.kv.count(name)) return def;
  return parse_number(o.kv.at(name), -1e300, 1e300).value_or(def);
}

// Every numeric option, checked before joining the network: a bad one is a
// usage error naming it (exit 2), not an abort (ENGRAM_DOMAIN: rt::read_dds_env).
std::optional<std::string> check_numbers(const Opts& o) {
  struct Rule {
    const char* name;
    double lo, hi;
    const char* what;
  };
  static const Rule rules[] = {{"timeout", 0.0, 86400.0, "a number of seconds from 0 to 86400"},
                               {"seconds", 0.0, 1e7, "a number of seconds, 0 or more"},
                               {"rate", 0.1, 1000.0, "a rate in Hz from 0.1 to 1000"},
                               {"domain", 0.0, 232.0, "a DDS domain id from 0 to 232"},
                               {"chunks", 1.0, 1e9, "a number of chunks, 1 or more"},
                               {"flip-byte", 0.0, 1e12, "a byte offset, 0 or more"}};
  for (const Rule& r : rules) {
    if (!o.kv.count(r.name)) continue;
    const auto v = parse_number(o.kv.at(r.name), r.lo, r.hi);
    const std::string n = r.name;
    if (!v || ((n == "domain" || n == "chunks" || n == "flip-byte") && *v != std::floor(*v)))
      return fmt::format("--{} needs {}, got '{}'", r.name, r.what, o.kv.at(r.name));
  }
  return std::nullopt;
}

// The node number of --node, or -1 when it is not one.
long node_arg(const Opts& o) {
  try {
    std::size_t used = 0;
    const long n = std::stol(o.kv.at("node"), &used);
    return used == o.kv.at("node").size() && n >= 0 ? n : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

int cmd_locate(rt::Participant& p, const Opts& o) {
  if (!o.kv.count("node")) return usage_error("locate needs --node N");
  const long n = node_arg(o);
  if (n < 0) return usage_error("--node needs a node number, got '" + o.kv.at("node") + "'");
  // The memory's size comes with every percept: refuse a node it does not have.
  rt::Reader<msg::Percept> percepts;
  if (auto st = percepts.open(p, rt::topics::kPercept, rt::Delivery::Latest, 1, {},
                              [](msg::Percept& pc) { components::reserve(pc); });
      !st) {
    return 1;
  }
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < end && percepts.read_latest() == rt::ReadStatus::NoData)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (percepts.read_latest() == rt::ReadStatus::NoData) {
    fmt::print(stderr, "engram-console: no memory/percept within 5 s, so the node cannot be checked (is engram-clustering running?)\n");
    return 1;
  }
  const std::uint32_t count = percepts.latest().node_count();
  if (static_cast<std::uint64_t>(n) >= count) {
    fmt::print(stderr, "engram-console: node {} is unknown: the memory has {} nodes (0 to {})\n", n, count,
               count ? count - 1 : 0);
    return 2;
  }
  msg::Locate l;
  l.seq(unique_seq());
  l.node(static_cast<std::uint32_t>(n));
  if (const int rc = send_to_planner<msg::Locate>(p, rt::topics::kLocate, l); rc != 0) return rc;
  fmt::print("located: the robot is at node {}\n", n);
  return 0;
}

// override --wait: until the planner's and the actuator's writers deliver
// here, then what came before is dropped.
void wait_for_links(rt::Reader<msg::ActionCommand>& cmds, rt::Reader<msg::ActuatorState>& states) {
  for (int i = 0; i < 100 && (cmds.matched() == 0 || states.matched() == 0); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // These readers having matched does not mean the planner's and the
  // actuator's writers have matched them: with DDS Security that side
  // waits for its own exchange of keys, and until then their samples are
  // not sent here (a command decided in between would never be seen). A
  // moving robot reports every decision and every action it finishes:
  // wait (up to 10 s: a lost handshake message is resent every 500 ms,
  // and under load several in a row have been lost) for one of each, so
  // the round trip is timed over links that work. A robot standing still
  // reports nothing until the override moves it. What came before the
  // override is then dropped.
  const auto links_end = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < links_end && !(cmds.front() && states.front())) {
    if (!cmds.front()) cmds.wait(50'000'000);
    else states.wait(50'000'000);
  }
  while (cmds.front()) cmds.pop();
  while (states.front()) states.pop();
}

// What override --wait saw: the operator commands of the override's action,
// when the planner decided it and when the actuator applied it.
struct OverrideSeen {
  std::uint64_t seq = 0;
  int operator_cmds = 0;
  double planner_ms = -1, actuator_ms = -1;
};

OverrideSeen watch_override(rt::Reader<msg::ActionCommand>& cmds, rt::Reader<msg::ActuatorState>& states, const msg::Override& ov,
                            Clock::time_point t0, double timeout) {
  OverrideSeen seen;
  auto& [seq, operator_cmds, planner_ms, actuator_ms] = seen;
  auto ms_since = [&] { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); };
  // After the first operator command, watch a little longer to count repeats.
  while (ms_since() < timeout * 1000 && !(actuator_ms >= 0 && ms_since() > actuator_ms + 500)) {
    cmds.wait(5'000'000);
    while (msg::ActionCommand* c = cmds.front()) {
      if (c->source() == msg::SOURCE_OPERATOR && c->action() == ov.action()) {
        if (++operator_cmds == 1) {
          seq = c->decision_seq();
          planner_ms = ms_since();
        }
      }
      cmds.pop();
    }
    while (msg::ActuatorState* s2 = states.front()) {
      // actuator/state is best effort: the state of this very command may be
      // lost on the way, and a later one (seqs only grow) says it was applied too.
      if (seq != 0 && s2->command_seq() >= seq && s2->command_seq() - seq < 1'000'000'000 && actuator_ms < 0)
        actuator_ms = ms_since();
      states.pop();
    }
  }
  return seen;
}

int cmd_override(rt::Participant& p, const Opts& o) {
  if (o.pos.size() != 1) return usage_error("override needs one ACTION");
  planner::Action a;
  if (!planner::parse_action(o.pos[0], a)) {
    fmt::print(stderr, "engram-console: unknown action '{}' (forward, spin_left, spin_right, back, stop)\n", o.pos[0]);
    return 2;
  }
  msg::Override ov;
  ov.seq(unique_seq());
  ov.action(components::to_msg(a));
  const bool wait = o.kv.count("wait") > 0;
  // --wait: watch the planner's commands and the actuator's state, so the
  // operator learns that the override was applied, once, and how long the
  // round trip took (console -> planner -> actuator -> console).
  rt::Reader<msg::ActionCommand> cmds;
  rt::Reader<msg::ActuatorState> states;
  if (wait && (!cmds.open(p, rt::topics::kCommand, rt::Delivery::Queue, 512) ||
               !states.open(p, rt::topics::kActuatorState.name, rt::QosPreset::Status, rt::Delivery::Queue, 512))) {
    return 1;
  }
  if (wait) {
    wait_for_links(cmds, states);
  }
  if (!wait) {
    if (const int rc = send_to_planner<msg::Override>(p, rt::topics::kOverride, ov); rc != 0) return rc;
    fmt::print("override sent: {} (one decision cycle)\n", planner::to_string(a));
    return 0;
  }
  // The writer lives until the effect is seen (no acknowledgement wait: it
  // comes with the next heartbeat, up to 100 ms later).
  rt::Writer<msg::Override> w;
  if (const int rc = open_override_writer(p, w); rc != 0) return rc;
  const auto t0 = Clock::now();
  w.write(ov);
  const double timeout = num_arg(o, "timeout", 3.0);
  const OverrideSeen seen = watch_override(cmds, states, ov, t0, timeout);
  const auto& [seq, operator_cmds, planner_ms, actuator_ms] = seen;
  if (planner_ms < 0) {
    fmt::print(stderr, "engram-console: the planner made no operator command of {} within {} s\n", planner::to_string(a), timeout);
    return 1;
  }
  if (actuator_ms < 0) {
    fmt::print(stderr, "engram-console: the planner decided {} (command {}) but the actuator did not report it within {} s\n",
               planner::to_string(a), seq, timeout);
    return 1;
  }
  fmt::print("override applied: {} as command {}; round trip: planner {:.2f} ms, actuator {:.2f} ms; operator commands {}\n",
             planner::to_string(a), seq, planner_ms, actuator_ms, operator_cmds);
  return operator_cmds == 1 ? 0 : 1;
}

// Hold-to-move: one override every 1/rate s while held (--seconds, or until
// Ctrl-C), then a stop. Each override moves the robot for one decision
// cycle, so when the overrides stop arriving (the key released, the console
// killed, the link cut) the planner stops the robot at its next cycle, and
// the actuator's watchdog stops it if nothing arrives at all.
int cmd_drive(rt::Participant& p, const Opts& o) {
  if (o.pos.size() != 1) return usage_error("drive needs one ACTION");
  planner::Action a;
  if (!planner::parse_action(o.pos[0], a)) {
    fmt::print(stderr, "engram-console: unknown action '{}' (forward, spin_left, spin_right, back, stop)\n", o.pos[0]);
    return 2;
  }
  const double seconds = num_arg(o, "seconds", 0);
  const double rate = num_arg(o, "rate", 20.0);
  if (!(rate > 0 && rate <= 1000)) return usage_error("--rate is in (0, 1000] overrides per second");
  rt::Writer<msg::Override> w;
  if (const int rc = open_override_writer(p, w); rc != 0) return rc;
  std::signal(SIGINT, on_sig);
  std::signal(SIGTERM, on_sig);
  msg::Override ov;
  ov.action(components::to_msg(a));
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  const auto gap = std::chrono::duration<double>(1.0 / rate);
  std::uint64_t sent = 0;
  while (!g_stop && (seconds <= 0 || Clock::now() < end)) {
    ov.seq(unique_seq());
    w.write(ov);
    ++sent;
    std::this_thread::sleep_for(gap);
  }
  ov.seq(unique_seq());
  ov.action(msg::ACTION_STOP);
  w.write(ov);
  (void)acknowledged(w);
  fmt::print("drove {} ({} overrides), then stop\n", planner::to_string(a), sent);
  return 0;
}

int cmd_mode(rt::Participant& p, const Opts& o) {
  if (o.pos.size() != 1) return usage_error("mode needs one of idle, explore, seek, teleop");
  msg::ModeRequest r;
  r.seq(unique_seq());
  const std::string m = o.pos[0];
  if (m == "idle") r.mode(msg::MODE_IDLE);
  else if (m == "explore") r.mode(msg::MODE_EXPLORE);
  else if (m == "seek") r.mode(msg::MODE_SEEK);
  else if (m == "teleop") r.mode(msg::MODE_TELEOP);
  else return usage_error("unknown mode '" + m + "'");
  const std::string learn = o.kv.count("learn") ? o.kv.at("learn") : "on";
  if (learn != "on" && learn != "off") return usage_error("--learn takes on or off");
  r.learning(learn == "on");
  rt::Writer<msg::ModeRequest> w;
  if (auto st = w.open(p, rt::topics::kMode); !st) return 1;
  if (!wait_matched(w, kMatchWaitS / 1.5, 2)) {
    fmt::print(stderr, "engram-console: nobody is listening on hri/mode (is the robot running?)\n");
    return kNobodyListening;
  }
  w.write(r);
  if (!acknowledged(w)) {
    // Matched but silent (a secure link can start so): the same request
    // again is harmless, so once more on a new participant.
    fmt::print(stderr, "engram-console: the mode request was not acknowledged within 5 s\n");
    return kNobodyListening;
  }
  fmt::print("mode {} (learning {})\n", m, learn);
  return 0;
}

const std::vector<std::string> kComponents{"camera", "clustering", "planner", "actuator"};

int cmd_watch(rt::Participant& p, const Opts& o) {
  const double seconds = num_arg(o, "seconds", 0);
  rt::Reader<msg::HelpRequest> help;
  rt::Reader<msg::ActionCommand> cmds;
  rt::Reader<msg::ActuatorState> states;
  std::vector<std::unique_ptr<rt::Reader<msg::Health>>> health;
  if (!help.open(p, rt::topics::kHelp, rt::Delivery::Queue, 64) ||
      !cmds.open(p, rt::topics::kCommand, rt::Delivery::Queue, 256) ||
      !states.open(p, rt::topics::kActuatorState, rt::Delivery::Queue, 256))
    return 1;
  std::uint64_t last_applied_seq = 0;  // each command's first state with applied_ns says when the body took it
  for (const auto& c : kComponents) {
    health.push_back(std::make_unique<rt::Reader<msg::Health>>());
    if (!health.back()->open(p, "health/" + c, rt::QosPreset::Status, rt::Delivery::Queue, 8)) return 1;
  }
  std::signal(SIGINT, on_sig);
  std::signal(SIGTERM, on_sig);
  // A watch runs for long: its links heal as a component's do, recreating a
  // silent reader again rather than exiting (engram/runtime/link_health.hpp).
  rt::LinkHealer healer;
  healer.open(p, "console", rt::LinkHealer::Options{true, 3.0, 3, false}, "engram-console");
  std::string heal_why;
  auto next_heal = Clock::now() + std::chrono::seconds(1);
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (!g_stop && (seconds <= 0 || Clock::now() < end)) {
    cmds.wait(50'000'000);
    if (Clock::now() >= next_heal) {
      next_heal = Clock::now() + std::chrono::seconds(1);
      healer.check(rt::monotonic_ns(), heal_why);
    }
    while (msg::HelpRequest* h = help.front()) {
      if (o.json)
        fmt::print("{{\"event\": \"help\", \"reason\": \"{}\", \"node\": {}, \"goal\": {}, \"steps\": {}, \"estimate\": {}}}\n",
                   components::help_name(h->reason()), h->current_node(), h->goal_node(), h->steps_taken(), h->estimate());
      else
        fmt::print("HELP  {}: at node {}, goal node {}, {} steps taken of {} estimated\n",
                   components::help_name(h->reason()), h->current_node(), h->goal_node(), h->steps_taken(), h->estimate());
      if (h->reason() == msg::HELP_AMBIGUOUS) {
        std::string c;
        for (std::size_t k = 0; k < h->nodes().size() && k < h->probabilities().size(); ++k)
          c += fmt::format("{}node {} ({:.0f}%)", k ? ", " : "", h->nodes()[k], 100.0 * h->probabilities()[k]);
        fmt::print("{}      where am I? {}; answer with: engram-console locate --node N\n", o.json ? "# " : "", c);
      }
      if (h->reason() == msg::HELP_AMBIGUOUS_GOAL) {
        const auto name = [](std::uint32_t n) { return n == 0xFFFFFFFFu ? std::string("?") : std::to_string(n); };
        std::string c;
        for (std::size_t k = 0; k < h->nodes().size() && k < h->probabilities().size(); ++k) {
          const bool beside = k < h->left_nodes().size() && k < h->right_nodes().size();
          c += fmt::format("{}node {} ({:.0f}%{})", k ? ", " : "", h->nodes()[k], 100.0 * h->probabilities()[k],
                           beside ? fmt::format(", beside it {} left and {} right", name(h->left_nodes()[k]), name(h->right_nodes()[k])) : "");
        }
        fmt::print("{}      which place? {}; answer with: engram-console goal --node N\n", o.json ? "# " : "", c);
      }
      help.pop();
    }
    while (msg::ActionCommand* c = cmds.front()) {
      planner::Action a = planner::Action::Stop;
      components::from_msg(c->action(), a);
      if (c->goal_reached()) {
        if (o.json)
          fmt::print("{{\"event\": \"goal_reached\", \"node\": {}, \"decision\": {}, \"goal_seq\": {}}}\n", c->node(), c->decision_seq(),
                     c->goal_seq());
        else fmt::print("GOAL  {} reached at node {}\n", c->goal_seq(), c->node());
      }
      if (o.json)
        fmt::print("{{\"event\": \"command\", \"t_ms\": {}, \"decided_ms\": {}, \"decision\": {}, \"action\": \"{}\", \"source\": \"{}\", \"node\": {}, \"frame\": {}, \"plan_length\": {}}}\n",
                   rt::realtime_ns() / 1'000'000, c->decided_ns() / 1'000'000, c->decision_seq(), planner::to_string(a),
                   components::source_name(c->source()), c->node(), c->frame_seq(), c->plan_length());
      else if (a != planner::Action::Stop || c->source() == msg::SOURCE_OPERATOR)
        fmt::print("CMD   #{} {} ({}) at node {}, plan {}\n", c->decision_seq(), planner::to_string(a),
                   components::source_name(c->source()), c->node(), c->plan_length());
      cmds.pop();
    }
    while (msg::ActuatorState* st = states.front()) {
      if (o.json && st->applied_ns() > 0 && st->command_seq() != last_applied_seq && !st->watchdog_stop()) {
        last_applied_seq = st->command_seq();
        planner::Action a = planner::Action::Stop;
        components::from_msg(st->action(), a);
        fmt::print("{{\"event\": \"applied\", \"decision\": {}, \"action\": \"{}\", \"applied_ms\": {}}}\n", st->command_seq(),
                   planner::to_string(a), st->applied_ns() / 1'000'000);
      }
      states.pop();
    }
    for (auto& r : health) {
      while (msg::Health* h = r->front()) {
        if (o.json)
          fmt::print("{{\"event\": \"health\", \"component\": \"{}\", \"cycles\": {}, \"deadline_misses\": {}, \"exec_p99_us\": {:.1f}, \"wake_p99_us\": {:.1f}, \"status\": \"{}\"}}\n",
                     h->name().to_string(), h->cycles(), h->deadline_misses(), h->exec_p99_us(), h->wake_p99_us(), h->status().to_string());
        else
          fmt::print("HLTH  {:<10} {} cycles, {} misses, exec p99 {:.0f} us: {}\n", h->name().to_string(), h->cycles(),
                     h->deadline_misses(), h->exec_p99_us(), h->status().to_string());
        r->pop();
      }
    }
    std::fflush(stdout);
  }
  return 0;
}

int cmd_status(rt::Participant& p, const Opts& o) {
  const double timeout = num_arg(o, "timeout", 3.0);
  std::vector<std::unique_ptr<rt::Reader<msg::Health>>> readers;
  for (const auto& c : kComponents) {
    readers.push_back(std::make_unique<rt::Reader<msg::Health>>());
    if (!readers.back()->open(p, "health/" + c, rt::QosPreset::Status, rt::Delivery::Latest)) return 1;
  }
  std::vector<bool> got(kComponents.size(), false);
  const auto end = Clock::now() + std::chrono::duration<double>(timeout);
  while (Clock::now() < end && std::count(got.begin(), got.end(), true) < static_cast<long>(got.size())) {
    for (std::size_t i = 0; i < readers.size(); ++i)
      if (readers[i]->read_latest() == rt::ReadStatus::NewData) got[i] = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (o.json) {
    // One JSON object: every component's figures, for scripts (tests/bench/e2e.sh).
    std::string out = "{";
    int missing = 0;
    for (std::size_t i = 0; i < readers.size(); ++i) {
      if (i) out += ", ";
      if (!got[i]) {
        out += fmt::format("\"{}\": null", kComponents[i]);
        ++missing;
        continue;
      }
      const msg::Health& h = readers[i]->latest();
      std::string hops;
      for (std::size_t k = 0; k < std::min(h.hop_p50_us().size(), h.hop_p99_us().size()); ++k)
        hops += fmt::format("{}{{\"p50\": {:.1f}, \"p99\": {:.1f}}}", k ? ", " : "", h.hop_p50_us()[k], h.hop_p99_us()[k]);
      out += fmt::format(
          "\"{}\": {{\"state\": {}, \"period_us\": {:.0f}, \"cycles\": {}, \"deadline_misses\": {}, \"exec_p99_us\": {:.1f}, "
          "\"wake_p99_us\": {:.1f}, \"rejected\": {}, \"queue_drops\": {}, \"e2e_us\": {{\"p50\": {:.1f}, \"p99\": {:.1f}, "
          "\"max\": {:.1f}, \"count\": {}}}, \"hops_us\": [{}]}}",
          kComponents[i], h.state(), h.period_us(), h.cycles(), h.deadline_misses(), h.exec_p99_us(), h.wake_p99_us(),
          h.rejected(), h.queue_drops(), h.e2e_p50_us(), h.e2e_p99_us(), h.e2e_max_us(), h.e2e_count(), hops);
    }
    fmt::print("{}}}\n", out);
    return missing ? 1 : 0;
  }
  fmt::print("{:<11} {:>6} {:>9} {:>8} {:>10} {:>10} {:>10} {:>8}  {}\n", "component", "state", "period_us", "cycles",
             "misses", "exec_p99", "wake_p99", "rejected", "status");
  int missing = 0;
  static const char* states[] = {"unconf", "inactive", "active", "final"};
  for (std::size_t i = 0; i < readers.size(); ++i) {
    if (!got[i]) {
      fmt::print("{:<11} MISSING (no health/{} within {:.1f} s)\n", kComponents[i], kComponents[i], timeout);
      ++missing;
      continue;
    }
    const msg::Health& h = readers[i]->latest();
    fmt::print("{:<11} {:>6} {:>9.0f} {:>8} {:>10} {:>8.1f}us {:>8.1f}us {:>8}  {}\n", kComponents[i], states[h.state() & 3],
               h.period_us(), h.cycles(), h.deadline_misses(), h.exec_p99_us(), h.wake_p99_us(), h.rejected(),
               h.status().to_string());
  }
  // The actuator's end-to-end figures, total and per hop.
  for (std::size_t i = 0; i < readers.size(); ++i) {
    if (!got[i] || readers[i]->latest().e2e_count() == 0) continue;
    const msg::Health& h = readers[i]->latest();
    fmt::print("\nend to end, frame capture -> command applied ({} commands): p50 {:.1f}us  p99 {:.1f}us  max {:.1f}us\n",
               h.e2e_count(), h.e2e_p50_us(), h.e2e_p99_us(), h.e2e_max_us());
    static const char* hops[msg::HOPS] = {"capture -> clustering took it", "clustering (features, memory)",
                                          "percept -> planner took it", "planner (belief, plan)", "decision -> actuator applied it"};
    const std::size_t n = std::min<std::size_t>({h.hop_p50_us().size(), h.hop_p99_us().size(), msg::HOPS});
    for (std::size_t k = 0; k < n; ++k)
      fmt::print("  hop {} {:<32} p50 {:>8.1f}us  p99 {:>8.1f}us\n", k, hops[k], h.hop_p50_us()[k], h.hop_p99_us()[k]);
  }
  return missing ? 1 : 0;
}


namespace {

// One robot's state at a glance, from its health, plan and actuator topics.
struct RobotGlance {
  std::string name;
  std::set<std::string> programs;
  std::map<std::string, std::string> health;  // component -> "ok" or what is wrong
  std::string mode = "?";
  bool localising = false;  // finding where it is before it takes its goal
  long goal_node = -1;  // -1: no goal
  double command_age_s = -1;  // -1: no command seen in the window
  std::string action;
};

std::string json_escape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) o += c;
  }
  return o;
}

Result<RobotGlance> glance(rt::Participant& p, const rt::RobotSeen& seen, double seconds) {
  RobotGlance g;
  g.name = seen.name;
  g.programs = seen.programs;
  std::vector<std::unique_ptr<rt::Reader<msg::Health>>> health;
  for (const auto& c : kComponents) {
    health.push_back(std::make_unique<rt::Reader<msg::Health>>());
    if (auto st = health.back()->open(p, "health/" + c, rt::QosPreset::Status, rt::Delivery::Latest); !st) return st.error();
  }
  rt::Reader<msg::PlanView> plan;
  rt::Reader<msg::ActuatorState> state;
  if (auto st = plan.open(p, rt::topics::kPlan, rt::Delivery::Latest); !st) return st.error();
  if (auto st = state.open(p, rt::topics::kActuatorState, rt::Delivery::Latest); !st) return st.error();
  std::vector<bool> got(kComponents.size(), false);
  bool have_plan = false;
  std::int64_t last_applied_ns = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    for (std::size_t i = 0; i < health.size(); ++i)
      if (health[i]->read_latest() == rt::ReadStatus::NewData) got[i] = true;
    if (plan.read_latest() == rt::ReadStatus::NewData) have_plan = true;
    if (state.read_latest() == rt::ReadStatus::NewData) {
      last_applied_ns = state.latest().applied_ns();
      planner::Action a = planner::Action::Stop;
      components::from_msg(state.latest().action(), a);
      g.action = planner::to_string(a);
    }
    if (std::count(got.begin(), got.end(), true) == static_cast<long>(got.size()) && have_plan && last_applied_ns) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (std::size_t i = 0; i < health.size(); ++i) {
    if (!got[i]) {
      g.health[kComponents[i]] = "missing";
      continue;
    }
    const msg::Health& h = health[i]->latest();
    g.health[kComponents[i]] = h.state() == 2 ? (h.deadline_misses() ? fmt::format("ok, {} misses", h.deadline_misses()) : "ok")
                                              : fmt::format("state {}", h.state());
    if (kComponents[i] == "planner") {
      const std::string st = h.status().to_string();
      if (st.rfind("mode ", 0) == 0) g.mode = st.substr(5, st.find(',') - 5);
      static constexpr std::string_view kLocalising = " (localising)";
      if (g.mode.size() > kLocalising.size() && g.mode.ends_with(kLocalising)) {
        g.localising = true;
        g.mode.resize(g.mode.size() - kLocalising.size());
      }
    }
  }
  if (have_plan && plan.latest().goal_node() != 0xFFFFFFFFu) g.goal_node = plan.latest().goal_node();
  if (last_applied_ns) g.command_age_s = std::max(0.0, static_cast<double>(rt::realtime_ns() - last_applied_ns) / 1e9);
  return g;
}

}  // namespace

int cmd_robots(const rt::RobotDirectory& dir, const ParticipantFor& participant_for, int domain, const Opts& o) {
  const double timeout = num_arg(o, "timeout", 2.0);
  const auto seen = dir.wait({}, static_cast<std::int64_t>(timeout * 1e9), 500'000'000);
  std::vector<RobotGlance> glances;
  int rc = 0;
  for (const auto& r : seen) {
    auto p = participant_for(r.name);
    if (!p) {
      fmt::print(stderr, "engram-console: robot {}: {}\n", r.name, p.error().message);
      rc = 1;
      continue;
    }
    auto g = glance(*p, r, timeout);
    if (!g) {
      fmt::print(stderr, "engram-console: robot {}: {}\n", r.name, g.error().message);
      rc = 1;
      continue;
    }
    glances.push_back(std::move(g).value());
  }
  if (o.json) {
    std::string out = "[";
    for (std::size_t i = 0; i < glances.size(); ++i) {
      const RobotGlance& g = glances[i];
      std::string progs, health;
      for (const auto& p : g.programs) progs += fmt::format("{}\"{}\"", progs.empty() ? "" : ", ", json_escape(p));
      for (const auto& [c, h] : g.health) health += fmt::format("{}\"{}\": \"{}\"", health.empty() ? "" : ", ", c, json_escape(h));
      out += fmt::format("{}{{\"name\": \"{}\", \"programs\": [{}], \"health\": {{{}}}, \"mode\": \"{}\", \"localising\": {}, \"goal_node\": {}, "
                         "\"command_age_s\": {}, \"action\": \"{}\"}}",
                         i ? ", " : "", g.name, progs, health, json_escape(g.mode), g.localising, g.goal_node < 0 ? "null" : std::to_string(g.goal_node),
                         g.command_age_s < 0 ? "null" : fmt::format("{:.2f}", g.command_age_s), g.action);
    }
    fmt::print("{}]\n", out);
    return rc;
  }
  if (glances.empty()) {
    fmt::print("no robots on DDS domain {} (none seen within {:.1f} s)\n", domain, timeout);
    return rc;
  }
  fmt::print("{:<16} {:<8} {:<6} {:<14} {:<40} {}\n", "robot", "mode", "goal", "last command", "health", "programs");
  for (const RobotGlance& g : glances) {
    std::string health, progs;
    for (const auto& [c, h] : g.health) health += fmt::format("{}{} {}", health.empty() ? "" : ", ", c, h);
    for (const auto& p : g.programs) progs += (progs.empty() ? "" : " ") + p;
    const std::string cmd = g.command_age_s < 0 ? "none" : fmt::format("{} {:.1f}s ago", g.action, g.command_age_s);
    fmt::print("{:<16} {:<8} {:<6} {:<14} {:<40} {}\n", g.name, g.localising ? g.mode + "*" : g.mode, g.goal_node < 0 ? "-" : std::to_string(g.goal_node), cmd,
               health, progs);
  }
  if (std::any_of(glances.begin(), glances.end(), [](const RobotGlance& g) { return g.localising; }))
    fmt::print("(mode*: finding where it is before it takes its goal)\n");
  return rc;
}

int cmd_map_copy(const rt::RobotDirectory& dir, const ParticipantFor& participant_for, int domain, const Opts& o) {
  if (o.pos.size() != 1 || o.pos[0] != "copy") return usage_error("map needs 'copy'");
  if (!o.kv.count("from") || !o.kv.count("to")) return usage_error("map copy needs --from ROBOT and --to ROBOT");
  const std::string from = o.kv.at("from"), to = o.kv.at("to");
  if (from == to) return usage_error("map copy: --from and --to name the same robot");
  for (const auto& r : {from, to}) {
    auto c = rt::choose_robot(dir, r, true, 3'000'000'000, domain);
    if (!c) {
      fmt::print(stderr, "engram-console: {}\n", c.error().message);
      return 2;
    }
  }
  auto a = participant_for(from), b = participant_for(to);
  if (!a || !b) {
    fmt::print(stderr, "engram-console: {}\n", (!a ? a : b).error().message);
    return 1;
  }
  rt::PushOptions opt;
  opt.max_chunks = static_cast<std::size_t>(num_arg(o, "chunks", 0));
  opt.flip_byte = static_cast<std::int64_t>(num_arg(o, "flip-byte", -1));
  opt.say = [](const std::string& m) { fmt::print("{}\n", m); };
  struct Part {
    const char* kind;
    const char* what;
    const rt::Topic<msg::FileChunk>& chunks;
    const rt::Topic<msg::FileStatus>& status;
  };
  const Part parts[] = {{"memory", "memory (the clustering's memory.file)", rt::topics::kMemoryFile, rt::topics::kMemoryFileStatus},
                        {"chain", "chain (the planner's planner.chain_file)", rt::topics::kPlannerFile, rt::topics::kPlannerFileStatus}};
  for (const Part& part : parts) {
    auto file = rt::fetch_file(*a, part.chunks, part.kind, 10);
    if (!file) {
      fmt::print(stderr, "engram-console: {} from {}: {}\n", part.what, from, file.error().message);
      return 1;
    }
    fmt::print("{}'s {}: {} bytes, SHA-256 {}\n", from, part.what, file->data.size(), rt::hex(file->sha256).substr(0, 16));
    std::fflush(stdout);
    auto st = rt::push_file(*b, part.status, part.kind, *file, opt);
    if (!st) {
      fmt::print(stderr, "engram-console: {} to {}: {}{}\n", part.what, to, st.error().message,
                 opt.max_chunks ? "; run it again to go on from there" : "");
      return 1;
    }
    if (st->state() != msg::FILE_SAVED) {
      fmt::print(stderr, "engram-console: {} to {}: {}\n", part.what, to, st->reason().to_string());
      return 1;
    }
    fmt::print("{}: {}\n", to, st->reason().to_string());
    std::fflush(stdout);
  }
  fmt::print("{} starts again with {}'s memory and chain; it finds where it is by looking (engram-console status --robot {})\n",
             to, from, to);
  return 0;
}

}  // namespace engram::console
