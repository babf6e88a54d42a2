#include "engram/map/motion_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

namespace engram::map {

namespace {
constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;
}

MotionGrid::MotionGrid(const MotionGridConfig& cfg) : cfg_(cfg) {
  const std::uint32_t size = std::bit_ceil(std::clamp<std::uint32_t>(cfg.size, 16, 4096));
  cfg_.size = size;
  mask_ = size - 1;
  cfg_.search_budget = std::max<std::uint32_t>(cfg.search_budget, 16);
  const std::size_t states = static_cast<std::size_t>(size) * size * kMaxHeadings;
  visits_.assign(states, 0);
  wall_.assign(states, 0);
  seen_.assign(states, 0);
  queue_.resize(cfg_.search_budget);
  cell_m_ = cfg.cell_m > 0 ? cfg.cell_m : 0.0f;
}

std::uint32_t MotionGrid::index(int cx, int cy, int h) const noexcept {
  const auto ux = static_cast<std::uint32_t>(cx) & mask_, uy = static_cast<std::uint32_t>(cy) & mask_;
  return (uy * cfg_.size + ux) * kMaxHeadings + static_cast<std::uint32_t>(h);
}

void MotionGrid::cell_of(float x, float y, int& cx, int& cy) const noexcept {
  if (!(cell_m_ > 0)) {  // no forward measured yet: the robot is at the origin
    cx = cy = 0;
    return;
  }
  cx = static_cast<int>(std::lround(x / cell_m_));
  cy = static_cast<int>(std::lround(y / cell_m_));
}

int MotionGrid::step_class(int h) const noexcept {
  // A quarter turn maps a square floor onto itself: headings a quarter
  // turn apart move as far (with H not a multiple of 4, each its own).
  const int H = static_cast<int>(headings_);
  return H % 4 == 0 ? h % (H / 4) : h;
}

float MotionGrid::step_of(int h) const noexcept {
  const int k = step_class(h);
  if (step_n_[k] > 0) return step_[k];
  float sum = 0;  // not measured yet: the mean of those that are
  int n = 0;
  for (int j = 0; j < static_cast<int>(headings_); ++j)
    if (step_n_[j] > 0) {
      sum += step_[j];
      ++n;
    }
  return n ? sum / static_cast<float>(n) : 0.0f;
}

void MotionGrid::visit() noexcept {
  int cx, cy;
  cell_of(pose_.x, pose_.y, cx, cy);
  const std::uint32_t i = index(cx, cy, heading_);
  std::uint32_t& v = visits_[i];
  if (v == 0) ++visited_;
  v = ++clock_;
}

void MotionGrid::relocated() noexcept {
  std::fill(visits_.begin(), visits_.end(), 0u);
  clock_ = 0;
  std::fill(wall_.begin(), wall_.end(), std::uint8_t{0});
  visited_ = 0;
  pose_ = Pose2{};
  heading_ = 0;
}

void MotionGrid::place(int cx, int cy, int heading) noexcept {
  const int H = static_cast<int>(headings_);
  heading_ = ((heading % H) + H) % H;
  // A lattice cell is one axis step (a diagonal step is one cell along each axis).
  const float step = step_of(0) > 0 ? step_of(0) : 2.0f * cell_m_;
  pose_ = Pose2{static_cast<float>(cx) * step, static_cast<float>(cy) * step,
                wrap_angle(static_cast<float>(heading_) * kTwoPi / static_cast<float>(H))};
  visit();
}

void MotionGrid::moved(bool forward, const Odometry& odo, bool still, bool mark) noexcept {
  if (!std::isfinite(odo.forward_m) || !std::isfinite(odo.turn_rad)) return;
  // The wheels turned and the view did not change: the body did not move.
  // Unless that is common: then the memory is too coarse to tell one place
  // from the next (neighbours share their nearest node), and the wheels
  // are believed.
  still_rate_ = 0.97f * still_rate_ + (still ? 0.03f : 0.0f);
  if (still && still_rate_ < kStillTrusted) {
    ++slips_seen_;
    visit();
    return;
  }
  if (std::abs(odo.turn_rad) > 1e-3f) {
    if (!headings_known_) {
      // The first turn tells how many headings the turns make (the visits
      // before it are all at heading 0, whatever that number).
      const long h = std::lround(kTwoPi / std::abs(odo.turn_rad));
      headings_ = static_cast<std::uint32_t>(std::clamp<long>(h, 4, kMaxHeadings));
      headings_known_ = true;
    }
    const int H = static_cast<int>(headings_);
    const long n = std::lround(odo.turn_rad / (kTwoPi / static_cast<float>(H)));
    heading_ = static_cast<int>(((heading_ + n) % H + H) % H);
    pose_.theta = wrap_angle(static_cast<float>(heading_) * kTwoPi / static_cast<float>(H));
  }
  if (forward) {
    int cx, cy;
    cell_of(pose_.x, pose_.y, cx, cy);
    const std::uint32_t here = index(cx, cy, heading_);
    const float known = step_of(heading_);
    const float d = std::abs(odo.forward_m);
    if (d < (known > 0 ? known / 3.0f : 0.01f)) {
      wall_[here] = 1;  // stalled: a wall ahead
    } else {
      wall_[here] = 0;
      const int k = step_class(heading_);
      if (step_n_[k] == 0) {
        // Each class's step is its first measured forward, so that the
        // positions are sums of fixed moves and a place reached again by
        // another way falls in the same cell.
        step_[k] = d;
        step_n_[k] = 1;
      }
      if (!(cell_m_ > 0)) cell_m_ = d / 2.0f;  // half the first step: two places never share a cell
      const float s = odo.forward_m < 0 ? -step_[k] : step_[k];
      pose_.x += s * std::cos(pose_.theta);
      pose_.y += s * std::sin(pose_.theta);
    }
  }
  if (mark) visit();
}

Motion MotionGrid::next(std::uint32_t* steps) noexcept {
  if (++search_ == 0) {  // the stamps wrapped: start them again
    std::fill(seen_.begin(), seen_.end(), 0u);
    search_ = 1;
  }
  const int H = static_cast<int>(headings_);
  if (!(cell_m_ > 0)) {  // no step measured yet: a forward shows the first new place
    const bool blocked = wall_[index(0, 0, heading_)] != 0;
    if (steps) *steps = 1;
    return blocked ? Motion::TurnLeft : Motion::Forward;
  }
  std::uint32_t head = 0, tail = 0;
  auto push = [&](float x, float y, int h, std::uint8_t first, std::uint16_t depth) -> bool {
    int cx, cy;
    cell_of(x, y, cx, cy);
    const std::uint32_t i = index(cx, cy, h);
    if (seen_[i] == search_) return false;
    seen_[i] = search_;
    if (tail >= queue_.size()) return false;
    queue_[tail++] = Node{x, y, static_cast<std::uint8_t>(h), first, depth};
    return visits_[i] == 0 || (cfg_.forget > 0 && clock_ - visits_[i] >= cfg_.forget);
  };
  (void)push(pose_.x, pose_.y, heading_, 0, 0);
  while (head < tail) {
    const Node n = queue_[head++];
    int cx, cy;
    cell_of(n.x, n.y, cx, cy);
    const auto depth = static_cast<std::uint16_t>(std::min<int>(n.depth + 1, 0xFFFF));
    const auto motion = [&](Motion m) { return n.depth == 0 ? static_cast<std::uint8_t>(m) : n.first; };
    // Forward first: of two ways equally near, the one that moves on.
    if (!wall_[index(cx, cy, n.h)]) {
      const float s = step_of(n.h) > 0 ? step_of(n.h) : (cell_m_ > 0 ? 2.0f * cell_m_ : 1.0f);
      const float th = static_cast<float>(n.h) * kTwoPi / static_cast<float>(H);
      if (push(n.x + s * std::cos(th), n.y + s * std::sin(th), n.h, motion(Motion::Forward), depth)) {
        if (steps) *steps = depth;
        return static_cast<Motion>(queue_[tail - 1].first);
      }
    }
    if (push(n.x, n.y, (n.h + 1) % H, motion(Motion::TurnLeft), depth)) {
      if (steps) *steps = depth;
      return static_cast<Motion>(queue_[tail - 1].first);
    }
    if (push(n.x, n.y, (n.h + H - 1) % H, motion(Motion::TurnRight), depth)) {
      if (steps) *steps = depth;
      return static_cast<Motion>(queue_[tail - 1].first);
    }
  }
  if (steps) *steps = 0;
  return Motion::None;
}

}  // namespace engram::map
