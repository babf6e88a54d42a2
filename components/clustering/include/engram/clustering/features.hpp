#pragma once
// Image -> feature vector: resize to a configured size (area averaging),
// grey or YUV, float32 scaled to [0, 1], then (by default) patch-normalised
// as SeqSLAM does (Milford and Wyeth, ICRA 2012): every patch x patch block of
// each channel is shifted to zero mean and divided by its standard deviation,
// so a change of brightness or contrast, global or local, leaves the vector
// unchanged. A block flatter than `flat_std` is divided by flat_std instead,
// so a blank wall's pixel noise is not blown up into texture. Buffers are
// preallocated; after the first frame of a given input size, extract() reuses
// them.
#include <opencv2/core.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::clustering {

enum class FeatureColor : std::uint8_t { Grey, Yuv };
enum class FeatureNorm : std::uint8_t { None, Patch };
enum class PixelFormat : std::uint8_t { Gray8, Rgb8, Yuyv };

struct FeatureConfig {
  int width = 32;
  int height = 24;
  FeatureColor color = FeatureColor::Grey;
  FeatureNorm normalize = FeatureNorm::Patch;
  int patch = 8;          // block size in feature pixels
  float blur = 0.0f;      // Gaussian std-dev in feature pixels before normalising (0 = none)
  float flat_std = 0.02f; // std-dev floor of a block, in [0, 1] units
  int dims() const { return width * height * (color == FeatureColor::Grey ? 1 : 3); }
};

class FeatureExtractor {
 public:
  /// Not real-time safe.
  explicit FeatureExtractor(const FeatureConfig& cfg);
  const FeatureConfig& config() const { return cfg_; }
  int dims() const { return cfg_.dims(); }
  /// What the vectors mean (size, colour, normalisation), recorded in memory
  /// files so that a memory is never read with features it was not learned with.
  std::string tag() const;

  /// From an OpenCV image: CV_8UC1 (grey) or CV_8UC3 in RGB order.
  /// Writes dims() floats to out. Real-time safe once warmed up for the
  /// input size (OpenCV reuses destination buffers of the right size).
  Status extract(const cv::Mat& image, float* out);
  /// From raw pixel bytes (a Frame). Checks the byte count against the size
  /// and format; a mismatch is an error, not a crash.
  Status extract(const std::uint8_t* data, std::size_t bytes, int width, int height, PixelFormat fmt, float* out);

 private:
  void normalise(float* out) const noexcept;
  void blur(float* out) noexcept;
  std::vector<float> kernel_, tmp_;
  FeatureConfig cfg_;
  cv::Mat rgb_, small_, conv_, f32_;
};

}  // namespace engram::clustering
