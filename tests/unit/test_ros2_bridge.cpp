// engram-ros2-bridge's logic: actions to velocities over time, images in.
#include <gtest/gtest.h>

#include <vector>

#include "engram/ros2/bridge.hpp"

using namespace engram;
using ros2::ImageRefusal;
using ros2::TwistMapper;

namespace {
constexpr std::int64_t kMs = 1'000'000;

ros2::VelocityTable table() {
  ros2::VelocityTable t;
  t.forward_mps = 0.3;
  t.forward_s = 0.5;
  t.back_mps = 0.1;
  t.back_s = 1.0;
  t.spin_radps = 0.8;
  t.spin_s = 0.25;
  return t;
}
}  // namespace

TEST(TwistMapper, EachActionHasItsVelocityForItsDurationThenZero) {
  TwistMapper m(table(), 2000 * kMs);
  EXPECT_TRUE(m.at(0).zero());  // nothing commanded yet
  m.command(planner::Action::Forward, 1000 * kMs);
  EXPECT_DOUBLE_EQ(m.at(1000 * kMs).linear_x, 0.3);
  EXPECT_DOUBLE_EQ(m.at(1499 * kMs).linear_x, 0.3);
  EXPECT_TRUE(m.at(1500 * kMs).zero());
  m.command(planner::Action::SpinLeft, 2000 * kMs);
  EXPECT_DOUBLE_EQ(m.at(2100 * kMs).angular_z, 0.8);  // REP 103: positive z turns left
  EXPECT_DOUBLE_EQ(m.at(2100 * kMs).linear_x, 0.0);
  EXPECT_TRUE(m.at(2250 * kMs).zero());
  m.command(planner::Action::SpinRight, 3000 * kMs);
  EXPECT_DOUBLE_EQ(m.at(3000 * kMs).angular_z, -0.8);
  m.command(planner::Action::Back, 4000 * kMs);
  EXPECT_DOUBLE_EQ(m.at(4900 * kMs).linear_x, -0.1);
  EXPECT_TRUE(m.at(5000 * kMs).zero());
}

TEST(TwistMapper, StopAndTheWatchdogZeroAtOnce) {
  TwistMapper m(table(), 200 * kMs);
  m.command(planner::Action::Back, 0);
  EXPECT_FALSE(m.at(100 * kMs).zero());
  EXPECT_TRUE(m.at(201 * kMs).zero());  // the back lasts 1 s, but no command came for 200 ms
  m.command(planner::Action::Back, 300 * kMs);
  m.command(planner::Action::Stop, 350 * kMs);
  EXPECT_TRUE(m.at(351 * kMs).zero());
  m.command(planner::Action::Forward, 400 * kMs);
  m.stop();  // the actuator's watchdog
  EXPECT_TRUE(m.at(401 * kMs).zero());
}

TEST(ConvertImage, Rgb8IsCopiedWithoutRowPadding) {
  msg::Frame f;
  f.data().reserve(msg::MAX_FRAME_BYTES);
  std::vector<std::uint8_t> img = {1, 2, 3, 4, 5, 6, 0xEE, 7, 8, 9, 10, 11, 12, 0xEE};  // 2x2, step 7
  ASSERT_EQ(ros2::convert_image(2, 2, "rgb8", 7, img.data(), img.size(), f), ImageRefusal::None);
  EXPECT_EQ(f.width(), 2u);
  EXPECT_EQ(f.encoding(), msg::RGB8);
  EXPECT_EQ(f.data(), (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
}

TEST(ConvertImage, Bgr8MonoAndYuvBecomeEngramEncodings) {
  msg::Frame f;
  f.data().reserve(msg::MAX_FRAME_BYTES);
  std::vector<std::uint8_t> bgr = {10, 20, 30};
  ASSERT_EQ(ros2::convert_image(1, 1, "bgr8", 3, bgr.data(), bgr.size(), f), ImageRefusal::None);
  EXPECT_EQ(f.data(), (std::vector<std::uint8_t>{30, 20, 10}));
  std::vector<std::uint8_t> mono = {7, 8};
  ASSERT_EQ(ros2::convert_image(2, 1, "mono8", 2, mono.data(), mono.size(), f), ImageRefusal::None);
  EXPECT_EQ(f.encoding(), msg::GRAY8);
  std::vector<std::uint8_t> uyvy = {128, 50, 130, 60};  // U Y0 V Y1
  ASSERT_EQ(ros2::convert_image(2, 1, "yuv422", 4, uyvy.data(), uyvy.size(), f), ImageRefusal::None);
  EXPECT_EQ(f.encoding(), msg::YUYV);
  EXPECT_EQ(f.data(), (std::vector<std::uint8_t>{50, 128, 60, 130}));  // Y0 U Y1 V
  ASSERT_EQ(ros2::convert_image(2, 1, "yuv422_yuy2", 4, uyvy.data(), uyvy.size(), f), ImageRefusal::None);
  EXPECT_EQ(f.data(), uyvy);
}

TEST(ConvertImage, DamagedImagesAreRefusedWithTheReason) {
  msg::Frame f;
  f.data().reserve(msg::MAX_FRAME_BYTES);
  std::vector<std::uint8_t> d(12, 0);
  EXPECT_EQ(ros2::convert_image(0, 2, "rgb8", 6, d.data(), d.size(), f), ImageRefusal::Size);
  EXPECT_EQ(ros2::convert_image(2, 2, "bayer_rggb8", 6, d.data(), d.size(), f), ImageRefusal::Encoding);
  EXPECT_EQ(ros2::convert_image(2, 2, "rgb8", 7, d.data(), d.size(), f), ImageRefusal::Step);  // 7 x 2 != 12
  EXPECT_EQ(ros2::convert_image(2, 2, "rgb8", 5, d.data(), 10, f), ImageRefusal::Step);       // a row needs 6
  EXPECT_EQ(ros2::convert_image(3, 1, "yuyv", 6, d.data(), 6, f), ImageRefusal::Size);        // odd width
  std::vector<std::uint8_t> big(1000 * 1000 * 3);
  EXPECT_EQ(ros2::convert_image(1000, 1000, "rgb8", 3000, big.data(), big.size(), f), ImageRefusal::TooLarge);
  EXPECT_STREQ(ros2::to_string(ImageRefusal::Step), "step x height does not match the data");
}
