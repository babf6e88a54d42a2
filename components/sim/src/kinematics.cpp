#include "engram/sim/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace engram::sim {

namespace {
constexpr int kDir8[8][2] = {{1, 0}, {1, -1}, {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}, {0, 1}, {1, 1}};
constexpr int kDir4[4][2] = {{1, 0}, {0, -1}, {-1, 0}, {0, 1}};
}  // namespace

Kinematics::Kinematics(const World& world, const KinematicsConfig& cfg)
    : world_(&world), cfg_(cfg), rng_(cfg.seed), wheel_rng_(cfg.seed * 0x9E3779B97F4A7C15ull + 11) {}

map::Odometry Kinematics::odometry(const Pose& from, planner::Action a, const StepResult& r) noexcept {
  map::Odometry m;
  std::normal_distribution<double> n(0.0, 1.0);
  const double step_rad = 2.0 * std::numbers::pi / cfg_.headings;
  switch (a) {
    case planner::Action::SpinLeft:
    case planner::Action::SpinRight: {
      const double turn = a == planner::Action::SpinLeft ? step_rad : -step_rad;
      m.turn_rad = static_cast<float>(turn + cfg_.turn_noise_deg * std::numbers::pi / 180.0 * n(wheel_rng_));
      break;
    }
    case planner::Action::Forward:
    case planner::Action::Back: {
      if (r.bumped && !r.slipped) break;  // the wheels stall against the wall
      int dx, dy;
      direction(from.heading, dx, dy);
      const double len = cfg_.cell_m * ((dx != 0 && dy != 0) ? std::numbers::sqrt2 : 1.0);
      const double d = len * (1.0 + cfg_.distance_noise * n(wheel_rng_));
      m.forward_m = static_cast<float>(a == planner::Action::Back ? -d : d);
      break;
    }
    case planner::Action::Stop:
      break;
  }
  return m;
}

void Kinematics::direction(int heading, int& dx, int& dy) const noexcept {
  if (cfg_.headings == 4) {
    dx = kDir4[heading & 3][0];
    dy = kDir4[heading & 3][1];
  } else {
    dx = kDir8[heading & 7][0];
    dy = kDir8[heading & 7][1];
  }
}

bool Kinematics::can_move(const Pose& p, int dx, int dy) const noexcept {
  if (!world_->free(p.x + dx, p.y + dy)) return false;
  // A diagonal step may not cut a wall corner.
  if (dx != 0 && dy != 0) return world_->free(p.x + dx, p.y) && world_->free(p.x, p.y + dy);
  return true;
}

StepResult Kinematics::apply(const Pose& p, planner::Action a) const noexcept {
  StepResult r{p, false, false};
  const int H = cfg_.headings;
  switch (a) {
    case planner::Action::Stop:
      break;
    case planner::Action::SpinLeft:
      r.pose.heading = (p.heading + 1) % H;
      break;
    case planner::Action::SpinRight:
      r.pose.heading = (p.heading + H - 1) % H;
      break;
    case planner::Action::Forward:
    case planner::Action::Back: {
      if (a == planner::Action::Back && !cfg_.allow_back) break;
      int dx, dy;
      direction(p.heading, dx, dy);
      if (a == planner::Action::Back) {
        dx = -dx;
        dy = -dy;
      }
      if (can_move(p, dx, dy)) {
        r.pose.x += dx;
        r.pose.y += dy;
      } else {
        r.bumped = true;
      }
      break;
    }
  }
  return r;
}

Pose Kinematics::jitter(Pose p) noexcept {
  std::normal_distribution<double> n(0.0, 1.0);
  if (cfg_.position_jitter > 0) {
    p.off_x = static_cast<float>(std::clamp(cfg_.position_jitter * n(rng_), -0.4, 0.4));
    p.off_y = static_cast<float>(std::clamp(cfg_.position_jitter * n(rng_), -0.4, 0.4));
  }
  if (cfg_.heading_jitter_deg > 0) {
    p.off_heading_deg = static_cast<float>(std::clamp(n(rng_), -3.0, 3.0) * cfg_.heading_jitter_deg);
  }
  return p;
}

StepResult Kinematics::step(const Pose& p, planner::Action a) noexcept {
  if (a == planner::Action::Stop) return StepResult{p, false, false};
  StepResult r = apply(p, a);
  if (cfg_.slip > 0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng_) < cfg_.slip) {
      if (u(rng_) < 0.5) {
        r = StepResult{p, false, true};  // nothing happened
      } else {
        StepResult twice = apply(r.pose, a);  // overshoot: twice
        twice.slipped = true;
        twice.bumped = r.bumped || twice.bumped;
        r = twice;
      }
    }
  }
  // The body moved (or tried to): it comes to rest a little off.
  r.pose = jitter(r.pose);
  return r;
}

}  // namespace engram::sim
