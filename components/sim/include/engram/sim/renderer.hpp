#pragma once
// First-person raycast renderer of the textured walls from a pose:
// one DDA ray per image column, perspective-correct wall heights, textures
// sampled per pixel, distance and side shading, floor and ceiling
// gradients, optional pixel noise and slow lighting drift (both seeded).
// render() reuses its output buffer: real-time safe after the first call.
#include <opencv2/core.hpp>
#include <cstdint>
#include <vector>

#include "engram/sim/kinematics.hpp"
#include "engram/sim/world.hpp"

namespace engram::sim {

struct RenderConfig {
  int width = 160;
  int height = 120;
  double fov_deg = 70.0;
  double noise = 0.0;           // std-dev of pixel noise, in grey levels
  double drift = 0.0;           // lighting drift amplitude (fraction of brightness)
  double drift_period = 2000;   // frames per drift cycle
  std::uint64_t seed = 1;
};

/// Real-time safe. An RGB texel times a shade: out[c] = the float
/// tc[c] * shade, clamped to [0, 255] and truncated, for the three channels
/// (SIMD where the build has it: the same IEEE operations, so the same bytes
/// as one channel at a time).
void shade_texel(const std::uint8_t* tc, float shade, std::uint8_t* out) noexcept;

class Renderer {
 public:
  /// Not real-time safe.
  Renderer(const World& world, int headings, const RenderConfig& cfg);
  const RenderConfig& config() const { return cfg_; }
  /// The view from `pose` as CV_8UC3 RGB, height x width. `frame` drives the
  /// lighting drift and the noise stream. The returned Mat is reused.
  const cv::Mat& render(const Pose& pose, std::uint64_t frame = 0) noexcept;
  /// Same, into a caller's buffer (must be height x width CV_8UC3).
  void render_into(const Pose& pose, std::uint64_t frame, cv::Mat& out) noexcept;

 private:
  const World* world_;
  int headings_;
  RenderConfig cfg_;
  cv::Mat out_;
  std::vector<float> floor_shade_;  // per row below the horizon
  std::vector<const cv::Mat*> tex_by_id_;  // 256 entries
  std::vector<cv::Vec3b> floor_row_, ceiling_row_;  // this frame's floor and ceiling colour per row
  std::vector<std::int16_t> noise_field_;   // noise x sigma, rounded: 4 frames' worth, read from a per-frame offset
};

}  // namespace engram::sim
