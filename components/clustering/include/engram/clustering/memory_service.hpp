#pragma once
// MemoryService: the clustering component's logic, without DDS. Stepped by
// engram-clustering's cycle (one frame at a time) and driven in-process by
// tests:
//  - step(): a frame's features, classified or learned, with its best few
//    matches (what memory/percept carries);
//  - goals: prepare_goal() turns a goal into a GoalRequest off the real-time
//    thread (decoding and resizing an image of up to 640x480 costs more than
//    a cycle may spend, and may use OpenCV's thread pool); answer() then
//    classifies it in the cycle, never learning from it;
//  - the memory view: fill_view() copies prototypes and counts in the cycle
//    (a memcpy into a preallocated snapshot) and render_thumbnails() draws
//    them from another thread.
// Memory files are loaded here; saving stays with the component (it owns
// the saver thread).
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engram/clustering/memory.hpp"
#include "engram/clustering/whitener.hpp"

namespace engram::clustering {

/// A frame or a goal image, as raw bytes.
struct Image {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  int width = 0, height = 0;
  PixelFormat format = PixelFormat::Gray8;
};

struct PerceptResult {
  Match best;
  std::uint32_t node_count = 0;
  std::uint64_t memory_version = 0;
  bool learned = false;
  std::array<Match, kMaxMatches> matches{};  // nearest first
  std::size_t match_count = 0;
  /// A goal picture watched for (watch_goal) was seen in this frame: its
  /// answer (found_goal()) is now valid, with this view's node.
  bool goal_found = false;
};

enum class GoalKind : std::uint8_t { Image, CurrentView, Node, Clear };

/// A goal made ready for answer(): an image's features already computed.
struct GoalRequest {
  std::uint64_t goal_seq = 0;
  GoalKind kind = GoalKind::Clear;
  std::uint32_t node = 0;    // GoalKind::Node
  bool features_ok = false;  // GoalKind::Image: the image could be read
  std::vector<float> x;      // GoalKind::Image: its features (sized by make_goal_request)
};

struct GoalAnswer {
  std::uint64_t goal_seq = 0;
  std::uint64_t memory_version = 0;
  bool valid = false;          // node is the goal
  bool unknown_place = false;  // nothing in memory looks like the image
  std::uint32_t node = kNoNode;
  float distance = 0;
  /// GoalKind::Image: the picture's nearest nodes, nearest first (node is the first).
  std::array<Match, kMaxMatches> matches{};
  std::size_t match_count = 0;
};

/// The memory as the view shows it: prototypes and counts of its nodes.
/// A node's colour exemplar: a frame it learned from, kExemplarW x
/// kExemplarH RGB, the most typical one seen (nearest its node when learned).
inline constexpr int kExemplarW = 16, kExemplarH = 12;
inline constexpr std::size_t kExemplarBytes = static_cast<std::size_t>(kExemplarW) * kExemplarH * 3;

struct ViewSnapshot {
  std::uint64_t memory_version = 0;
  std::uint32_t node_count = 0;
  int width = 0, height = 0, channels = 1;  // of each prototype (features.*)
  std::vector<std::uint64_t> counts;        // capacity entries
  std::vector<float> prototypes;            // capacity x dims
  std::vector<std::uint8_t> exemplars;      // capacity x kExemplarBytes (RGB)
  std::vector<std::uint8_t> has_exemplar;   // capacity entries: 1 where the node has one
};

struct MemoryServiceConfig {
  FeatureConfig features;
  ClustererConfig clusterer;
  float goal_match_max = 0;  // a goal image farther than this from every node is unknown (0 = always match)
  WhitenConfig whiten;       // the features' map from spin-away-and-back pairs (pairs = 0: off)
};

/// What the frame given to step() is, for the whitening: the first view
/// after an action finished, with the action's turn (+1 a spin left, -1 a
/// spin right, 0 anything else), or any other frame.
inline constexpr int kNotAnOutcome = OutcomeViews::kNotAnOutcome;

class MemoryService : private MergeListener {
 public:
  /// Not real-time safe. Errors (code 2) for impossible configurations.
  static Result<std::unique_ptr<MemoryService>> make(const MemoryServiceConfig& cfg);
  /// Not real-time safe. memory.* and features.* (add_memory_schema) plus memory.goal_match_max.
  static MemoryServiceConfig config_from(const Config& c);
  /// Not real-time safe. Adds memory.goal_match_max (add_memory_schema adds the rest).
  static void add_schema(ConfigSchema& s);

  /// Not real-time safe. Loads a memory file; refuses a damaged or
  /// mismatched one with a message, leaving the memory empty and the file as it is.
  Status load(const std::string& path);

  /// Real-time safe (once warmed up for the frame size), except once: the
  /// step that completes memory.whiten_pairs estimates the map and maps the
  /// memory (an eigen-decomposition of dims x dims and a rebuild of the
  /// memory's edges: tens of ms at 1024 nodes, once in the robot's life).
  /// False when the frame's bytes do not match its size and format.
  /// `turn`: what the frame is (kNotAnOutcome, or an action outcome's turn).
  bool step(const Image& frame, bool learning, PerceptResult& out, int turn = kNotAnOutcome) noexcept;
  /// The features' map: active once estimated (or loaded with the memory).
  const Whitener& whitener() const noexcept { return *whiten_; }
  /// Real-time safe once warmed up for the image size. An image's features,
  /// mapped as step() maps a frame's, into out (features().dims() floats):
  /// nothing is learned and the whitening is not fed. It uses the cycle's
  /// extractor, so call it from the thread that calls step(). False when the
  /// bytes do not match the size and format.
  bool view_features(const Image& image, float* out) noexcept;

  /// Not real-time safe. A request with its feature buffer allocated.
  GoalRequest make_goal_request() const;
  /// Real-time safe. answer(r), and a goal picture that no place looks like
  /// (unknown_place) is watched for: each frame step() sees afterwards
  /// checks whether it is the place (see watch_goal). Any other answer stops
  /// the watch.
  GoalAnswer answer_and_watch(const GoalRequest& r) noexcept;
  /// Real-time safe. Watches for the goal picture whose features (mapped,
  /// as view_features() gives them) are `x_mapped`: the first frame that
  /// step() sees whose nearest node is within memory.goal_match_max of the
  /// picture ends the watch with PerceptResult::goal_found, and
  /// found_goal() answers the goal with that node. Without
  /// memory.goal_match_max (0) nothing is watched.
  void watch_goal(std::uint64_t goal_seq, const float* x_mapped) noexcept;
  /// Real-time safe.
  void stop_watching() noexcept { watching_ = false; }
  bool watching() const noexcept { return watching_; }
  /// The answer of the goal found by the last step() that set goal_found.
  const GoalAnswer& found_goal() const noexcept { return found_; }
  /// Not real-time safe (decodes and resizes the image). The goal thread's
  /// own: it never touches what step() uses, so it may run while the cycle
  /// does. For GoalKind::Image, computes the image's features into r.x.
  void prepare_goal(GoalKind kind, std::uint64_t goal_seq, std::uint32_t node, const Image* image, GoalRequest& r);
  /// Real-time safe. Classifies the goal (never learning from it).
  GoalAnswer answer(const GoalRequest& r) const noexcept;

  /// Not real-time safe. A snapshot with room for every node.
  ViewSnapshot make_view_snapshot() const;
  /// Real-time safe: copies into the preallocated snapshot.
  void fill_view(ViewSnapshot& v) const noexcept;

  Clusterer& memory() noexcept { return *memory_; }
  const Clusterer& memory() const noexcept { return *memory_; }
  const FeatureExtractor& features() const noexcept { return *fx_; }
  const MemoryServiceConfig& config() const noexcept { return cfg_; }
  /// Real-time safe. Node i's colour exemplar (kExemplarBytes of RGB), or
  /// nullptr while it has none (a node loaded from a file, until it learns
  /// a frame again: the memory file keeps no images).
  const std::uint8_t* exemplar(std::uint32_t i) const noexcept;

 private:
  MemoryService() = default;
  // The exemplars follow the memory's merges.
  void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept override;
  void keep_exemplar(const Image& frame, const Match& best) noexcept;
  MemoryServiceConfig cfg_;
  std::vector<std::uint8_t> exemplars_;  // capacity x kExemplarBytes
  std::vector<float> exemplar_dist_;     // per node: its exemplar's distance when learned (+inf: none)
  std::uint32_t fresh_ = kNoNode;        // the node the frame being learned made, if any
  std::vector<float> watch_x_;           // the goal picture watched for (mapped features)
  bool watching_ = false;
  std::uint64_t watch_seq_ = 0;
  GoalAnswer found_;
  void check_watch(PerceptResult& out) noexcept;
  std::unique_ptr<FeatureExtractor> fx_, goal_fx_;  // the cycle's, the goal thread's
  std::unique_ptr<Clusterer> memory_;
  std::vector<float> x_;  // the last frame's features (mapped once the whitening is active)
  bool have_view_ = false;
  std::unique_ptr<Whitener> whiten_;
  mutable std::vector<float> goal_x_;  // a goal's features, mapped (answer(), in the cycle)
};

/// Not real-time safe (OpenCV resizes). Draws node i's prototype (its grey
/// or Y channel) as a tw x th grey thumbnail at out + i * tw * th, each
/// stretched to its own range (patch-normalised features lie around zero,
/// raw ones in [0, 1]; either way the picture shows). Writes
/// min(v.node_count, max_nodes) thumbnails and returns how many.
std::uint32_t render_thumbnails(const ViewSnapshot& v, int tw, int th, std::uint8_t* out, std::uint32_t max_nodes);

/// Not real-time safe. The first `n` nodes' colour exemplars as one JPEG
/// (`cols` tiles a row; a node without one is a black tile), at most
/// `max_bytes` (the quality is lowered until it fits). False when no node
/// has an exemplar or it cannot fit.
bool encode_exemplars(const ViewSnapshot& v, std::uint32_t n, std::vector<std::uint8_t>& jpeg, std::size_t max_bytes,
                      std::uint32_t& cols);

}  // namespace engram::clustering
