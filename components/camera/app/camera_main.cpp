// engram-camera: publishes camera/frame on a fixed period, a thin DDS
// adapter over a camera::CameraSource chosen by camera.source from the
// registry (app/sources.cpp): v4l2:/dev/videoN, file:PATH (a video at its
// frame rate, or a folder of images), sim:WORLD (renders the view from the
// latest sim/pose), pattern. Sources that block (a device, a file) are read
// on a capture thread into a mailbox; the loop publishes the newest frame,
// so it never blocks. The others render in the loop (bounded work).
#include <fmt/core.h>

#include <atomic>
#include <opencv2/core.hpp>
#include <thread>

#include "engram/components/messages.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/paths.hpp"
#include "engram/runtime/topics.hpp"
#include "camera_msgs.hpp"
#include "sources.hpp"

using namespace engram;
using engram::rt::CycleResult;

namespace {

class Camera final : public rt::Component {
 public:
  Camera() : Component("camera") {}

  Status on_configure(const Config& cfg) override {
    // OpenCV's parallel loops (resize, colour conversion) would hand work
    // from the SCHED_FIFO cycle to its own thread pool at normal priority.
    cv::setNumThreads(0);
    camera::SourceSettings s;
    s.width = static_cast<int>(cfg.get_int("camera.width"));
    s.height = static_cast<int>(cfg.get_int("camera.height"));
    s.loop = cfg.get_bool("camera.loop");
    s.retry_s = cfg.get_double("camera.retry_s");
    s.period_ns = loop()->config().period_ns;
    const std::string spec = cfg.get_string("camera.source");
    const bool wants_pose = camera::source_needs_pose(camera::builtin_sources(), spec);
    if (wants_pose)
      if (auto st = poses_.reader.open(participant(), rt::topics::kSimPose, rt::Delivery::Latest); !st) return st;
    auto src = camera::make_source(camera::builtin_sources(), spec, cfg, s, wants_pose ? &poses_ : nullptr);
    if (!src) return src.error();
    source_ = std::move(src).value();
    const auto bytes = static_cast<std::size_t>(s.width * s.height * 3);
    captured_ = std::make_unique<rt::Mailbox<msg::Frame>>([bytes](msg::Frame& f) { f.data().reserve(bytes); });
    return frames_.open(participant(), rt::topics::kFrame, 2, [bytes](msg::Frame& f) { f.data().reserve(bytes); });
  }

  Status on_activate() override {
    if (source_->blocking()) capture_thread_ = std::thread([this] { capture_loop(); });
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo&) override {
    msg::Frame* out = frames_.begin_publish();
    if (!out) return CycleResult::Continue;  // outbox full: counted as a drop
    if (source_->blocking()) {
      if (captured_->read() != rt::ReadStatus::NewData) return CycleResult::Continue;
      *out = captured_->value();  // capacity reserved: no allocation
      out->seq(seq_++);
    } else {
      const camera::ReadStatus st = source_->read(frame_);
      if (st == camera::ReadStatus::Bad) bad_.fetch_add(1, std::memory_order_relaxed);
      if (st != camera::ReadStatus::Frame) return CycleResult::Continue;  // the slot stays free
      camera::to_msg(frame_, *out);
      out->seq(seq_++);
    }
    frames_.commit_publish();
    return CycleResult::Continue;
  }

  void on_deactivate() override {
    capture_run_.store(false);
    if (capture_thread_.joinable()) capture_thread_.join();
  }
  void on_cleanup() override {
    if (source_) source_->close();
    frames_.close();
    poses_.reader.close();
  }
  void fill_health(msg::Health& h) override {
    h.queue_drops(frames_.drops());
    h.rejected(bad_.load());
    h.status(fmt::format("{} frames, {}", seq_.load(), source_->status()));
  }

 private:
  // Capture thread (not real-time): reads a blocking source into the mailbox.
  void capture_loop() {
    camera::Frame frame;
    const auto period = std::chrono::nanoseconds(loop()->config().period_ns);
    while (capture_run_.load()) {
      switch (source_->read(frame)) {
        case camera::ReadStatus::Frame:
          camera::to_msg(frame, captured_->back());
          captured_->publish();
          break;
        case camera::ReadStatus::Bad: bad_.fetch_add(1, std::memory_order_relaxed); break;
        case camera::ReadStatus::End: std::this_thread::sleep_for(period); break;  // until stopped
        case camera::ReadStatus::NoFrame:
        case camera::ReadStatus::Lost: break;  // the source paces and reopens itself
      }
    }
  }

  std::unique_ptr<camera::CameraSource> source_;
  camera::Frame frame_;
  camera::PoseIn poses_;
  std::unique_ptr<rt::Mailbox<msg::Frame>> captured_;
  rt::Writer<msg::Frame> frames_;
  std::atomic<std::uint64_t> seq_{0}, bad_{0};
  std::atomic<bool> capture_run_{true};
  std::thread capture_thread_;
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(50'000);
#if ENGRAM_SIM_DRIVERS
  const std::string def = "sim:" + rt::data_file("config/worlds/default.yaml");
#else
  const std::string def = "v4l2:/dev/video0";
#endif
  camera::add_source_keys(schema, camera::builtin_sources(), def);
  schema.add_int("camera.width", 160, 8, 640, "frame width");
  schema.add_int("camera.height", 120, 6, 480, "frame height");
  schema.add_bool("camera.loop", true, "file source: start again at the end");
  schema.add_double("camera.retry_s", 10.0, 0.0, 3600.0, "v4l2: how long to retry a missing device at start");
  Camera c;
  return rt::run_component(c, schema, argc, argv, "camera: publishes camera/frame");
}
