// engram-clustering: each cycle takes the newest frame, computes its
// features, classifies it (and learns from it when learning is on) and
// publishes memory/percept; answers hri/goal with memory/goal_node without
// learning; publishes every BSOC merge on memory/merge and a low-rate
// memory/view; loads its memory file at start and saves it on a period
// (from a saver thread) and at shutdown.
#include <fmt/core.h>

#include <random>

#include <array>
#include <span>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engram/clustering/memory.hpp"
#include "engram/components/messages.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/snapshot_saver.hpp"
#include "engram/runtime/topics.hpp"

using namespace engram;
using engram::rt::CycleResult;

namespace {

constexpr std::uint32_t kThumbW = 16, kThumbH = 12;

class Clustering final : public rt::Component, private clustering::MergeListener {
 public:
  Clustering() : Component("clustering") {}

  Status on_configure(const Config& cfg) override {
    // OpenCV's parallel loops (resize, colour conversion) would hand work
    // from the SCHED_FIFO cycle to its own thread pool at normal priority;
    // in the calling thread they are bounded by the cycle's own time.
    cv::setNumThreads(0);
    fx_ = std::make_unique<clustering::FeatureExtractor>(clustering::feature_config_from(cfg));
    const auto kc = clustering::clusterer_config_from(cfg);
    auto made = clustering::make_clusterer(kc, fx_->dims(), fx_->tag());
    if (!made) return made.error();
    memory_ = std::move(made).value();
    memory_file_ = cfg.get_string("memory.file");
    learning_.store(cfg.get_bool("memory.learn"), std::memory_order_relaxed);
    goal_match_max_ = static_cast<float>(cfg.get_double("memory.goal_match_max"));
    if (!memory_file_.empty() && std::filesystem::exists(memory_file_)) {
      // A damaged or mismatched file is refused and left as it is: the
      // component says why and stops rather than overwrite what was learned.
      if (auto st = clustering::load_clusterer(memory_file_, *memory_); !st) {
        return make_error(st.error().message + " (move it away to start with an empty memory)", 1);
      }
      fmt::print("engram-clustering: loaded {} nodes ({} steps) from {}\n", memory_->node_count(), memory_->steps(),
                 memory_file_);
    }
    std::fflush(stdout);
    // This process's identity on memory/info and memory/merge: the planner
    // tells a restart (merge seqs from 1 again, perhaps an older file) from
    // lost merges.
    instance_ = (static_cast<std::uint64_t>(std::random_device{}()) << 32) ^ std::random_device{}() ^
                static_cast<std::uint64_t>(rt::monotonic_ns());
    if (instance_ == 0) instance_ = 1;
    loaded_version_ = memory_->version();
    version_.store(loaded_version_, std::memory_order_relaxed);
    memory_->add_merge_listener(this);
    auto snap = clustering::make_clusterer(kc, fx_->dims(), fx_->tag());
    const std::string file = memory_file_;
    if (!file.empty()) {
      saver_ = std::make_unique<rt::SnapshotSaver<std::unique_ptr<clustering::Clusterer>>>(
          std::move(snap).value(),
          [file](const std::unique_ptr<clustering::Clusterer>& c) { return clustering::save_clusterer(file, *c); });
    }
    save_every_ = static_cast<std::uint64_t>(cfg.get_double("memory.save_period_s") * 1e9 /
                                             static_cast<double>(cfg.get_int("loop.period_us") * 1000));
    view_every_ = static_cast<std::uint64_t>(cfg.get_double("memory.view_period_s") * 1e9 /
                                             static_cast<double>(cfg.get_int("loop.period_us") * 1000));
    x_.resize(static_cast<std::size_t>(fx_->dims()));
    goal_x_.resize(x_.size());
    thumb_src_.create(fx_->config().height, fx_->config().width, CV_32FC1);
    thumb_.create(static_cast<int>(kThumbH), static_cast<int>(kThumbW), CV_32FC1);

    auto reserve_frame = [](msg::Frame& f) { f.data().reserve(msg::MAX_FRAME_BYTES); };
    auto reserve_goal = [](msg::Goal& g) { g.image().reserve(msg::MAX_FRAME_BYTES); };
    // Validators run on the listener thread: impossible samples never reach the loop.
    auto frame_ok = [this](const msg::Frame& f) {
      const bool ok = components::frame_ok(f);
      if (!ok) bad_frames_.fetch_add(1, std::memory_order_relaxed);
      return ok;
    };
    const std::uint32_t cap = memory_->capacity();
    auto goal_ok = [cap](const msg::Goal& g) { return components::goal_ok(g, cap); };
    Status st;
    if ((st = frames_.open(participant(), rt::topics::kFrame, rt::Delivery::Latest, 1, frame_ok, reserve_frame)) &&
        (st = goals_.open(participant(), rt::topics::kGoal, rt::Delivery::Latest, 1, goal_ok, reserve_goal)) &&
        (st = modes_.open(participant(), rt::topics::kMode, rt::Delivery::Latest)) &&
        (st = percepts_.open(participant(), rt::topics::kPercept, 8, [](msg::Percept& p) {
          p.match_nodes().reserve(msg::MAX_MATCHES);
          p.match_distances().reserve(msg::MAX_MATCHES);
        })) &&
        (st = goal_nodes_.open(participant(), rt::topics::kGoalNode, 4)) &&
        (st = merges_.open(participant(), rt::topics::kMerge, 256)) &&
        (st = infos_.open(participant(), rt::topics::kMemoryInfo, 2)) &&
        (st = views_.open(participant(), rt::topics::kMemoryView, 2, [](msg::MemoryView& v) {
          v.counts().reserve(msg::MAX_VIEW_NODES);
          v.thumbs().reserve(msg::MAX_THUMB_BYTES);
        }))) {
      frames_.release_loop(loop());  // loop.release: data runs a cycle per frame
      return {};
    }
    return st;
  }

  CycleResult on_cycle(const rt::CycleInfo& info) override {
    if (modes_.read_latest() == rt::ReadStatus::NewData) learning_.store(modes_.latest().learning(), std::memory_order_relaxed);
    const bool learning = learning_.load(std::memory_order_relaxed);
    if (frames_.read_latest() == rt::ReadStatus::NewData) {
      const std::int64_t taken = rt::realtime_ns();
      const msg::Frame& f = frames_.latest();
      const auto fmt_ = f.encoding() == msg::GRAY8 ? clustering::PixelFormat::Gray8
                        : f.encoding() == msg::RGB8 ? clustering::PixelFormat::Rgb8
                                                    : clustering::PixelFormat::Yuyv;
      if (fx_->extract(f.data().data(), f.data().size(), static_cast<int>(f.width()), static_cast<int>(f.height()),
                       fmt_, x_.data())) {
        const clustering::Match m = learning ? memory_->learn(x_.data()) : memory_->classify(x_.data());
        if (learning) learn_steps_.fetch_add(1, std::memory_order_relaxed);
        version_.store(memory_->version(), std::memory_order_relaxed);
        have_view_ = true;
        if (msg::Percept* p = percepts_.begin_publish()) {
          p->frame_seq(f.seq());
          p->frame_stamp_ns(f.stamp_ns());
          p->frame_taken_ns(taken);
          p->node(m.node);
          p->distance(m.distance);
          p->node_count(memory_->node_count());
          p->memory_version(memory_->version());
          p->learned(learning);
          p->has_pose(f.has_pose());
          p->pose(f.pose());
          const std::size_t k = memory_->last_matches(std::span(matches_.data(), matches_.size()));
          p->match_nodes().resize(k);  // within the reserved capacity: no allocation
          p->match_distances().resize(k);
          for (std::size_t i = 0; i < k; ++i) {
            p->match_nodes()[i] = matches_[i].node;
            p->match_distances()[i] = matches_[i].distance;
          }
          p->published_ns(rt::realtime_ns());
          percepts_.commit_publish();
        }
      } else {
        bad_frames_.fetch_add(1, std::memory_order_relaxed);
      }
    }
    if (goals_.read_latest() == rt::ReadStatus::NewData) answer_goal(goals_.latest());
    if (view_every_ && info.cycle % view_every_ == 0) publish_view();
    if (saver_ && save_every_ && info.cycle > 0 && info.cycle % save_every_ == 0) {
      saver_->try_fill([this](std::unique_ptr<clustering::Clusterer>& s) { s->copy_state_from(*memory_); });
    }
    return CycleResult::Continue;
  }

  void on_cleanup() override {
    if (saver_) {
      saver_->stop();
      if (auto st = clustering::save_clusterer(memory_file_, *memory_); !st) {
        fmt::print(stderr, "engram-clustering: could not save the memory: {}\n", st.error().message);
      } else {
        fmt::print("engram-clustering: saved {} nodes to {}\n", memory_->node_count(), memory_file_);
      }
    }
    frames_.close();
    goals_.close();
    modes_.close();
    percepts_.close();
    goal_nodes_.close();
    merges_.close();
    infos_.close();
    views_.close();
  }

  void fill_health(msg::Health& h) override {
    // memory/info, from this (health) thread only: its one writer.
    msg::MemoryInfo info;
    info.instance(instance_);
    info.capacity(memory_->capacity());
    info.node_count(node_count_.load());
    info.memory_version(version_.load(std::memory_order_relaxed));
    info.loaded_version(loaded_version_);
    info.merge_seq(merge_seq_out_.load(std::memory_order_relaxed));
    infos_.write(info);
    h.learn_steps(learn_steps_.load());
    h.rejected(frames_.rejected() + goals_.rejected());
    h.queue_drops(percepts_.drops() + merges_.drops() + goal_nodes_.drops());
    const auto bad = bad_frames_.load();
    if (bad > reported_bad_) {  // rate-limited: at most one line per health period
      fmt::print(stderr, "engram-clustering: dropped {} frames of impossible size or encoding\n", bad - reported_bad_);
      reported_bad_ = bad;
    }
    h.status(fmt::format("{} nodes, learning {}, {} merges sent, {} frames superseded", node_count_.load(),
                         learning_.load(std::memory_order_relaxed) ? "on" : "off", merges_sent_.load(), frames_.superseded()));
    if (saver_ && saver_->failures() > save_failures_) {
      save_failures_ = saver_->failures();
      fmt::print(stderr, "engram-clustering: saving the memory failed: {}\n", saver_->last_error());
    }
  }

 private:
  void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept override {
    // The seq counts every merge, sent or not: a merge the outbox had no
    // room for shows as a gap at the planner instead of going unnoticed.
    const std::uint64_t seq = ++merge_seq_;
    merge_seq_out_.store(seq, std::memory_order_relaxed);
    version_.store(memory_->version(), std::memory_order_relaxed);
    if (msg::NodeMerge* m = merges_.begin_publish()) {
      m->merge_seq(seq);
      m->instance(instance_);
      m->kept(kept);
      m->removed(removed);
      m->moved(moved);
      m->memory_version(memory_->version());
      merges_.commit_publish();
      merges_sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void answer_goal(const msg::Goal& g) noexcept {
    msg::GoalNode* out = goal_nodes_.begin_publish();
    if (!out) return;
    out->goal_seq(g.goal_seq());
    out->memory_version(memory_->version());
    out->valid(false);
    out->unknown_place(false);
    switch (g.kind()) {
      case msg::GOAL_IMAGE: {
        const auto fmt_ = g.encoding() == msg::GRAY8 ? clustering::PixelFormat::Gray8
                          : g.encoding() == msg::RGB8 ? clustering::PixelFormat::Rgb8
                                                      : clustering::PixelFormat::Yuyv;
        if (fx_->extract(g.image().data(), g.image().size(), static_cast<int>(g.width()), static_cast<int>(g.height()),
                         fmt_, goal_x_.data())) {
          const auto m = memory_->classify(goal_x_.data());  // never learned from
          const bool known = goal_match_max_ <= 0 || m.distance <= goal_match_max_;
          out->valid(m.node != clustering::kNoNode && known);
          out->unknown_place(m.node == clustering::kNoNode || !known);
          out->node(m.node);
          out->distance(m.distance);
        }
        break;
      }
      case msg::GOAL_CURRENT_VIEW:
        if (have_view_) {
          const auto m = memory_->classify(x_.data());
          out->valid(m.node != clustering::kNoNode);
          out->node(m.node);
          out->distance(m.distance);
        }
        break;
      case msg::GOAL_NODE:
        out->valid(g.node() < memory_->node_count());
        out->node(g.node());
        out->distance(0);
        break;
      case msg::GOAL_CLEAR:
        break;
    }
    goal_nodes_.commit_publish();
  }

  void publish_view() noexcept {
    node_count_.store(memory_->node_count(), std::memory_order_relaxed);
    msg::MemoryView* v = views_.begin_publish();
    if (!v) return;
    const std::uint32_t n = std::min<std::uint32_t>(memory_->node_count(), msg::MAX_VIEW_NODES);
    v->memory_version(memory_->version());
    v->node_count(n);
    v->thumb_width(kThumbW);
    v->thumb_height(kThumbH);
    v->counts().resize(n);
    v->thumbs().resize(static_cast<std::size_t>(n) * kThumbW * kThumbH);
    const int fw = fx_->config().width, fh = fx_->config().height;
    const int ch = fx_->config().color == clustering::FeatureColor::Grey ? 1 : 3;
    for (std::uint32_t i = 0; i < n; ++i) {
      v->counts()[i] = static_cast<std::uint32_t>(std::min<std::uint64_t>(memory_->count(i), UINT32_MAX));
      const float* p = memory_->prototype(i);
      for (int y = 0; y < fh; ++y)
        for (int xx = 0; xx < fw; ++xx) thumb_src_.at<float>(y, xx) = p[(y * fw + xx) * ch];  // grey or Y
      cv::resize(thumb_src_, thumb_, thumb_.size(), 0, 0, cv::INTER_AREA);
      std::uint8_t* dst = v->thumbs().data() + static_cast<std::size_t>(i) * kThumbW * kThumbH;
      // Stretched to the thumbnail's own range: patch-normalised features
      // lie around zero, raw ones in [0, 1]; either way the picture shows.
      float lo = thumb_.at<float>(0), hi = lo;
      for (std::uint32_t k = 1; k < kThumbW * kThumbH; ++k) {
        lo = std::min(lo, thumb_.at<float>(static_cast<int>(k)));
        hi = std::max(hi, thumb_.at<float>(static_cast<int>(k)));
      }
      const float scale = hi > lo ? 255.0f / (hi - lo) : 0.0f;
      for (std::uint32_t k = 0; k < kThumbW * kThumbH; ++k)
        dst[k] = static_cast<std::uint8_t>(std::clamp((thumb_.at<float>(static_cast<int>(k)) - lo) * scale, 0.0f, 255.0f));
    }
    views_.commit_publish();
  }

  std::unique_ptr<clustering::FeatureExtractor> fx_;
  std::unique_ptr<clustering::Clusterer> memory_;
  std::unique_ptr<rt::SnapshotSaver<std::unique_ptr<clustering::Clusterer>>> saver_;
  std::string memory_file_;
  std::atomic<bool> learning_{true};  // written by the cycle, read by the health thread
  bool have_view_ = false;
  float goal_match_max_ = 0;
  std::uint64_t save_every_ = 0, view_every_ = 0, merge_seq_ = 0, reported_bad_ = 0, save_failures_ = 0;
  std::uint64_t instance_ = 0, loaded_version_ = 0;
  std::atomic<std::uint64_t> merge_seq_out_{0}, version_{0};  // for memory/info, read by the health thread
  rt::Writer<msg::MemoryInfo> infos_;
  std::vector<float> x_, goal_x_;
  cv::Mat thumb_src_, thumb_;
  rt::Reader<msg::Frame> frames_;
  rt::Reader<msg::Goal> goals_;
  rt::Reader<msg::ModeRequest> modes_;
  rt::Writer<msg::Percept> percepts_;
  std::array<clustering::Match, msg::MAX_MATCHES> matches_{};
  rt::Writer<msg::GoalNode> goal_nodes_;
  rt::Writer<msg::NodeMerge> merges_;
  rt::Writer<msg::MemoryView> views_;
  std::atomic<std::uint64_t> bad_frames_{0}, learn_steps_{0}, merges_sent_{0};
  std::atomic<std::uint32_t> node_count_{0};
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(20'000);
  clustering::add_memory_schema(schema);
  schema.add_string("memory.file", "", "memory file to load at start and save to (empty = none)");
  schema.add_bool("memory.learn", true, "learn from frames (hri/mode can change it)");
  schema.add_double("memory.save_period_s", 30.0, 0.5, 86400.0, "how often the memory is saved");
  schema.add_double("memory.view_period_s", 2.0, 0.1, 3600.0, "how often memory/view is published");
  schema.add_double("memory.goal_match_max", 0.0, 0.0, 1e6,
                    "a goal image farther than this from every node is an unknown place (0 = always match)");
  Clustering c;
  return rt::run_component(c, schema, argc, argv, "clustering: the memory of places");
}
