#pragma once
// engram-clustering's glue between the topic types and the MemoryService.
// Real-time safe: every sequence written here was reserved ahead, so
// filling it does not allocate.
#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>

#include "engram/clustering/memory_file.hpp"
#include "engram/clustering/memory_service.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/msgs.hpp"
#include "engram/runtime/snapshot_saver.hpp"

namespace engram::clustering {

inline PixelFormat pixel_format(std::uint32_t encoding) noexcept {
  return encoding == msg::GRAY8 ? PixelFormat::Gray8 : encoding == msg::RGB8 ? PixelFormat::Rgb8 : PixelFormat::Yuyv;
}

inline Image image_of(const msg::Frame& f) noexcept {
  return Image{f.data().data(), f.data().size(), static_cast<int>(f.width()), static_cast<int>(f.height()),
               pixel_format(f.encoding())};
}

inline GoalKind goal_kind(std::uint32_t kind) noexcept {
  switch (kind) {
    case msg::GOAL_IMAGE: return GoalKind::Image;
    case msg::GOAL_CURRENT_VIEW: return GoalKind::CurrentView;
    case msg::GOAL_NODE: return GoalKind::Node;
    default: return GoalKind::Clear;
  }
}

/// Goal thread: a goal sample into a request (an image's features computed).
inline void prepare(MemoryService& s, const msg::Goal& g, GoalRequest& r) {
  const Image img{g.image().data(), g.image().size(), static_cast<int>(g.width()), static_cast<int>(g.height()),
                  pixel_format(g.encoding())};
  s.prepare_goal(goal_kind(g.kind()), g.goal_seq(), g.node(), &img, r);
}

/// The nearest matches (at most msg::MAX_MATCHES) into a message's node and
/// distance sequences (a percept's or a goal answer's). Real-time safe once
/// the sequences have reached MAX_MATCHES (the messages are reused).
template <class Msg>
inline void copy_matches(const clustering::Match* matches, std::size_t count, Msg& m) noexcept {
  const std::size_t k = std::min<std::size_t>(count, msg::MAX_MATCHES);
  m.match_nodes().resize(k);
  m.match_distances().resize(k);
  for (std::size_t i = 0; i < k; ++i) {
    m.match_nodes()[i] = matches[i].node;
    m.match_distances()[i] = matches[i].distance;
  }
}

/// A percept of frame `f` (all but the publishing stamp).
inline void to_msg(const msg::Frame& f, std::int64_t taken_ns, const PerceptResult& r, msg::Percept& p) noexcept {
  p.frame_seq(f.seq());
  p.frame_stamp_ns(f.stamp_ns());
  p.frame_taken_ns(taken_ns);
  p.node(r.best.node);
  p.distance(r.best.distance);
  p.node_count(r.node_count);
  p.memory_version(r.memory_version);
  p.learned(r.learned);
  p.has_pose(f.has_pose());
  p.pose(f.pose());
  copy_matches(r.matches.data(), r.match_count, p);
}

inline void to_msg(const GoalAnswer& a, msg::GoalNode& out) noexcept {
  out.goal_seq(a.goal_seq);
  out.memory_version(a.memory_version);
  out.valid(a.valid);
  out.unknown_place(a.unknown_place);
  out.node(a.node);
  out.distance(a.distance);
  copy_matches(a.matches.data(), a.match_count, out);
}

inline constexpr int kThumbW = 16, kThumbH = 12;

/// View thread (not real-time safe: draws the thumbnails).
inline void to_msg(const ViewSnapshot& v, msg::MemoryView& out) {
  const std::uint32_t n = std::min<std::uint32_t>(v.node_count, msg::MAX_VIEW_NODES);
  out.memory_version(v.memory_version);
  out.node_count(n);
  out.thumb_width(kThumbW);
  out.thumb_height(kThumbH);
  out.counts().resize(n);
  for (std::uint32_t i = 0; i < n; ++i) out.counts()[i] = static_cast<std::uint32_t>(std::min<std::uint64_t>(v.counts[i], UINT32_MAX));
  out.thumbs().resize(static_cast<std::size_t>(n) * kThumbW * kThumbH);
  render_thumbnails(v, kThumbW, kThumbH, out.thumbs().data(), n);
  static_assert(kThumbW == kExemplarW && kThumbH == kExemplarH, "the exemplars are drawn as the thumbnails are");
  out.exemplar_cols(0);
  out.has_exemplar().clear();
  out.exemplars().clear();
  if (!encode_exemplars(v, n, out.exemplars(), msg::MAX_EXEMPLAR_BYTES, out.exemplar_cols())) out.exemplars().clear();
  if (!out.exemplars().empty()) out.has_exemplar().assign(v.has_exemplar.begin(), v.has_exemplar.begin() + n);
}

/// hri/goal, read by a goal thread of normal priority that computes an
/// image's features and hands the request to the cycle through a mailbox.
class GoalIn {
 public:
  rt::Reader<msg::Goal> reader;
  /// Not real-time safe. After reader is open.
  void start(MemoryService& s) {
    box_ = std::make_unique<rt::Mailbox<GoalRequest>>([&s](GoalRequest& r) { r = s.make_goal_request(); });
    thread_ = std::jthread([this, &s](const std::stop_token& stop) {
      rt::use_normal_scheduler();
      while (!stop.stop_requested()) {
        reader.wait(100'000'000);
        if (reader.read_latest() != rt::ReadStatus::NewData) continue;
        prepare(s, reader.latest(), box_->back());
        box_->publish();
      }
    });
  }
  /// Real-time safe. The newest prepared goal, if one came since the last call.
  const GoalRequest* next() noexcept { return box_ && box_->read() == rt::ReadStatus::NewData ? &box_->value() : nullptr; }
  /// Not real-time safe.
  void close() {
    if (thread_.joinable()) thread_.request_stop(), thread_.join();
    reader.close();
  }

 private:
  std::unique_ptr<rt::Mailbox<GoalRequest>> box_;
  std::jthread thread_;
};

/// memory/view, drawn and written by a view thread from a snapshot the
/// cycle fills.
class ViewOut {
 public:
  rt::Writer<msg::MemoryView> writer;
  /// Not real-time safe. After writer is open.
  void start(const MemoryService& s) {
    saver_ = std::make_unique<rt::SnapshotSaver<ViewSnapshot>>(s.make_view_snapshot(), [this](const ViewSnapshot& v) {
      to_msg(v, msg_);
      writer.write(msg_);
      return Status{};
    });
  }
  /// Real-time safe: a copy of the prototypes; skipped while the last view is still being drawn.
  void offer(const MemoryService& s) noexcept {
    if (saver_) saver_->try_fill([&s](ViewSnapshot& v) { s.fill_view(v); });
  }
  /// Not real-time safe.
  void close() {
    if (saver_) saver_->stop();
    writer.close();
  }

 private:
  std::unique_ptr<rt::SnapshotSaver<ViewSnapshot>> saver_;
  msg::MemoryView msg_;
};

/// memory/merge and memory/info: the memory's identity for the planner. A
/// random process id, the version loaded, and a seq that counts every
/// merge, sent or not (one the outbox had no room for shows as a gap at the
/// planner instead of going unnoticed).
class MergeOut final : public MergeListener {
 public:
  rt::Writer<msg::NodeMerge> merges;
  rt::Writer<msg::MemoryInfo> infos;
  /// Not real-time safe.
  void start(Clusterer& c, std::uint64_t instance) {
    memory_ = &c;
    instance_ = instance | 1;
    loaded_version_ = c.version();
    version_.store(loaded_version_, std::memory_order_relaxed);
    c.add_merge_listener(this);
  }
  /// Real-time safe. The cycle's: the memory's version after a step.
  void stepped() noexcept {
    version_.store(memory_->version(), std::memory_order_relaxed);
    node_count_.store(memory_->node_count(), std::memory_order_relaxed);
  }
  std::uint32_t node_count() const noexcept { return node_count_.load(std::memory_order_relaxed); }
  /// Real-time safe, the cycle's (merges happen in its learn step): this
  /// process's id and the merges made so far, for each percept.
  std::uint64_t instance() const noexcept { return instance_; }
  std::uint64_t seq() const noexcept { return seq_; }
  std::uint64_t sent() const noexcept { return sent_.load(std::memory_order_relaxed); }
  /// Not real-time safe: writes memory/info, with the version of the newest
  /// memory file on disk. One thread only (health).
  void write_info(std::uint64_t saved_version) {
    msg::MemoryInfo info;
    info.instance(instance_);
    info.capacity(memory_->capacity());
    info.node_count(node_count());
    info.memory_version(version_.load(std::memory_order_relaxed));
    info.loaded_version(loaded_version_);
    info.merge_seq(seq_out_.load(std::memory_order_relaxed));
    info.saved_version(saved_version);
    infos.write(info);
  }
  void close() { merges.close(), infos.close(); }

 private:
  void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept override {
    seq_out_.store(++seq_, std::memory_order_relaxed);
    version_.store(memory_->version(), std::memory_order_relaxed);
    if (msg::NodeMerge* m = merges.begin_publish()) {
      m->merge_seq(seq_), m->instance(instance_), m->kept(kept), m->removed(removed), m->moved(moved);
      m->memory_version(memory_->version());
      merges.commit_publish();
      sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  const Clusterer* memory_ = nullptr;
  std::uint64_t instance_ = 0, loaded_version_ = 0, seq_ = 0;
  std::atomic<std::uint64_t> seq_out_{0}, version_{0}, sent_{0};  // read by the health thread
  std::atomic<std::uint32_t> node_count_{0};
};

}  // namespace engram::clustering
