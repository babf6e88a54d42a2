// v4l2:/dev/videoN: a webcam through OpenCV's V4L2 back end. A camera may be
// plugged in late (retried with back-off up to camera.retry_s at start) or
// unplugged while running (reopened with back-off, the status says so).
#include <fmt/core.h>

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "capture_util.hpp"

namespace fs = std::filesystem;

namespace engram::camera {
namespace {

class V4l2Source final : public detail::CaptureSource {
 public:
  V4l2Source(std::string device, const SourceSettings& s) : CaptureSource(s, "starting"), device_(std::move(device)) {}

  Status open() override {
    double waited = 0, delay = 0.25;
    for (;;) {
      std::error_code ec;
      const bool exists = fs::exists(device_, ec);
      if (exists) {
        cap_.open(device_, cv::CAP_V4L2);
        if (cap_.isOpened()) break;
      }
      if (waited >= s_.retry_s) {
        return make_error(fmt::format("camera device {} {} (waited {:.0f} s; check the cable, "
                                      "`v4l2-ctl --list-devices`, and that you are in the video group)",
                                      device_, exists ? "cannot be opened" : "does not exist", waited));
      }
      fmt::print(stderr, "engram-camera: {} not available, retrying in {:.2f} s\n", device_, delay);
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      waited += delay;
      delay = std::min(delay * 2, 4.0);
    }
    cap_.set(cv::CAP_PROP_FRAME_WIDTH, s_.width);
    cap_.set(cv::CAP_PROP_FRAME_HEIGHT, s_.height);
    return {};
  }
  ReadStatus read(Frame& out) noexcept override {
    try {
      if (cap_.read(bgr_)) {
        delay_ = 0.25;
        status_.set("capturing");
        out.stamp_ns = rt::realtime_ns();
        detail::to_rgb(bgr_, s_, sized_, rgb_, out);
        return ReadStatus::Frame;
      }
      // Unplugged, or the driver failed: reopen with back-off.
      status_.set("camera lost, reopening");
      fmt::print(stderr, "engram-camera: no frame from {}, reopening in {:.2f} s\n", device_, delay_);
      cap_.release();
      std::this_thread::sleep_for(std::chrono::duration<double>(delay_));
      delay_ = std::min(delay_ * 2, 4.0);
      std::error_code ec;
      if (fs::exists(device_, ec)) cap_.open(device_, cv::CAP_V4L2);
    } catch (const std::exception& e) {
      status_.set(fmt::format("camera error: {}", e.what()));
    }
    return ReadStatus::Lost;
  }

 private:
  std::string device_;
  double delay_ = 0.25;
};

}  // namespace

Result<std::unique_ptr<CameraSource>> make_v4l2_source(const SourceContext& ctx) {
  return std::unique_ptr<CameraSource>(std::make_unique<V4l2Source>(ctx.arg.empty() ? "/dev/video0" : ctx.arg, ctx.settings));
}

}  // namespace engram::camera
