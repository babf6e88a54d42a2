#pragma once
// Consolidation: the chain re-learned from the robot's recent experience as
// a hidden Markov model, offline, as sleep consolidates a day (Baum and
// Welch's expectation-maximisation over the transitions only).
//
// Online, every transition is counted from the percept's winner: a view the
// memory mistook for another place (one in ten under camera noise and a body
// that never rests at the same spot) teaches the chain a jump that does not
// exist, and the planner then plans through it. The same experience, read
// backward as well as forward, usually shows the mistake: the views before
// and after it agree on where the robot was. So the cycle keeps its last
// `history` steps (each percept's best matches with their distances, and the
// action that led to it) in a fixed ring, and consolidate():
//  1. E-step: for each unbroken run of steps, the forward-backward
//     smoother gives, for every step, the probability of each pair (node
//     before, node after) among the two percepts' matches, under the current
//     chain (with a pseudo-count `unseen` for a transition never counted) and
//     the match likelihoods the belief uses, L(n) = (d_min / d_n)^sharpness;
//  2. M-step: the chain's counts from those steps (what the winners taught)
//     are replaced by these expected counts; counts from before the ring are
//     kept as they were;
//  3. repeated `iterations` times, then written back rounded to whole counts.
// Nodes outside a percept's matches are taken as impossible for that step, so
// each step costs at most matches^2 successor look-ups.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "engram/clustering/clusterer.hpp"
#include "engram/planner/markov_chain.hpp"

namespace engram::planner {

struct ConsolidationConfig {
  std::uint32_t history = 0;     // steps kept for consolidation (0: none kept, consolidate() does nothing)
  std::uint32_t iterations = 4;  // EM iterations per consolidation
  double sharpness = 15.0;       // match likelihood, as the belief's
  double unseen = 0.05;          // pseudo-count of a transition never counted
};

/// The last steps of experience, in a fixed ring.
class History {
 public:
  static constexpr std::uint8_t kBreak = 0xFF;  // a step that follows no action (a run starts)
  struct Step {
    std::uint8_t action = kBreak;
    std::uint8_t count = 0;
    std::array<clustering::Match, clustering::kMaxMatches> matches{};
  };

  /// Not real-time safe.
  explicit History(std::uint32_t capacity);
  /// Real-time safe. A percept's matches (nearest first), reached by `action` from the
  /// previous step, or kBreak when it follows none.
  void push(std::uint8_t action, std::span<const clustering::Match> matches) noexcept;
  /// Real-time safe; O(capacity x matches). Follows the memory's merge.
  void merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;
  /// Real-time safe.
  void clear() noexcept { size_ = 0; }
  std::uint32_t capacity() const noexcept { return static_cast<std::uint32_t>(ring_.size()); }
  std::uint32_t size() const noexcept { return size_; }
  /// Step i, oldest first (i < size()).
  const Step& at(std::uint32_t i) const noexcept { return ring_[(head_ + capacity() - size_ + i) % capacity()]; }

 private:
  std::vector<Step> ring_;
  std::uint32_t head_ = 0;  // where the next step goes
  std::uint32_t size_ = 0;
};

struct ConsolidationStats {
  std::uint32_t steps = 0;        // steps read
  std::uint32_t transitions = 0;  // of them, steps that follow an action
  double relabelled = 0;          // expected transitions whose pair differs from the winners' pair
  double seconds = 0;
};

/// Not real-time safe (allocates its scratch; a few milliseconds per
/// thousand steps). Re-estimates `chain` from `history`.
ConsolidationStats consolidate(const History& history, MarkovChain& chain, const ConsolidationConfig& cfg);

}  // namespace engram::planner
