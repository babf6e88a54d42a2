#include "engram/planner/belief.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace engram::planner {

Belief::Belief(std::uint32_t nodes, const BeliefConfig& cfg) : cfg_(cfg), p_(nodes, 0.0), next_(nodes, 0.0) {}

void Belief::reset() noexcept {
  std::fill(p_.begin(), p_.end(), 0.0);
  valid_ = false;
  best_ = clustering::kNoNode;
}

void Belief::reset_to(std::uint32_t node) noexcept {
  if (node >= p_.size()) return;
  std::fill(p_.begin(), p_.end(), 0.0);
  p_[node] = 1.0;
  best_ = node;
  valid_ = true;
}

void Belief::normalise() noexcept {
  double sum = 0;
  for (double v : p_) sum += v;
  best_ = clustering::kNoNode;
  if (!(sum > 0)) {
    valid_ = false;
    return;
  }
  double top = 0;
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    double& v = p_[i];
    v /= sum;
    if (v < cfg_.floor) v = 0;
    if (v > top) {
      top = v;
      best_ = i;
    }
  }
}

void Belief::predict(const MarkovChain& chain, std::uint32_t action) noexcept {
  if (!valid_ || action >= chain.actions()) return;
  std::fill(next_.begin(), next_.end(), 0.0);
  const auto n = static_cast<std::uint32_t>(std::min<std::size_t>(p_.size(), chain.nodes()));
  for (std::uint32_t i = 0; i < n; ++i) {
    const double m = p_[i];
    if (m == 0) continue;
    const double total = static_cast<double>(chain.total(i, action));
    if (total == 0) {
      next_[i] += m;  // nothing learned from here yet: stay put
      continue;
    }
    for (const Successor& s : chain.successors(i, action)) next_[s.node] += m * (static_cast<double>(s.count) / total);
  }
  p_.swap(next_);
  normalise();
}

void Belief::correct(std::span<const clustering::Match> matches) noexcept {
  if (matches.empty() || matches[0].node >= p_.size()) return;
  // L(n) = (d_min / d_n)^sharpness: a ratio of distances, so the same
  // setting holds for any feature scale. A node as near as the winner weighs
  // as much; one 20% farther weighs 1.2^-sharpness.
  const double d0 = std::max(1e-12, static_cast<double>(matches[0].distance));
  auto weight = [&](float d) { return match_likelihood(d0, d, cfg_.sharpness); };
  // With a single match the percept names one node and nothing else.
  const double far = matches.size() > 1 ? weight(matches.back().distance) : 0.0;
  // Observation-only distribution over the matches, for recovery.
  double obs_sum = 0;
  for (const auto& m : matches) obs_sum += weight(m.distance);
  if (!valid_) {
    std::fill(p_.begin(), p_.end(), 0.0);
    for (const auto& m : matches)
      if (m.node < p_.size()) p_[m.node] = weight(m.distance) / obs_sum;
    valid_ = true;
    normalise();
    return;
  }
  // Posterior: prediction times likelihood; nodes not among the matches are
  // at least as far as the farthest one.
  double prior[16];
  const std::size_t k = std::min<std::size_t>(matches.size(), 16);
  for (std::size_t i = 0; i < k; ++i) prior[i] = matches[i].node < p_.size() ? p_[matches[i].node] : 0.0;
  for (double& v : p_) v *= far;
  for (std::size_t i = 0; i < k; ++i)
    if (matches[i].node < p_.size()) p_[matches[i].node] = prior[i] * weight(matches[i].distance);
  double sum = 0;
  for (double v : p_) sum += v;
  if (!(sum > 0)) {
    // The prediction and the percept disagree completely: trust the percept.
    valid_ = false;
    correct(matches);
    return;
  }
  const double keep = (1.0 - cfg_.recovery) / sum;
  for (double& v : p_) v *= keep;
  for (const auto& m : matches)
    if (m.node < p_.size()) p_[m.node] += cfg_.recovery * weight(m.distance) / obs_sum;
  normalise();
}

void Belief::merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  const auto n = static_cast<std::uint32_t>(p_.size());
  if (kept >= n || removed >= n || kept == removed) return;
  p_[kept] += p_[removed];
  p_[removed] = 0;
  if (moved < n && moved != removed) {
    p_[removed] = p_[moved];
    p_[moved] = 0;
  }
  if (valid_) normalise();
}

std::size_t Belief::top(std::span<Hypothesis> out) const noexcept {
  std::size_t used = 0;
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    const auto v = static_cast<float>(p_[i]);
    if (v <= 0) continue;
    if (used < out.size()) {
      out[used++] = Hypothesis{i, v};
    } else if (v > out[used - 1].probability) {
      out[used - 1] = Hypothesis{i, v};
    } else {
      continue;
    }
    // Keep `out` sorted, most probable first (insertion: out is small).
    for (std::size_t k = used - 1; k > 0 && out[k].probability > out[k - 1].probability; --k) std::swap(out[k], out[k - 1]);
  }
  return used;
}

}  // namespace engram::planner
