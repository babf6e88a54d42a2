#include "engram/clustering/features.hpp"
#include "engram/clustering/feature_kinds.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <fmt/core.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace engram::clustering {

FeatureExtractor::FeatureExtractor(const FeatureConfig& cfg, std::span<const FeatureKindEntry> kinds)
    : cfg_(cfg), dims_(cfg.dims(kinds)) {
  if (const FeatureKindEntry* k = find_feature_kind(kinds, cfg.kind)) encoder_ = k->make(cfg_);
}

FeatureExtractor::~FeatureExtractor() = default;

Status FeatureExtractor::extract(const cv::Mat& image, float* out) {
  if (image.empty()) return make_error("empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return make_error(fmt::format("unsupported image type (need 8-bit grey or RGB, got {} channels of depth {})",
                                  image.channels(), image.depth()));
  }
  if (!encoder_) return make_error(fmt::format("features.kind: no feature kind with id {}", static_cast<int>(cfg_.kind)));
  return encoder_->encode(image, out);
}

// A quarter of the HOG features' time went to this loop, pixel by pixel.
// Sixteen pixels at a time with OpenCV's universal intrinsics: the same
// multiplies and adds in the same order (no fused multiply-add), so the same
// floats as the tail.
void rgb_to_grey_row(const std::uint8_t* src, float* g, int n) noexcept {
  constexpr float kR = 0.299f, kG = 0.587f, kB = 0.114f, kScale = 1.0f / 255.0f;
  int x = 0;
#if CV_SIMD128
  const cv::v_float32x4 r4 = cv::v_setall_f32(kR), g4 = cv::v_setall_f32(kG), b4 = cv::v_setall_f32(kB),
                        s4 = cv::v_setall_f32(kScale);
  for (; x + 16 <= n; x += 16) {
    cv::v_uint8x16 R, G, B;
    cv::v_load_deinterleave(src + 3 * x, R, G, B);
    cv::v_uint16x8 R16[2], G16[2], B16[2];
    cv::v_expand(R, R16[0], R16[1]);
    cv::v_expand(G, G16[0], G16[1]);
    cv::v_expand(B, B16[0], B16[1]);
    for (int h = 0; h < 2; ++h) {
      cv::v_uint32x4 R32[2], G32[2], B32[2];
      cv::v_expand(R16[h], R32[0], R32[1]);
      cv::v_expand(G16[h], G32[0], G32[1]);
      cv::v_expand(B16[h], B32[0], B32[1]);
      for (int q = 0; q < 2; ++q) {
        const cv::v_float32x4 fr = cv::v_cvt_f32(cv::v_reinterpret_as_s32(R32[q]));
        const cv::v_float32x4 fg = cv::v_cvt_f32(cv::v_reinterpret_as_s32(G32[q]));
        const cv::v_float32x4 fb = cv::v_cvt_f32(cv::v_reinterpret_as_s32(B32[q]));
        cv::v_store(g + x + 8 * h + 4 * q, ((r4 * fr + g4 * fg) + b4 * fb) * s4);
      }
    }
  }
#endif
  for (; x < n; ++x)
    g[x] = (kR * static_cast<float>(src[3 * x]) + kG * static_cast<float>(src[3 * x + 1]) +
            kB * static_cast<float>(src[3 * x + 2])) *
           kScale;
}

std::string FeatureExtractor::tag() const { return encoder_ ? encoder_->tag() : "no features"; }

int FeatureConfig::channels(std::span<const FeatureKindEntry> kinds) const {
  const FeatureKindEntry* k = find_feature_kind(kinds, kind);
  return k ? k->channels(*this) : 1;
}

Status FeatureExtractor::extract(const std::uint8_t* data, std::size_t bytes, int width, int height,
                                 PixelFormat fmt, float* out) {
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096) {
    return make_error(fmt::format("impossible image size {}x{}", width, height));
  }
  const std::size_t px = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const std::size_t need = fmt == PixelFormat::Gray8 ? px : fmt == PixelFormat::Rgb8 ? px * 3 : px * 2;
  if (bytes != need) {
    return make_error(fmt::format("image of {}x{} needs {} bytes, got {}", width, height, need, bytes));
  }
  auto* p = const_cast<std::uint8_t*>(data);
  switch (fmt) {
    case PixelFormat::Gray8:
      return extract(cv::Mat(height, width, CV_8UC1, p), out);
    case PixelFormat::Rgb8:
      return extract(cv::Mat(height, width, CV_8UC3, p), out);
    case PixelFormat::Yuyv:
      if (width % 2 != 0) return make_error("YUYV images need an even width");
      cv::cvtColor(cv::Mat(height, width, CV_8UC2, p), rgb_, cv::COLOR_YUV2RGB_YUYV);
      return extract(rgb_, out);
  }
  return make_error("unknown pixel format");
}

}  // namespace engram::clustering
