// file:VIDEO: a recorded video, played at its own frame rate (as a camera
// would deliver it), from the start again at the end when camera.loop.
#include <fmt/core.h>

#include <opencv2/videoio.hpp>

#include "capture_util.hpp"
#include "file_sources.hpp"

namespace engram::camera {
namespace {

class VideoFileSource final : public detail::CaptureSource {
 public:
  VideoFileSource(std::string path, const SourceSettings& s) : CaptureSource(s, "starting"), path_(std::move(path)) {}

  Status open() override {
    if (!cap_.open(path_) || !cap_.isOpened())
      return make_error(fmt::format("camera source file {} is not a readable video", path_));
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    // A file that gives no usable rate plays at the camera loop's period.
    step_ns_ = fps_ > 0.1 && fps_ < 1000 ? static_cast<std::int64_t>(1e9 / fps_) : std::max<std::int64_t>(s_.period_ns, 1'000'000);
    status_.set(fmt::format("playing {} at {:.1f} frames/s", path_, 1e9 / static_cast<double>(step_ns_)));
    return {};
  }
  ReadStatus read(Frame& out) noexcept override {
    try {
      detail::pace(due_ns_, step_ns_);
      if (!cap_.read(bgr_)) {
        if (!s_.loop || restarted_) {
          status_.set("end of video");
          restarted_ = false;
          return ReadStatus::End;
        }
        cap_.set(cv::CAP_PROP_POS_FRAMES, 0);
        restarted_ = true;  // an empty video must not loop for ever here
        return ReadStatus::NoFrame;
      }
      restarted_ = false;
      out.stamp_ns = rt::realtime_ns();
      detail::to_rgb(bgr_, s_, sized_, rgb_, out);
      return ReadStatus::Frame;
    } catch (const std::exception& e) {
      status_.set(fmt::format("video error: {}", e.what()));
      return ReadStatus::Bad;
    }
  }

 private:
  std::string path_;
  double fps_ = 0;
  std::int64_t step_ns_ = 0, due_ns_ = 0;
  bool restarted_ = false;
};

}  // namespace

Result<std::unique_ptr<CameraSource>> make_video_file_source(const std::string& path, const SourceSettings& s) {
  return std::unique_ptr<CameraSource>(std::make_unique<VideoFileSource>(path, s));
}

}  // namespace engram::camera
