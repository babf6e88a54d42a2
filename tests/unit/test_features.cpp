#include "engram/clustering/features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace engram::clustering;

TEST(Features, GreyResizeAndScale) {
  FeatureConfig c;
  c.width = 2;
  c.height = 1;
  c.normalize = FeatureNorm::None;
  FeatureExtractor fx(c);
  ASSERT_EQ(fx.dims(), 2);
  // 4x2 grey image: left half 0, right half 255.
  std::vector<std::uint8_t> img{0, 0, 255, 255, 0, 0, 255, 255};
  std::vector<float> out(2);
  ASSERT_TRUE(fx.extract(img.data(), img.size(), 4, 2, PixelFormat::Gray8, out.data()));
  EXPECT_FLOAT_EQ(out[0], 0.0f);
  EXPECT_FLOAT_EQ(out[1], 1.0f);
}

TEST(Features, RgbToGreyAndYuvDims) {
  FeatureConfig c;
  c.width = 4;
  c.height = 3;
  c.color = FeatureColor::Yuv;
  c.normalize = FeatureNorm::None;
  FeatureExtractor fx(c);
  EXPECT_EQ(fx.dims(), 36);
  std::vector<std::uint8_t> img(8 * 6 * 3, 128);
  std::vector<float> out(36, -1);
  ASSERT_TRUE(fx.extract(img.data(), img.size(), 8, 6, PixelFormat::Rgb8, out.data()));
  for (float v : out) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
  EXPECT_NEAR(out[0], 128.0 / 255.0, 1e-2);  // Y of mid grey
}

TEST(Features, WrongByteCountIsAnErrorNotACrash) {
  FeatureExtractor fx(FeatureConfig{});
  std::vector<std::uint8_t> img(100);
  std::vector<float> out(static_cast<std::size_t>(fx.dims()));
  auto st = fx.extract(img.data(), img.size(), 160, 120, PixelFormat::Rgb8, out.data());
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("needs 57600 bytes, got 100"), std::string::npos) << st.error().message;
  EXPECT_FALSE(fx.extract(img.data(), img.size(), 0, 10, PixelFormat::Gray8, out.data()));
}

// Patch normalisation: a brighter or dimmer view of the same place gives the
// same vector (each block zero mean, unit std-dev); a flat block stays flat.
TEST(Features, PatchNormalisationIgnoresBrightnessAndKeepsFlatBlocksFlat) {
  FeatureConfig c;
  c.width = 8;
  c.height = 4;
  c.patch = 4;
  FeatureExtractor fx(c);
  std::vector<std::uint8_t> img(8 * 4), dim(8 * 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      // Left block: a ramp; right block: flat grey.
      img[static_cast<std::size_t>(y * 8 + x)] = static_cast<std::uint8_t>(x < 4 ? 40 + 30 * x + 5 * y : 120);
      dim[static_cast<std::size_t>(y * 8 + x)] = static_cast<std::uint8_t>(img[static_cast<std::size_t>(y * 8 + x)] / 2);
    }
  std::vector<float> a(32), b(32);
  ASSERT_TRUE(fx.extract(img.data(), img.size(), 8, 4, PixelFormat::Gray8, a.data()));
  ASSERT_TRUE(fx.extract(dim.data(), dim.size(), 8, 4, PixelFormat::Gray8, b.data()));
  double mean = 0, var = 0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) mean += a[static_cast<std::size_t>(y * 8 + x)] / 16.0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) var += std::pow(a[static_cast<std::size_t>(y * 8 + x)] - mean, 2) / 16.0;
  EXPECT_NEAR(mean, 0.0, 1e-5);
  EXPECT_NEAR(var, 1.0, 1e-3);
  for (std::size_t i = 0; i < 32; ++i) {
    // Halving every pixel rounds a little (8-bit input): nearly the same vector.
    EXPECT_NEAR(a[i], b[i], 0.05) << i;
    if (i % 8 >= 4) {
      EXPECT_NEAR(a[i], 0.0f, 1e-5) << "flat block " << i;
    }
  }
  EXPECT_NE(fx.tag(), FeatureExtractor(FeatureConfig{}).tag());
}
