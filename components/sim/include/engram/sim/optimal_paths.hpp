#pragma once
// Breadth-first search over the true (cell, heading) states with the
// deterministic kinematics: fewest actions between two poses, and the
// optimal next action toward a goal (for scoring runs and for a scripted
// operator). Not real-time safe (allocates per goal).
#include <cstdint>
#include <vector>

#include "engram/sim/kinematics.hpp"

namespace engram::sim {

class OptimalPaths {
 public:
  OptimalPaths(const World& world, const Kinematics& kin);
  static constexpr int kUnreachable = -1;
  /// Sets the goal and computes every state's distance to it.
  void set_goal(const Pose& goal);
  /// Fewest actions from p to the goal, or kUnreachable.
  int distance(const Pose& p) const;
  /// Fewest actions between two poses.
  int distance(const Pose& from, const Pose& to);
  /// An action on a shortest path from p to the goal (Stop at the goal or when unreachable).
  planner::Action best_action(const Pose& p) const;
  /// Every valid pose, in state order.
  const std::vector<Pose>& states() const { return states_; }
  /// Index of a pose among states(), or -1.
  int state_index(const Pose& p) const { return index(p); }
  /// Poses reachable from `from` (including it).
  std::vector<Pose> reachable_from(const Pose& from) const;

 private:
  int index(const Pose& p) const;
  const World* world_;
  const Kinematics* kin_;
  std::vector<Pose> states_;
  std::vector<int> index_;                 // cell*headings+heading -> state or -1
  std::vector<std::vector<int>> next_;     // state -> per action next state
  std::vector<std::vector<int>> prev_;     // state -> states that reach it in one action
  std::vector<int> dist_;
  Pose goal_;
};

}  // namespace engram::sim
