#pragma once
// The discrete actions. The values match msg::Action in idl/engram.idl;
// the Markov chain indexes learned actions from 0 (Forward) upward.
#include <cstdint>
#include <string_view>

namespace engram::planner {

enum class Action : std::uint8_t { Stop = 0, Forward = 1, SpinLeft = 2, SpinRight = 3, Back = 4 };
inline constexpr int kMaxActions = 4;  // learnable actions: Forward .. Back

/// Chain index (0-based) <-> action.
constexpr Action action_of(int index) noexcept { return static_cast<Action>(index + 1); }
constexpr int index_of(Action a) noexcept { return static_cast<int>(a) - 1; }

const char* to_string(Action a) noexcept;
/// "forward", "spin_left", "spin_right", "back", "stop".
bool parse_action(std::string_view s, Action& out) noexcept;

}  // namespace engram::planner
