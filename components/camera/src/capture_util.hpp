#pragma once
// Shared by the sources that read through OpenCV (not real-time).
#include <chrono>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <thread>

#include "engram/camera/camera_source.hpp"
#include "engram/runtime/clock.hpp"

namespace engram::camera::detail {

/// BGR of any size → RGB at the configured size, into `out` (its buffers reused).
inline void to_rgb(const cv::Mat& bgr, const SourceSettings& s, cv::Mat& sized, cv::Mat& rgb, Frame& out) {
  cv::resize(bgr, sized, cv::Size(s.width, s.height), 0, 0, cv::INTER_AREA);
  cv::cvtColor(sized, rgb, cv::COLOR_BGR2RGB);
  out.rgb = rgb;
  out.has_pose = false;
}

/// Sleeps until the monotonic time `due_ns` (0: not yet set), then moves
/// it on by `step_ns`, from now if it fell behind by more than a step (no
/// burst to catch up).
inline void pace(std::int64_t& due_ns, std::int64_t step_ns) {
  const std::int64_t now = rt::monotonic_ns();
  if (due_ns > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due_ns - now));
  const std::int64_t t = rt::monotonic_ns();
  due_ns = due_ns == 0 || t - due_ns > step_ns ? t + step_ns : due_ns + step_ns;
}

/// A status line written by the capture thread and read by the health thread.
class StatusText {
 public:
  explicit StatusText(std::string s) : text_(std::move(s)) {}
  void set(std::string s) {
    std::lock_guard<std::mutex> lock(m_);
    text_ = std::move(s);
  }
  std::string get() const {
    std::lock_guard<std::mutex> lock(m_);
    return text_;
  }

 private:
  mutable std::mutex m_;
  std::string text_;
};

/// What the sources read through cv::VideoCapture share: the capture, its
/// buffers, the status line, and reading on the capture thread (blocking).
class CaptureSource : public CameraSource {
 public:
  explicit CaptureSource(const SourceSettings& s, std::string status) : s_(s), status_(std::move(status)) {}
  bool blocking() const noexcept override { return true; }
  std::string status() const override { return status_.get(); }
  void close() noexcept override { cap_.release(); }

 protected:
  SourceSettings s_;
  cv::VideoCapture cap_;
  cv::Mat bgr_, sized_, rgb_;
  StatusText status_;
};

}  // namespace engram::camera::detail
