#pragma once
// Distances between feature vectors, with Eigen so they vectorise.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace engram::clustering {

using Vec = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using Prototypes = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstVecMap = Eigen::Map<const Vec>;

/// Euclidean distance: sqrt of the sum of squared differences. Real-time safe.
inline float euclidean(const float* a, const float* b, int dims) noexcept {
  return std::sqrt((ConstVecMap(a, dims) - ConstVecMap(b, dims)).squaredNorm());
}

/// Shift-tolerant matching. A camera body never rests at exactly the same
/// heading or spot, so a place's view slides sideways by a pixel or two of
/// the feature image. With max_shift > 0 the distance from an input to a
/// node is the least over horizontal shifts s in [-max_shift, max_shift] of
/// the distance from the input shifted by s columns (edge columns repeated)
/// to the prototype, and learning pulls nodes toward the input aligned to
/// its winner, so prototypes stay sharp instead of smearing over shifts.
/// Inputs are row-major images of width x height x channels floats.
struct Alignment {
  int width = 0;
  int height = 0;
  int channels = 1;
  int max_shift = 0;  // 0: plain Euclidean distance
};

/// Real-time safe. Writes x shifted sideways by s columns (out(col) =
/// x(col + s), edge columns repeated) to out, both width x height x channels.
inline void shift_columns(const Alignment& a, const float* x, int s, float* out) noexcept {
  for (int y = 0; y < a.height; ++y)
    for (int col = 0; col < a.width; ++col) {
      const int src = std::clamp(col + s, 0, a.width - 1);
      const float* from = x + (static_cast<std::ptrdiff_t>(y) * a.width + src) * a.channels;
      float* to = out + (static_cast<std::ptrdiff_t>(y) * a.width + col) * a.channels;
      for (int c = 0; c < a.channels; ++c) to[c] = from[c];
    }
}

}  // namespace engram::clustering
