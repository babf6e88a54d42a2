// The registry of feature kinds. A new kind is one file with its encoder
// and factory, and one line here.
#include "engram/clustering/feature_kinds.hpp"

#include "engram/clustering/features.hpp"

namespace engram::clustering {

std::span<const FeatureKindEntry> builtin_feature_kinds() {
  static const FeatureKindEntry kKinds[] = {
      {"pixels", FeatureKind::Pixels, "a patch-normalised thumbnail", &pixel_channels, &pixel_default_size, &make_pixel_features},
      {"hog", FeatureKind::Hog, "histograms of oriented gradients on a coarse grid (tolerates small shifts)", &hog_channels,
       &hog_default_size, &make_hog_features},
  };
  return kKinds;
}

const FeatureKindEntry* find_feature_kind(std::span<const FeatureKindEntry> registry, const std::string& name) {
  for (const auto& e : registry)
    if (name == e.name) return &e;
  return nullptr;
}

const FeatureKindEntry* find_feature_kind(std::span<const FeatureKindEntry> registry, FeatureKind id) noexcept {
  for (const auto& e : registry)
    if (id == e.id) return &e;
  return nullptr;
}

}  // namespace engram::clustering
