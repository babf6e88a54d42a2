// features.kind=pixels: the view resized to width x height (area
// averaging), grey or YUV, in [0, 1], optionally blurred, then
// patch-normalised as SeqSLAM does (see features.hpp).
#include <fmt/core.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "engram/clustering/feature_kinds.hpp"
#include "engram/clustering/features.hpp"
#include "gaussian_blur.hpp"

namespace engram::clustering {
namespace {

class PixelFeatures final : public FeatureEncoder {
 public:
  explicit PixelFeatures(const FeatureConfig& cfg)
      : cfg_(cfg), blur_(cfg.blur, static_cast<std::size_t>(cfg.dims())) {
    small_.create(cfg_.height, cfg_.width, CV_8UC3);
    f32_.create(cfg_.height, cfg_.width, cfg_.color == FeatureColor::Grey ? CV_32FC1 : CV_32FC3);
  }
  Status encode(const cv::Mat& image, float* out) override {
    cv::resize(image, small_, cv::Size(cfg_.width, cfg_.height), 0, 0, cv::INTER_AREA);
    const cv::Mat* src = &small_;
    if (cfg_.color == FeatureColor::Grey) {
      if (small_.channels() == 3) {
        cv::cvtColor(small_, conv_, cv::COLOR_RGB2GRAY);
        src = &conv_;
      }
    } else {
      if (small_.channels() == 1) {
        cv::cvtColor(small_, rgb_, cv::COLOR_GRAY2RGB);
        cv::cvtColor(rgb_, conv_, cv::COLOR_RGB2YUV);
      } else {
        cv::cvtColor(small_, conv_, cv::COLOR_RGB2YUV);
      }
      src = &conv_;
  }
  // Write straight into the caller's buffer: a Mat header over `out`.
  cv::Mat dst(cfg_.height, cfg_.width, cfg_.color == FeatureColor::Grey ? CV_32FC1 : CV_32FC3, out);
  src->convertTo(dst, dst.type(), 1.0 / 255.0);
  if (blur_.on()) blur_.apply(out, cfg_.width, cfg_.height, cfg_.color == FeatureColor::Grey ? 1 : 3);
  if (cfg_.normalize == FeatureNorm::Patch) normalise(out);
  return {};
  }
  std::string tag() const override {
    return fmt::format("{}x{} {} blur{} {}", cfg_.width, cfg_.height, cfg_.color == FeatureColor::Grey ? "grey" : "yuv", cfg_.blur,
                       cfg_.normalize == FeatureNorm::Patch ? fmt::format("patch{}/{}", cfg_.patch, cfg_.flat_std) : "raw");
  }

 private:
  void normalise(float* out) const noexcept;
  FeatureConfig cfg_;
  GaussianBlur blur_;
  cv::Mat small_, conv_, f32_, rgb_;
};

void PixelFeatures::normalise(float* out) const noexcept {
  const int W = cfg_.width, H = cfg_.height, C = cfg_.color == FeatureColor::Grey ? 1 : 3;
  const int P = std::max(1, cfg_.patch);
  for (int c = 0; c < C; ++c) {
    for (int by = 0; by < H; by += P) {
      for (int bx = 0; bx < W; bx += P) {
        // A last block narrower than P takes what is left of the row or column.
        const int y1 = std::min(H, by + P), x1 = std::min(W, bx + P);
        double sum = 0, sum2 = 0;
        for (int y = by; y < y1; ++y)
          for (int x = bx; x < x1; ++x) {
            const double v = out[(y * W + x) * C + c];
            sum += v;
            sum2 += v * v;
          }
        const double n = static_cast<double>((y1 - by) * (x1 - bx));
        const double mean = sum / n;
        const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
        const auto inv = static_cast<float>(1.0 / std::max(sd, static_cast<double>(cfg_.flat_std)));
        const auto m = static_cast<float>(mean);
        for (int y = by; y < y1; ++y)
          for (int x = bx; x < x1; ++x) {
            float& v = out[(y * W + x) * C + c];
            v = (v - m) * inv;
          }
      }
    }
  }
}

}  // namespace

int pixel_channels(const FeatureConfig& cfg) { return cfg.color == FeatureColor::Grey ? 1 : 3; }

void pixel_default_size(FeatureConfig& cfg) {
  if (cfg.width == 0) cfg.width = 32;
  if (cfg.height == 0) cfg.height = 24;
}

std::unique_ptr<FeatureEncoder> make_pixel_features(const FeatureConfig& cfg) { return std::make_unique<PixelFeatures>(cfg); }

}  // namespace engram::clustering
