#include "engram/ros2/bridge.hpp"

#include <cstring>

namespace engram::ros2 {

Twist TwistMapper::velocity(planner::Action a) const noexcept {
  Twist t;
  switch (a) {
    case planner::Action::Forward: t.linear_x = table_.forward_mps; break;
    case planner::Action::Back: t.linear_x = -table_.back_mps; break;
    case planner::Action::SpinLeft: t.angular_z = table_.spin_radps; break;  // REP 103: +z turns left
    case planner::Action::SpinRight: t.angular_z = -table_.spin_radps; break;
    case planner::Action::Stop: break;
  }
  return t;
}

void TwistMapper::command(planner::Action a, std::int64_t now_ns) noexcept {
  last_command_ns_ = now_ns;
  current_ = velocity(a);
  double s = 0;
  switch (a) {
    case planner::Action::Forward: s = table_.forward_s; break;
    case planner::Action::Back: s = table_.back_s; break;
    case planner::Action::SpinLeft:
    case planner::Action::SpinRight: s = table_.spin_s; break;
    case planner::Action::Stop: s = 0; break;
  }
  until_ns_ = s > 0 ? now_ns + static_cast<std::int64_t>(s * 1e9) : 0;
}

Twist TwistMapper::at(std::int64_t now_ns) const noexcept {
  if (until_ns_ == 0 || now_ns >= until_ns_) return {};
  if (now_ns - last_command_ns_ > watchdog_ns_) return {};
  return current_;
}

const char* to_string(ImageRefusal r) noexcept {
  switch (r) {
    case ImageRefusal::None: return "none";
    case ImageRefusal::Size: return "zero size";
    case ImageRefusal::Step: return "step x height does not match the data";
    case ImageRefusal::Encoding: return "unsupported encoding";
    case ImageRefusal::TooLarge: return "larger than a frame may be";
  }
  return "?";
}

ImageRefusal convert_image(std::uint32_t width, std::uint32_t height, const std::string& encoding, std::uint32_t step,
                           const std::uint8_t* data, std::size_t bytes, msg::Frame& out) noexcept {
  if (width == 0 || height == 0) return ImageRefusal::Size;
  std::uint32_t bpp = 0;
  msg::Encoding enc = msg::RGB8;
  enum class Op { Copy, SwapRB, UyvyToYuyv } op = Op::Copy;
  if (encoding == "rgb8") {
    bpp = 3;
  } else if (encoding == "bgr8") {
    bpp = 3;
    op = Op::SwapRB;
  } else if (encoding == "mono8") {
    bpp = 1;
    enc = msg::GRAY8;
  } else if (encoding == "yuv422_yuy2" || encoding == "yuyv") {
    bpp = 2;
    enc = msg::YUYV;
  } else if (encoding == "yuv422" || encoding == "uyvy") {  // ROS's yuv422 is UYVY
    bpp = 2;
    enc = msg::YUYV;
    op = Op::UyvyToYuyv;
  } else {
    return ImageRefusal::Encoding;
  }
  if (enc == msg::YUYV && width % 2 != 0) return ImageRefusal::Size;
  const std::uint64_t row = static_cast<std::uint64_t>(width) * bpp;
  if (step < row || static_cast<std::uint64_t>(step) * height != bytes || !data) return ImageRefusal::Step;
  if (row * height > msg::MAX_FRAME_BYTES || width > 4096 || height > 4096) return ImageRefusal::TooLarge;
  out.width(width);
  out.height(height);
  out.encoding(enc);
  auto& d = out.data();
  d.resize(static_cast<std::size_t>(row * height));  // within the reserved capacity
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::uint8_t* src = data + static_cast<std::size_t>(y) * step;
    std::uint8_t* dst = d.data() + static_cast<std::size_t>(y) * row;
    switch (op) {
      case Op::Copy: std::memcpy(dst, src, static_cast<std::size_t>(row)); break;
      case Op::SwapRB:
        for (std::uint32_t x = 0; x < width; ++x) {
          dst[3 * x] = src[3 * x + 2];
          dst[3 * x + 1] = src[3 * x + 1];
          dst[3 * x + 2] = src[3 * x];
        }
        break;
      case Op::UyvyToYuyv:
        for (std::uint32_t x = 0; x < width * 2; x += 2) {
          dst[x] = src[x + 1];
          dst[x + 1] = src[x];
        }
        break;
    }
  }
  return ImageRefusal::None;
}

}  // namespace engram::ros2
