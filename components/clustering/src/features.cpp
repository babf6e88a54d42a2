#include "engram/clustering/features.hpp"

#include <fmt/core.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace engram::clustering {

FeatureExtractor::FeatureExtractor(const FeatureConfig& cfg) : cfg_(cfg) {
  if (cfg_.blur > 0) {
    const int r = std::max(1, static_cast<int>(std::ceil(2.5f * cfg_.blur)));
    kernel_.resize(static_cast<std::size_t>(2 * r + 1));
    float sum = 0;
    for (int i = -r; i <= r; ++i) sum += kernel_[static_cast<std::size_t>(i + r)] = std::exp(-0.5f * static_cast<float>(i * i) / (cfg_.blur * cfg_.blur));
    for (float& k : kernel_) k /= sum;
    tmp_.resize(static_cast<std::size_t>(cfg_.dims()));
  }
  small_.create(cfg_.height, cfg_.width, CV_8UC3);
  f32_.create(cfg_.height, cfg_.width, cfg_.color == FeatureColor::Grey ? CV_32FC1 : CV_32FC3);
}

Status FeatureExtractor::extract(const cv::Mat& image, float* out) {
  if (image.empty()) return make_error("empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return make_error(fmt::format("unsupported image type (need 8-bit grey or RGB, got {} channels of depth {})",
                                  image.channels(), image.depth()));
  }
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
  if (cfg_.blur > 0) blur(out);
  if (cfg_.normalize == FeatureNorm::Patch) normalise(out);
  return {};
}

// Separable Gaussian, edges clamped, through a preallocated buffer: a view
// shifted by a pixel or two (the body never rests at exactly the same
// heading) then changes the vector a little instead of flipping fine
// texture in and out of phase.
void FeatureExtractor::blur(float* out) noexcept {
  const int W = cfg_.width, H = cfg_.height, C = cfg_.color == FeatureColor::Grey ? 1 : 3;
  const int r = static_cast<int>(kernel_.size() / 2);
  auto at = [C](const float* b, int W_, int x, int y, int c) { return b[(y * W_ + x) * C + c]; };
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < C; ++c) {
        float s = 0;
        for (int i = -r; i <= r; ++i) s += kernel_[static_cast<std::size_t>(i + r)] * at(out, W, std::clamp(x + i, 0, W - 1), y, c);
        tmp_[static_cast<std::size_t>((y * W + x) * C + c)] = s;
      }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < C; ++c) {
        float s = 0;
        for (int i = -r; i <= r; ++i) s += kernel_[static_cast<std::size_t>(i + r)] * at(tmp_.data(), W, x, std::clamp(y + i, 0, H - 1), c);
        out[(y * W + x) * C + c] = s;
      }
}

void FeatureExtractor::normalise(float* out) const noexcept {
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

std::string FeatureExtractor::tag() const {
  return fmt::format("{}x{} {} blur{} {}", cfg_.width, cfg_.height, cfg_.color == FeatureColor::Grey ? "grey" : "yuv", cfg_.blur,
                     cfg_.normalize == FeatureNorm::Patch ? fmt::format("patch{}/{}", cfg_.patch, cfg_.flat_std) : "raw");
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
