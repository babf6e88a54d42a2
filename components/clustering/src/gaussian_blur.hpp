#pragma once
// The separable Gaussian both built-in feature kinds smooth with (private
// to the clustering library).
#include <cstddef>
#include <vector>

namespace engram::clustering {

class GaussianBlur {
 public:
  /// Not real-time safe. Off when sigma <= 0; `floats` is the largest buffer it will blur.
  GaussianBlur(float sigma, std::size_t floats);
  bool on() const noexcept { return !kernel_.empty(); }
  /// Real-time safe. Blurs W x H x C floats in place.
  void apply(float* out, int W, int H, int C) noexcept;

 private:
  std::vector<float> kernel_, tmp_;
};

}  // namespace engram::clustering
