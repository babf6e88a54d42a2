#pragma once
// Belief: where am I, as a probability over the memory's nodes (Markov
// localisation over a topological map: Koenig and Simmons 1996; Thrun,
// Burgard and Fox, Probabilistic Robotics ch. 8).
//
//  - predict(a): b'(j) = sum_i b(i) P(j | i, a), through the learned chain.
//    A row with no data yet keeps its mass where it is (the robot may not
//    have moved). Only nodes holding mass are visited, each with at most
//    max_successors successors: O(M + M * S), bounded by configuration.
//  - correct(matches): the percept's best few matches with their distances
//    weigh the prediction: L(n) = (d_min / d_n)^sharpness, a ratio of
//    distances, so no constant depends on the features' scale or the world;
//    nodes outside the matches get the weight of the farthest match. A
//    fraction `recovery` of the mass is then taken from the percept alone,
//    so a robot that was carried somewhere else (or a wrong belief) recovers
//    within a few cycles instead of never.
//  - merge(kept, removed, moved) follows the memory's merges.
//
// Everything after construction is real-time safe: fixed arrays, no
// allocation, no locks.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "engram/clustering/clusterer.hpp"
#include "engram/planner/markov_chain.hpp"

namespace engram::planner {

struct BeliefConfig {
  double sharpness = 15.0;  // L(n) = (d_min / d_n)^sharpness
  double recovery = 0.05;   // mass taken from the percept alone, each correction
  double floor = 1e-6;      // probabilities below this are dropped
};

/// Real-time safe. A match's likelihood against the nearest match (distance
/// d_min): (d_min / d)^sharpness, 1 for the nearest. The belief's correction
/// and consolidation weigh matches alike with it.
inline double match_likelihood(double d_min, double d, double sharpness) noexcept {
  return std::pow(d_min / std::max(d_min, d), sharpness);
}

struct Hypothesis {
  std::uint32_t node = clustering::kNoNode;
  float probability = 0;
};

class Belief {
 public:
  /// Not real-time safe.
  Belief(std::uint32_t nodes, const BeliefConfig& cfg);

  /// Real-time safe. True once a percept was seen since the last reset.
  bool valid() const noexcept { return valid_; }
  /// Real-time safe. Forget everything (the next percept alone decides).
  void reset() noexcept;
  /// Real-time safe. Certain of one node (an operator's answer).
  void reset_to(std::uint32_t node) noexcept;
  /// Real-time safe. Moves the mass through the chain for `action`.
  void predict(const MarkovChain& chain, std::uint32_t action) noexcept;
  /// Real-time safe. Weighs by the percept's matches (nearest first; the first 16 count).
  void correct(std::span<const clustering::Match> matches) noexcept;
  /// Real-time safe.
  void merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;

  /// Real-time safe. The most probable node (kNoNode when not valid).
  std::uint32_t best() const noexcept { return best_; }
  double probability(std::uint32_t node) const noexcept { return node < p_.size() ? p_[node] : 0.0; }
  double best_probability() const noexcept { return probability(best_); }
  /// Real-time safe. Writes up to out.size() most probable nodes, most probable first; returns how many.
  std::size_t top(std::span<Hypothesis> out) const noexcept;

 private:
  void normalise() noexcept;
  BeliefConfig cfg_;
  std::vector<double> p_, next_;
  std::uint32_t best_ = clustering::kNoNode;
  bool valid_ = false;
};

}  // namespace engram::planner
