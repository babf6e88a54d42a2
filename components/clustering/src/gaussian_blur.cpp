#include "gaussian_blur.hpp"

#include <algorithm>
#include <cmath>

namespace engram::clustering {

GaussianBlur::GaussianBlur(float sigma, std::size_t floats) {
  if (sigma <= 0) return;
  const int r = std::max(1, static_cast<int>(std::ceil(2.5f * sigma)));
  kernel_.resize(static_cast<std::size_t>(2 * r + 1));
  float sum = 0;
  for (int i = -r; i <= r; ++i) sum += kernel_[static_cast<std::size_t>(i + r)] = std::exp(-0.5f * static_cast<float>(i * i) / (sigma * sigma));
  for (float& k : kernel_) k /= sum;
  tmp_.resize(floats);
}

// Separable Gaussian, edges clamped, through a preallocated buffer: a view
// shifted by a pixel or two (the body never rests at exactly the same
// heading) then changes the vector a little instead of flipping fine
// texture in and out of phase.
// Its loops are element by element (no sums across elements), so letting
// g++ vectorise them whatever their trip count gives the same floats.
__attribute__((optimize("vect-cost-model=dynamic"))) void GaussianBlur::apply(float* out, int W, int H, int C) noexcept {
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


}  // namespace engram::clustering
