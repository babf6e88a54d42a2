#include "engram/clustering/features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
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

namespace {
// A 96x72 RGB test card: vertical bars of two colours and a dark square.
std::vector<std::uint8_t> card(int shift = 0, float gain = 1.0f, int offset = 0) {
  const int W = 96, H = 72;
  std::vector<std::uint8_t> img(static_cast<std::size_t>(W * H * 3));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int xs = x - shift;
      const bool bar = ((xs + 96) / 8) % 2 == 0;
      const bool square = xs > 50 && xs < 80 && y > 20 && y < 50;
      const int rgb[3] = {square ? 30 : bar ? 200 : 60, square ? 30 : bar ? 80 : 160, square ? 40 : bar ? 60 : 90};
      for (int c = 0; c < 3; ++c)
        img[static_cast<std::size_t>((y * W + x) * 3 + c)] =
            static_cast<std::uint8_t>(std::clamp(static_cast<int>(std::lround(gain * static_cast<float>(rgb[c]))) + offset, 0, 255));
    }
  return img;
}
float dist(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return static_cast<float>(std::sqrt(s));
}
std::vector<float> hog_of(FeatureExtractor& fx, const std::vector<std::uint8_t>& img) {
  std::vector<float> out(static_cast<std::size_t>(fx.dims()), -1.0f);
  EXPECT_TRUE(fx.extract(img.data(), img.size(), 96, 72, PixelFormat::Rgb8, out.data()));
  return out;
}
FeatureConfig hog_config() {
  FeatureConfig c;
  c.kind = FeatureKind::Hog;
  c.width = 4;
  c.height = 3;
  return c;
}
}  // namespace

TEST(Features, HogIsUnitLengthCellByCellAndVerticalBarsVoteForOneOrientation) {
  FeatureConfig c = hog_config();
  c.hog_color = 0;  // edges only
  FeatureExtractor fx(c);
  ASSERT_EQ(fx.dims(), 4 * 3 * 9);
  // Plain vertical bars (no square): every gradient is horizontal, angle 0,
  // which votes half into bin 0 (centred at 10 degrees) and half into bin 8 (170).
  std::vector<std::uint8_t> bars(96 * 72 * 3);
  for (int y = 0; y < 72; ++y)
    for (int x = 0; x < 96; ++x)
      for (int k = 0; k < 3; ++k) bars[static_cast<std::size_t>((y * 96 + x) * 3 + k)] = (x / 8) % 2 ? 200 : 40;
  const auto v = hog_of(fx, bars);
  double n = 0, outside = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    n += v[i] * v[i];
    const std::size_t bin = i % 9;
    if (bin != 0 && bin != 8) outside += v[i] * v[i];
  }
  EXPECT_NEAR(n, 1.0, 1e-4);
  EXPECT_LT(outside, 1e-6);
}

TEST(Features, HogIgnoresBrightnessAndContrastAndToleratesASmallShift) {
  FeatureExtractor fx(hog_config());
  ASSERT_EQ(fx.dims(), 4 * 3 * 11);  // 9 orientations + U, V per cell
  const auto base = hog_of(fx, card());
  // Half the light plus a grey offset: gradients and chroma scale alike.
  EXPECT_LT(dist(base, hog_of(fx, card(0, 0.5f, 20))), 0.05f);
  // Slid by 3 of 96 pixels (the body rests a little off its heading): much
  // nearer than another view (the card mirrored by 8 px, bars out of phase).
  const float slid = dist(base, hog_of(fx, card(3)));
  const float other = dist(base, hog_of(fx, card(40)));
  EXPECT_LT(slid, 0.5f * other);
  // A flat grey image has no edges and no chroma: all zeros, not NaN.
  std::vector<std::uint8_t> grey(96 * 72 * 3, 128);
  for (float x : hog_of(fx, grey)) EXPECT_EQ(x, 0.0f);
}

// The grey row goes 16 pixels at a time where the build has SIMD: every
// pixel, in the vector part and in the tail (37 = 2 x 16 + 5), must have
// exactly the bits of the formula computed one pixel at a time.
TEST(Features, GreyRowIsTheScalarFormulaBitForBit) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> rgb(37 * 3);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(rng() & 0xFF);
  rgb[0] = rgb[1] = rgb[2] = 255;  // white and black, at both ends
  rgb[108] = rgb[109] = rgb[110] = 0;
  std::vector<float> got(37, -1.0f);
  rgb_to_grey_row(rgb.data(), got.data(), 37);
  for (int x = 0; x < 37; ++x) {
    const volatile float r = static_cast<float>(rgb[3 * x]), g = static_cast<float>(rgb[3 * x + 1]),
                         b = static_cast<float>(rgb[3 * x + 2]);
    const volatile float sum = 0.299f * r + 0.587f * g;
    const volatile float all = sum + 0.114f * b;
    const float want = all * (1.0f / 255.0f);
    std::uint32_t gw, ww;
    std::memcpy(&gw, &got[static_cast<std::size_t>(x)], 4);
    std::memcpy(&ww, &want, 4);
    EXPECT_EQ(gw, ww) << "pixel " << x << ": " << got[static_cast<std::size_t>(x)] << " against " << want;
  }
  EXPECT_FLOAT_EQ(got[0], 1.0f);
  EXPECT_FLOAT_EQ(got[36], 0.0f);
}
