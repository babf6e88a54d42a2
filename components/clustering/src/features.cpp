#include "engram/clustering/features.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <fmt/core.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace engram::clustering {

FeatureExtractor::FeatureExtractor(const FeatureConfig& cfg) : cfg_(cfg) {
  const bool hog = cfg_.kind == FeatureKind::Hog;
  const float sigma = hog ? cfg_.hog_blur : cfg_.blur;
  if (sigma > 0) {
    const int r = std::max(1, static_cast<int>(std::ceil(2.5f * sigma)));
    kernel_.resize(static_cast<std::size_t>(2 * r + 1));
    float sum = 0;
    for (int i = -r; i <= r; ++i) sum += kernel_[static_cast<std::size_t>(i + r)] = std::exp(-0.5f * static_cast<float>(i * i) / (sigma * sigma));
    for (float& k : kernel_) k /= sum;
  }
  if (hog) {
    const auto px = static_cast<std::size_t>(cfg_.width * cfg_.hog_cell) * static_cast<std::size_t>(cfg_.height * cfg_.hog_cell);
    grey_.resize(px);
    tmp_.resize(px);
    auto place = [C = cfg_.hog_cell](int n, std::vector<int>& k0, std::vector<float>& f) {
      k0.resize(static_cast<std::size_t>(n));
      f.resize(static_cast<std::size_t>(n));
      for (int p = 0; p < n; ++p) {
        const float c = (static_cast<float>(p) + 0.5f) / static_cast<float>(C) - 0.5f;
        k0[static_cast<std::size_t>(p)] = static_cast<int>(std::floor(c));
        f[static_cast<std::size_t>(p)] = c - std::floor(c);
      }
    };
    cell_rgb_.assign(static_cast<std::size_t>(cfg_.width) * cfg_.height * 3, 0.0);
    place(cfg_.width * cfg_.hog_cell, cell_x0_, cell_fx_);
    place(cfg_.height * cfg_.hog_cell, cell_y0_, cell_fy_);
    return;
  }
  if (cfg_.blur > 0) tmp_.resize(static_cast<std::size_t>(cfg_.dims()));
  small_.create(cfg_.height, cfg_.width, CV_8UC3);
  f32_.create(cfg_.height, cfg_.width, cfg_.color == FeatureColor::Grey ? CV_32FC1 : CV_32FC3);
}

Status FeatureExtractor::extract(const cv::Mat& image, float* out) {
  if (image.empty()) return make_error("empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return make_error(fmt::format("unsupported image type (need 8-bit grey or RGB, got {} channels of depth {})",
                                  image.channels(), image.depth()));
  }
  if (cfg_.kind == FeatureKind::Hog) return extract_hog(image, out);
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
  if (cfg_.blur > 0) blur(out, cfg_.width, cfg_.height, cfg_.color == FeatureColor::Grey ? 1 : 3);
  if (cfg_.normalize == FeatureNorm::Patch) normalise(out);
  return {};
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

// Separable Gaussian, edges clamped, through a preallocated buffer: a view
// shifted by a pixel or two (the body never rests at exactly the same
// heading) then changes the vector a little instead of flipping fine
// texture in and out of phase.
// Its loops are element by element (no sums across elements), so letting
// g++ vectorise them whatever their trip count gives the same floats.
__attribute__((optimize("vect-cost-model=dynamic"))) void FeatureExtractor::blur(float* out, int W, int H, int C) noexcept {
  const int r = static_cast<int>(kernel_.size() / 2);
  const float* k = kernel_.data() + r;  // k[-r .. r]
  const int row = W * C;
  // Along rows, tap by tap over the whole row (the inner loop runs along
  // memory and vectorises); the columns past either end take the edge pixel.
  for (int y = 0; y < H; ++y) {
    const float* src = out + static_cast<std::ptrdiff_t>(y) * row;
    float* dst = tmp_.data() + static_cast<std::ptrdiff_t>(y) * row;
    std::fill(dst, dst + row, 0.0f);
    for (int i = -r; i <= r; ++i) {
      const float w = k[i];
      const int x0 = std::clamp(-i, 0, W), x1 = std::clamp(W - i, 0, W);  // x + i inside [0, W)
      const int shift = i * C;
      for (int j = x0 * C; j < x1 * C; ++j) dst[j] += w * src[j + shift];
      for (int x = 0; x < x0; ++x)
        for (int c = 0; c < C; ++c) dst[x * C + c] += w * src[c];
      for (int x = std::max(x1, x0); x < W; ++x)
        for (int c = 0; c < C; ++c) dst[x * C + c] += w * src[(W - 1) * C + c];
    }
  }
  // Down columns: whole rows at a time, so the inner loop runs along memory.
  for (int y = 0; y < H; ++y) {
    float* dst = out + static_cast<std::ptrdiff_t>(y) * row;
    std::fill(dst, dst + row, 0.0f);
    for (int i = -r; i <= r; ++i) {
      const float* src = tmp_.data() + static_cast<std::ptrdiff_t>(std::clamp(y + i, 0, H - 1)) * row;
      const float w = k[i];
      for (int j = 0; j < row; ++j) dst[j] += w * src[j];
    }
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

// Area weights from n source pixels to m output pixels: output k averages
// [k n/m, (k+1) n/m), each source pixel weighted by its overlap.
void FeatureExtractor::AreaMap::build(int n, int m) {
  src_size = n;
  first.assign(static_cast<std::size_t>(m) + 1, 0);
  index.clear();
  weight.clear();
  const double scale = static_cast<double>(n) / m;
  for (int k = 0; k < m; ++k) {
    const double a = k * scale, b = (k + 1) * scale;
    for (int i = static_cast<int>(std::floor(a)); i < n && i < b; ++i) {
      const double w = std::min<double>(b, i + 1) - std::max<double>(a, i);
      if (w <= 1e-9) continue;
      index.push_back(i);
      weight.push_back(static_cast<float>(w / scale));
    }
    first[static_cast<std::size_t>(k) + 1] = static_cast<int>(index.size());
  }
}

// As blur(): g++ vectorises only loops without sums across elements (float
// reductions keep their order), so the features stay the same floats.
__attribute__((optimize("vect-cost-model=dynamic"))) Status FeatureExtractor::extract_hog(const cv::Mat& image, float* out) {
  const int C = cfg_.hog_cell, NX = cfg_.width, NY = cfg_.height, B = cfg_.hog_bins, CH = cfg_.channels();
  const int W = NX * C, H = NY * C;
  const int IC = image.channels();
  // Down to the working size by area averaging, done here rather than by
  // cv::resize, which allocates a buffer on every call at a scale that is
  // not a whole number (160x120 to 64x48). The tables are rebuilt only
  // when the input size changes.
  if (ax_.src_size != image.cols || ay_.src_size != image.rows || area_channels_ != IC) {
    ax_.build(image.cols, W);
    ay_.build(image.rows, H);
    area_channels_ = IC;
    src_grey_.assign(static_cast<std::size_t>(image.cols) * image.rows, 0.0f);
    area_rows_.assign(static_cast<std::size_t>(image.rows) * W, 0.0f);
    cell_of_x_.resize(static_cast<std::size_t>(image.cols));
    cell_of_y_.resize(static_cast<std::size_t>(image.rows));
    for (int x = 0; x < image.cols; ++x) cell_of_x_[static_cast<std::size_t>(x)] = std::min(NX - 1, x * NX / image.cols);
    for (int y = 0; y < image.rows; ++y) cell_of_y_[static_cast<std::size_t>(y)] = std::min(NY - 1, y * NY / image.rows);
  }
  // One pass over the camera's pixels: grey as cv::COLOR_RGB2GRAY weighs it
  // (ITU-R BT.601), in [0, 1], and each cell's colour sums for its chroma.
  std::fill(cell_rgb_.begin(), cell_rgb_.end(), 0.0);
  const int IW = image.cols, IH = image.rows;
  for (int y = 0; y < IH; ++y) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(y);
    float* g = src_grey_.data() + static_cast<std::size_t>(y) * IW;
    if (IC == 3) {
      double* sums = cell_rgb_.data() + static_cast<std::size_t>(cell_of_y_[static_cast<std::size_t>(y)]) * NX * 3;
      rgb_to_grey_row(src, g, IW);
      int r = 0, gr = 0, b = 0, cx = 0;
      for (int x = 0; x < IW; ++x) {
        const int R = src[3 * x], G = src[3 * x + 1], Bl = src[3 * x + 2];
        const int k = cell_of_x_[static_cast<std::size_t>(x)];
        if (k != cx) {
          sums[cx * 3] += r;
          sums[cx * 3 + 1] += gr;
          sums[cx * 3 + 2] += b;
          r = gr = b = 0;
          cx = k;
        }
        r += R;
        gr += G;
        b += Bl;
      }
      sums[cx * 3] += r;
      sums[cx * 3 + 1] += gr;
      sums[cx * 3 + 2] += b;
    } else {
      for (int x = 0; x < IW; ++x) g[x] = static_cast<float>(src[x]) * (1.0f / 255.0f);
    }
  }
  // Down to the working size by area averaging (done here rather than by
  // cv::resize, which allocates a buffer on every call at a scale that is
  // not a whole number, 160x120 to 64x48). The tables are rebuilt only when
  // the input size changes.
  for (int y = 0; y < IH; ++y) {
    const float* src = src_grey_.data() + static_cast<std::size_t>(y) * IW;
    float* dst = area_rows_.data() + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W; ++x) {
      float sum = 0;
      for (int k = ax_.first[static_cast<std::size_t>(x)]; k < ax_.first[static_cast<std::size_t>(x) + 1]; ++k)
        sum += ax_.weight[static_cast<std::size_t>(k)] * src[ax_.index[static_cast<std::size_t>(k)]];
      dst[x] = sum;
    }
  }
  for (int y = 0; y < H; ++y) {
    float* dst = grey_.data() + static_cast<std::size_t>(y) * W;
    std::fill(dst, dst + W, 0.0f);
    for (int k = ay_.first[static_cast<std::size_t>(y)]; k < ay_.first[static_cast<std::size_t>(y) + 1]; ++k) {
      const float w = ay_.weight[static_cast<std::size_t>(k)];
      const float* src = area_rows_.data() + static_cast<std::size_t>(ay_.index[static_cast<std::size_t>(k)]) * W;
      for (int j = 0; j < W; ++j) dst[j] += w * src[j];
    }
  }
  if (!kernel_.empty()) blur(grey_.data(), W, H, 1);
  const auto dims = static_cast<std::size_t>(cfg_.dims());
  std::fill(out, out + dims, 0.0f);
  // Each pixel's two nearest cells along x and y and its weights between
  // them (cell centres at (k + 0.5) C): the same for every image, so kept.
  const float* g = grey_.data();
  const int* cx0 = cell_x0_.data();
  const float* cfx = cell_fx_.data();
  const float bins_per_degree = static_cast<float>(B) / 180.0f;
  for (int y = 0; y < H; ++y) {
    const int y0 = cell_y0_[static_cast<std::size_t>(y)];
    const float fy = cell_fy_[static_cast<std::size_t>(y)];
    const float* up = g + static_cast<std::ptrdiff_t>(std::max(0, y - 1)) * W;
    const float* down = g + static_cast<std::ptrdiff_t>(std::min(H - 1, y + 1)) * W;
    const float* mid = g + static_cast<std::ptrdiff_t>(y) * W;
    // The rows of cells this pixel row votes into, with their weights.
    float* rows[2] = {y0 >= 0 ? out + static_cast<std::ptrdiff_t>(y0) * NX * CH : nullptr,
                      y0 + 1 < NY ? out + static_cast<std::ptrdiff_t>(y0 + 1) * NX * CH : nullptr};
    const float wys[2] = {1.0f - fy, fy};
    for (int x = 0; x < W; ++x) {
      const float gx = mid[std::min(W - 1, x + 1)] - mid[std::max(0, x - 1)], gy = down[x] - up[x];
      const float m = std::sqrt(gx * gx + gy * gy);
      if (m <= 0.0f) continue;
      // cv::fastAtan2: degrees in [0, 360), to about 0.3 degrees.
      float a = cv::fastAtan2(gy, gx);
      if (a >= 180.0f) a -= 180.0f;
      const float b = a * bins_per_degree - 0.5f;
      // floor(b) for b in [-0.5, B): truncation, and -1 below zero (without
      // SSE4.1 std::floor is a library call, 15% of this function).
      int b0 = b < 0.0f ? -1 : static_cast<int>(b);
      const float fb = b - static_cast<float>(b0);
      if (b0 < 0) b0 += B;
      const int b1 = b0 + 1 == B ? 0 : b0 + 1;
      const int x0 = cx0[x];
      const float fx = cfx[x];
      const float v0 = m * (1.0f - fb), v1 = m * fb;
      for (int j = 0; j < 2; ++j) {
        if (!rows[j]) continue;
        const float wy = wys[j];
        if (x0 >= 0) {
          float* cell = rows[j] + x0 * CH;
          const float w = wy * (1.0f - fx);
          cell[b0] += w * v0;
          cell[b1] += w * v1;
        }
        if (x0 + 1 < NX) {
          float* cell = rows[j] + (x0 + 1) * CH;
          const float w = wy * fx;
          cell[b0] += w * v0;
          cell[b1] += w * v1;
        }
      }
    }
  }
  double edges = 0;
  for (int k = 0; k < NX * NY; ++k)
    for (int b = 0; b < B; ++b) {
      float& v = out[k * CH + b];
      v = std::sqrt(v);
      edges += static_cast<double>(v) * v;
    }
  const float e_scale = edges > 0 ? static_cast<float>(1.0 / std::sqrt(edges)) : 0.0f;
  for (int k = 0; k < NX * NY; ++k)
    for (int b = 0; b < B; ++b) out[k * CH + b] *= e_scale;
  if (cfg_.hog_color > 0) {
    if (IC == 3) {
      // Each cell's mean colour (of the camera pixels in its part of the
      // image), then its chroma as cv::COLOR_RGB2YUV has it:
      // U = 0.492 (B - Y), V = 0.877 (R - Y), over 128.
      double chroma = 0;
      for (int k = 0; k < NX * NY; ++k) {
        const double* sum = cell_rgb_.data() + static_cast<std::size_t>(k) * 3;
        const double r = sum[0], gr = sum[1], b = sum[2], luma = 0.299 * r + 0.587 * gr + 0.114 * b;
        const double n = std::max(1e-9, r + gr + b);  // only the direction counts: scaled below
        float* cell = out + static_cast<std::size_t>(k * CH);
        cell[B] = static_cast<float>(0.492 * (b - luma) / n);
        cell[B + 1] = static_cast<float>(0.877 * (r - luma) / n);
        chroma += static_cast<double>(cell[B]) * cell[B] + static_cast<double>(cell[B + 1]) * cell[B + 1];
      }
      // A grey scene has no chroma to scale: it stays zero rather than noise blown up.
      const float c_scale = chroma > 1e-6 ? static_cast<float>(cfg_.hog_color / std::sqrt(chroma)) : 0.0f;
      for (int k = 0; k < NX * NY; ++k) {
        out[k * CH + B] *= c_scale;
        out[k * CH + B + 1] *= c_scale;
      }
    }
    // Edges weigh 1 and chroma hog_color: back to unit length overall.
    double total = 0;
    for (std::size_t i = 0; i < dims; ++i) total += static_cast<double>(out[i]) * out[i];
    if (total > 0) {
      const auto s = static_cast<float>(1.0 / std::sqrt(total));
      for (std::size_t i = 0; i < dims; ++i) out[i] *= s;
    }
  }
  return {};
}

std::string FeatureExtractor::tag() const {
  if (cfg_.kind == FeatureKind::Hog)
    return fmt::format("hog {}x{} cells of {} px, {} bins, blur{}, colour {}", cfg_.width, cfg_.height, cfg_.hog_cell,
                       cfg_.hog_bins, cfg_.hog_blur, cfg_.hog_color);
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
