#pragma once
// MotionGrid: where the robot has been, by dead reckoning of the motion its
// body measured, and the way to the nearest place it has not been (frontier
// exploration, Yamauchi 1997, on a grid of the robot's own moves).
//
// engram's actions are motion primitives: a forward of one step, a turn of
// 360/H degrees. The grid learns both from the odometry (the first turn
// gives H, the forwards give each heading's step length), snaps the heading
// after every turn to the nearest of the H (so the wheels' small turn noise
// never adds up), and integrates each forward along the snapped heading. A
// state is (cell of `cell_m`, heading); the grid counts the visits of each
// and remembers where a forward stalled (a wall). next() searches, breadth
// first over the primitives from the current state, for the nearest state
// never visited (unknown space counts as open, a stalled forward as a wall),
// and returns the first motion of the way there.
//
// What it cannot see: a slip (the wheels measured a motion the body did not
// make) puts the grid's pose off by a step or a turn for good, since
// nothing here corrects it with the views. Exploring then covers a shifted
// copy of the world; it still goes to new ground. The experience map is
// the part that corrects the pose with the views.
//
// The grid wraps (a torus of `size` cells each way), so a long walk needs no
// memory beyond the fixed arrays; at 0.5 m cells and size 256 that is 128 m.
// Everything after construction is real-time safe: fixed arrays, no
// allocation, no locks, no exceptions; next() reads at most
// `search_budget` states.
#include <cstdint>
#include <vector>

#include "engram/map/experience_map.hpp"

namespace engram::map {

struct MotionGridConfig {
  std::uint32_t size = 256;            // cells per side (a power of two, 16..4096)
  float cell_m = 0;                    // cell side; 0: the shortest forward measured
  std::uint32_t search_budget = 40000; // states next() reads at most
  std::uint32_t forget = 0;            // a visit counts for this many visits after it (0: for ever)
};

/// A motion primitive, as the grid plans it.
enum class Motion : std::uint8_t { None, Forward, TurnLeft, TurnRight };

class MotionGrid {
 public:
  static constexpr std::uint32_t kMaxHeadings = 16;

  /// Not real-time safe (allocates the arrays). `size` is rounded up to a
  /// power of two and clamped to 16..4096.
  explicit MotionGrid(const MotionGridConfig& cfg = {});

  /// Real-time safe. The body finished a motion: `forward` says whether it
  /// was a forward (or back) command, and `odo` what the wheels measured. A
  /// forward that measured less than a third of a step stalled: the way
  /// ahead is marked a wall. Marks the state reached visited.
  /// `still`: the view after the motion is the view before it (the
  /// memory's nearest node did not change), which after a turn or a step
  /// that the wheels measured means the body did not move (the wheels
  /// slipped); the grid then keeps its pose, unless more than about one
  /// motion in seven shows no change (a memory too coarse to tell
  /// neighbours apart), when the wheels are believed.
  /// `mark`: false when place() follows with the pose a filter corrected.
  void moved(bool forward, const Odometry& odo, bool still = false, bool mark = true) noexcept;
  /// Real-time safe. The pose, corrected from outside: map.kind=lattice's
  /// filter, in lattice cells and headings of the same frame (origin at the
  /// first pose, heading 0 its first heading; an axis heading, as the lattice
  /// assumes). The grid goes there and marks it visited.
  void place(int cx, int cy, int heading) noexcept;
  /// Real-time safe. Marks the current state visited (the first view).
  void visit() noexcept;
  /// Motions the wheels measured and the views did not show (slips).
  std::uint64_t slips_seen() const noexcept { return slips_seen_; }
  /// Real-time safe. The robot was carried elsewhere: a new origin; the
  /// visits before are in another frame and are forgotten.
  void relocated() noexcept;
  /// Real-time safe; reads at most search_budget states. The first motion
  /// toward the nearest state never visited, or Motion::None when none is
  /// within the budget. `steps` (optional) gets the way's length.
  Motion next(std::uint32_t* steps = nullptr) noexcept;

  /// Real-time safe. States visited at least once.
  std::uint32_t visited() const noexcept { return visited_; }
  std::uint32_t headings() const noexcept { return headings_; }
  float cell_m() const noexcept { return cell_m_; }
  /// The dead-reckoned pose (metres, radians; the first pose is the origin).
  Pose2 pose() const noexcept { return pose_; }
  int heading() const noexcept { return heading_; }

 private:
  std::uint32_t index(int cx, int cy, int h) const noexcept;
  void cell_of(float x, float y, int& cx, int& cy) const noexcept;
  float step_of(int h) const noexcept;
  int step_class(int h) const noexcept;

  MotionGridConfig cfg_;
  std::uint32_t mask_ = 255;
  std::uint32_t headings_ = 8;  // until a turn says otherwise
  bool headings_known_ = false;
  float cell_m_ = 0;
  float step_[kMaxHeadings] = {};  // the forward of each step class (step_class), its first measured
  std::uint32_t step_n_[kMaxHeadings] = {};
  Pose2 pose_{};
  int heading_ = 0;
  std::vector<std::uint32_t> visits_;  // per state: the visit stamp (clock_ when last visited; 0: never)
  std::uint32_t clock_ = 0;            // visits so far
  std::vector<std::uint8_t> wall_;     // per state: a forward from it stalled
  std::uint64_t slips_seen_ = 0;
  static constexpr float kStillTrusted = 0.15f;  // views that did not change are slips while rarer than this
  float still_rate_ = 0;                         // running share of motions whose view did not change
  std::uint32_t visited_ = 0;
  // next()'s breadth-first search: a queue of states and, per state, the
  // search that last reached it and the first motion of its way.
  struct Node {
    float x, y;
    std::uint8_t h, first;
    std::uint16_t depth;
  };
  std::vector<Node> queue_;
  std::vector<std::uint32_t> seen_;
  std::uint32_t search_ = 0;
};

}  // namespace engram::map
