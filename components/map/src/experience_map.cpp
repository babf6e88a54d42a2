#include "engram/map/experience_map.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#include "engram/runtime/persist.hpp"

namespace engram::map {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;
constexpr double kDrop = 1e-9;  // hypotheses lighter than this are forgotten
// The map payload's own version (inside the persist container's): 1 is the
// first; 2 adds the kind and, for a lattice, each experience's lattice pose.
constexpr std::uint32_t kMapVersion = 2;
constexpr const char* kKind = "experience-map";
}  // namespace

const char* to_string(MapKind k) noexcept {
  return k == MapKind::Experience ? "experience" : k == MapKind::Lattice ? "lattice" : "none";
}

float wrap_angle(float a) noexcept {
  if (!std::isfinite(a)) return 0.0f;
  a = std::fmod(a, 2.0f * kPi);
  if (a > kPi) a -= 2.0f * kPi;
  if (a <= -kPi) a += 2.0f * kPi;
  return a;
}

Pose2 compose(const Pose2& p, const Odometry& m) noexcept {
  Pose2 q;
  q.theta = wrap_angle(p.theta + m.turn_rad);
  q.x = p.x + m.forward_m * std::cos(q.theta);
  q.y = p.y + m.forward_m * std::sin(q.theta);
  return q;
}

ExperienceMap::ExperienceMap(const MapConfig& cfg)
    : cfg_(cfg),
      radius2_(cfg.match_radius_m * cfg.match_radius_m),
      angle_rad_(cfg.match_angle_deg * kPi / 180.0f),
      far_(std::pow(cfg.view_decay, static_cast<double>(clustering::kMaxMatches))),
      likelihood_(cfg.capacity, 0.0),
      exps_(cfg.capacity),
      rows_(static_cast<std::size_t>(cfg.capacity) * cfg.actions),
      in_(cfg.capacity),
      in_next_(cfg.capacity, 0),
      local_of_(cfg.capacity, kNone),
      holders_(cfg.capacity, kNone),
      cell_of_(cfg.kind == MapKind::Lattice ? cfg.capacity : 0),
      cell_index_(cfg.kind == MapKind::Lattice ? std::bit_ceil(std::max<std::size_t>(16, 2 * static_cast<std::size_t>(cfg.capacity))) : 0,
                  kNone),
      node_views_(cfg.kind == MapKind::Lattice ? cfg.node_capacity : 0, 0) {
  cfg_.hypotheses = std::clamp<std::uint32_t>(cfg_.hypotheses, 1, kMaxHypotheses);
  if (cfg_.headings != 4) cfg_.headings = 8;
  for (std::size_t r = 0; r < decay_pow_.size(); ++r) decay_pow_[r] = std::pow(cfg_.view_decay, static_cast<double>(r));
}

void ExperienceMap::clear() noexcept {
  std::fill(exps_.begin(), exps_.end(), Experience{});
  std::fill(rows_.begin(), rows_.end(), LinkRow{});
  std::fill(in_.begin(), in_.end(), std::array<InLink, kInLinks>{});
  std::fill(in_next_.begin(), in_next_.end(), std::uint8_t{0});
  for (std::size_t k = 0; k < local_count_; ++k) local_of_[local_exp_[k]] = kNone;
  local_count_ = 0;
  count_ = 0;
  bank_count_ = next_count_ = 0;
  last_sure_ = kNone;
  last_sure_fresh_ = false;
  relax_at_ = 0;
  std::fill(cell_index_.begin(), cell_index_.end(), kNone);
  std::fill(node_views_.begin(), node_views_.end(), 0u);
  views_ = 0;
  short_step_ = long_step_ = 0;
}

void ExperienceMap::relocated() noexcept {
  bank_count_ = 0;
  last_sure_ = kNone;
  last_sure_fresh_ = false;
}

void ExperienceMap::locate(std::uint32_t e) noexcept {
  if (e >= count_) return;
  bank_[0] = PoseHypothesis{e, exps_[e].pose, 1.0};
  if (cfg_.kind == MapKind::Lattice) bank_cell_[0] = cell_of_[e];
  bank_count_ = 1;
  last_sure_ = e;
  last_sure_fresh_ = false;  // no action links the step before to this one
}

void ExperienceMap::apply_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  if (kept == removed) return;
  if (kept < node_views_.size() && removed < node_views_.size()) {
    node_views_[kept] += node_views_[removed];
    node_views_[removed] = 0;
    if (moved != removed && moved < node_views_.size()) {
      node_views_[removed] = node_views_[moved];
      node_views_[moved] = 0;
    }
  }
  for (std::uint32_t e = 0; e < count_; ++e) {
    Experience& x = exps_[e];
    // removed -> kept (summing with kept where both are held), then moved -> removed.
    std::size_t at_kept = kViewNodes, at_removed = kViewNodes;
    for (std::size_t k = 0; k < kViewNodes; ++k) {
      if (x.nodes[k] == kept) at_kept = k;
      if (x.nodes[k] == removed) at_removed = k;
    }
    if (at_removed < kViewNodes) {
      if (at_kept < kViewNodes) {
        x.node_counts[at_kept] += x.node_counts[at_removed];
        x.nodes[at_removed] = kNone;
        x.node_counts[at_removed] = 0;
      } else {
        x.nodes[at_removed] = kept;
      }
    }
    if (moved != removed && moved != kNone)
      for (std::size_t k = 0; k < kViewNodes; ++k)
        if (x.nodes[k] == moved) x.nodes[k] = removed;
  }
}

void ExperienceMap::forget_views() noexcept {
  for (std::uint32_t e = 0; e < count_; ++e) {
    exps_[e].nodes.fill(kNone);
    exps_[e].node_counts.fill(0);
  }
  std::fill(node_views_.begin(), node_views_.end(), 0u);
  views_ = 0;
  bank_count_ = 0;
  last_sure_fresh_ = false;
}

void ExperienceMap::rank_matches(std::span<const clustering::Match> matches) noexcept {
  // A match whose node no experience holds (the memory's node for this very
  // view, just made) says nothing of which experience this is: the ranks
  // count only the nodes the map knows. Each experience's likelihood is
  // then view_decay^(the rank of its best node), far_ for none.
  const std::size_t n = std::min(matches.size(), clustering::kMaxMatches);
  std::array<bool, clustering::kMaxMatches> known{};
  for (std::uint32_t e = 0; e < count_; ++e)
    for (std::uint32_t v : exps_[e].nodes)
      if (v != kNone)
        for (std::size_t k = 0; k < n; ++k) known[k] = known[k] || matches[k].node == v;
  rank_count_ = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (known[k]) ranked_[rank_count_++] = matches[k].node;
  winner_ = n > 0 && known[0] ? matches[0].node : kNone;
  holder_count_ = 0;
  for (std::uint32_t e = 0; e < count_; ++e) {
    std::size_t best = clustering::kMaxMatches;
    for (std::size_t r = 0; r < rank_count_ && best == clustering::kMaxMatches; ++r)
      for (std::uint32_t v : exps_[e].nodes)
        if (v == ranked_[r]) best = r;
    likelihood_[e] = decay_pow_[best];
    // The experiences holding the memory's winner, in id order: view_led's
    // proposals, the same for every hypothesis of this view.
    if (winner_ != kNone && std::find(exps_[e].nodes.begin(), exps_[e].nodes.end(), winner_) != exps_[e].nodes.end())
      holders_[holder_count_++] = e;
  }
}

std::uint32_t ExperienceMap::landing(const Pose2& q, bool& near) const noexcept {
  std::uint32_t best = kNone;
  float best_d = 0;
  for (std::uint32_t e = 0; e < count_; ++e) {
    float d = 0;  // position and heading weigh alike at the edges of the window
    if (within(exps_[e].pose, q, 1.5f, d) && (best == kNone || d < best_d)) {
      best = e;
      best_d = d;
    }
  }
  // Inside the window itself on both counts.
  float d = 0;
  if (best != kNone) near = within(exps_[best].pose, q, 1.0f, d);
  return best;
}

void ExperienceMap::add(std::uint32_t e, const Pose2& pose, double p) noexcept {
  if (!(p > 0)) return;
  for (std::size_t k = 0; k < next_count_; ++k) {
    PoseHypothesis& h = next_[k];
    if (h.experience != e) continue;
    if (e == kNone) {  // two unmapped places: the same one when path integration puts them together
      const float dx = h.pose.x - pose.x, dy = h.pose.y - pose.y;
      if (dx * dx + dy * dy > radius2_ || std::abs(wrap_angle(h.pose.theta - pose.theta)) > angle_rad_) continue;
    }
    h.probability += p;
    return;
  }
  if (next_count_ < next_.size()) {
    next_[next_count_++] = PoseHypothesis{e, pose, p};
    return;
  }
  std::size_t lightest = 0;
  for (std::size_t k = 1; k < next_count_; ++k)
    if (next_[k].probability < next_[lightest].probability) lightest = k;
  if (next_[lightest].probability < p) next_[lightest] = PoseHypothesis{e, pose, p};
}

void ExperienceMap::settle() noexcept {
  std::sort(next_.begin(), next_.begin() + static_cast<std::ptrdiff_t>(next_count_),
            [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.probability > b.probability; });
  std::size_t n = std::min<std::size_t>(next_count_, cfg_.hypotheses);
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) sum += next_[k].probability;
  bank_count_ = 0;
  if (!(sum > 0)) return;
  for (std::size_t k = 0; k < n; ++k) {
    const double p = next_[k].probability / sum;
    if (p < kDrop) break;
    bank_[bank_count_] = next_[k];
    bank_[bank_count_++].probability = p;
  }
  next_count_ = 0;
}

void ExperienceMap::go(std::uint32_t e, const Pose2& pose, std::uint32_t action, const Odometry& m, double mass,
                       std::span<Target> out, std::size_t& n) noexcept {
  // Where one action leads from (e, pose): the learned links of (e, action)
  // or, where there are none, the experience path integration lands on, or
  // a new place at that pose.
  auto put = [&](std::uint32_t to, const Pose2& at, double p) {
    if (n < out.size() && p > 0) out[n++] = Target{to, at, p};
  };
  const LinkRow* r = e != kNone && action < cfg_.actions ? &rows_[row(e, action)] : nullptr;
  if (r && r->total > 0) {
    for (const LinkSlot& s : r->slots)
      if (s.count > 0 && s.to < count_) put(s.to, exps_[s.to].pose, mass * s.count / r->total);
    return;
  }
  if (cfg_.view_led) {
    go_view_led(e, pose, m, mass, out, n);
    return;
  }
  const Pose2 q = compose(e != kNone ? exps_[e].pose : pose, m);
  bool near = false;
  const std::uint32_t l = landing(q, near);
  if (l == kNone) {
    put(kNone, q, mass);
  } else if (near) {
    put(l, exps_[l].pose, mass);
  } else {
    // Within 1.5 times the window (path integration drifts between sure
    // places): that experience or a new place, as the view will tell.
    put(l, exps_[l].pose, mass * 0.5);
    put(kNone, q, mass * 0.5);
  }
}

bool ExperienceMap::within(const Pose2& p, const Pose2& q, float scale, float& d) const noexcept {
  const float dx = p.x - q.x, dy = p.y - q.y;
  const float d2 = dx * dx + dy * dy;
  const float da = std::abs(wrap_angle(p.theta - q.theta));
  if (d2 > scale * scale * radius2_ || da > scale * angle_rad_) return false;
  d = d2 / std::max(1e-9f, radius2_) + (da * da) / std::max(1e-9f, angle_rad_ * angle_rad_);
  return true;
}

std::uint32_t ExperienceMap::dominant(const LinkRow& r) const noexcept {
  if (r.total == 0) return kNone;
  const LinkSlot* top = &r.slots[0];
  for (const LinkSlot& s : r.slots)
    if (s.count > top->count) top = &s;
  return top->count > 0 && top->to < count_ ? top->to : kNone;
}

void ExperienceMap::rebuild_inlinks() noexcept {
  std::fill(in_.begin(), in_.end(), std::array<InLink, kInLinks>{});
  std::fill(in_next_.begin(), in_next_.end(), std::uint8_t{0});
  for (std::uint32_t e = 0; e < count_; ++e)
    for (std::uint32_t a = 0; a < cfg_.actions; ++a)
      for (const LinkSlot& s : rows_[row(e, a)].slots)
        if (s.count > 0 && s.to < count_ && s.to != e) add_inlink(s.to, e, a);
}

void ExperienceMap::add_inlink(std::uint32_t to, std::uint32_t from, std::uint32_t action) noexcept {
  std::uint8_t& at = in_next_[to];  // round robin over the slots: the oldest is overwritten
  in_[to][at] = InLink{from, action};
  at = static_cast<std::uint8_t>((at + 1) % kInLinks);
}

void ExperienceMap::local_frame(std::uint32_t from) noexcept {
  for (std::size_t k = 0; k < local_count_; ++k) local_of_[local_exp_[k]] = kNone;
  local_count_ = 0;
  if (from >= count_) return;
  // Breadth first over the dominant links, forwards (compose the link's
  // mean motion) and backwards (undo it): the fewest links, the least
  // drift, give each experience its pose in from's frame.
  std::size_t n = 0;
  local_exp_[n] = from;
  local_pose_[n] = Pose2{};
  local_hop_[n] = 0;
  local_of_[from] = 0;
  ++n;
  for (std::size_t at = 0; at < n; ++at) {
    const std::uint32_t x = local_exp_[at];
    const Pose2 px = local_pose_[at];
    if (local_hop_[at] >= cfg_.local_hops) continue;
    auto reach = [&](std::uint32_t y, const Pose2& py) {
      if (y >= count_ || local_of_[y] != kNone || n >= kLocalMax) return;
      local_of_[y] = static_cast<std::uint32_t>(n);
      local_exp_[n] = y;
      local_pose_[n] = py;
      local_hop_[n] = static_cast<std::uint8_t>(local_hop_[at] + 1);
      ++n;
    };
    for (std::uint32_t a = 0; a < cfg_.actions; ++a) {
      const LinkRow& r = rows_[row(x, a)];
      const std::uint32_t y = dominant(r);
      if (y != kNone) reach(y, compose(px, r.motion));
    }
    for (const InLink& in : in_[x]) {
      if (in.from == kNone || in.from >= count_) continue;
      const LinkRow& r = rows_[row(in.from, in.action)];
      if (dominant(r) != x) continue;
      Pose2 py;  // undo the motion: back along the heading, then the turn
      py.x = px.x - r.motion.forward_m * std::cos(px.theta);
      py.y = px.y - r.motion.forward_m * std::sin(px.theta);
      py.theta = wrap_angle(px.theta - r.motion.turn_rad);
      reach(in.from, py);
    }
  }
  local_count_ = n;
}

void ExperienceMap::go_view_led(std::uint32_t e, const Pose2& pose, const Odometry& m, double mass, std::span<Target> out,
                                std::size_t& n) noexcept {
  // No link leads on from here. Where the motion lands in the local frame
  // (a place reached again along a new way), else what the view names
  // (the memory's winner is a node of the right place on most revisits),
  // unless the local frame puts that place elsewhere (a look-alike nearby),
  // where the global poses land, and a new place: each an equal proposal,
  // which the view then weighs.
  const Pose2 q_global = compose(e != kNone ? exps_[e].pose : pose, m);
  const Pose2 q = compose(Pose2{}, m);
  std::array<std::uint32_t, kProposals + 1> props{};
  std::size_t np = 0;
  if (e != kNone) {
    local_frame(e);
    std::size_t best = local_count_;
    float best_d = 0;
    for (std::size_t k = 1; k < local_count_; ++k) {
      float d = 0;
      if (within(local_pose_[k], q, 1.0f, d) && (best == local_count_ || d < best_d)) best = k, best_d = d;
    }
    if (best < local_count_) {
      if (n < out.size()) out[n++] = Target{local_exp_[best], exps_[local_exp_[best]].pose, mass};
      return;
    }
  }
  // Only the memory's own winner counts as "seen before": among the nodes
  // the map knows one always ranks first, whether the view is new or not.
  for (std::size_t h = 0; h < holder_count_ && np < kProposals; ++h) {
    const std::uint32_t x = holders_[h];
    // Placed by the local frame, and not where the motion lands: a look-alike.
    if (x == e || (e != kNone && local_of_[x] != kNone)) continue;
    props[np++] = x;
  }
  // And where the global poses land, as without view_led (with good
  // odometry and a map whose poses hold, that is the place). Within the
  // window it takes `landing_share` of the mass; the view's proposals, a
  // new place (and a landing within only 1.5 times the window) share the
  // rest equally, for the view to weigh.
  bool near = false;
  std::uint32_t l = landing(q_global, near);
  if (l == e) l = kNone;
  for (std::size_t k = 0; k < np; ++k)
    if (props[k] == l) props[k] = props[--np];
  const bool held = l != kNone && near;
  const double lw = held ? std::clamp(cfg_.landing_share, 0.0, 1.0) : 0.0;
  const std::size_t shares = np + 1 + (l != kNone && !near ? 1 : 0);
  const double share = mass * (1.0 - lw) / static_cast<double>(shares);
  auto put = [&](std::uint32_t to, const Pose2& at, double p) {
    if (n < out.size() && p > 0) out[n++] = Target{to, at, p};
  };
  if (l != kNone) put(l, exps_[l].pose, held ? mass * lw : share);
  for (std::size_t k = 0; k < np; ++k) put(props[k], exps_[props[k]].pose, share);
  put(kNone, q_global, share);
}

void ExperienceMap::predict(std::uint32_t action, const Odometry& m) noexcept {
  next_count_ = 0;
  // The body's motion against the wheels': none (a share `slip`: the wheels
  // turned, the body did not), twice it (a share `overshoot`: it slid on),
  // or the measured one.
  const double stay = std::clamp(cfg_.slip, 0.0, 1.0);
  const double twice = std::clamp(cfg_.overshoot, 0.0, 1.0 - stay);
  std::array<Target, kMaxTargets> first{}, second{};
  for (std::size_t k = 0; k < bank_count_; ++k) {
    const PoseHypothesis& h = bank_[k];
    add(h.experience, h.experience != kNone ? exps_[h.experience].pose : h.pose, h.probability * stay);
    std::size_t n1 = 0;
    go(h.experience, h.pose, action, m, 1.0, first, n1);
    for (std::size_t i = 0; i < n1; ++i)
      add(first[i].experience, first[i].pose, h.probability * (1.0 - stay - twice) * first[i].probability);
    if (!(twice > 0)) continue;
    for (std::size_t i = 0; i < n1; ++i) {
      std::size_t n2 = 0;
      go(first[i].experience, first[i].pose, action, m, h.probability * twice * first[i].probability, second, n2);
      for (std::size_t j = 0; j < n2; ++j) add(second[j].experience, second[j].pose, second[j].probability);
    }
  }
  settle();
}

void ExperienceMap::seed_from_view() noexcept {
  next_count_ = 0;
  for (std::uint32_t e = 0; e < count_; ++e) {
    const double l = likelihood_[e];
    if (l > far_) add(e, exps_[e].pose, l * (1.0 + 1e-6 * exps_[e].visits));  // ties: the most visited first
  }
  settle();
}

void ExperienceMap::correct() noexcept {
  next_count_ = 0;
  for (std::size_t k = 0; k < bank_count_; ++k) {
    const PoseHypothesis& h = bank_[k];
    const double l = h.experience != kNone ? likelihood_[h.experience] : cfg_.new_place;
    add(h.experience, h.experience != kNone ? exps_[h.experience].pose : h.pose, h.probability * l);
  }
  double sum = 0;
  for (std::size_t k = 0; k < next_count_; ++k) sum += next_[k].probability;
  if (!(sum > 0)) {
    seed_from_view();
    return;
  }
  // What the view alone names, for a share `recovery` of the mass.
  double named = 0;
  for (std::uint32_t e = 0; e < count_; ++e) {
    const double l = likelihood_[e];
    if (l > far_) named += l;
  }
  const double rec = named > 0 ? std::clamp(cfg_.recovery, 0.0, 1.0) : 0.0;
  const double keep = (1.0 - rec) / sum;
  for (std::size_t k = 0; k < next_count_; ++k) next_[k].probability *= keep;
  if (rec > 0)
    for (std::uint32_t e = 0; e < count_; ++e) {
      const double l = likelihood_[e];
      if (l > far_) add(e, exps_[e].pose, rec * l / named);
    }
  settle();
}

std::uint32_t ExperienceMap::make_experience(const Pose2& pose, std::uint32_t node) noexcept {
  if (count_ >= cfg_.capacity) {
    ++full_drops_;
    return kNone;
  }
  const std::uint32_t e = count_++;
  exps_[e] = Experience{};
  exps_[e].pose = pose;
  exps_[e].nodes[0] = node;
  exps_[e].node_counts[0] = 1;
  exps_[e].visits = 1;
  for (std::uint32_t a = 0; a < cfg_.actions; ++a) rows_[row(e, a)] = LinkRow{};
  in_[e] = {};
  in_next_[e] = 0;
  ++created_;
  return e;
}

void ExperienceMap::learn_view(std::uint32_t e, std::uint32_t node) noexcept {
  Experience& x = exps_[e];
  if (x.visits < UINT32_MAX) ++x.visits;
  if (node == kNone) return;
  std::size_t slot = 0;
  for (std::size_t k = 0; k < kViewNodes; ++k) {
    if (x.nodes[k] == node) {
      if (x.node_counts[k] < UINT32_MAX) ++x.node_counts[k];
      return;
    }
    if (x.node_counts[k] < x.node_counts[slot]) slot = k;  // an empty slot has count 0
  }
  // A new node for this place: into an empty slot, or over the least seen one.
  x.nodes[slot] = node;
  x.node_counts[slot] = 1;
}

void ExperienceMap::link(std::uint32_t from, std::uint32_t action, std::uint32_t to, const Odometry& m) noexcept {
  if (from >= count_ || to >= count_ || action >= cfg_.actions) return;
  LinkRow& r = rows_[row(from, action)];
  std::size_t slot = kLinkSlots;
  for (std::size_t k = 0; k < kLinkSlots; ++k)
    if (r.slots[k].count > 0 && r.slots[k].to == to) slot = k;
  if (slot == kLinkSlots) {
    slot = 0;
    for (std::size_t k = 1; k < kLinkSlots; ++k)
      if (r.slots[k].count < r.slots[slot].count) slot = k;
    r.total -= r.slots[slot].count;  // the least seen outcome is forgotten to make room
    r.slots[slot] = LinkSlot{to, 0};
    if (to != from) add_inlink(to, from, action);
  }
  ++r.slots[slot].count;
  ++r.total;
  const float w = 1.0f / static_cast<float>(r.total);
  r.motion.forward_m += (m.forward_m - r.motion.forward_m) * w;
  r.motion.turn_rad = wrap_angle(r.motion.turn_rad + wrap_angle(m.turn_rad - r.motion.turn_rad) * w);
}

void ExperienceMap::link_step(MapStep& s, bool here, int action, const Odometry& motion, bool learn) noexcept {
  if (!here) {
    last_sure_fresh_ = false;
    return;
  }
  if (learn && last_sure_fresh_ && last_sure_ != kNone) {
    link(last_sure_, static_cast<std::uint32_t>(action), s.experience, motion);
    s.linked = true;
    s.from = last_sure_;
    s.action = static_cast<std::uint32_t>(action);
  }
  last_sure_ = s.experience;
  last_sure_fresh_ = true;
}

void ExperienceMap::collapse_unmapped() noexcept {
  // Every unmapped hypothesis says the same of the view: a place not in the
  // map. Where they outweigh the mapped ones, they are one new place, at
  // the heaviest one's pose (path integration's best guess).
  double unmapped = 0, mapped_best = 0;
  std::size_t heaviest = bank_count_;
  for (std::size_t k = 0; k < bank_count_; ++k) {
    if (bank_[k].experience == kNone) {
      unmapped += bank_[k].probability;
      if (heaviest == bank_count_) heaviest = k;
    } else {
      mapped_best = std::max(mapped_best, bank_[k].probability);
    }
  }
  if (heaviest == bank_count_ || unmapped <= mapped_best) return;
  const Pose2 at = bank_[heaviest].pose;
  std::size_t n = 0;
  next_[n++] = PoseHypothesis{kNone, at, unmapped};
  for (std::size_t k = 0; k < bank_count_; ++k)
    if (bank_[k].experience != kNone) next_[n++] = bank_[k];
  next_count_ = n;
  settle();
}

MapStep ExperienceMap::observe(int action, const Odometry& motion, std::span<const clustering::Match> matches,
                               bool learning) noexcept {
  if (cfg_.kind == MapKind::Lattice) return observe_lattice(action, motion, matches, learning);
  MapStep s;
  if (matches.empty() || matches[0].node == kNone) return s;  // no view: nothing to localise with
  const bool moved = action >= 0 && static_cast<std::uint32_t>(action) < cfg_.actions;
  const Pose2 expected = compose(pose(), motion);
  const bool had = bank_count_ > 0;
  rank_matches(matches);
  if (moved && had) predict(static_cast<std::uint32_t>(action), motion);
  if (bank_count_ == 0) {
    seed_from_view();
    if (bank_count_ == 0 && count_ == 0 && learning) {  // the very first view: the map's origin
      bank_[0] = PoseHypothesis{kNone, Pose2{}, 1.0};
      bank_count_ = 1;
    }
  } else {
    correct();
  }
  if (bank_count_ == 0) {
    last_sure_fresh_ = false;
    return s;
  }
  collapse_unmapped();
  PoseHypothesis& best = bank_[0];
  s.probability = best.probability;
  s.sure = best.probability > cfg_.sure;
  if (s.sure && learning) {
    if (best.experience == kNone) {
      // A new place is made only when the known places are all but ruled
      // out: while one of them keeps some of the mass, the next steps may
      // show that the robot is back where it has been (a loop closing).
      if (best.probability > cfg_.create_sure) best.experience = make_experience(best.pose, matches[0].node);
      s.created = best.experience != kNone;
    } else if (likelihood_[best.experience] > far_ || exps_[best.experience].nodes == Experience{}.nodes) {
      // A view like this place's: a new node for it is one more view of it
      // (a place seen from a slightly different spot). A view unlike it
      // (the robot is elsewhere, and the map does not know it yet) is not
      // learned, unless the place has no view at all (forget_views()).
      learn_view(best.experience, matches[0].node);
    }
  }
  s.experience = best.experience;
  if (s.sure && best.experience != kNone && had && moved) {
    const Pose2& at = exps_[best.experience].pose;
    const float dx = at.x - expected.x, dy = at.y - expected.y;
    if (dx * dx + dy * dy > 4.0f * radius2_) ++relocalisations_;  // the view moved it off path integration
  }
  // A step that relocalised the robot is linked too: most often the robot
  // was where it believed, in a stretch mapped twice, and this link is what
  // joins that stretch to the first one (a loop closure).
  link_step(s, s.sure && best.experience != kNone, action, motion, learning && moved);
  return s;
}

// ---- kind Lattice ----

namespace {
constexpr int kLattice8[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
constexpr int kLattice4[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
std::uint64_t cell_hash(std::int32_t x, std::int32_t y, std::int32_t h) noexcept {
  std::uint64_t k = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) ^
                    (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 4) ^ static_cast<std::uint64_t>(h);
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  return k;
}
}  // namespace

ExperienceMap::Cell ExperienceMap::lattice_step(const Cell& c, int forward, int turn) const noexcept {
  const auto H = static_cast<std::int32_t>(cfg_.headings);
  Cell n = c;
  n.h = ((c.h + turn) % H + H) % H;
  const int* d = H == 4 ? kLattice4[n.h & 3] : kLattice8[n.h & 7];
  n.x += forward * d[0];
  n.y += forward * d[1];
  return n;
}

Pose2 ExperienceMap::lattice_pose(const Cell& c) const noexcept {
  const float cell = short_step_ > 0 ? short_step_ : 1.0f;
  return Pose2{static_cast<float>(c.x) * cell, static_cast<float>(c.y) * cell,
               wrap_angle(static_cast<float>(c.h) * 2.0f * kPi / static_cast<float>(cfg_.headings))};
}

std::uint32_t ExperienceMap::lattice_find(const Cell& c) const noexcept {
  if (cell_index_.empty()) return kNone;
  const std::size_t mask = cell_index_.size() - 1;
  for (std::size_t i = cell_hash(c.x, c.y, c.h) & mask, probes = 0; probes < cell_index_.size(); i = (i + 1) & mask, ++probes) {
    const std::uint32_t e = cell_index_[i];
    if (e == kNone) return kNone;
    const Cell& o = cell_of_[e];
    if (o.x == c.x && o.y == c.y && o.h == c.h) return e;
  }
  return kNone;
}

void ExperienceMap::lattice_index(std::uint32_t e) noexcept {
  const std::size_t mask = cell_index_.size() - 1;
  const Cell& c = cell_of_[e];
  for (std::size_t i = cell_hash(c.x, c.y, c.h) & mask, probes = 0; probes < cell_index_.size(); i = (i + 1) & mask, ++probes)
    if (cell_index_[i] == kNone) {
      cell_index_[i] = e;
      return;
    }
}

void ExperienceMap::lattice_reindex() noexcept {
  std::fill(cell_index_.begin(), cell_index_.end(), kNone);
  std::fill(node_views_.begin(), node_views_.end(), 0u);
  views_ = 0;
  for (std::uint32_t e = 0; e < count_; ++e) {
    lattice_index(e);
    for (std::size_t k = 0; k < kViewNodes; ++k)
      if (exps_[e].node_counts[k] > 0) count_node(exps_[e].nodes[k], exps_[e].node_counts[k]);
  }
}

void ExperienceMap::count_node(std::uint32_t node, std::int64_t by) noexcept {
  if (node >= node_views_.size() || by <= 0) return;
  node_views_[node] += static_cast<std::uint32_t>(by);
  views_ += static_cast<std::uint64_t>(by);
}

double ExperienceMap::lattice_likelihood(std::uint32_t e, std::span<const clustering::Match> matches) const noexcept {
  return std::pow(lattice_view(e, matches), cfg_.view_temper);
}

double ExperienceMap::lattice_view(std::uint32_t e, std::span<const clustering::Match> matches) const noexcept {
  // The matches, nearest first, weighed 1, 1/2, 1/4: for each, the chance
  // that this place shows that node, its counts smoothed toward how often
  // the memory's node is seen anywhere (which is what a place not yet mapped
  // predicts).
  const double nodes = static_cast<double>(std::max<std::size_t>(1, node_views_.size()));
  const double total = static_cast<double>(views_);
  double l = 0, w = 0, wk = 1;
  const std::size_t n = std::min<std::size_t>(matches.size(), 3);
  for (std::size_t k = 0; k < n; ++k, wk *= 0.5) {
    const std::uint32_t node = matches[k].node;
    if (node == kNone) break;
    const double seen = node < node_views_.size() ? node_views_[node] : 0.0;
    const double q = (seen + 1.0) / (total + std::min(nodes, 1024.0));
    double c = 0, v = 0;
    if (e != kNone) {
      const Experience& x = exps_[e];
      v = x.visits;
      for (std::size_t s = 0; s < kViewNodes; ++s)
        if (x.nodes[s] == node) c = x.node_counts[s];
    }
    l += wk * (c + cfg_.view_prior * q) / (v + cfg_.view_prior);
    w += wk;
  }
  if (!(w > 0)) return 1.0;
  return l / w;
}

void ExperienceMap::lattice_add(const Cell& c, double p) noexcept {
  if (!(p > kDrop)) return;
  for (std::size_t k = 0; k < next_count_; ++k)
    if (next_cell_[k].x == c.x && next_cell_[k].y == c.y && next_cell_[k].h == c.h) {
      next_[k].probability += p;
      return;
    }
  if (next_count_ < next_.size()) {
    next_cell_[next_count_] = c;
    next_[next_count_++] = PoseHypothesis{kNone, Pose2{}, p};
    return;
  }
  // Full: the new one replaces the lightest if heavier.
  std::size_t lightest = 0;
  for (std::size_t k = 1; k < next_count_; ++k)
    if (next_[k].probability < next_[lightest].probability) lightest = k;
  if (next_[lightest].probability < p) {
    next_cell_[lightest] = c;
    next_[lightest] = PoseHypothesis{kNone, Pose2{}, p};
  }
}

void ExperienceMap::lattice_settle() noexcept {
  // Sort by mass (insertion sort: at most kMaxHypotheses), keep `hypotheses`, normalise.
  for (std::size_t i = 1; i < next_count_; ++i)
    for (std::size_t j = i; j > 0 && next_[j].probability > next_[j - 1].probability; --j) {
      std::swap(next_[j], next_[j - 1]);
      std::swap(next_cell_[j], next_cell_[j - 1]);
    }
  const std::size_t n = std::min<std::size_t>(next_count_, cfg_.hypotheses);
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) sum += next_[k].probability;
  bank_count_ = 0;
  if (!(sum > 0)) return;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t e = lattice_find(next_cell_[k]);
    bank_cell_[k] = next_cell_[k];
    bank_[k] = PoseHypothesis{e, lattice_pose(next_cell_[k]), next_[k].probability / sum};
  }
  bank_count_ = n;
}

void ExperienceMap::lattice_predict(const Odometry& m) noexcept {
  // The motion primitive the wheels measured: a forward (or back) of one
  // cell, a spin of one heading, or a forward that stalled (nothing moved).
  const float len = std::fabs(m.forward_m);
  int forward = 0, turn = 0;
  bool stalled = false;
  if (std::fabs(m.turn_rad) > 0.25f * 2.0f * kPi / static_cast<float>(cfg_.headings)) turn = m.turn_rad > 0 ? 1 : -1;
  const float stall_below = short_step_ > 0 ? short_step_ / 3.0f : 0.02f;
  if (turn == 0) {
    if (len < stall_below) stalled = true;
    else forward = m.forward_m > 0 ? 1 : -1;
  }
  if (forward != 0) {
    short_step_ = short_step_ > 0 ? std::min(short_step_, len) : len;
    long_step_ = std::max(long_step_, len);
  }
  // Whether this forward faces a diagonal, once both lengths have been seen.
  const bool classes = cfg_.headings == 8 && short_step_ > 0 && long_step_ > 1.2f * short_step_;
  const bool diagonal = classes && len > std::sqrt(short_step_ * long_step_);
  const double slip = std::clamp(cfg_.slip, 0.0, 0.5);
  next_count_ = 0;
  for (std::size_t k = 0; k < bank_count_; ++k) {
    const Cell& c = bank_cell_[k];
    double w = bank_[k].probability;
    if (stalled || (forward == 0 && turn == 0)) {
      lattice_add(c, w);
      continue;
    }
    if (forward != 0 && classes && ((c.h & 1) != 0) != diagonal) w *= cfg_.parity_miss;
    lattice_add(lattice_step(c, forward, turn), w * (1.0 - slip));
    lattice_add(c, w * slip / 2);                                    // the body did not move
    lattice_add(lattice_step(lattice_step(c, forward, turn), forward, turn), w * slip / 2);  // it moved twice
  }
  // next_ holds the prediction; lattice_correct() weighs it.
}

void ExperienceMap::lattice_correct(std::span<const clustering::Match> matches) noexcept {
  for (std::size_t k = 0; k < next_count_; ++k)
    next_[k].probability *= lattice_likelihood(lattice_find(next_cell_[k]), matches);
  lattice_settle();
}

void ExperienceMap::lattice_seed(std::span<const clustering::Match> matches) noexcept {
  // Lost: the places holding the view's nodes, as the view weighs them.
  next_count_ = 0;
  std::array<std::uint32_t, kMaxHypotheses> found{};
  for (std::size_t r = 0; r < std::min<std::size_t>(matches.size(), 3); ++r) {
    const std::size_t n = experiences_of(matches[r].node, found);
    for (std::size_t k = 0; k < n; ++k) lattice_add(cell_of_[found[k]], lattice_likelihood(found[k], matches));
  }
  lattice_settle();
}

std::size_t ExperienceMap::lattice_goals(std::span<const clustering::Match> matches, std::span<std::uint32_t> out) const noexcept {
  // The places the picture is likeliest of, as the filter weighs a view
  // (untempered): a place that once saw the picture's node among many other
  // views is not one of them. Those within kGoalShare of the likeliest, most
  // likely first.
  constexpr double kGoalShare = 0.5;
  if (out.empty() || matches.empty() || matches[0].node == kNone) return 0;
  double best = 0;
  for (std::uint32_t e = 0; e < count_; ++e) best = std::max(best, lattice_view(e, matches));
  if (!(best > lattice_view(kNone, matches))) return 0;  // no place shows it better than a place never seen
  std::array<double, kMaxHypotheses> kept{};  // the likelihood of each place in out
  const std::size_t room = std::min(out.size(), kept.size());
  std::size_t n = 0;
  for (std::uint32_t e = 0; e < count_; ++e) {
    const double l = lattice_view(e, matches);
    if (l < kGoalShare * best) continue;
    std::size_t at = n < room ? n++ : room;
    if (at == room) {
      if (kept[room - 1] >= l) continue;
      at = room - 1;
    }
    for (; at > 0 && kept[at - 1] < l; --at) {
      out[at] = out[at - 1];
      kept[at] = kept[at - 1];
    }
    out[at] = e;
    kept[at] = l;
  }
  return n;
}

MapStep ExperienceMap::observe_lattice(int action, const Odometry& motion, std::span<const clustering::Match> matches,
                                       bool learning) noexcept {
  MapStep s;
  if (matches.empty() || matches[0].node == kNone) return s;
  const bool moved = action >= 0 && static_cast<std::uint32_t>(action) < cfg_.actions;
  if (bank_count_ > 0 && moved) {
    lattice_predict(motion);
    lattice_correct(matches);
  } else if (bank_count_ > 0) {
    next_count_ = 0;
    for (std::size_t k = 0; k < bank_count_; ++k) lattice_add(bank_cell_[k], bank_[k].probability);
    lattice_correct(matches);
  }
  if (bank_count_ == 0) {
    lattice_seed(matches);
    if (bank_count_ == 0 && count_ == 0 && learning) {  // the very first view: the lattice's origin
      bank_cell_[0] = Cell{};
      bank_[0] = PoseHypothesis{kNone, Pose2{}, 1.0};
      bank_count_ = 1;
    }
  }
  if (bank_count_ == 0) {
    last_sure_fresh_ = false;
    return s;
  }
  PoseHypothesis& best = bank_[0];
  s.probability = best.probability;
  s.sure = best.probability > cfg_.sure;
  if (learning) {
    // The best pose is where the robot is: its place learns the view (the
    // filter weighs every hypothesis each step; waiting for a sure one
    // leaves new ground unmapped).
    if (best.experience == kNone && count_ < cfg_.capacity) {
      best.experience = make_experience(best.pose, matches[0].node);
      cell_of_[best.experience] = bank_cell_[0];
      lattice_index(best.experience);
      count_node(matches[0].node, 1);
      s.created = true;
    } else if (best.experience == kNone) {
      ++full_drops_;
    } else {
      learn_view(best.experience, matches[0].node);
      count_node(matches[0].node, 1);
    }
  }
  s.experience = best.experience;
  link_step(s, best.experience != kNone, action, motion, learning && moved);
  return s;
}

std::uint32_t ExperienceMap::relax() noexcept {
  if (cfg_.kind == MapKind::Lattice) return 0;  // a lattice pose is corrected by the filter
  const std::uint32_t rows = count_ * cfg_.actions;
  if (rows == 0) return 0;
  std::uint32_t done = 0;
  const float k = std::clamp(cfg_.relax_rate, 0.0f, 1.0f) * 0.5f;
  for (std::uint32_t i = 0; i < cfg_.relax_links && i < rows; ++i) {
    relax_at_ = relax_at_ + 1 >= rows ? 0 : relax_at_ + 1;
    const std::uint32_t e = relax_at_ / cfg_.actions;
    const LinkRow& r = rows_[relax_at_];
    if (r.total == 0) continue;
    // The dominant outcome only: a slip's rare outcome would pull the wrong way.
    const LinkSlot* top = &r.slots[0];
    for (const LinkSlot& s : r.slots)
      if (s.count > top->count) top = &s;
    if (top->to == e || top->to >= count_ || 2 * top->count < r.total) continue;
    Pose2& a = exps_[e].pose;
    Pose2& b = exps_[top->to].pose;
    const Pose2 want = compose(a, r.motion);
    const float ex = b.x - want.x, ey = b.y - want.y, et = wrap_angle(b.theta - want.theta);
    b.x -= ex * k;
    b.y -= ey * k;
    b.theta = wrap_angle(b.theta - et * k);
    a.x += ex * k;
    a.y += ey * k;
    a.theta = wrap_angle(a.theta + et * k);
    ++done;
  }
  return done;
}

std::size_t ExperienceMap::experiences_of(std::uint32_t node, std::span<std::uint32_t> out) const noexcept {
  std::size_t n = 0;
  if (node == kNone) return 0;
  for (std::uint32_t e = 0; e < count_; ++e) {
    bool holds = false;
    for (std::uint32_t v : exps_[e].nodes) holds = holds || v == node;
    if (!holds) continue;
    // Insert, most visited first; drop the least visited when full.
    std::size_t at = n < out.size() ? n++ : out.size();
    if (at == out.size()) {
      if (out.empty() || exps_[out.back()].visits >= exps_[e].visits) continue;
      at = out.size() - 1;
    }
    out[at] = e;
    for (; at > 0 && exps_[out[at]].visits > exps_[out[at - 1]].visits; --at) std::swap(out[at], out[at - 1]);
  }
  return n;
}

std::size_t ExperienceMap::goal_experiences(std::span<const clustering::Match> matches, double goal_ratio,
                                            std::span<std::uint32_t> out) const noexcept {
  if (cfg_.kind == MapKind::Lattice) return lattice_goals(matches, out);
  std::size_t n = 0;
  std::size_t first = matches.size();
  for (std::size_t r = 0; r < matches.size() && n == 0; ++r) {
    n = experiences_of(matches[r].node, out);
    first = r;
  }
  if (n == 0) return 0;
  const float limit = matches[first].distance * static_cast<float>(goal_ratio);
  std::array<std::uint32_t, 16> more{};
  for (std::size_t r = first + 1; r < matches.size() && n < out.size(); ++r) {
    if (!(matches[r].distance <= limit)) break;
    const std::size_t m = experiences_of(matches[r].node, more);
    for (std::size_t k = 0; k < m && n < out.size(); ++k)
      if (std::find(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n), more[k]) == out.begin() + static_cast<std::ptrdiff_t>(n))
        out[n++] = more[k];
  }
  return n;
}

std::vector<char> ExperienceMap::serialize() const {
  persist::BlobWriter w;
  w.put(kMapVersion);
  w.put(cfg_.capacity);
  w.put(cfg_.actions);
  w.put(static_cast<std::uint32_t>(kViewNodes));
  w.put(static_cast<std::uint32_t>(kLinkSlots));
  w.put_array(exps_.data(), count_);
  w.put_array(rows_.data(), static_cast<std::size_t>(count_) * cfg_.actions);
  w.put(static_cast<std::uint32_t>(cfg_.kind));
  w.put(cfg_.headings);
  w.put(short_step_);
  w.put(long_step_);
  w.put_array(cell_of_.data(), cfg_.kind == MapKind::Lattice ? count_ : 0);
  return w.bytes();
}

Status ExperienceMap::deserialize(const std::vector<char>& payload, const std::string& what) {
  persist::BlobReader rd(payload.data(), payload.size(), what);
  std::uint32_t version = 0, capacity = 0, actions = 0, view_nodes = 0, link_slots = 0;
  for (std::uint32_t* v : {&version, &capacity, &actions, &view_nodes, &link_slots})
    if (auto st = rd.get(*v); !st) return st;
  if (version != kMapVersion && version != 1)
    return make_error(fmt::format("{}: map format version {} (this build reads versions 1 and {})", what, version, kMapVersion));
  if (capacity != cfg_.capacity || actions != cfg_.actions)
    return make_error(fmt::format("{}: a map of {} experiences and {} actions, but map.capacity is {} and {} actions are used", what,
                                  capacity, actions, cfg_.capacity, cfg_.actions));
  if (view_nodes != kViewNodes || link_slots != kLinkSlots)
    return make_error(fmt::format("{}: experiences of {} views and {} link slots (this build keeps {} and {})", what, view_nodes,
                                  link_slots, kViewNodes, kLinkSlots));
  std::vector<Experience> exps;
  std::vector<LinkRow> rows;
  if (auto st = rd.get_array(exps, capacity); !st) return st;
  if (auto st = rd.get_array(rows, static_cast<std::size_t>(capacity) * actions); !st) return st;
  if (rows.size() != exps.size() * actions)
    return make_error(fmt::format("{}: {} link rows for {} experiences", what, rows.size(), exps.size()));
  // Version 1 maps are of kind experience.
  std::uint32_t kind = static_cast<std::uint32_t>(MapKind::Experience), headings = cfg_.headings;
  float short_step = 0, long_step = 0;
  std::vector<Cell> cells;
  if (version >= 2) {
    for (std::uint32_t* v : {&kind, &headings})
      if (auto st = rd.get(*v); !st) return st;
    if (auto st = rd.get(short_step); !st) return st;
    if (auto st = rd.get(long_step); !st) return st;
    if (auto st = rd.get_array(cells, capacity); !st) return st;
  }
  if (kind != static_cast<std::uint32_t>(cfg_.kind))
    return make_error(fmt::format("{}: a map of kind {}, but map.kind is {}", what,
                                  kind <= 2 ? to_string(static_cast<MapKind>(kind)) : "unknown", to_string(cfg_.kind)));
  if (cfg_.kind == MapKind::Lattice) {
    if (headings != cfg_.headings)
      return make_error(fmt::format("{}: a lattice of {} headings, but this robot spins {} per turn", what, headings, cfg_.headings));
    if (cells.size() != exps.size())
      return make_error(fmt::format("{}: {} lattice poses for {} experiences", what, cells.size(), exps.size()));
    if (!std::isfinite(short_step) || !std::isfinite(long_step) || short_step < 0 || long_step < 0)
      return make_error(what + ": the lattice's step lengths are not numbers");
    for (const Cell& c : cells)
      if (c.h < 0 || c.h >= static_cast<std::int32_t>(headings)) return make_error(what + ": a lattice pose has an impossible heading");
  }
  const auto n = static_cast<std::uint32_t>(exps.size());
  for (const Experience& x : exps)
    if (!std::isfinite(x.pose.x) || !std::isfinite(x.pose.y) || !std::isfinite(x.pose.theta))
      return make_error(what + ": an experience has a pose that is not a number");
  for (const LinkRow& r : rows) {
    std::uint64_t sum = 0;
    for (const LinkSlot& s : r.slots) {
      if (s.count > 0 && s.to >= n) return make_error(fmt::format("{}: a link leads to experience {} of {}", what, s.to, n));
      sum += s.count;
    }
    if (sum != r.total) return make_error(what + ": a link row's counts do not add up to its total");
  }
  clear();
  std::copy(exps.begin(), exps.end(), exps_.begin());
  std::copy(rows.begin(), rows.end(), rows_.begin());
  count_ = n;
  rebuild_inlinks();
  if (cfg_.kind == MapKind::Lattice) {
    std::copy(cells.begin(), cells.end(), cell_of_.begin());
    short_step_ = short_step;
    long_step_ = long_step;
    lattice_reindex();
  }
  return {};
}

Status save_map(const std::string& path, const ExperienceMap& m, const std::vector<char>& extra) {
  // The map's part and the extra part, each with its length.
  const std::vector<char> map_part = m.serialize();
  persist::BlobWriter w;
  w.put_array(map_part.data(), map_part.size());
  w.put_array(extra.data(), extra.size());
  return persist::save_atomic(path, kKind, w.bytes());
}

Status load_map(const std::string& path, ExperienceMap& m, std::vector<char>* extra) {
  auto blob = persist::load_blob(path, kKind);
  if (!blob) return blob.error();
  const std::vector<char>& payload = blob.value();
  persist::BlobReader rd(payload.data(), payload.size(), path);
  std::vector<char> map_part, rest;
  if (auto st = rd.get_array(map_part, payload.size()); !st) return st;
  if (auto st = rd.get_array(rest, payload.size()); !st) return st;
  if (!rd.at_end()) return make_error(path + ": bytes after the end of the map");
  // deserialize() checks everything before it changes the map: on error `m` is unchanged.
  if (auto st = m.deserialize(map_part, path); !st) return st;
  if (extra) *extra = std::move(rest);
  return {};
}

}  // namespace engram::map
