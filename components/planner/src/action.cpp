#include "engram/planner/action.hpp"

namespace engram::planner {

const char* to_string(Action a) noexcept {
  switch (a) {
    case Action::Stop: return "stop";
    case Action::Forward: return "forward";
    case Action::SpinLeft: return "spin_left";
    case Action::SpinRight: return "spin_right";
    case Action::Back: return "back";
  }
  return "?";
}

bool parse_action(std::string_view s, Action& out) noexcept {
  for (int v = 0; v <= 4; ++v) {
    if (s == to_string(static_cast<Action>(v))) {
      out = static_cast<Action>(v);
      return true;
    }
  }
  return false;
}

}  // namespace engram::planner
