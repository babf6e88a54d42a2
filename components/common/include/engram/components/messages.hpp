#pragma once
// The topic types' own helpers: the validators that reject samples with
// impossible values, and sequences reserved ahead. Depends on the topic
// types only (the planner's types on the wire: engram/planner/wire.hpp).
// Real-time safe unless marked.
#include <cmath>
#include <cstdint>

#include "engram/runtime/msgs.hpp"

namespace engram::components {

// Not real-time safe: each reserves a sample's sequences to their IDL bound
// (given to Reader/Writer::open as `prepare`), so that filling or receiving
// one in the cycle never allocates.
inline void reserve(msg::Percept& p) {
  p.match_nodes().reserve(msg::MAX_MATCHES);
  p.match_distances().reserve(msg::MAX_MATCHES);
}
inline void reserve(msg::GoalNode& g) {
  g.match_nodes().reserve(msg::MAX_MATCHES);
  g.match_distances().reserve(msg::MAX_MATCHES);
}
inline void reserve(msg::HelpRequest& h) {
  h.nodes().reserve(msg::MAX_HELP_NODES);
  h.probabilities().reserve(msg::MAX_HELP_NODES);
  h.left_nodes().reserve(msg::MAX_HELP_NODES);
  h.right_nodes().reserve(msg::MAX_HELP_NODES);
}
inline void reserve(msg::PlanView& p) {
  p.nodes().reserve(msg::MAX_PATH_NODES);
  p.actions().reserve(msg::MAX_PATH_NODES);
}
inline void reserve(msg::Frame& f) { f.data().reserve(msg::MAX_FRAME_BYTES); }

inline const char* source_name(msg::CommandSource s) noexcept {
  switch (s) {
    case msg::SOURCE_AUTONOMOUS: return "autonomous";
    case msg::SOURCE_OPERATOR: return "operator";
    case msg::SOURCE_EXPLORE: return "explore";
    case msg::SOURCE_STOP: return "stop";
  }
  return "?";
}
inline std::size_t bytes_per_pixel(msg::Encoding e) noexcept {
  switch (e) {
    case msg::GRAY8: return 1;
    case msg::RGB8: return 3;
    case msg::YUYV: return 2;
  }
  return 0;
}
/// A frame or goal image is possible if its size, encoding and byte count agree.
inline bool image_ok(std::uint32_t w, std::uint32_t h, msg::Encoding e, std::size_t bytes) noexcept {
  const std::size_t bpp = bytes_per_pixel(e);
  return bpp != 0 && w > 0 && h > 0 && w <= 640 && h <= 480 && bytes == static_cast<std::size_t>(w) * h * bpp;
}


// Sample validators: each reader runs one on its listener thread, so a
// sample with impossible values is counted and dropped before any loop sees
// it. `nodes` is the receiving memory's or chain's node bound. Real-time
// safe. (tests/fuzz/fuzz_samples.cpp feeds them arbitrary bytes.)
inline bool pose_ok(const msg::SimPose& p) noexcept {
  return std::isfinite(p.off_x()) && std::isfinite(p.off_y()) && std::isfinite(p.off_heading_deg());
}
inline bool frame_ok(const msg::Frame& f) noexcept {
  return image_ok(f.width(), f.height(), f.encoding(), f.data().size()) && (!f.has_pose() || pose_ok(f.pose()));
}
inline bool goal_ok(const msg::Goal& g, std::uint32_t nodes) noexcept {
  switch (g.kind()) {
    case msg::GOAL_IMAGE: return image_ok(g.width(), g.height(), g.encoding(), g.image().size());
    case msg::GOAL_NODE: return g.node() < nodes;
    case msg::GOAL_CURRENT_VIEW:
    case msg::GOAL_CLEAR: return true;
  }
  return false;
}
inline bool goal_node_ok(const msg::GoalNode& g, std::uint32_t nodes) noexcept {
  if (g.valid() && g.node() >= nodes) return false;
  // The picture's nearest nodes: as many distances as nodes, each node in
  // the memory, each distance a distance, nearest first.
  if (g.match_nodes().size() != g.match_distances().size()) return false;
  float last = 0;
  for (std::size_t i = 0; i < g.match_nodes().size(); ++i) {
    const float d = g.match_distances()[i];
    if (g.match_nodes()[i] >= nodes || !(d >= last) || !std::isfinite(d)) return false;
    last = d;
  }
  return true;
}
inline bool merge_ok(const msg::NodeMerge& m, std::uint32_t nodes) noexcept {
  return m.kept() < nodes && m.removed() < nodes && m.kept() != m.removed();
}
inline bool action_ok(msg::Action a) noexcept { return static_cast<std::uint32_t>(a) <= msg::ACTION_BACK; }
inline bool override_ok(const msg::Override& o) noexcept { return action_ok(o.action()); }
inline bool mode_ok(const msg::ModeRequest& r) noexcept { return static_cast<std::uint32_t>(r.mode()) <= msg::MODE_TELEOP; }
inline bool locate_ok(const msg::Locate& l, std::uint32_t nodes) noexcept { return l.node() < nodes; }
/// A body's measured motion within reason: finite, at most 100 m and one
/// full turn per action.
inline bool actuator_state_ok(const msg::ActuatorState& s) noexcept {
  if (!s.has_odometry()) return true;
  const float d = s.odom_forward_m(), t = s.odom_turn_rad();
  return std::isfinite(d) && std::isfinite(t) && std::abs(d) <= 100.0f && std::abs(t) <= 6.2831855f;
}
inline bool command_ok(const msg::ActionCommand& c) noexcept { return action_ok(c.action()); }
/// The winner and its best matches: ids in range, distances finite, not
/// negative and nearest first, matches[0] the winner.
inline bool percept_ok(const msg::Percept& p, std::uint32_t nodes) noexcept {
  if (p.node() >= nodes || p.match_nodes().size() != p.match_distances().size()) return false;
  if (!p.match_nodes().empty() && p.match_nodes()[0] != p.node()) return false;
  for (std::size_t i = 0; i < p.match_nodes().size(); ++i) {
    const float d = p.match_distances()[i];
    if (p.match_nodes()[i] >= nodes || !std::isfinite(d) || d < 0) return false;
    if (i > 0 && d < p.match_distances()[i - 1]) return false;
  }
  return std::isfinite(p.distance()) && p.distance() >= 0 && (!p.has_pose() || pose_ok(p.pose()));
}

}  // namespace engram::components
