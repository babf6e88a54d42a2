// Goal photos: a file's bytes through the console's decoder (PNG, JPEG, BMP
// or WebP; anything else is refused), then, as engram-clustering does with the hri/goal sample,
// the size check and the feature extractor.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engram/clustering/features.hpp"
#include "engram/components/goal_image.hpp"
#include "engram/components/messages.hpp"

using namespace engram;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  auto img = components::decode_goal_image(bytes, "fuzz.img");
  if (!img) return 0;
  const cv::Mat& rgb = img.value();
  const std::size_t n = rgb.total() * rgb.elemSize();
  if (!components::image_ok(static_cast<std::uint32_t>(rgb.cols), static_cast<std::uint32_t>(rgb.rows), msg::RGB8, n)) {
    __builtin_trap();  // the decoder promised an image the topic carries
  }
  static clustering::FeatureExtractor fx(clustering::FeatureConfig{});
  static std::vector<float> out(static_cast<std::size_t>(fx.dims()));
  if (!fx.extract(rgb.data, n, rgb.cols, rgb.rows, clustering::PixelFormat::Rgb8, out.data())) __builtin_trap();
  return 0;
}
