#pragma once
// The kinds of features a view can be described by, by name
// (features.kind). A new kind is one file (a FeatureEncoder and its
// factory) and one line in src/feature_kinds.cpp; its tag (recorded in
// memory files) must name it, so that a memory is never read with features
// of another kind.
#include <opencv2/core.hpp>
#include <memory>
#include <span>
#include <string>

#include "engram/runtime/result.hpp"

namespace engram::clustering {

struct FeatureConfig;
enum class FeatureKind : std::uint8_t;

/// Turns an image into dims() floats. Made by its factory (not real-time
/// safe); encode() is real-time safe once warmed up for the input size.
class FeatureEncoder {
 public:
  virtual ~FeatureEncoder() = default;
  /// `image` is CV_8UC1 (grey) or CV_8UC3 in RGB order, checked by the
  /// caller. Writes FeatureConfig::dims() floats to `out`.
  virtual Status encode(const cv::Mat& image, float* out) = 0;
  /// What the vectors mean (kind, size, settings), for memory files.
  virtual std::string tag() const = 0;
};

struct FeatureKindEntry {
  const char* name;  // features.kind's value
  FeatureKind id;
  const char* help;
  /// Floats per feature column (a cell, or a pixel) for `cfg`.
  int (*channels)(const FeatureConfig& cfg);
  /// Fills what features.width and features.height leave at 0.
  void (*default_size)(FeatureConfig& cfg);
  std::unique_ptr<FeatureEncoder> (*make)(const FeatureConfig& cfg);
};

/// The built-in kinds: pixels, hog.
std::span<const FeatureKindEntry> builtin_feature_kinds();
/// The entry named `name` or with id `id`, or null.
const FeatureKindEntry* find_feature_kind(std::span<const FeatureKindEntry> registry, const std::string& name);
const FeatureKindEntry* find_feature_kind(std::span<const FeatureKindEntry> registry, FeatureKind id) noexcept;

/// The built-in kinds' parts (src/pixel_features.cpp, src/hog_features.cpp).
int pixel_channels(const FeatureConfig& cfg);
void pixel_default_size(FeatureConfig& cfg);
std::unique_ptr<FeatureEncoder> make_pixel_features(const FeatureConfig& cfg);
int hog_channels(const FeatureConfig& cfg);
void hog_default_size(FeatureConfig& cfg);
std::unique_ptr<FeatureEncoder> make_hog_features(const FeatureConfig& cfg);

}  // namespace engram::clustering
