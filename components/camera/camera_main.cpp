// engram-camera: publishes camera/frame on a fixed period.
// Sources: v4l2:/dev/videoN (OpenCV VideoCapture), file:PATH (a video or a
// folder of images), sim:WORLD (renders the view from the latest sim/pose),
// pattern (synthetic). Device and file reads run on a capture thread (they
// block in the driver); the loop publishes the newest captured frame, so it
// never blocks. sim and pattern render in the loop (bounded work).
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "engram/runtime/paths.hpp"
#include "engram/components/messages.hpp"
#include "engram/runtime/component.hpp"
#include "engram/sim/eval_config.hpp"
#include "engram/sim/renderer.hpp"
#include "engram/version.hpp"
#include "engram/runtime/topics.hpp"

namespace fs = std::filesystem;
using namespace engram;
using engram::rt::CycleResult;

namespace {

enum class SourceKind { V4l2, File, Sim, Pattern };

class Camera final : public rt::Component {
 public:
  Camera() : Component("camera") {}

  Status on_configure(const Config& cfg) override {
    // OpenCV's parallel loops (resize, colour conversion) would hand work
    // from the SCHED_FIFO cycle to its own thread pool at normal priority;
    // in the calling thread they are bounded by the cycle's own time.
    cv::setNumThreads(0);
    const std::string src = cfg.get_string("camera.source");
    width_ = static_cast<int>(cfg.get_int("camera.width"));
    height_ = static_cast<int>(cfg.get_int("camera.height"));
    loop_files_ = cfg.get_bool("camera.loop");
    retry_s_ = cfg.get_double("camera.retry_s");
    const auto colon = src.find(':');
    const std::string kind = src.substr(0, colon), arg = colon == std::string::npos ? "" : src.substr(colon + 1);
    if (kind == "v4l2") {
      kind_ = SourceKind::V4l2;
      device_ = arg.empty() ? "/dev/video0" : arg;
      if (auto st = open_device(); !st) return st;
    } else if (kind == "file") {
      kind_ = SourceKind::File;
      if (auto st = open_files(arg); !st) return st;
    } else if (kind == "sim") {
      kind_ = SourceKind::Sim;
      auto w = sim::load_world(arg);
      if (!w) return w.error();
      world_ = std::make_unique<sim::World>(std::move(w).value());
      sim::RenderConfig rc = sim::render_config_from(cfg);
      rc.width = width_;
      rc.height = height_;
      renderer_ = std::make_unique<sim::Renderer>(*world_, static_cast<int>(cfg.get_int("kinematics.headings")), rc);
      pose_.x(world_->start.x);
      pose_.y(world_->start.y);
      pose_.heading(world_->start.heading);
      if (auto st = poses_.open(participant(), rt::topics::kSimPose, rt::Delivery::Latest); !st) return st;
    } else if (kind == "pattern") {
      kind_ = SourceKind::Pattern;
    } else {
      return make_error(fmt::format("camera.source '{}': expected v4l2:/dev/videoN, file:PATH, sim:WORLD or pattern", src), 2);
    }
    if (kind_ == SourceKind::Sim) set_status("rendering " + fs::path(arg).filename().string());
    if (kind_ == SourceKind::Pattern) set_status("test pattern");
    const auto bytes = static_cast<std::size_t>(width_ * height_ * 3);
    captured_ = std::make_unique<rt::Mailbox<msg::Frame>>([bytes](msg::Frame& f) { f.data().reserve(bytes); });
    return frames_.open(participant(), rt::topics::kFrame, 2,
                        [bytes](msg::Frame& f) { f.data().reserve(bytes); });
  }

  Status on_activate() override {
    if (kind_ == SourceKind::V4l2 || kind_ == SourceKind::File) {
      capture_thread_ = std::thread([this] { capture_loop(); });
    }
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo&) override {
    if (fatal_.load()) return CycleResult::Stop;  // the capture thread said why
    msg::Frame* out = frames_.begin_publish();
    if (!out) return CycleResult::Continue;  // outbox full: counted as a drop
    switch (kind_) {
      case SourceKind::Sim: {
        if (poses_.read_latest() == rt::ReadStatus::NewData) pose_ = poses_.latest();
        const sim::Pose p{pose_.x(), pose_.y(), pose_.heading(), pose_.off_x(), pose_.off_y(), pose_.off_heading_deg()};
        if (!world_->free(p.x, p.y) || !(std::abs(p.off_x) < 0.5f) || !(std::abs(p.off_y) < 0.5f) ||
            !(std::abs(p.off_heading_deg) < 90.0f)) {
          bad_poses_.fetch_add(1, std::memory_order_relaxed);
          break;
        }
        const std::int64_t t = rt::realtime_ns();
        const cv::Mat& img = renderer_->render(p, seq_);
        fill(*out, img, t);
        out->has_pose(true);
        out->pose(pose_);
        frames_.commit_publish();
        return CycleResult::Continue;
      }
      case SourceKind::Pattern: {
        if (pattern_.empty()) pattern_.create(height_, width_, CV_8UC3);
        const std::int64_t t = rt::realtime_ns();
        const int shift = static_cast<int>(seq_ % static_cast<std::uint64_t>(width_));
        for (int y = 0; y < height_; ++y)
          for (int x = 0; x < width_; ++x)
            pattern_.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>((x + shift) * 255 / width_),
                                                     static_cast<std::uint8_t>(y * 255 / height_), 128);
        fill(*out, pattern_, t);
        out->has_pose(false);
        frames_.commit_publish();
        return CycleResult::Continue;
      }
      case SourceKind::V4l2:
      case SourceKind::File:
        if (captured_->read() == rt::ReadStatus::NewData) {
          *out = captured_->value();  // capacity reserved: no allocation
          out->seq(seq_++);
          frames_.commit_publish();
          return CycleResult::Continue;
        }
        break;
    }
    return CycleResult::Continue;  // nothing committed this cycle; the slot stays free
  }

  void on_deactivate() override {
    capture_run_.store(false);
    if (capture_thread_.joinable()) capture_thread_.join();
  }
  void on_cleanup() override {
    frames_.close();
    poses_.close();
  }
  void fill_health(msg::Health& h) override {
    h.queue_drops(frames_.drops());
    h.rejected(bad_poses_.load());
    h.status(fmt::format("{} frames, {}", seq_.load(), status_text()));
  }

 private:
  std::string status_text() const {
    std::lock_guard<std::mutex> lock(status_mutex_);
    return status_;
  }
  void set_status(std::string s) {
    std::lock_guard<std::mutex> lock(status_mutex_);
    status_ = std::move(s);
  }
  void fill(msg::Frame& f, const cv::Mat& rgb, std::int64_t stamp) noexcept {
    f.seq(seq_++);
    f.stamp_ns(stamp);
    f.width(static_cast<std::uint32_t>(rgb.cols));
    f.height(static_cast<std::uint32_t>(rgb.rows));
    f.encoding(msg::RGB8);
    const std::size_t n = static_cast<std::size_t>(rgb.cols) * rgb.rows * 3;
    f.data().resize(n);  // within the reserved capacity
    if (rgb.isContinuous()) std::memcpy(f.data().data(), rgb.data, n);
  }

  Status open_device() {
    // A camera may be plugged in late: retry with back-off up to retry_s.
    double waited = 0, delay = 0.25;
    for (;;) {
      if (fs::exists(device_)) {
        cap_.open(device_, cv::CAP_V4L2);
        if (cap_.isOpened()) break;
      }
      if (waited >= retry_s_) {
        return make_error(fmt::format("camera device {} {} (waited {:.0f} s; check the cable, "
                                      "`v4l2-ctl --list-devices`, and that you are in the video group)",
                                      device_, fs::exists(device_) ? "cannot be opened" : "does not exist", waited));
      }
      fmt::print(stderr, "engram-camera: {} not available, retrying in {:.2f} s\n", device_, delay);
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      waited += delay;
      delay = std::min(delay * 2, 4.0);
    }
    cap_.set(cv::CAP_PROP_FRAME_WIDTH, width_);
    cap_.set(cv::CAP_PROP_FRAME_HEIGHT, height_);
    return {};
  }

  Status open_files(const std::string& path) {
    if (path.empty()) return make_error("camera.source file: needs a path (file:PATH)", 2);
    if (!fs::exists(path)) return make_error(fmt::format("camera source file {} does not exist", path));
    if (fs::is_directory(path)) {
      for (const auto& e : fs::directory_iterator(path)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".ppm") images_.push_back(e.path().string());
      }
      std::sort(images_.begin(), images_.end());
      if (images_.empty()) return make_error(fmt::format("camera source folder {} holds no images (png, jpg, bmp, ppm)", path));
      return {};
    }
    cap_.open(path);
    if (!cap_.isOpened()) return make_error(fmt::format("camera source file {} is not a readable video", path));
    return {};
  }

  // Capture thread (not real-time): reads the device or files into a mailbox.
  void capture_loop() {
    cv::Mat bgr, rgb, sized;
    std::size_t next_image = 0;
    double delay = 0.25;
    const auto period = std::chrono::nanoseconds(loop()->config().period_ns);
    while (capture_run_.load()) {
      bool ok = false;
      if (!images_.empty()) {
        if (next_image >= images_.size()) {
          if (!loop_files_) {
            set_status("end of images");
            std::this_thread::sleep_for(period);
            continue;
          }
          next_image = 0;
        }
        bgr = cv::imread(images_[next_image++], cv::IMREAD_COLOR);
        ok = !bgr.empty();
        if (!ok) fmt::print(stderr, "engram-camera: {} is not a readable image; skipped\n", images_[next_image - 1]);
        std::this_thread::sleep_for(period);
      } else {
        ok = cap_.read(bgr);
        if (!ok && kind_ == SourceKind::File) {
          if (loop_files_) {
            cap_.set(cv::CAP_PROP_POS_FRAMES, 0);
            continue;
          }
          set_status("end of video");
          std::this_thread::sleep_for(period);
          continue;
        }
        if (!ok) {  // a camera unplugged: reopen with back-off
          set_status("camera lost, reopening");
          fmt::print(stderr, "engram-camera: no frame from {}, reopening in {:.2f} s\n", device_, delay);
          cap_.release();
          std::this_thread::sleep_for(std::chrono::duration<double>(delay));
          delay = std::min(delay * 2, 4.0);
          if (fs::exists(device_)) cap_.open(device_, cv::CAP_V4L2);
          continue;
        }
        delay = 0.25;
        set_status("capturing");
      }
      if (!ok) continue;
      const std::int64_t stamp = rt::realtime_ns();
      cv::resize(bgr, sized, cv::Size(width_, height_), 0, 0, cv::INTER_AREA);
      cv::cvtColor(sized, rgb, cv::COLOR_BGR2RGB);
      msg::Frame& f = captured_->back();
      f.stamp_ns(stamp);
      f.width(static_cast<std::uint32_t>(width_));
      f.height(static_cast<std::uint32_t>(height_));
      f.encoding(msg::RGB8);
      f.data().assign(rgb.data, rgb.data + static_cast<std::size_t>(width_ * height_ * 3));
      f.has_pose(false);
      captured_->publish();
    }
  }

  SourceKind kind_ = SourceKind::Pattern;
  int width_ = 160, height_ = 120;
  bool loop_files_ = true;
  double retry_s_ = 10;
  std::string device_;
  cv::VideoCapture cap_;
  std::vector<std::string> images_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::Renderer> renderer_;
  msg::SimPose pose_;
  cv::Mat pattern_;
  std::unique_ptr<rt::Mailbox<msg::Frame>> captured_;
  rt::Writer<msg::Frame> frames_;
  rt::Reader<msg::SimPose> poses_;
  std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> bad_poses_{0};
  std::atomic<bool> capture_run_{true};
  std::atomic<bool> fatal_{false};
  std::thread capture_thread_;
  mutable std::mutex status_mutex_;
  std::string status_ = "starting";
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(50'000);
  schema.add_string("camera.source", "sim:" + rt::data_file("config/worlds/default.yaml"),
                    "v4l2:/dev/videoN | file:PATH (video or image folder) | sim:WORLD | pattern");
  schema.add_int("camera.width", 160, 8, 640, "frame width");
  schema.add_int("camera.height", 120, 6, 480, "frame height");
  schema.add_bool("camera.loop", true, "file source: start again at the end");
  schema.add_double("camera.retry_s", 10.0, 0.0, 3600.0, "v4l2: how long to retry a missing device at start");
  sim::add_sim_schema(schema);
  Camera c;
  return rt::run_component(c, schema, argc, argv, "camera: publishes camera/frame");
}
