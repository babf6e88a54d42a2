#include "engram/clustering/features.hpp"

#include <gtest/gtest.h>

#include <vector>

using namespace engram::clustering;

TEST(Features, GreyResizeAndScale) {
  FeatureConfig c;
  c.width = 2;
  c.height = 1;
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
