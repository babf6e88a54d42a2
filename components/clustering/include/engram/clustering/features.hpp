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
//
// kind=hog instead describes the view by where its edges lie and which way
// they run, as histograms of oriented gradients (Dalal and Triggs, CVPR
// 2005) over a coarse grid of width x height cells, each cell hog_cell
// pixels of a working image (so 4x3 cells of 16 px look at a 64x48
// image). Each pixel's gradient votes, weighted by its magnitude, into the
// two nearest of hog_bins orientation bins (0-180 degrees) of the four
// nearest cells, so a view that slides by part of a cell (the body never
// rests at exactly the same spot) moves its votes smoothly instead of
// flipping them. The histograms are square-rooted (Hellinger) and scaled to
// unit length; a change of brightness or contrast scales every gradient
// alike and so leaves them unchanged. With hog_color > 0 each cell also
// carries its mean chroma (U, V of YUV, scaled to unit length over the
// image, so also brightness-free), weighted by hog_color against the edges.
// Vectors are laid out cell by cell, [bins..., U, V] per cell, so that
// shift-tolerant matching slides whole cells.
#include <opencv2/core.hpp>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engram/clustering/feature_kinds.hpp"
#include "engram/runtime/result.hpp"

namespace engram::clustering {

enum class FeatureColor : std::uint8_t { Grey, Yuv };
enum class FeatureNorm : std::uint8_t { None, Patch };
/// The built-in kinds' ids; another kind (feature_kinds.hpp) takes a number of its own.
enum class FeatureKind : std::uint8_t { Pixels = 0, Hog = 1 };
enum class PixelFormat : std::uint8_t { Gray8, Rgb8, Yuyv };

struct FeatureConfig {
  FeatureKind kind = FeatureKind::Pixels;
  int width = 32;         // pixels: feature image width; hog: cells across
  int height = 24;
  FeatureColor color = FeatureColor::Grey;
  FeatureNorm normalize = FeatureNorm::Patch;
  int patch = 8;          // block size in feature pixels
  float blur = 0.0f;      // Gaussian std-dev in feature pixels before normalising (0 = none)
  float flat_std = 0.02f; // std-dev floor of a block, in [0, 1] units
  int hog_cell = 16;      // hog: pixels per cell side in the working image
  int hog_bins = 9;       // hog: orientation bins over 0-180 degrees
  float hog_blur = 0.6f;  // hog: Gaussian std-dev in working pixels before the gradients
  float hog_color = 0.5f; // hog: weight of the cells' chroma against their edges (0 = edges only)
  /// Floats per cell (hog) or per pixel (pixels): the channels of a column,
  /// as the kind's entry in `kinds` says (1 for a kind it does not have).
  int channels(std::span<const FeatureKindEntry> kinds = builtin_feature_kinds()) const;
  int dims(std::span<const FeatureKindEntry> kinds = builtin_feature_kinds()) const { return width * height * channels(kinds); }
};

/// Real-time safe. One row of `n` RGB pixels to grey in [0, 1], weighed as
/// cv::COLOR_RGB2GRAY does (ITU-R BT.601): (0.299 R + 0.587 G + 0.114 B) /
/// 255, in exactly that float arithmetic for every pixel (SIMD where the
/// build has it, with no fused multiply-add, so the same bits as one pixel
/// at a time).
void rgb_to_grey_row(const std::uint8_t* rgb, float* grey, int n) noexcept;

/// Validates an image and hands it to the encoder of its kind (features.kind,
/// from the registry of feature_kinds.hpp).
class FeatureExtractor {
 public:
  /// Not real-time safe. With a kind `kinds` does not have, extract() fails.
  explicit FeatureExtractor(const FeatureConfig& cfg, std::span<const FeatureKindEntry> kinds = builtin_feature_kinds());
  ~FeatureExtractor();
  const FeatureConfig& config() const { return cfg_; }
  int dims() const { return dims_; }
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
  FeatureConfig cfg_;
  int dims_ = 0;
  std::unique_ptr<FeatureEncoder> encoder_;
  cv::Mat rgb_;  // a YUYV frame converted
};

}  // namespace engram::clustering
