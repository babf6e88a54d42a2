#include "engram/sim/renderer.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdint>

namespace engram::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;

inline std::uint8_t clamp8(float v) noexcept { return static_cast<std::uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v); }

// p[k] += z[k], saturated to 0..255. Written so that g++ vectorises it at
// -O2 (no aliasing, a fixed 16-bit lane): 35% of a rendered frame's time
// went to the scalar form of this loop.
__attribute__((optimize("vect-cost-model=dynamic"))) void add_saturated(std::uint8_t* __restrict p, const std::int16_t* __restrict z, int n) noexcept {
  for (int k = 0; k < n; ++k) {
    const std::int16_t v = static_cast<std::int16_t>(p[k] + z[k]);
    p[k] = static_cast<std::uint8_t>(std::min<std::int16_t>(255, std::max<std::int16_t>(0, v)));
  }
}

// xorshift64*: a fast, seeded stream for pixel noise.
struct Noise {
  std::uint64_t s;
  float uniform() noexcept {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return static_cast<float>((s * 2685821657736338717ull) >> 40) / static_cast<float>(1ull << 24);
  }
  // Sum of four uniforms: close to normal, unit variance after scaling.
  float normal() noexcept { return (uniform() + uniform() + uniform() + uniform() - 2.0f) * 1.7320508f; }
};
}  // namespace

// Two thirds of a frame went to shading texels one channel at a time.
void shade_texel(const std::uint8_t* tc, float shade, std::uint8_t* out) noexcept {
#if CV_SIMD128
  const cv::v_float32x4 f = cv::v_cvt_f32(cv::v_int32x4(tc[0], tc[1], tc[2], 0)) * cv::v_setall_f32(shade);
  const cv::v_int32x4 r = cv::v_trunc(cv::v_min(cv::v_max(f, cv::v_setzero_f32()), cv::v_setall_f32(255.0f)));
  out[0] = static_cast<std::uint8_t>(cv::v_extract_n<0>(r));
  out[1] = static_cast<std::uint8_t>(cv::v_extract_n<1>(r));
  out[2] = static_cast<std::uint8_t>(cv::v_extract_n<2>(r));
#else
  out[0] = clamp8(tc[0] * shade);
  out[1] = clamp8(tc[1] * shade);
  out[2] = clamp8(tc[2] * shade);
#endif
}

Renderer::Renderer(const World& world, int headings, const RenderConfig& cfg)
    : world_(&world), headings_(headings), cfg_(cfg), tex_by_id_(256, nullptr) {
  Noise table{0x5DEECE66Dull};
  if (cfg_.noise > 0) {
    noise_field_.resize(static_cast<std::size_t>(cfg_.width) * static_cast<std::size_t>(cfg_.height) * 3 * 4 + 1);
    for (auto& z : noise_field_) z = static_cast<std::int16_t>(std::lround(cfg_.noise * table.normal()));
  }
  out_.create(cfg_.height, cfg_.width, CV_8UC3);
  for (const auto& [id, m] : world.textures) tex_by_id_[static_cast<unsigned char>(id)] = &m;
  // Floor and ceiling: rows farther from the horizon show nearer ground, lit more.
  const double focal = (cfg_.width / 2.0) / std::tan(cfg_.fov_deg * kPi / 360.0);
  floor_shade_.resize(static_cast<std::size_t>(cfg_.height));
  floor_row_.resize(static_cast<std::size_t>(cfg_.height));
  ceiling_row_.resize(static_cast<std::size_t>(cfg_.height));
  for (int y = 0; y < cfg_.height; ++y) {
    const double off = std::abs(y + 0.5 - cfg_.height / 2.0);
    const double dist = off > 0 ? 0.5 * focal / off : 1e9;
    floor_shade_[static_cast<std::size_t>(y)] = static_cast<float>(
        world.lighting.ambient + (1.0 - world.lighting.ambient) / (1.0 + world.lighting.falloff * dist * dist));
  }
}

const cv::Mat& Renderer::render(const Pose& pose, std::uint64_t frame) noexcept {
  render_into(pose, frame, out_);
  return out_;
}

void Renderer::render_into(const Pose& pose, std::uint64_t frame, cv::Mat& out) noexcept {
  const int W = cfg_.width, H = cfg_.height;
  const World& w = *world_;
  const double theta = 2.0 * kPi * pose.heading / headings_ + pose.off_heading_deg * kPi / 180.0;
  const double dir_x = std::cos(theta), dir_y = -std::sin(theta);
  const double t = std::tan(cfg_.fov_deg * kPi / 360.0);
  const double plane_x = -dir_y * t, plane_y = dir_x * t;  // to the right of the view
  // The continuous position: the cell centre plus the body's rest offset.
  const double pos_x = pose.x + 0.5 + pose.off_x, pos_y = pose.y + 0.5 + pose.off_y;
  const double focal = (W / 2.0) / t;
  const float drift =
      static_cast<float>(1.0 + cfg_.drift * std::sin(2.0 * kPi * static_cast<double>(frame) / cfg_.drift_period));
  const auto& L = w.lighting;

  // Floor and ceiling: the same colour along a row, so once per row.
  for (int y = 0; y < H; ++y) {
    const float sh = drift * floor_shade_[static_cast<std::size_t>(y)];
    ceiling_row_[static_cast<std::size_t>(y)] = cv::Vec3b(clamp8(L.ceiling[0] * sh), clamp8(L.ceiling[1] * sh), clamp8(L.ceiling[2] * sh));
    floor_row_[static_cast<std::size_t>(y)] = cv::Vec3b(clamp8(L.floor[0] * sh), clamp8(L.floor[1] * sh), clamp8(L.floor[2] * sh));
  }
  for (int c = 0; c < W; ++c) {
    const double cam = 2.0 * (c + 0.5) / W - 1.0;
    const double rx = dir_x + plane_x * cam, ry = dir_y + plane_y * cam;
    int mx = pose.x, my = pose.y;
    const double ddx = rx == 0 ? 1e30 : std::abs(1.0 / rx);
    const double ddy = ry == 0 ? 1e30 : std::abs(1.0 / ry);
    int sx, sy;
    double side_x, side_y;
    if (rx < 0) {
      sx = -1;
      side_x = (pos_x - mx) * ddx;
    } else {
      sx = 1;
      side_x = (mx + 1.0 - pos_x) * ddx;
    }
    if (ry < 0) {
      sy = -1;
      side_y = (pos_y - my) * ddy;
    } else {
      sy = 1;
      side_y = (my + 1.0 - pos_y) * ddy;
    }
    int side = 0;
    char id = '#';
    for (int steps = 0; steps < 1024; ++steps) {
      if (side_x < side_y) {
        side_x += ddx;
        mx += sx;
        side = 0;
      } else {
        side_y += ddy;
        my += sy;
        side = 1;
      }
      id = w.at(mx, my);
      if (id != '.') break;
    }
    const double perp = std::max(1e-3, side == 0 ? side_x - ddx : side_y - ddy);
    double wall_x = side == 0 ? pos_y + perp * ry : pos_x + perp * rx;
    wall_x -= std::floor(wall_x);
    const cv::Mat* tex = tex_by_id_[static_cast<unsigned char>(id)];
    if (!w.cell_textures.empty() && w.in_bounds(mx, my)) {
      // The face the ray hit: a ray going east hits the west face, and so on.
      const int face = side == 0 ? (sx > 0 ? 0 : 1) : (sy > 0 ? 2 : 3);
      const cv::Mat& v = w.cell_textures[static_cast<std::size_t>((my * w.width + mx) * 4 + face)];
      if (!v.empty()) tex = &v;
    }
    if (!tex) tex = tex_by_id_[static_cast<unsigned char>('#')];
    const int T = tex ? tex->cols : 1;
    int tx = static_cast<int>(wall_x * T);
    if ((side == 0 && rx > 0) || (side == 1 && ry < 0)) tx = T - tx - 1;
    tx = std::clamp(tx, 0, T - 1);
    const double line = focal / perp;
    const double top = H / 2.0 - line / 2.0;
    const int y0 = std::max(0, static_cast<int>(std::ceil(top - 0.5)));
    const int y1 = std::min(H, static_cast<int>(std::ceil(top + line - 0.5)));
    const float shade = drift * (side == 1 ? 0.8f : 1.0f) *
                        static_cast<float>(L.ambient + (1.0 - L.ambient) / (1.0 + L.falloff * perp * perp));
    // Down the column by pointer (the image's rows are `row` bytes apart).
    std::uint8_t* px = out.data + static_cast<std::size_t>(c) * 3;
    const std::size_t row = out.step;
    for (int y = 0; y < y0; ++y, px += row) std::memcpy(px, &ceiling_row_[static_cast<std::size_t>(y)], 3);
    const double tex_step = T / line;
    if (tex) {
      const std::uint8_t* column = tex->data + static_cast<std::size_t>(tx) * 3;
      const std::size_t tex_row = tex->step;
      // A near wall spans more rows than its texture has: each texel's
      // shaded colour is worked out once and repeated down its rows.
      int last_ty = -1;
      std::uint8_t shaded[3] = {0, 0, 0};
      for (int y = y0; y < y1; ++y, px += row) {
        const int ty = std::clamp(static_cast<int>((y + 0.5 - top) * tex_step), 0, T - 1);
        if (ty != last_ty) {
          const std::uint8_t* tc = column + static_cast<std::size_t>(ty) * tex_row;
          shade_texel(tc, shade, shaded);
          last_ty = ty;
        }
        std::memcpy(px, shaded, 3);
      }
    } else {
      for (int y = y0; y < y1; ++y, px += row) px[0] = px[1] = px[2] = 128;
    }
    for (int y = y1; y < H; ++y, px += row) std::memcpy(px, &floor_row_[static_cast<std::size_t>(y)], 3);
  }
  if (cfg_.noise > 0 && !noise_field_.empty()) {
    // Pixel noise: a window of a precomputed field of normal samples (four
    // frames' worth) at an offset drawn for this frame, added with
    // saturation. Each frame's noise is independent of the view and, at a
    // fresh offset, of the last frame's, at a fraction of drawing each sample.
    Noise n{(cfg_.seed + 1) * 0x9E3779B97F4A7C15ull ^ (frame + 1) * 0xD1B54A32D192ED03ull};
    const std::size_t per_frame = static_cast<std::size_t>(W) * static_cast<std::size_t>(H) * 3;
    n.uniform();
    const std::size_t offset = static_cast<std::size_t>(n.s % (noise_field_.size() - per_frame));
    const std::int16_t* z = noise_field_.data() + offset;
    for (int y = 0; y < H; ++y) add_saturated(out.ptr<std::uint8_t>(y), z + static_cast<std::size_t>(y) * static_cast<std::size_t>(W) * 3, W * 3);
  }
}

}  // namespace engram::sim
