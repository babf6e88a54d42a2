#include "engram/sim/optimal_paths.hpp"

#include <queue>

namespace engram::sim {

OptimalPaths::OptimalPaths(const World& world, const Kinematics& kin) : world_(&world), kin_(&kin) {
  const int H = kin.config().headings;
  index_.assign(static_cast<std::size_t>(world.width * world.height * H), -1);
  for (int y = 0; y < world.height; ++y)
    for (int x = 0; x < world.width; ++x) {
      if (!world.free(x, y)) continue;
      for (int h = 0; h < H; ++h) {
        index_[static_cast<std::size_t>((y * world.width + x) * H + h)] = static_cast<int>(states_.size());
        states_.push_back(Pose{x, y, h});
      }
    }
  next_.resize(states_.size());
  prev_.resize(states_.size());
  for (std::size_t s = 0; s < states_.size(); ++s) {
    for (int a = 0; a < kin.actions(); ++a) {
      const int t = index(kin.apply(states_[s], planner::action_of(a)).pose);
      next_[s].push_back(t);
      if (t != static_cast<int>(s)) prev_[static_cast<std::size_t>(t)].push_back(static_cast<int>(s));
    }
  }
  dist_.assign(states_.size(), kUnreachable);
}

int OptimalPaths::index(const Pose& p) const {
  const int H = kin_->config().headings;
  if (!world_->in_bounds(p.x, p.y) || p.heading < 0 || p.heading >= H) return -1;
  return index_[static_cast<std::size_t>((p.y * world_->width + p.x) * H + p.heading)];
}

void OptimalPaths::set_goal(const Pose& goal) {
  goal_ = goal;
  std::fill(dist_.begin(), dist_.end(), kUnreachable);
  const int g = index(goal);
  if (g < 0) return;
  std::queue<int> q;
  dist_[static_cast<std::size_t>(g)] = 0;
  q.push(g);
  while (!q.empty()) {
    const int s = q.front();
    q.pop();
    for (int p : prev_[static_cast<std::size_t>(s)]) {
      if (dist_[static_cast<std::size_t>(p)] == kUnreachable) {
        dist_[static_cast<std::size_t>(p)] = dist_[static_cast<std::size_t>(s)] + 1;
        q.push(p);
      }
    }
  }
}

int OptimalPaths::distance(const Pose& p) const {
  const int s = index(p);
  return s < 0 ? kUnreachable : dist_[static_cast<std::size_t>(s)];
}

int OptimalPaths::distance(const Pose& from, const Pose& to) {
  if (!(to == goal_) || dist_.empty()) set_goal(to);
  return distance(from);
}

planner::Action OptimalPaths::best_action(const Pose& p) const {
  const int s = index(p);
  if (s < 0) return planner::Action::Stop;
  const int d = dist_[static_cast<std::size_t>(s)];
  if (d <= 0) return planner::Action::Stop;
  for (int a = 0; a < kin_->actions(); ++a) {
    const int t = next_[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)];
    if (t >= 0 && dist_[static_cast<std::size_t>(t)] == d - 1) return planner::action_of(a);
  }
  return planner::Action::Stop;
}

std::vector<Pose> OptimalPaths::reachable_from(const Pose& from) const {
  std::vector<Pose> out;
  const int s0 = index(from);
  if (s0 < 0) return out;
  std::vector<char> seen(states_.size(), 0);
  std::queue<int> q;
  q.push(s0);
  seen[static_cast<std::size_t>(s0)] = 1;
  while (!q.empty()) {
    const int s = q.front();
    q.pop();
    out.push_back(states_[static_cast<std::size_t>(s)]);
    for (int t : next_[static_cast<std::size_t>(s)]) {
      if (t >= 0 && !seen[static_cast<std::size_t>(t)]) {
        seen[static_cast<std::size_t>(t)] = 1;
        q.push(t);
      }
    }
  }
  return out;
}

}  // namespace engram::sim
