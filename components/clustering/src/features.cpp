#include "engram/clustering/features.hpp"

#include <fmt/core.h>

#include <opencv2/imgproc.hpp>

namespace engram::clustering {

FeatureExtractor::FeatureExtractor(const FeatureConfig& cfg) : cfg_(cfg) {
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
  return {};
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
