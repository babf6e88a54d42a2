#pragma once
// The planner's types on the wire: actions, command sources, modes and help
// reasons to and from their topic enumerations. Real-time safe. For the
// programs that speak both (the planner, the actuator, the operator's
// tools); engram/components/messages.hpp depends on the topic types alone.
#include <cstdint>

#include "engram/components/messages.hpp"
#include "engram/planner/help_reason.hpp"
#include "engram/planner/policy.hpp"

namespace engram::components {

static_assert(static_cast<std::uint32_t>(planner::Action::Back) == msg::ACTION_BACK, "actions and their IDL enumerators in one order");
static_assert(static_cast<std::uint32_t>(planner::Action::Stop) == msg::ACTION_STOP, "actions and their IDL enumerators in one order");

inline msg::Action to_msg(planner::Action a) noexcept { return static_cast<msg::Action>(a); }
inline bool from_msg(msg::Action a, planner::Action& out) noexcept {
  if (!action_ok(a)) return false;  // the same order (asserted above)
  out = static_cast<planner::Action>(a);
  return true;
}
inline msg::CommandSource to_msg(planner::Source s) noexcept {
  switch (s) {
    case planner::Source::Autonomous: return msg::SOURCE_AUTONOMOUS;
    case planner::Source::Operator: return msg::SOURCE_OPERATOR;
    case planner::Source::Explore: return msg::SOURCE_EXPLORE;
    case planner::Source::Stop: return msg::SOURCE_STOP;
  }
  return msg::SOURCE_STOP;
}
// Both ways from the one table of reasons (engram/planner/help_reason.hpp):
// a reason without its IDL enumerator does not compile.
#define ENGRAM_HELP_TO_MSG(name, wire, idl) \
  case planner::HelpReason::name: return msg::idl;
#define ENGRAM_HELP_FROM_MSG(name, wire, idl) \
  case msg::idl: out = planner::HelpReason::name; return true;
/// Real-time safe. Only a request with a reason is published (None never is;
/// it maps to the first reason only so that the function is total).
inline msg::HelpReason to_msg(planner::HelpReason r) noexcept {
  switch (r) {
    ENGRAM_HELP_REASONS(ENGRAM_HELP_TO_MSG)
    case planner::HelpReason::None: break;
  }
  return msg::HelpReason{};
}
/// Real-time safe. False for a value no reason has (a bad sample).
inline bool from_msg(msg::HelpReason r, planner::HelpReason& out) noexcept {
  switch (r) {
    ENGRAM_HELP_REASONS(ENGRAM_HELP_FROM_MSG)
  }
  return false;
}
#undef ENGRAM_HELP_TO_MSG
#undef ENGRAM_HELP_FROM_MSG
inline bool from_msg(msg::Mode m, planner::Mode& out) noexcept {
  switch (m) {
    case msg::MODE_IDLE: out = planner::Mode::Idle; return true;
    case msg::MODE_EXPLORE: out = planner::Mode::Explore; return true;
    case msg::MODE_SEEK: out = planner::Mode::Seek; return true;
    case msg::MODE_TELEOP: out = planner::Mode::Teleop; return true;
  }
  return false;
}
// The names are the planner's (planner::to_string): one table.
inline const char* help_name(msg::HelpReason r) noexcept {
  planner::HelpReason h = planner::HelpReason::None;
  return from_msg(r, h) ? planner::to_string(h) : "?";
}

}  // namespace engram::components
