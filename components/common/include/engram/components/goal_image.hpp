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
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram::components {

inline constexpr int kGoalMaxWidth = 640, kGoalMaxHeight = 480;
/// Larger images are refused before they are decoded: a small file can
/// claim a huge size (a decompression bomb), and OpenCV's own limit (2^30
/// pixels, 3 GB decoded) is read once when the library loads, too late and
/// too large to set from here. 40 Mpixels is a 120 MB decode, above any
/// camera a person takes a goal photo with.
inline constexpr std::uint64_t kGoalMaxPixels = 40'000'000;

/// Whether the bytes start as a PNG, JPEG, BMP or WebP file does: the photo
/// formats a goal is read in. Anything else is refused before OpenCV sees
/// it, since imdecode picks a decoder by signature among every codec it was
/// built with: Debian's hands bytes with "DICM" at offset 128 to GDCM, which
/// aborts the process on a malformed file (found by fuzz_goal_image), and a
/// goal image comes from a person, over the web console or hri/goal. These
/// four formats' decoders are tried before GDCM's, so none of their files
/// reaches it. Real-time safe (reads only).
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

/// The width and height a PNG, JPEG, BMP or WebP file's header claims, read
/// where its decoder reads them (PNG's IHDR; JPEG's first SOF marker; BMP's
/// info header, negative for a top-down file; WebP's VP8X canvas or its
/// VP8 or VP8L frame header), or {0, 0} when the header is cut short or
/// names no size. Real-time safe (reads only).
struct ClaimedSize {
  std::uint64_t width = 0, height = 0;
};
inline ClaimedSize goal_image_claimed_size(const std::vector<std::uint8_t>& b) noexcept {
  const std::size_t n = b.size();
  auto le = [&](std::size_t at, int bytes) -> std::uint64_t {
    std::uint64_t v = 0;
    for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | b[at + static_cast<std::size_t>(k)];
    return v;
  };
  auto be = [&](std::size_t at, int bytes) -> std::uint64_t {
    std::uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v = (v << 8) | b[at + static_cast<std::size_t>(k)];
    return v;
  };
  if (n < 4) return {};
  if (b[0] == 0x89) return n >= 24 ? ClaimedSize{be(16, 4), be(20, 4)} : ClaimedSize{};
  if (b[0] == 'B') {
    if (n < 26) return {};
    if (le(14, 4) == 12) return {le(18, 2), le(20, 2)};
    const auto w = static_cast<std::int32_t>(le(18, 4)), h = static_cast<std::int32_t>(le(22, 4));
    auto mag = [](std::int32_t v) { return v < 0 ? static_cast<std::uint64_t>(-static_cast<std::int64_t>(v)) : static_cast<std::uint64_t>(v); };
    return {mag(w), mag(h)};
  }
  if (b[0] == 0xFF) {  // JPEG: markers from offset 2 to the first frame header (SOF0..SOF15 but DHT, JPG, DAC)
    std::size_t at = 2;
    while (at + 4 <= n) {
      if (b[at] != 0xFF) return {};
      const std::uint8_t m = b[at + 1];
      if (m == 0xFF) {  // fill byte
        ++at;
        continue;
      }
      if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) {  // no length
        at += 2;
        continue;
      }
      if (m == 0xDA || m == 0xD9) return {};  // scan or end before any frame header
      const std::size_t len = be(at + 2, 2);
      if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC)
        return at + 9 <= n ? ClaimedSize{be(at + 7, 2), be(at + 5, 2)} : ClaimedSize{};
      if (len < 2) return {};
      at += 2 + len;
    }
    return {};
  }
  // WebP: the first chunk after "RIFF size WEBP".
  if (n < 30) return {};
  if (b[12] == 'V' && b[13] == 'P' && b[14] == '8' && b[15] == 'X') return {le(24, 3) + 1, le(27, 3) + 1};
  if (b[12] == 'V' && b[13] == 'P' && b[14] == '8' && b[15] == 'L') {
    const std::uint64_t bits = le(21, 4);
    return {(bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1};
  }
  if (b[12] == 'V' && b[13] == 'P' && b[14] == '8' && b[15] == ' ') return {le(26, 2) & 0x3FFF, le(28, 2) & 0x3FFF};
  return {};
}

inline Result<cv::Mat> decode_goal_image(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  if (bytes.empty()) return make_error(fmt::format("{} is empty, not an image", name), 2);
  if (!goal_image_format_ok(bytes))
    return make_error(fmt::format("{} is not a readable image (a goal image is PNG, JPEG, BMP or WebP)", name), 2);
  const ClaimedSize claimed = goal_image_claimed_size(bytes);
  if (claimed.width == 0 || claimed.height == 0)
    return make_error(fmt::format("{} is not a readable image (its header names no size)", name), 2);
  if (claimed.width * claimed.height > kGoalMaxPixels)
    return make_error(fmt::format("{} claims {} x {} pixels, more than the {} a goal image may have", name, claimed.width,
                                  claimed.height, kGoalMaxPixels),
                      2);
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
