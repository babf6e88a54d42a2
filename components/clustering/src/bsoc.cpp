#include "engram/clustering/bsoc.hpp"
#include "engram/clustering/touzet_som.hpp"

#include <fmt/core.h>

#include <cmath>
#include <limits>

namespace engram::clustering {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

Bsoc::Bsoc(int dims, std::uint32_t max_nodes, BsocMerge rule, bool keep_norm)
    : Clusterer(ClustererKind::Bsoc, dims, max_nodes, 1),
      rule_(rule),
      keep_norm_(keep_norm),
      stride_(max_nodes + 1),
      dist_(static_cast<std::size_t>(max_nodes + 1) * (max_nodes + 1), 0.0f),
      best_(max_nodes + 1, Edge{kInf, kNoNode}),
      displaced_(max_nodes + 1, Edge{kInf, kNoNode}) {}

void Bsoc::rescan(std::uint32_t k) noexcept {
  // The same weights as weight(k, j), the loop-invariant part hoisted: this
  // is the memory's hot loop when a merge leaves many nodes to rescan.
  const float* row = &dist_[static_cast<std::size_t>(k) * stride_];
  const auto nk = static_cast<float>(counts_[k]);
  Edge e{kInf, kNoNode};
  const std::uint32_t n = node_count_;
  for (std::uint32_t j = 0; j < n; ++j) {
    float w;
    if (rule_ == BsocMerge::Distance) {
      w = row[j];
    } else if (rule_ == BsocMerge::Ward) {
      const auto nj = static_cast<float>(counts_[j]);
      w = std::sqrt(nk * nj / (nk + nj)) * row[j];
    } else {
      w = static_cast<float>(std::max(counts_[k], counts_[j])) * row[j];
    }
    if (w < e.weight && j != k) e = Edge{w, j};
  }
  best_[k] = e;
}

void Bsoc::refresh_distances(std::uint32_t a) noexcept {
  // Row a against every row, no temporary (a copy of the row would allocate).
  for (std::uint32_t j = 0; j < node_count_; ++j) {
    const float v = j == a ? 0.0f : (protos_.row(j) - protos_.row(a)).norm();
    d(a, j) = v;
    d(j, a) = v;
  }
}

void Bsoc::move_node(std::uint32_t from, std::uint32_t to) noexcept {
  protos_.row(to) = protos_.row(from);
  counts_[to] = counts_[from];
  for (std::uint32_t j = 0; j < stride_; ++j) {
    d(to, j) = d(from, j);
    d(j, to) = d(j, from);
  }
  d(to, to) = 0.0f;
  best_[to] = best_[from];
}

Match Bsoc::learn(const float* x) noexcept {
  ++steps_;
  // Distances from x to every node (classify fills dist2_ for them).
  // With alignment on, the node learns the input as aligned to its winner.
  if (node_count_ > 0) x = aligned_input(classify(x).node, x);
  const std::uint32_t t = node_count_;
  copy_row(protos_, t, x, dims_);
  counts_[t] = 1;
  for (std::uint32_t k = 0; k < t; ++k) {
    const float v = std::sqrt(dist2_[k]);
    d(t, k) = v;
    d(k, t) = v;
  }
  d(t, t) = 0.0f;
  ++node_count_;
  best_[t] = Edge{kInf, kNoNode};
  for (std::uint32_t k = 0; k < t; ++k) {
    const float w = weight(k, t);
    if (w < best_[k].weight) {
      displaced_[k] = best_[k];  // restored below if the input joins a node (no rescan)
      best_[k] = Edge{w, t};
    }
    if (w < best_[t].weight) best_[t] = Edge{w, k};
  }
  if (node_count_ <= capacity_) {
    ++version_;
    return classify(x);
  }

  // M + 1 nodes: merge the lightest edge. On a tie the new input's own edge
  // wins, so a view seen before joins its node instead of two old nodes
  // merging (which would leave the input in a slot of its own).
  std::uint32_t a = t;
  for (std::uint32_t k = 0; k < t; ++k)
    if (best_[k].weight < best_[a].weight) a = k;
  std::uint32_t b = best_[a].partner;
  if (b == kNoNode) {
    // Every distance overflowed (prototypes of huge magnitude): nothing to
    // merge with, so the input is not kept. The bound on nodes holds.
    node_count_ = t;
    return classify(x);
  }
  if (b < a) std::swap(a, b);
  const auto na = static_cast<float>(counts_[a]), nb = static_cast<float>(counts_[b]);
  // The count-weighted mean, written as a step from a toward b: for equal
  // prototypes the step is exactly zero, so duplicates stay bit-identical
  // (the sum-then-divide form rounds, and a view would then flip between
  // two nodes that are the same place).
  const float norm_a = protos_.row(a).norm(), norm_b = protos_.row(b).norm();
  protos_.row(a) += (nb / (na + nb)) * (protos_.row(b) - protos_.row(a));
  if (keep_norm_) {
    // Spherical merge: the mean of different views is shorter than any view,
    // and a short prototype is near every input, so it would swallow the
    // memory (a hub). Scaled back to its members' length, it is not.
    const float want = (na * norm_a + nb * norm_b) / (na + nb), have = protos_.row(a).norm();
    if (have > 0 && std::abs(want / have - 1.0f) > 1e-6f) protos_.row(a) *= want / have;
  }
  counts_[a] += counts_[b];
  ++merges_;

  const std::uint32_t last = node_count_ - 1;  // == t == capacity_
  if (b != last) {
    move_node(last, b);
    for (std::uint32_t k = 0; k < last; ++k)
      if (best_[k].partner == last) best_[k].partner = b;
  }
  node_count_ = last;
  refresh_distances(a);
  for (std::uint32_t k = 0; k < node_count_; ++k) {
    if (k == a) continue;
    if (b == t && best_[k].partner == t && displaced_[k].partner < node_count_ && displaced_[k].partner != a) {
      // The input was k's lightest edge and joined a. Every other edge of k
      // is as it was before the input came, when the displaced edge was the
      // lightest, except the edge to a: the lighter of the two, the lower
      // id on a tie (as a rescan would choose). A Ward memory's fresh input
      // is the lightest edge of hundreds of heavy nodes, so this replaces
      // hundreds of rescans of the whole memory per input.
      const Edge p = displaced_[k];
      const float wa = weight(k, a);
      best_[k] = wa < p.weight || (wa == p.weight && a < p.partner) ? Edge{wa, a} : p;
    } else if (best_[k].partner == a || best_[k].partner == b || best_[k].partner >= node_count_) {
      rescan(k);
    } else {
      const float w = weight(k, a);
      if (w < best_[k].weight) best_[k] = Edge{w, a};
    }
  }
  rescan(a);
  if (b != last) rescan(b);
  if (b != last) {
    ++version_;
    notify_merge(a, b, last);
  }
  // The percept is the winner after learning, as classify() would say for
  // the same view (with exact duplicates the lowest id), so that the chain
  // and goal lookups agree on the node of a view. The input's distances to
  // the nodes the merge left alone stand: only a (merged) and b (now the
  // node that was last) are worked out again.
  return reclassify(x, a, b != last ? b : kNoNode);
}

void Bsoc::rebuild() noexcept {
  for (std::uint32_t a = 0; a < node_count_; ++a) refresh_distances(a);
  for (std::uint32_t a = 0; a < node_count_; ++a) rescan(a);
}

void Bsoc::save_params(persist::BlobWriter& w) const { w.put<std::uint64_t>(merges_); }

Status Bsoc::load_params(persist::BlobReader& r) {
  return r.get(merges_);
}

void Bsoc::on_loaded() noexcept { rebuild(); }  // distances and cached edges are derived

}  // namespace engram::clustering
