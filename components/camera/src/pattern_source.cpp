// pattern: a synthetic test image that scrolls one column per frame.
#include "engram/camera/camera_source.hpp"
#include "engram/runtime/clock.hpp"

namespace engram::camera {
namespace {

class PatternSource final : public CameraSource {
 public:
  explicit PatternSource(const SourceSettings& s) : img_(s.height, s.width, CV_8UC3) {}
  Status open() override { return {}; }
  bool blocking() const noexcept override { return false; }
  ReadStatus read(Frame& out) noexcept override {
    const int w = img_.cols, h = img_.rows;
    const int shift = static_cast<int>(frames_++ % static_cast<std::uint64_t>(w));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img_.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>((x + shift) % w * 255 / w),
                                             static_cast<std::uint8_t>(y * 255 / h), 128);
    out.rgb = img_;  // a header: no copy, no allocation
    out.stamp_ns = rt::realtime_ns();
    out.has_pose = false;
    return ReadStatus::Frame;
  }
  std::string status() const override { return "test pattern"; }

 private:
  cv::Mat img_;
  std::uint64_t frames_ = 0;
};

}  // namespace

Result<std::unique_ptr<CameraSource>> make_pattern_source(const SourceContext& ctx) {
  return std::unique_ptr<CameraSource>(std::make_unique<PatternSource>(ctx.settings));
}

}  // namespace engram::camera
