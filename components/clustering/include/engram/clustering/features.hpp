#pragma once
// Image -> feature vector: resize to a configured size (area averaging),
// grey or YUV, float32 scaled to [0, 1]. Buffers are preallocated; after the
// first frame of a given input size, extract() reuses them.
#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::clustering {

enum class FeatureColor : std::uint8_t { Grey, Yuv };
enum class PixelFormat : std::uint8_t { Gray8, Rgb8, Yuyv };

struct FeatureConfig {
  int width = 32;
  int height = 24;
  FeatureColor color = FeatureColor::Grey;
  int dims() const { return width * height * (color == FeatureColor::Grey ? 1 : 3); }
};

class FeatureExtractor {
 public:
  /// Not real-time safe.
  explicit FeatureExtractor(const FeatureConfig& cfg);
  const FeatureConfig& config() const { return cfg_; }
  int dims() const { return cfg_.dims(); }

  /// From an OpenCV image: CV_8UC1 (grey) or CV_8UC3 in RGB order.
  /// Writes dims() floats to out. Real-time safe once warmed up for the
  /// input size (OpenCV reuses destination buffers of the right size).
  Status extract(const cv::Mat& image, float* out);
  /// From raw pixel bytes (a Frame). Checks the byte count against the size
  /// and format; a mismatch is an error, not a crash.
  Status extract(const std::uint8_t* data, std::size_t bytes, int width, int height, PixelFormat fmt, float* out);

 private:
  FeatureConfig cfg_;
  cv::Mat rgb_, small_, conv_, f32_;
};

}  // namespace engram::clustering
