#pragma once
// A person's photo of a place, from a file, as the goal image sent on
// hri/goal: RGB, shrunk (keeping its aspect) to fit the topic's 640 x 480.
// Not real-time safe (decodes, allocates). engram-console uses it;
// tests/fuzz/fuzz_goal_image.cpp feeds it arbitrary bytes.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::components {

inline constexpr int kGoalMaxWidth = 640, kGoalMaxHeight = 480;
/// Larger images are refused before they are decoded (a small file can
/// claim a huge size: a decompression bomb).
inline constexpr const char* kGoalMaxPixels = "40000000";

/// Whether the bytes start as a PNG, JPEG, BMP or WebP file does: the photo
/// formats a goal is read in. Anything else is refused before OpenCV sees
/// it, since imdecode picks a decoder by signature among every codec it was
/// built with: Debian's hands bytes with "DICM" at offset 128 to GDCM, which
/// aborts the process on a malformed file (found by fuzz_goal_image), and a
/// goal image comes from a person, over the web console or hri/goal. These
/// four formats' decoders are tried before GDCM's, so none of their files
/// reaches it.
inline bool goal_image_format_ok(const std::vector<std::uint8_t>& b) noexcept {
  auto starts = [&](std::size_t at, std::initializer_list<std::uint8_t> sig) {
    if (b.size() < at + sig.size()) return false;
    std::size_t k = at;
    for (const std::uint8_t c : sig)
      if (b[k++] != c) return false;
    return true;
  };
  return starts(0, {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A}) || starts(0, {0xFF, 0xD8, 0xFF}) || starts(0, {'B', 'M'}) ||
         (starts(0, {'R', 'I', 'F', 'F'}) && starts(8, {'W', 'E', 'B', 'P'}));
}

inline Result<cv::Mat> decode_goal_image(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  // OpenCV reads this limit once, at its first decode.
  ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", kGoalMaxPixels, 0);
  if (bytes.empty()) return make_error(fmt::format("{} is empty, not an image", name), 2);
  if (!goal_image_format_ok(bytes))
    return make_error(fmt::format("{} is not a readable image (a goal image is PNG, JPEG, BMP or WebP)", name), 2);
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()));
    cv::Mat bgr = cv::imdecode(raw, cv::IMREAD_COLOR);
    if (bgr.empty() || bgr.type() != CV_8UC3) return make_error(fmt::format("{} is not a readable image", name), 2);
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    if (rgb.cols > kGoalMaxWidth || rgb.rows > kGoalMaxHeight) {
      const double f = std::min(static_cast<double>(kGoalMaxWidth) / rgb.cols, static_cast<double>(kGoalMaxHeight) / rgb.rows);
      // A very thin image would shrink to nothing along its short side: keep one pixel.
      const cv::Size to(std::clamp(static_cast<int>(rgb.cols * f), 1, kGoalMaxWidth),
                        std::clamp(static_cast<int>(rgb.rows * f), 1, kGoalMaxHeight));
      cv::resize(rgb, rgb, to, 0, 0, cv::INTER_AREA);
    }
    return rgb;
  } catch (const cv::Exception& e) {
    return make_error(fmt::format("{} cannot be decoded: {}", name, e.what()), 2);
  }
}

inline Result<cv::Mat> load_goal_image(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(fmt::format("{} cannot be read", path), 2);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return make_error(fmt::format("{} cannot be read", path), 2);
  return decode_goal_image(bytes, path);
}

}  // namespace engram::components
