#pragma once
// Bsoc: Ferrer's Bounded Self-Organizing Clusters. At most M nodes, each
// with a count n. Every pair of nodes has an edge weighted
// max(n_a, n_b) * dist(a, b). A new input becomes a node with n = 1; when
// that makes M + 1 nodes, the two nodes of the lightest edge merge into their
// count-weighted mean with count n_a + n_b. The lower id is kept; the last
// node takes the removed id so that ids stay compact; listeners hear
// (kept, removed, moved).
//
// The merge rule is Ferrer's weight max(n_a, n_b) * dist(a, b) (`count`,
// as published), or the plain distance (`distance`, the default): with a
// camera that never repeats a frame, the count weight makes a new view of a
// well-known place (n large) the heaviest edge of all, so two rarely seen
// distinct places merge instead; by distance, noisy repeats of one place
// join before distinct places do.
//
// Cost per input: O(M d) for the new node's distances, O(M) to find the
// lightest edge from each node's cached lightest edge, and O(M d) to refresh
// the merged node; nodes whose cached edge pointed at a merged node are
// rescanned in O(M) each. All bounded by M and d, never by how many inputs
// came before. Memory: an (M+1)^2 distance matrix.
#include <cmath>
#include <cstdint>
#include <vector>

#include "engram/clustering/clusterer.hpp"

namespace engram::clustering {

enum class BsocMerge : std::uint8_t { Count, Distance, Ward };

class Bsoc final : public Clusterer {
 public:
  static constexpr std::uint32_t kMaxNodes = 4096;
  /// Not real-time safe.
  Bsoc(int dims, std::uint32_t max_nodes, BsocMerge rule = BsocMerge::Count, bool keep_norm = false);
  /// Real-time safe.
  Match learn(const float* x) noexcept override;
  /// Number of merges so far.
  std::uint64_t merges() const noexcept { return merges_; }

 protected:
  void save_params(persist::BlobWriter& w) const override;
  Status load_params(persist::BlobReader& r) override;
  void on_loaded() noexcept override;
  void copy_params_from(const Clusterer& other) noexcept override {
    merges_ = static_cast<const Bsoc&>(other).merges_;
  }

 private:
  struct Edge {
    float weight;
    std::uint32_t partner;
  };
  float weight(std::uint32_t a, std::uint32_t b) const noexcept {
    if (rule_ == BsocMerge::Distance) return d(a, b);
    if (rule_ == BsocMerge::Ward) {
      // Ward's criterion, as a distance: the growth of the within-node spread
      // if a and b became one, sqrt(na nb / (na + nb)) |a - b|.
      const auto na = static_cast<float>(counts_[a]), nb = static_cast<float>(counts_[b]);
      return std::sqrt(na * nb / (na + nb)) * d(a, b);
    }
    const auto n = static_cast<float>(std::max(counts_[a], counts_[b]));
    return n * d(a, b);
  }
  float& d(std::uint32_t a, std::uint32_t b) noexcept { return dist_[a * stride_ + b]; }
  float d(std::uint32_t a, std::uint32_t b) const noexcept { return dist_[a * stride_ + b]; }
  void rescan(std::uint32_t k) noexcept;
  void refresh_distances(std::uint32_t a) noexcept;
  void move_node(std::uint32_t from, std::uint32_t to) noexcept;
  void rebuild() noexcept;

  BsocMerge rule_;
  bool keep_norm_;
  std::uint32_t stride_;
  std::vector<float> dist_;  // (M+1) x (M+1), symmetric
  std::vector<Edge> best_;   // each node's lightest edge
  std::vector<Edge> displaced_;  // learn(): the lightest edge each node had before the input took its place
  std::uint64_t merges_ = 0;
};

}  // namespace engram::clustering
