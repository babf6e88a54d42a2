// engram-clustering: clustering::MemoryService on a fixed period, wired to
// DDS. Each cycle classifies (or learns from) the newest frame and publishes
// memory/percept, answers hri/goal with memory/goal_node (a goal thread
// computes an image's features first), publishes every merge on
// memory/merge and, from a view thread, a low-rate memory/view. The memory
// is loaded at start and saved on a period (saver thread) and at shutdown.
// actuator/state tells which frames show where an action ended, for the
// features' whitening (memory.whiten_pairs).
#include <fmt/core.h>

#include <filesystem>
#include <random>

#include "clustering_msgs.hpp"
#include "engram/components/messages.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/file_transfer.hpp"
#include "engram/runtime/topics.hpp"

using namespace engram;
using engram::rt::CycleResult;

namespace {

class Clustering final : public rt::Component {
 public:
  Clustering() : Component("clustering") {}

  Status on_configure(const Config& cfg) override {
    cv::setNumThreads(0);  // OpenCV's pool would take work from the SCHED_FIFO cycle at normal priority
    auto made = clustering::MemoryService::make(clustering::MemoryService::config_from(cfg));
    if (!made) return made.error();
    svc_ = std::move(made).value();
    file_ = cfg.get_string("memory.file");
    learning_.store(cfg.get_bool("memory.learn"), std::memory_order_relaxed);
    if (!file_.empty()) {
      // A memory the operator sent (engram-console map copy) replaces the file.
      if (auto st = rt::FileExchange::adopt(file_, "engram-clustering"); !st) return st;
    }
    if (!file_.empty() && std::filesystem::exists(file_)) {
      // A damaged or mismatched file is refused and left as it is.
      if (auto st = svc_->load(file_); !st) return make_error(st.error().message + " (move it away to start with an empty memory)", 1);
      fmt::print("engram-clustering: loaded {} nodes ({} steps) from {}{}\n", svc_->memory().node_count(), svc_->memory().steps(), file_,
                 svc_->whitener().active() ? ", features whitened" : "");
      whitened_.store(svc_->whitener().active(), std::memory_order_relaxed);
      saver_.set_loaded(svc_->memory().version());
    }
    std::fflush(stdout);
    saver_.start(*svc_, file_);
    const double period_s = static_cast<double>(cfg.get_int("loop.period_us")) * 1e-6;
    save_every_ = static_cast<std::uint64_t>(cfg.get_double("memory.save_period_s") / period_s);
    view_every_ = static_cast<std::uint64_t>(cfg.get_double("memory.view_period_s") / period_s);

    // Validators run on the listener thread: impossible samples never reach the loop.
    auto frame_ok = [this](const msg::Frame& f) {
      const bool ok = components::frame_ok(f);
      if (!ok) bad_frames_.fetch_add(1, std::memory_order_relaxed);
      return ok;
    };
    auto goal_ok = [cap = svc_->memory().capacity()](const msg::Goal& g) { return components::goal_ok(g, cap); };
    Status st;
    if ((st = frames_.open(participant(), rt::topics::kFrame, rt::Delivery::Latest, 1, frame_ok,
                           [](msg::Frame& f) { components::reserve(f); })) &&
        (st = goals_.reader.open(participant(), rt::topics::kGoal, rt::Delivery::Latest, 1, goal_ok)) &&
        (st = modes_.open(participant(), rt::topics::kMode, rt::Delivery::Latest)) &&
        (st = states_.open(participant(), rt::topics::kActuatorState, rt::Delivery::Latest)) &&
        (st = percepts_.open(participant(), rt::topics::kPercept, 8, [](msg::Percept& p) { components::reserve(p); })) &&
        (st = goal_nodes_.open(participant(), rt::topics::kGoalNode, 4, [](msg::GoalNode& g) { components::reserve(g); })) &&
        (st = ids_.merges.open(participant(), rt::topics::kMerge, 256)) &&
        (st = ids_.infos.open(participant(), rt::topics::kMemoryInfo)) &&
        (st = view_.writer.open(participant(), rt::topics::kMemoryView))) {
      frames_.release_loop(loop());  // loop.release: data runs a cycle per frame
      // This process's id on memory/info and memory/merge: the planner tells a
      // restart (merge seqs from 1 again, perhaps an older file) from lost merges.
      ids_.start(svc_->memory(), (static_cast<std::uint64_t>(std::random_device{}()) << 32) ^ std::random_device{}() ^
                                     static_cast<std::uint64_t>(rt::monotonic_ns()));
      view_.start(*svc_);
      goals_.start(*svc_);
      if (!file_.empty())
        return files_.start(participant(), rt::topics::kMemoryFile, rt::topics::kMemoryFileStatus, "memory", file_, "engram-clustering");
      return {};
    }
    return st;
  }

  CycleResult on_cycle(const rt::CycleInfo& info) override {
    if (files_.arrived()) return CycleResult::Stop;  // to start again with the memory that came (it said so)
    if (modes_.read_latest() == rt::ReadStatus::NewData) learning_.store(modes_.latest().learning(), std::memory_order_relaxed);
    if (states_.read_latest() == rt::ReadStatus::NewData) {
      // For the whitening (memory.whiten_pairs): which frame shows where an action ended.
      const msg::ActuatorState& a = states_.latest();
      const int turn = a.action() == msg::ACTION_SPIN_LEFT ? 1 : a.action() == msg::ACTION_SPIN_RIGHT ? -1 : 0;
      outcomes_.actuator(a.command_seq(), turn, a.done(), a.done_stamp_ns());
    }
    if (frames_.read_latest() == rt::ReadStatus::NewData) {
      const std::int64_t taken = rt::realtime_ns();
      const msg::Frame& f = frames_.latest();
      if (!svc_->step(clustering::image_of(f), learning_.load(std::memory_order_relaxed), percept_, outcomes_.frame(f.stamp_ns()))) {
        bad_frames_.fetch_add(1, std::memory_order_relaxed);
      } else if (msg::Percept* p = percepts_.begin_publish()) {
        clustering::to_msg(f, taken, percept_, *p);
        p->memory_instance(ids_.instance());
        p->merge_seq(ids_.seq());
        p->published_ns(rt::realtime_ns());
        percepts_.commit_publish();
      }
      if (percept_.goal_found) {  // the goal picture no place looked like: this is the place
        if (msg::GoalNode* out = goal_nodes_.begin_publish()) {
          clustering::to_msg(svc_->found_goal(), *out);
          out->memory_instance(ids_.instance());
          goal_nodes_.commit_publish();
        }
      }
      if (percept_.learned) learn_steps_.fetch_add(1, std::memory_order_relaxed);
      whiten_pairs_.store(svc_->whitener().pairs_seen(), std::memory_order_relaxed);
      whitened_.store(svc_->whitener().active(), std::memory_order_relaxed);
      ids_.stepped();
    }
    if (const clustering::GoalRequest* g = goals_.next()) {
      if (msg::GoalNode* out = goal_nodes_.begin_publish()) {
        clustering::to_msg(svc_->answer_and_watch(*g), *out);
        out->memory_instance(ids_.instance());
        goal_nodes_.commit_publish();
      }
    }
    if (view_every_ && info.cycle % view_every_ == 0) view_.offer(*svc_);
    if (save_every_ && info.cycle > 0 && info.cycle % save_every_ == 0) saver_.offer(*svc_);
    return CycleResult::Continue;
  }

  void on_cleanup() override {
    files_.stop();
    goals_.close(), view_.close();
    saver_.stop_and_save(*svc_);
    frames_.close(), modes_.close(), states_.close(), percepts_.close(), goal_nodes_.close(), ids_.close();
  }

  void fill_health(msg::Health& h) override {
    ids_.write_info(saver_.saved_version());  // memory/info, from this (health) thread only
    h.learn_steps(learn_steps_.load());
    h.rejected(frames_.rejected() + goals_.reader.rejected());
    h.queue_drops(percepts_.drops() + ids_.merges.drops() + goal_nodes_.drops());
    if (const auto bad = bad_frames_.load(); bad > reported_bad_) {  // at most one line per health period
      fmt::print(stderr, "engram-clustering: dropped {} frames of impossible size or encoding\n", bad - reported_bad_);
      reported_bad_ = bad;
    }
    const std::uint32_t want = svc_->config().whiten.pairs;
    // Short: the status is at most 96 characters (the IDL's bound).
    const std::string whitening = whitened_.load(std::memory_order_relaxed) ? "whitened"
                                  : want == 0                               ? "no whitening"
                                               : fmt::format("whitening {}/{}", whiten_pairs_.load(std::memory_order_relaxed), want);
    h.status(fmt::format("{} nodes, learning {}, {} merges sent, {} frames superseded, {}", ids_.node_count(),
                         learning_.load(std::memory_order_relaxed) ? "on" : "off", ids_.sent(), frames_.superseded(), whitening));
    saver_.report();
  }

 private:
  std::unique_ptr<clustering::MemoryService> svc_;
  clustering::MemoryFile saver_;
  clustering::PerceptResult percept_;
  std::string file_;
  std::atomic<bool> learning_{true};  // written by the cycle, read by the health thread
  std::uint64_t save_every_ = 0, view_every_ = 0, reported_bad_ = 0;
  rt::FileExchange files_;  // memory.file to and from the operator (map copy)
  rt::Reader<msg::Frame> frames_;
  rt::Reader<msg::ModeRequest> modes_;
  rt::Reader<msg::ActuatorState> states_;
  clustering::OutcomeViews outcomes_;
  rt::Writer<msg::Percept> percepts_;
  rt::Writer<msg::GoalNode> goal_nodes_;
  clustering::GoalIn goals_;
  clustering::ViewOut view_;
  clustering::MergeOut ids_;
  std::atomic<std::uint64_t> bad_frames_{0}, learn_steps_{0};
  std::atomic<std::uint32_t> whiten_pairs_{0};  // written by the cycle, read by the health thread
  std::atomic<bool> whitened_{false};
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(20'000);
  clustering::add_clustering_schema(schema);
  Clustering c;
  return rt::run_component(c, schema, argc, argv, "clustering: the memory of places");
}
