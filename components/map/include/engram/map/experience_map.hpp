#pragma once
// ExperienceMap: where the robot is, from what it sees and how it moved
// (RatSLAM's experience map, Milford and Wyeth 2008; OpenRatSLAM, Ball et
// al. 2013), with a small bank of pose hypotheses in place of pose cells.
//
// An experience ties an appearance (up to kViewNodes memory nodes, the
// percepts' winners seen there) to a pose estimate (x, y in metres, theta
// in radians) from path integration. Links carry the action and the
// motion the body measured (odometry); per (experience, action) the map
// counts where the action led (like the Markov chain) and keeps the mean
// measured motion.
//
// Where the robot is: a bank of at most `hypotheses` weighted hypotheses,
// each an experience (or a place not yet mapped, with the pose path
// integration gives it). Per observe():
//  1. predict with the finished action's measured motion: a hypothesis
//     follows the learned links of (experience, action); where there are
//     none, it goes to the experience path integration lands on (within
//     match_radius_m and match_angle_deg), else to a new place at that
//     pose. A share `slip` stays put: the wheels may have measured a motion
//     the body did not make; a share `overshoot` goes on as far again (the
//     body slid on);
//  2. correct with the view: an experience weighs view_decay^rank, rank the
//     place of its best node among the percept's matches (nearest first)
//     whose nodes the map knows (the memory's node made from this very view
//     says nothing of which experience it is), so no constant depends on
//     the features' scale; an unmapped place
//     weighs new_place; then a share `recovery` of the mass is given to the
//     experiences the view alone names. A view that names an experience far
//     from where path integration puts the robot therefore wins only after
//     a few consistent steps (each multiplies its odds by about
//     1 / new_place), and one stray view does not;
//  3. the best hypothesis, when it holds at least `sure` of the mass, is
//     where the robot is: a new place becomes an experience (learning), a
//     known one learns the view's node, and the step from the last sure
//     experience is linked;
//  4. relax(): loop closures correct the poses, a bounded number of links
//     per call (the dominant outcome of each (experience, action) pulls the
//     two poses toward the measured motion).
//
// kind Lattice (map.kind=lattice): the poses are not metres but the lattice
// of the robot's own motion primitives: a forward moves one cell along the
// heading (a diagonal one on odd headings of 8), a spin turns one of
// `headings`. The wheels' small errors are not integrated at all; what is
// modelled is what goes wrong on a lattice: a share `slip` of each
// hypothesis' mass did nothing, the same share did it twice. A forward's
// measured length says whether the body faces an axis or a diagonal, so a
// turn that slipped shows at the next forward (`parity_miss`). Each
// hypothesis is a lattice pose; a pose that has an experience weighs the
// view by that place's node counts, smoothed (`view_prior`) toward the
// memory's node frequencies, which is also what a place not yet mapped
// weighs; the product is tempered (`view_temper`). The best hypothesis is
// where the robot is; learning, its pose becomes (or teaches) an
// experience, and the step from the previous best is linked. No relaxation:
// a lattice pose is corrected by the filter, not by bending the map.
//
// Nothing but percepts (their matches) and measured motion reaches the map.
// Everything after construction is real-time safe unless its comment says
// otherwise: fixed arrays, no allocation, no locks, no exceptions. The cost
// of a call is bounded by the configuration (capacity, hypotheses, matches).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engram/clustering/clusterer.hpp"
#include "engram/runtime/result.hpp"

namespace engram::map {

inline constexpr std::uint32_t kNone = clustering::kNoNode;
inline constexpr std::size_t kViewNodes = 4;   // memory nodes one experience keeps
inline constexpr std::size_t kLinkSlots = 4;   // outcomes kept per (experience, action)
inline constexpr std::size_t kMaxHypotheses = 64;
inline constexpr std::size_t kInLinks = 8;     // links into one experience kept for the local frame
inline constexpr std::size_t kLocalMax = 96;   // experiences the local frame reaches at most
inline constexpr std::size_t kProposals = 4;   // experiences the view proposes where no link leads

// Experience: poses by path integration in metres, closed by the views;
// Lattice: poses on the lattice of the robot's own motion primitives (see
// below); None: no map.
enum class MapKind : std::uint8_t { None, Experience, Lattice };
const char* to_string(MapKind k) noexcept;

/// A pose on the floor: metres and radians (counter-clockwise, 0 = +x).
struct Pose2 {
  float x = 0, y = 0, theta = 0;
};

/// The motion the body measured for one finished action: forward distance
/// (metres) and turn (radians, counter-clockwise), turn first.
struct Odometry {
  float forward_m = 0, turn_rad = 0;
};

/// Real-time safe. `p` moved by `m` (turn, then forward along the new heading).
Pose2 compose(const Pose2& p, const Odometry& m) noexcept;
/// Real-time safe. An angle in (-pi, pi].
float wrap_angle(float a) noexcept;

struct MapConfig {
  MapKind kind = MapKind::None;    // the schema (map.kind) defaults to experience
  std::uint32_t capacity = 1024;   // experiences
  std::uint32_t actions = 3;       // learnable actions (Forward, SpinLeft, SpinRight[, Back])
  std::uint32_t hypotheses = 32;   // pose hypotheses kept (at most kMaxHypotheses)
  float match_radius_m = 0.25f;    // path integration lands on an experience this near ...
  float match_angle_deg = 22.5f;   // ... and facing within this
  double view_decay = 0.5;         // an experience's view likelihood: view_decay^rank
  double new_place = 0.25;         // the view likelihood of a place not yet mapped
  double slip = 0.05;              // share of the mass that stays put after an action
  double overshoot = 0.0;          // share of the mass that moves twice the measured motion
  double recovery = 0.05;          // share given to what the view alone names
  double sure = 0.5;               // the best hypothesis must hold more than this of the mass to count as where the robot is
  double create_sure = 0.5;        // ... and a new place above this share (and above `sure`) becomes an experience
  std::uint32_t relax_links = 64;  // links relaxed per relax() call
  bool view_led = true;            // where no link leads: the places the view names (and a new place), not the global poses
  std::uint32_t local_hops = 12;   // view_led: the local frame reaches this many links (either way)
  double landing_share = 0.5;      // view_led: the share of the mass the experience the global poses land on takes
  float relax_rate = 0.5f;         // share of a link's error corrected per relaxation
  // kind Lattice:
  std::uint32_t headings = 8;      // spins per full turn (4 or 8: the lattice's headings)
  double view_prior = 3.0;         // pseudo-views of a place: its view likelihood is smoothed toward the memory's node frequencies
  double view_temper = 0.5;        // the view likelihood's exponent (views of one place vary; one view is weak evidence)
  double parity_miss = 1e-3;       // likelihood of a forward whose measured length is the other heading class's (axis or diagonal)
  std::uint32_t node_capacity = 65'536;  // memory node ids counted for the node frequencies (larger ids count as unseen)
};

struct Experience {
  Pose2 pose;
  std::array<std::uint32_t, kViewNodes> nodes{kNone, kNone, kNone, kNone};
  std::array<std::uint32_t, kViewNodes> node_counts{};
  std::uint32_t visits = 0;
};

struct LinkSlot {
  std::uint32_t to = kNone;
  std::uint32_t count = 0;
};

/// One (experience, action): where it led, and the mean measured motion.
struct LinkRow {
  std::array<LinkSlot, kLinkSlots> slots{};
  std::uint32_t total = 0;
  Odometry motion;  // mean measured motion over `total`
};

struct PoseHypothesis {
  std::uint32_t experience = kNone;  // kNone: a place not yet mapped, at `pose`
  Pose2 pose;
  double probability = 0;
};

/// What one observe() concluded.
struct MapStep {
  std::uint32_t experience = kNone;  // the best hypothesis's experience (kNone: unmapped or unknown)
  double probability = 0;            // its mass
  bool sure = false;                 // probability > sure
  bool created = false;              // a new experience was made for this view
  bool linked = false;               // a transition was learned: from --action--> experience
  std::uint32_t from = kNone;
  std::uint32_t action = 0;
};

class ExperienceMap {
 public:
  /// Not real-time safe (allocates the fixed arrays).
  explicit ExperienceMap(const MapConfig& cfg);

  const MapConfig& config() const noexcept { return cfg_; }
  std::uint32_t capacity() const noexcept { return cfg_.capacity; }
  std::uint32_t size() const noexcept { return count_; }
  const Experience& experience(std::uint32_t e) const noexcept { return exps_[e]; }
  const LinkRow& links(std::uint32_t e, std::uint32_t action) const noexcept { return rows_[row(e, action)]; }
  std::span<const PoseHypothesis> hypotheses() const noexcept { return {bank_.data(), bank_count_}; }
  /// Real-time safe. The best hypothesis's experience, kNone when lost or unmapped.
  std::uint32_t current() const noexcept { return bank_count_ ? bank_[0].experience : kNone; }
  double current_probability() const noexcept { return bank_count_ ? bank_[0].probability : 0.0; }
  /// Real-time safe. Where path integration puts the robot (the best hypothesis's pose).
  Pose2 pose() const noexcept { return bank_count_ ? bank_[0].pose : Pose2{}; }
  /// Real-time safe. kind Lattice: the best hypothesis's lattice cell and
  /// heading; false when there is none (or another kind).
  bool lattice_cell(int& x, int& y, int& heading) const noexcept {
    if (cfg_.kind != MapKind::Lattice || bank_count_ == 0) return false;
    x = bank_cell_[0].x;
    y = bank_cell_[0].y;
    heading = bank_cell_[0].h;
    return true;
  }
  /// Experiences made since construction or the last load, and views that wanted one when the map was full.
  std::uint64_t created() const noexcept { return created_; }
  std::uint64_t full_drops() const noexcept { return full_drops_; }
  std::uint64_t relocalisations() const noexcept { return relocalisations_; }

  /// Real-time safe. One view. `action` is the learnable action (0-based)
  /// whose outcome this view is, with the motion the body measured; a
  /// negative action: a view with no action before it (the first one, or
  /// after relocated()). `learning`: make experiences and links.
  MapStep observe(int action, const Odometry& motion, std::span<const clustering::Match> matches, bool learning) noexcept;

  /// Real-time safe. Relaxes up to relax_links links (round robin); returns how many.
  std::uint32_t relax() noexcept;

  /// Real-time safe. The body was carried elsewhere: the bank is emptied and
  /// the next view alone decides (no experience is made until the robot
  /// knows again where it is).
  void relocated() noexcept;
  /// Real-time safe. A person says the robot is at experience `e`.
  void locate(std::uint32_t e) noexcept;
  /// Real-time safe. The memory merged node `removed` into `kept`; `moved` took id `removed`.
  void apply_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;
  /// Real-time safe. The memory's node ids mean nothing any more: every
  /// experience forgets its appearance (poses and links stay).
  void forget_views() noexcept;
  /// Real-time safe. Forget everything.
  void clear() noexcept;

  /// Real-time safe. The experiences a goal picture names: those holding the
  /// nearest match's node (or, when no experience holds it, the next
  /// match's), then those of further matches within goal_ratio x the nearest
  /// distance; most visited first, up to out.size(). Returns how many.
  /// kind Lattice: the places whose views make the picture at least half as
  /// likely as the likeliest place does (and more likely than a place never
  /// seen), likeliest first; O(size() x matches).
  std::size_t goal_experiences(std::span<const clustering::Match> matches, double goal_ratio,
                               std::span<std::uint32_t> out) const noexcept;
  /// Real-time safe. The experiences holding memory node `node`, most visited first.
  std::size_t experiences_of(std::uint32_t node, std::span<std::uint32_t> out) const noexcept;

  /// Not real-time safe. The map as a payload (see save_map).
  std::vector<char> serialize() const;
  /// Not real-time safe. Refuses a payload made for another capacity or action count.
  Status deserialize(const std::vector<char>& payload, const std::string& what);

 private:
  std::size_t row(std::uint32_t e, std::uint32_t a) const noexcept { return static_cast<std::size_t>(e) * cfg_.actions + a; }
  void predict(std::uint32_t action, const Odometry& m) noexcept;
  struct Target {
    std::uint32_t experience = kNone;
    Pose2 pose;
    double probability = 0;
  };
  static constexpr std::size_t kMaxTargets = kLinkSlots + kProposals + 2;
  // Where one action leads from (e, pose), with `mass` shared out, into out[n..].
  void go(std::uint32_t e, const Pose2& pose, std::uint32_t action, const Odometry& m, double mass, std::span<Target> out,
          std::size_t& n) noexcept;
  void correct() noexcept;         // with the likelihoods rank_matches() left
  void seed_from_view() noexcept;  // the same, from the view alone
  // The experience nearest where path integration lands within 1.5 times the
  // window (near: within the window itself), or kNone.
  std::uint32_t landing(const Pose2& q, bool& near) const noexcept;
  // view_led: the experiences within local_hops links of `from` (either
  // way), their poses composed from the links' measured motions in
  // `from`'s frame (local_of_, local_pose_ until the next call): a loop
  // closure that does not depend on global poses bent elsewhere.
  void local_frame(std::uint32_t from) noexcept;
  std::uint32_t dominant(const LinkRow& r) const noexcept;
  bool within(const Pose2& p, const Pose2& q, float scale, float& d) const noexcept;
  void rebuild_inlinks() noexcept;
  void go_view_led(std::uint32_t e, const Pose2& pose, const Odometry& m, double mass, std::span<Target> out,
                   std::size_t& n) noexcept;
  void add_inlink(std::uint32_t to, std::uint32_t from, std::uint32_t action) noexcept;
  // The view's ranks, and each experience's likelihood against them (likelihood_).
  void rank_matches(std::span<const clustering::Match> matches) noexcept;
  void add(std::uint32_t e, const Pose2& pose, double p) noexcept;  // into next_, merging duplicates
  void settle() noexcept;
  void collapse_unmapped() noexcept;  // next_ -> bank_: normalised, sorted, at most `hypotheses`
  std::uint32_t make_experience(const Pose2& pose, std::uint32_t node) noexcept;
  void learn_view(std::uint32_t e, std::uint32_t node) noexcept;
  void link(std::uint32_t from, std::uint32_t action, std::uint32_t to, const Odometry& m) noexcept;
  // The step ends at s.experience when `here` (the robot is sure it is
  // there): learning (`learn`), the step from the last sure place is linked.
  void link_step(MapStep& s, bool here, int action, const Odometry& motion, bool learn) noexcept;
  // kind Lattice.
  struct Cell {
    std::int32_t x = 0, y = 0, h = 0;
  };
  MapStep observe_lattice(int action, const Odometry& motion, std::span<const clustering::Match> matches, bool learning) noexcept;
  void lattice_predict(const Odometry& m) noexcept;
  void lattice_correct(std::span<const clustering::Match> matches) noexcept;
  void lattice_seed(std::span<const clustering::Match> matches) noexcept;
  double lattice_likelihood(std::uint32_t e, std::span<const clustering::Match> matches) const noexcept;  // tempered
  double lattice_view(std::uint32_t e, std::span<const clustering::Match> matches) const noexcept;        // not tempered
  std::size_t lattice_goals(std::span<const clustering::Match> matches, std::span<std::uint32_t> out) const noexcept;
  void lattice_add(const Cell& c, double p) noexcept;  // into next_/next_cell_, merging duplicates
  void lattice_settle() noexcept;                      // next_ -> bank_: normalised, sorted, at most `hypotheses`
  std::uint32_t lattice_find(const Cell& c) const noexcept;
  void lattice_index(std::uint32_t e) noexcept;
  void lattice_reindex() noexcept;
  Cell lattice_step(const Cell& c, int forward, int turn) const noexcept;
  Pose2 lattice_pose(const Cell& c) const noexcept;
  void count_node(std::uint32_t node, std::int64_t by) noexcept;

  MapConfig cfg_;
  float radius2_, angle_rad_;
  double far_;  // the view likelihood of an experience none of whose nodes the view matches
  std::vector<double> likelihood_;  // per experience, for the view being observed
  std::array<double, clustering::kMaxMatches + 1> decay_pow_{};  // view_decay^rank; the last is far_
  std::vector<Experience> exps_;
  std::vector<LinkRow> rows_;
  struct InLink {
    std::uint32_t from = kNone, action = 0;
  };
  std::vector<std::array<InLink, kInLinks>> in_;  // per experience: rows that led to it
  std::vector<std::uint8_t> in_next_;             // round-robin slot to overwrite
  std::vector<std::uint32_t> local_of_;           // experience -> index in local_exp_, or kNone
  std::array<std::uint32_t, kLocalMax> local_exp_{};
  std::array<Pose2, kLocalMax> local_pose_{};
  std::array<std::uint8_t, kLocalMax> local_hop_{};
  std::size_t local_count_ = 0;
  std::uint32_t count_ = 0;
  std::array<PoseHypothesis, kMaxHypotheses> bank_{}, next_{};
  std::size_t bank_count_ = 0, next_count_ = 0;
  std::array<std::uint32_t, clustering::kMaxMatches> ranked_{};  // this view's matches the map knows, nearest first
  std::size_t rank_count_ = 0;
  std::uint32_t winner_ = kNone;  // this view's winner, when an experience holds it
  std::vector<std::uint32_t> holders_;  // the experiences holding it, in id order (rank_matches)
  std::size_t holder_count_ = 0;
  std::uint32_t last_sure_ = kNone;  // the experience of the last sure step, for links
  bool last_sure_fresh_ = false;     // it was the step right before this one
  std::uint32_t relax_at_ = 0;       // round-robin cursor over rows
  std::uint64_t created_ = 0, full_drops_ = 0, relocalisations_ = 0;
  // kind Lattice:
  std::vector<Cell> cell_of_;                  // per experience: its lattice pose
  std::vector<std::uint32_t> cell_index_;      // open addressing: experience ids (kNone: empty)
  std::array<Cell, kMaxHypotheses> bank_cell_{}, next_cell_{};
  std::vector<std::uint32_t> node_views_;      // per memory node: views learned as it, over every place
  std::uint64_t views_ = 0;                    // their sum
  float short_step_ = 0, long_step_ = 0;       // the shortest and longest forward measured (0: none yet)
};

/// Not real-time safe. Atomically saves the map (kind "experience-map"),
/// followed by `extra` (the planner puts its chain over experiences there).
Status save_map(const std::string& path, const ExperienceMap& m, const std::vector<char>& extra = {});
/// Not real-time safe. Loads a map saved by save_map; `extra` gets what was
/// saved after it. A truncated, damaged, foreign or older file is refused
/// with a message naming it and why, and left untouched; so is a map made
/// for another capacity or action count. On error `m` is unchanged.
Status load_map(const std::string& path, ExperienceMap& m, std::vector<char>* extra = nullptr);

}  // namespace engram::map
