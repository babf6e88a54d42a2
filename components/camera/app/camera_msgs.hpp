#pragma once
// engram-camera's glue between the topic types and the camera sources.
// Real-time safe: the frame's buffer is reserved ahead, so filling it does
// not allocate.
#include <cstring>

#include "engram/camera/camera_source.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/msgs.hpp"

namespace engram::camera {

/// The body's newest pose, from sim/pose.
class PoseIn final : public PoseFeed {
 public:
  rt::Reader<msg::SimPose> reader;
  bool latest(CameraPose& out) noexcept override {
    if (reader.read_latest() == rt::ReadStatus::NewData) {
      const msg::SimPose& p = reader.latest();
      out = CameraPose{p.x(), p.y(), p.heading(), p.off_x(), p.off_y(), p.off_heading_deg(), p.command_seq()};
      return true;
    }
    return false;
  }
};

/// A source's frame into a camera/frame sample (all but its seq).
inline void to_msg(const Frame& in, msg::Frame& f) noexcept {
  const cv::Mat& rgb = in.rgb;
  f.stamp_ns(in.stamp_ns);
  f.width(static_cast<std::uint32_t>(rgb.cols));
  f.height(static_cast<std::uint32_t>(rgb.rows));
  f.encoding(msg::RGB8);
  const std::size_t n = static_cast<std::size_t>(rgb.cols) * rgb.rows * 3;
  f.data().resize(n);  // within the reserved capacity
  if (rgb.isContinuous()) std::memcpy(f.data().data(), rgb.data, n);
  f.has_pose(in.has_pose);
  if (in.has_pose) {
    msg::SimPose& p = f.pose();
    p.x(in.pose.x);
    p.y(in.pose.y);
    p.heading(in.pose.heading);
    p.off_x(in.pose.off_x);
    p.off_y(in.pose.off_y);
    p.off_heading_deg(in.pose.off_heading_deg);
    p.command_seq(in.pose.actions);
  }
}

}  // namespace engram::camera
