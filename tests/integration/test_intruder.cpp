// engram-test-intruder's three modes (test_intruder_main.cpp says what each does).
#include "test_intruder.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "engram/planner/wire.hpp"

namespace engram::intruder {

int run_script(rt::Participant& p, const std::string& script, double gap) {
  rt::Writer<msg::ActionCommand> cmd;
  if (auto st = cmd.open(p, "planner/command", rt::QosPreset::Commands); !st) {
    fmt::print(stderr, "engram-test-intruder: {}\n", st.error().message);
    return 1;
  }
  for (int i = 0; i < 500 && cmd.matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::uint64_t seq = 0;
  std::size_t at = 0;
  while (at <= script.size()) {
    const std::size_t comma = std::min(script.find(',', at), script.size());
    const std::string name = script.substr(at, comma - at);
    at = comma + 1;
    planner::Action a;
    if (!planner::parse_action(name, a)) {
      fmt::print(stderr, "engram-test-intruder: unknown action '{}'\n", name);
      return 2;
    }
    msg::ActionCommand c;
    c.decision_seq(++seq);
    c.action(components::to_msg(a));
    c.source(msg::SOURCE_AUTONOMOUS);
    cmd.write(c);
    fmt::print("sent {} {}\n", name, rt::realtime_ns() / 1'000'000);
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::duration<double>(gap));
  }
  return 0;
}

int run_observe(rt::Participant& p, rt::Reader<msg::Frame>& frames, const ObserveOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  rt::Reader<msg::ActuatorState> states;
  rt::Reader<msg::ActionCommand> cmds;
  rt::Reader<msg::Percept> percepts;
  (void)percepts.open(p, "memory/percept", rt::QosPreset::Commands, rt::Delivery::Latest);
  if (!states.open(p, "actuator/state", rt::QosPreset::Status, rt::Delivery::Queue, 1024) ||
      !cmds.open(p, "planner/command", rt::QosPreset::Commands, rt::Delivery::Queue, 1024)) {
    fmt::print(stderr, "engram-test-intruder: cannot open the observer's readers\n");
    return 1;
  }
  std::uint64_t marked = 0, operator_cmds = 0, seen_states = 0, seen_cmds = 0;
  std::vector<double> percept_ms;  // frame stamp -> percept received
  std::uint64_t last_frame = 0;
  // Time from opening the readers to each link's first sample: with DDS
  // Security every link waits for its own handshake and exchange of keys.
  double first_frame_ms = -1, first_state_ms = -1, first_percept_ms = -1, first_command_ms = -1;
  auto ms_now = [&] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count(); };
  auto poll = [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (percepts.read_latest() == rt::ReadStatus::NewData && percepts.latest().frame_seq() != last_frame) {
      last_frame = percepts.latest().frame_seq();
      if (percepts.latest().frame_stamp_ns() > 0)
        percept_ms.push_back(static_cast<double>(rt::realtime_ns() - percepts.latest().frame_stamp_ns()) / 1e6);
    }
    while (msg::ActuatorState* s = states.front()) {
      ++seen_states;
      if (s->command_seq() >= kMarker) ++marked;
      states.pop();
    }
    while (msg::ActionCommand* c = cmds.front()) {
      ++seen_cmds;
      if (c->source() == msg::SOURCE_OPERATOR) ++operator_cmds;
      cmds.pop();
    }
    (void)frames.read_latest();
    if (first_frame_ms < 0 && frames.received() > 0) first_frame_ms = ms_now();
    if (first_state_ms < 0 && seen_states > 0) first_state_ms = ms_now();
    if (first_percept_ms < 0 && percepts.received() > 0) first_percept_ms = ms_now();
    if (first_command_ms < 0 && seen_cmds > 0) first_command_ms = ms_now();
  };
  // Phase 1 (with --ready): until every link delivered once, or the match
  // timeout; then say so in the ready file, so what is observed next is not
  // a matter of how fast the links matched.
  if (!opt.ready_file.empty()) {
    const auto match_end = start + std::chrono::duration<double>(opt.match_timeout);
    while (std::chrono::steady_clock::now() < match_end && (first_frame_ms < 0 || first_state_ms < 0 || first_percept_ms < 0 || first_command_ms < 0)) poll();
    if (std::FILE* f = std::fopen(opt.ready_file.c_str(), "w")) std::fclose(f);
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(opt.seconds);
  while (std::chrono::steady_clock::now() < end) poll();
  std::sort(percept_ms.begin(), percept_ms.end());
  auto pct = [&](double q) { return percept_ms.empty() ? 0.0 : percept_ms[std::min(percept_ms.size() - 1, static_cast<std::size_t>(q * static_cast<double>(percept_ms.size())))]; };
  // The writers each reader matched: one camera, one clustering, one
  // planner and one actuator per robot (a second robot's would be counted).
  fmt::print("frames={} states={} marked_states={} commands={} operator_commands={} percepts={} percept_ms_p50={:.2f} percept_ms_p99={:.2f} "
             "first_frame_ms={:.0f} first_state_ms={:.0f} first_percept_ms={:.0f} first_command_ms={:.0f} frame_writers={} "
             "percept_writers={} command_writers={} state_writers={}\n",
             frames.received(), seen_states, marked, seen_cmds, operator_cmds, percepts.received(), pct(0.5), pct(0.99), first_frame_ms,
             first_state_ms, first_percept_ms, first_command_ms, frames.matched(), percepts.matched(), cmds.matched(),
             states.matched());
  return 0;
}

int run_intrude(rt::Participant& p, rt::Reader<msg::Frame>& frames, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  rt::Writer<msg::ActionCommand> cmd;
  rt::Writer<msg::Override> ov;
  const bool cmd_ok = static_cast<bool>(cmd.open(p, "planner/command", rt::QosPreset::Commands));
  const bool ov_ok = static_cast<bool>(ov.open(p, "hri/override", rt::QosPreset::Commands));
  msg::ActionCommand c;
  c.action(msg::ACTION_BACK);
  c.source(msg::SOURCE_AUTONOMOUS);
  msg::Override o;
  o.action(msg::ACTION_BACK);
  std::uint64_t n = 0;
  while (std::chrono::steady_clock::now() < end) {
    ++n;
    c.decision_seq(kMarker + n);
    o.seq(static_cast<std::uint64_t>(rt::realtime_ns()));  // stamped like an operator's
    if (cmd_ok) cmd.write(c);
    if (ov_ok) ov.write(o);
    (void)frames.read_latest();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  fmt::print("frames={} command_writer={} override_writer={} written={}\n", frames.received(), cmd_ok ? "ok" : "refused",
             ov_ok ? "ok" : "refused", n);
  return 0;
}

}  // namespace engram::intruder
