// features.kind=hog: histograms of oriented gradients over a coarse grid of
// cells, with each cell's chroma (see features.hpp).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "engram/clustering/feature_kinds.hpp"
#include "engram/clustering/features.hpp"
#include "gaussian_blur.hpp"

namespace engram::clustering {
namespace {

std::size_t working_pixels(const FeatureConfig& c) {
  return static_cast<std::size_t>(c.width * c.hog_cell) * static_cast<std::size_t>(c.height * c.hog_cell);
}

struct AreaMap {  // area-averaging weights along one axis
  int src_size = -1;
  std::vector<int> first, index;  // output k: taps first[k] .. first[k+1]
  std::vector<float> weight;
  void build(int n, int m);
};

class HogFeatures final : public FeatureEncoder {
 public:
  explicit HogFeatures(const FeatureConfig& cfg)
      : cfg_(cfg),
        g_{cfg.hog_cell, cfg.width, cfg.height, cfg.hog_bins, cfg.channels(), cfg.width * cfg.hog_cell, cfg.height * cfg.hog_cell,
           static_cast<std::size_t>(cfg.dims())},
        blur_(cfg.hog_blur, working_pixels(cfg)) {
    grey_.resize(working_pixels(cfg));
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
  }
  Status encode(const cv::Mat& image, float* out) override;
  std::string tag() const override {
    return fmt::format("hog {}x{} cells of {} px, {} bins, blur{}, colour {}", cfg_.width, cfg_.height, cfg_.hog_cell,
                       cfg_.hog_bins, cfg_.hog_blur, cfg_.hog_color);
  }

 private:
  // The steps of encode(), in order.
  void prepare_tables(const cv::Mat& image);   // the area and cell tables, when the input size changes
  void grey_and_colour(const cv::Mat& image);  // grey in [0, 1], each cell's colour sums
  void reduce_to_working(int IW, int IH);      // area averaging to the working size, then the blur
  void vote(float* out);                       // each pixel's gradient into its cells' bins
  void finish(float* out, int IC);             // Hellinger, unit length, the chroma
  struct Geometry {
    int C, NX, NY, B, CH, W, H;  // cell side, cells across and down, bins, floats per cell, working size
    std::size_t dims;            // floats out: NX x NY x CH
  };
  FeatureConfig cfg_;
  Geometry g_;
  GaussianBlur blur_;
  std::vector<float> grey_;
  AreaMap ax_, ay_;
  int area_channels_ = 0;
  std::vector<float> src_grey_, area_rows_;  // the camera image in grey; its rows reduced along x
  std::vector<int> cell_of_x_, cell_of_y_;   // the cell each camera column and row falls in
  std::vector<double> cell_rgb_;             // each cell's colour sums
  std::vector<int> cell_x0_, cell_y0_;       // each working pixel's first cell along x and y
  std::vector<float> cell_fx_, cell_fy_;     // its weight toward the next cell
};

// Area weights from n source pixels to m output pixels: output k averages
// [k n/m, (k+1) n/m), each source pixel weighted by its overlap.
void AreaMap::build(int n, int m) {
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
__attribute__((optimize("vect-cost-model=dynamic"))) void HogFeatures::prepare_tables(const cv::Mat& image) {
  const int NX = g_.NX, NY = g_.NY, W = g_.W, H = g_.H;
  const int IC = image.channels();
  // The area-averaging and cell tables, rebuilt only when the input size changes.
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
}

__attribute__((optimize("vect-cost-model=dynamic"))) void HogFeatures::grey_and_colour(const cv::Mat& image) {
  const int NX = g_.NX;
  const int IC = image.channels();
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
}

__attribute__((optimize("vect-cost-model=dynamic"))) void HogFeatures::reduce_to_working(int IW, int IH) {
  const int W = g_.W, H = g_.H;
  // Down to the working size by area averaging (done here rather than by
  // cv::resize, which allocates a buffer on every call at a scale that is
  // not a whole number, 160x120 to 64x48).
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
  if (blur_.on()) blur_.apply(grey_.data(), W, H, 1);
}

__attribute__((optimize("vect-cost-model=dynamic"))) void HogFeatures::vote(float* out) {
  const int NX = g_.NX, NY = g_.NY, B = g_.B, CH = g_.CH, W = g_.W, H = g_.H;
  const std::size_t dims = g_.dims;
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
}

__attribute__((optimize("vect-cost-model=dynamic"))) void HogFeatures::finish(float* out, int IC) {
  const int NX = g_.NX, NY = g_.NY, B = g_.B, CH = g_.CH;
  const std::size_t dims = g_.dims;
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
}

__attribute__((optimize("vect-cost-model=dynamic"))) Status HogFeatures::encode(const cv::Mat& image, float* out) {
  prepare_tables(image);
  grey_and_colour(image);
  reduce_to_working(image.cols, image.rows);
  vote(out);
  finish(out, image.channels());
  return {};
}


}  // namespace

int hog_channels(const FeatureConfig& cfg) { return cfg.hog_bins + (cfg.hog_color > 0 ? 2 : 0); }

void hog_default_size(FeatureConfig& cfg) {
  if (cfg.width == 0) cfg.width = 3;
  if (cfg.height == 0) cfg.height = 3;
}

std::unique_ptr<FeatureEncoder> make_hog_features(const FeatureConfig& cfg) { return std::make_unique<HogFeatures>(cfg); }

}  // namespace engram::clustering
