#pragma once
// Distances between feature vectors, with Eigen so they vectorise.
#include <Eigen/Core>
#include <cmath>

namespace engram::clustering {

using Vec = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using Prototypes = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstVecMap = Eigen::Map<const Vec>;

/// Euclidean distance: sqrt of the sum of squared differences. Real-time safe.
inline float euclidean(const float* a, const float* b, int dims) noexcept {
  return std::sqrt((ConstVecMap(a, dims) - ConstVecMap(b, dims)).squaredNorm());
}

}  // namespace engram::clustering
