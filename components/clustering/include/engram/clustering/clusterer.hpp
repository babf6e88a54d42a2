#pragma once
// Clusterer: the memory of places. A fixed number of nodes, each with a
// prototype feature vector; the active node for an input is the one whose
// prototype is nearest (Euclidean). learn() also adapts the memory.
//
// Threading: one thread uses a clusterer (the clustering loop or the
// evaluator). classify() and learn() are real-time safe: no allocation after
// construction (scratch space is preallocated).
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "engram/clustering/distance.hpp"
#include "engram/runtime/persist.hpp"
#include "engram/runtime/result.hpp"

namespace engram::clustering {

/// A clusterer's file id, recorded in memory files (the built-in ones are
/// named; another clusterer takes a number none has had, see
/// clusterer_registry.hpp).
enum class ClustererKind : std::uint8_t { Touzet = 0, Kohonen = 1, Bsoc = 2 };
/// Real-time safe. The built-in clusterer's name ("touzet", ...), "?" for another id.
const char* to_string(ClustererKind k) noexcept;
/// Not real-time safe. The built-in clusterer named `s`.
bool parse_clusterer_kind(const std::string& s, ClustererKind& out) noexcept;

inline constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();

struct Match {
  std::uint32_t node = kNoNode;
  float distance = std::numeric_limits<float>::infinity();
};
/// The most matches a percept carries (memory/percept's MAX_MATCHES).
inline constexpr std::size_t kMaxMatches = 8;

/// Told when two nodes become one, so that whatever is indexed by node id
/// (the Markov chain) can follow. After the merge, the node that had id
/// `moved` takes id `removed` (ids stay compact); moved == removed when no
/// node moved. A `moved` id >= node capacity is a fresh node with no history.
class MergeListener {
 public:
  virtual ~MergeListener() = default;
  /// Called from learn(), on the clusterer's thread. Must be real-time safe.
  virtual void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept = 0;
};

class Clusterer {
 public:
  Clusterer(ClustererKind kind, int dims, std::uint32_t capacity, std::uint32_t extra_rows = 0);
  virtual ~Clusterer() = default;
  Clusterer(const Clusterer&) = delete;
  Clusterer& operator=(const Clusterer&) = delete;

  ClustererKind kind() const noexcept { return kind_; }
  int dims() const noexcept { return dims_; }
  /// The most nodes this clusterer will ever have.
  std::uint32_t capacity() const noexcept { return capacity_; }
  /// Nodes in use (grows to capacity as inputs arrive, for some kinds).
  std::uint32_t node_count() const noexcept { return node_count_; }
  std::uint64_t steps() const noexcept { return steps_; }
  /// Bumped whenever the node set or ids change (merge, new node).
  std::uint64_t version() const noexcept { return version_; }

  /// Not real-time safe (allocates the shifted copies). Refused (false) when
  /// the geometry does not give dims() or the shift is not below the width.
  bool set_alignment(const Alignment& a);
  const Alignment& alignment() const noexcept { return align_; }

  /// Real-time safe. Winner for x without learning.
  Match classify(const float* x) const noexcept;
  /// Real-time safe. The nearest nodes to the input of the last classify()
  /// or learn() (learn ends with one), nearest first, up to out.size() of
  /// them; returns how many. O(M k) for k = out.size().
  std::size_t last_matches(std::span<Match> out) const noexcept;
  /// Real-time safe. The two nearest nodes (for the topographic error).
  void classify2(const float* x, Match& best, Match& second) const noexcept;
  /// Real-time safe. Learns x and returns the node that now stands for it.
  virtual Match learn(const float* x) noexcept = 0;

  const float* prototype(std::uint32_t node) const noexcept { return protos_.row(node).data(); }
  /// Not real-time safe. Every prototype p becomes W p (the features are
  /// mapped by W from now on: see Whitener), and what is derived from the
  /// prototypes (distances, edges) is rebuilt. The map is part of the
  /// memory (its prototypes mean mapped features): kept in its file.
  void transform_prototypes(const Eigen::MatrixXf& W);
  /// The map the features go through before this memory (W of every
  /// transform_prototypes() so far, composed); null: none (the identity).
  const Eigen::MatrixXf* feature_map() const noexcept { return has_map_ ? &feature_map_ : nullptr; }
  std::uint64_t count(std::uint32_t node) const noexcept { return counts_[node]; }

  /// For the topographic error: are two nodes neighbours on the map? False
  /// for kinds without a map topology (has_topology()).
  virtual bool adjacent(std::uint32_t a, std::uint32_t b) const noexcept;
  virtual bool has_topology() const noexcept { return false; }

  /// Not real-time safe.
  void add_merge_listener(MergeListener* l) { listeners_.push_back(l); }

  /// Real-time safe: copies what serialize() saves from `other`, a clusterer
  /// made from the same configuration (no allocation: equal sizes).
  void copy_state_from(const Clusterer& other) noexcept {
    protos_ = other.protos_;
    std::copy(other.counts_.begin(), other.counts_.end(), counts_.begin());
    node_count_ = other.node_count_;
    steps_ = other.steps_;
    version_ = other.version_;
    feature_map_ = other.feature_map_;  // equal sizes: no allocation
    has_map_ = other.has_map_;
    copy_params_from(other);
  }

  /// Not real-time safe. What the input vectors mean (FeatureExtractor::tag()),
  /// saved in memory files; a file with another tag is refused.
  void set_feature_tag(std::string tag) { feature_tag_ = std::move(tag); }
  const std::string& feature_tag() const noexcept { return feature_tag_; }
  /// Not real-time safe. Kind-specific parameters go in save_params/load_params.
  std::vector<char> serialize() const;
  Status deserialize(const std::vector<char>& payload, const std::string& what);

 protected:
  virtual void save_params(persist::BlobWriter& w) const = 0;
  virtual Status load_params(persist::BlobReader& r) = 0;
  /// After a successful deserialize(): rebuild derived state.
  virtual void on_loaded() noexcept {}

  /// copy_state_from(): kind-specific saved state.
  virtual void copy_params_from(const Clusterer& /*other*/) noexcept {}
  void notify_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
    for (auto* l : listeners_) l->on_merge(kept, removed, moved);
  }
  /// Real-time safe. classify(x) when dist2_ already holds x's squared
  /// distances to every node but `a` and `b` (kNoNode: none), whose
  /// prototypes changed since (a merge): only those are worked out again,
  /// in the same arithmetic, so the match and last_matches() are
  /// classify()'s bit for bit at a fraction of its cost. With alignment on,
  /// a full classify().
  Match reclassify(const float* x, std::uint32_t a, std::uint32_t b) noexcept;
  /// Real-time safe. |prototype(i) - x|^2, as classify() works it out.
  float squared_distance(std::uint32_t i, const float* x) const noexcept;
  /// Real-time safe. The nearest node by dist2_ (the lowest id on a tie).
  Match nearest() const noexcept;
  /// Real-time safe. After classify(x): x aligned (shifted) to `node`, in a
  /// buffer of the clusterer's own that the next classify() leaves alone;
  /// x itself when alignment is off.
  const float* aligned_input(std::uint32_t node, const float* x) noexcept;
  /// Pulls row i of the prototypes toward x by alpha. Real-time safe.
  void pull(std::uint32_t i, const float* x, float alpha) noexcept {
    protos_.row(i) += alpha * (Eigen::Map<const Eigen::RowVectorXf>(x, dims_) - protos_.row(i));
  }

  ClustererKind kind_;
  int dims_;
  std::uint32_t capacity_;
  std::uint32_t node_count_ = 0;
  std::uint64_t steps_ = 0;
  std::uint64_t version_ = 0;
  Prototypes protos_;                  // (capacity + extra_rows) x dims
  std::vector<std::uint64_t> counts_;  // wins (or merged counts for BSOC)
  mutable Vec dist2_;                  // scratch: squared distances
  Alignment align_;
  mutable std::vector<float> shifted_;      // (2 max_shift + 1) shifted copies of the input
  mutable std::vector<std::int8_t> shift_;  // best shift per node, from the last classify()
  std::vector<float> aligned_;              // the input aligned to a node
  std::vector<MergeListener*> listeners_;
  std::string feature_tag_;
  Eigen::MatrixXf feature_map_;  // dims x dims (allocated once: copies do not allocate)
  bool has_map_ = false;
};

/// Grid geometry shared by the two SOMs.
struct Grid {
  int width = 8, height = 8;
  int x(std::uint32_t n) const { return static_cast<int>(n) % width; }
  int y(std::uint32_t n) const { return static_cast<int>(n) / width; }
  bool adjacent4(std::uint32_t a, std::uint32_t b) const {
    const int dx = std::abs(x(a) - x(b)), dy = std::abs(y(a) - y(b));
    return dx + dy == 1;
  }
};

}  // namespace engram::clustering
