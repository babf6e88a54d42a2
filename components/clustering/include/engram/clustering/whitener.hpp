#pragma once
// A linear map of the features, learned from the robot's own moves, that
// shrinks the directions in which the views of one place vary. Where the
// body comes to rest is never exactly the same (a few cm, a few degrees),
// and near a wall that changes the picture more than pixel noise or light
// do; those changes run along a few directions of the feature space.
//
// The robot shows them itself: a spin away and back (left then right, or
// right then left) returns the body to the place it left, at rest a little
// off again, so the two views are of one place. The differences of such
// pairs estimate the within-place scatter S (the farthest `trim` of them
// are left out: a spin that slipped ends elsewhere). The map is
//   W = sqrt(s) (S + lambda s I)^(-1/2),   s = trace(S) / dims,
// the within-class whitening of linear discriminant analysis, regularised,
// with distances kept at about their old scale. Matching by Euclidean
// distance after W weighs a difference by how rarely views of one place
// differ that way.
//
// observe() and apply() are real-time safe (fixed buffers); estimate() is
// not (an eigen-decomposition of a dims x dims matrix), and runs once, when
// `pairs` pairs have been seen.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::clustering {

struct WhitenConfig {
  std::uint32_t pairs = 0;  // spin-away-and-back pairs to estimate from (0 = off; the schema default is 250)
  double lambda = 0.1;      // regularisation, a fraction of the mean variance
  double trim = 0.2;        // fraction of the farthest pairs left out
};

class Whitener {
 public:
  /// Not real-time safe: allocates room for `cfg.pairs` pairs.
  Whitener(int dims, const WhitenConfig& cfg);
  const WhitenConfig& config() const noexcept { return cfg_; }
  int dims() const noexcept { return dims_; }

  /// Real-time safe. The features of a view (before any map) and the turn
  /// that led to it: +1 a spin left, -1 a spin right, 0 anything else (a
  /// move, a stop, not known). Returns true when this view completes the
  /// pairs asked for: the caller then runs estimate().
  bool observe(const float* x, int turn) noexcept;
  std::uint32_t pairs_seen() const noexcept { return used_; }

  /// Not real-time safe. Estimates W from the pairs seen (at least 2 are
  /// needed); the map is then active().
  Status estimate();
  bool active() const noexcept { return active_; }
  /// Real-time safe. out = W x (out may not alias x). Identity until active.
  void apply(const float* x, float* out) const noexcept;
  /// Real-time safe. In place, through an internal buffer.
  void apply_in_place(float* x) noexcept;
  const Eigen::MatrixXf& matrix() const noexcept { return w_; }
  /// Not real-time safe. A map estimated before (from a memory file).
  Status set_matrix(const Eigen::MatrixXf& w);

 private:
  WhitenConfig cfg_;
  int dims_;
  Eigen::MatrixXf diffs_;  // pairs x dims: the pairs' differences
  std::uint32_t used_ = 0;
  // The last two views and the turns that led to them.
  Eigen::VectorXf prev_, prev2_;
  int turn_prev_ = 0, turn_prev2_ = 0;
  int have_ = 0;
  bool active_ = false;
  Eigen::MatrixXf w_;
  Eigen::VectorXf tmp_;
};

/// Which frames are the views after an action, for the whitening, from the
/// actuator's state and each frame's capture time: the first frame captured
/// after an action finished is its outcome (the rule the planner learns by).
/// An outcome after a gap (an action whose outcome was not seen) counts as
/// turn 0, so no pair spans the gap. Real-time safe.
class OutcomeViews {
 public:
  static constexpr int kNotAnOutcome = 2;
  /// The actuator's latest state: its command, whether it is done and
  /// when, and the command's turn (+1 spin left, -1 spin right, 0 other).
  void actuator(std::uint64_t command_seq, int turn, bool done, std::int64_t done_stamp_ns) noexcept {
    if (!done || (seen_any_ && command_seq == seen_seq_)) return;
    seen_any_ = true;
    seen_seq_ = command_seq;
    pending_ = true;
    pending_turn_ = turn;
    pending_stamp_ = done_stamp_ns;
  }
  /// A frame captured at `stamp_ns`: kNotAnOutcome, or the turn of the action it is the first view after.
  int frame(std::int64_t stamp_ns) noexcept {
    if (!pending_ || stamp_ns <= pending_stamp_) return kNotAnOutcome;
    pending_ = false;
    const bool gap = have_last_ && seen_seq_ != last_seq_ + 1;
    have_last_ = true;
    last_seq_ = seen_seq_;
    return gap ? 0 : pending_turn_;
  }

 private:
  bool seen_any_ = false, pending_ = false, have_last_ = false;
  std::uint64_t seen_seq_ = 0, last_seq_ = 0;
  int pending_turn_ = 0;
  std::int64_t pending_stamp_ = 0;
};

}  // namespace engram::clustering
