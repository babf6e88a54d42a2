#pragma once
// Why the robot asks a person for help: every reason, written once.
//   X(enumerator, wire name, IDL enumerator of msg::HelpReason)
// planner::HelpReason, its name (to_string, what the console, the web page,
// the evaluator and logs print) and the conversions to and from the wire
// (engram/planner/wire.hpp) are all made from this table, so a
// reason added here without its IDL enumerator (idl/engram.idl, in the
// same order) does not compile. A new reason is one line here, one in the
// IDL, and the policy that raises it.
#include <cstdint>

#define ENGRAM_HELP_REASONS(X)                                                                           \
  X(NoPath, "no_path", HELP_NO_PATH)                   /* no known way from here to the goal */           \
  X(OverEstimate, "over_estimate", HELP_OVER_ESTIMATE) /* more steps than the budget, still not there */ \
  X(PerceptionLost, "perception_lost", HELP_PERCEPTION_LOST) /* no percept for too long */                 \
  X(Ambiguous, "ambiguous", HELP_AMBIGUOUS)            /* the belief is split between places */              \
  X(AmbiguousGoal, "ambiguous_goal", HELP_AMBIGUOUS_GOAL) /* the goal picture looks like several places */

namespace engram::planner {

#define ENGRAM_HELP_ENUMERATOR(name, wire, idl) name,
/// None: no request. The others, in the table's order.
enum class HelpReason : std::uint8_t { None, ENGRAM_HELP_REASONS(ENGRAM_HELP_ENUMERATOR) };
#undef ENGRAM_HELP_ENUMERATOR

/// Real-time safe. The wire name ("no_path", ...; "none" for None).
const char* to_string(HelpReason r) noexcept;

}  // namespace engram::planner
