// OdometryDrive: an action closed on the base's odometry, against a base
// simulated here that integrates the velocity it is sent.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "alloc_counter.hpp"
#include "engram/ros2/odometry_drive.hpp"

using namespace engram;
using planner::Action;
using ros2::BasePose;
using ros2::DrivePhase;
using ros2::OdometryDrive;

namespace {
constexpr std::int64_t kMs = 1'000'000;
constexpr double kPi = std::numbers::pi;

// A differential base: integrates the twist each millisecond, reports its
// pose at odom_hz; `blocked_after_m` stops its wheels (a wall).
struct Base {
  BasePose pose{};
  double blocked_after_m = 1e9, driven_m = 0;
  double lag_s = 0;  // the velocity takes effect this late (a motor's response)
};

struct Outcome {
  DrivePhase end = DrivePhase::Idle;
  std::int64_t took_ms = 0;
};

Outcome drive(OdometryDrive& d, Base& b, Action a, double odom_hz = 50, std::int64_t from_ms = 0, std::int64_t limit_ms = 20000) {
  const std::int64_t odom_every = static_cast<std::int64_t>(1000 / odom_hz);
  d.odometry(b.pose, from_ms * kMs);
  EXPECT_TRUE(d.start(a, from_ms * kMs));
  ros2::Twist applied{};
  for (std::int64_t t = from_ms; t < from_ms + limit_ms; ++t) {
    const DrivePhase p = d.step(t * kMs);
    if (p == DrivePhase::Done || p == DrivePhase::Fault) return {p, t - from_ms};
    if (t % 10 == 0) applied = d.twist();  // the 100 Hz control loop sends it
    const double v = applied.linear_x, w = applied.angular_z;
    if (b.driven_m < b.blocked_after_m) {
      b.pose.yaw += w * 0.001;
      b.pose.x += v * 0.001 * std::cos(b.pose.yaw);
      b.pose.y += v * 0.001 * std::sin(b.pose.yaw);
      b.driven_m += std::abs(v) * 0.001;
    }
    if (t % odom_every == 0) d.odometry(b.pose, t * kMs);
  }
  return {DrivePhase::Idle, limit_ms};
}
}  // namespace

TEST(OdometryDrive, AForwardDrivesItsDistanceAlongItsHeadingWhateverTheOdometryRate) {
  for (double hz : {20.0, 50.0, 100.0}) {
    OdometryDrive d{ros2::DriveConfig{}};
    Base b;
    b.pose.yaw = 0.3;
    const Outcome r = drive(d, b, Action::Forward, hz);
    ASSERT_EQ(r.end, DrivePhase::Done) << hz;
    const double moved = std::hypot(b.pose.x, b.pose.y);
    EXPECT_NEAR(moved, 0.5, 0.025) << hz << " Hz";  // 0.5 m +- 5%
    EXPECT_NEAR(d.measured_forward_m(), moved, 0.02);
    EXPECT_NEAR(d.measured_turn_rad(), 0.0, 1e-9);
    EXPECT_FALSE(d.stalled());
    EXPECT_GT(r.took_ms, 1900);  // 0.5 m at 0.25 m/s, and slower at the end
    EXPECT_LT(r.took_ms, 4000);
  }
}

TEST(OdometryDrive, SpinsTurnTheirAngleAcrossTheWrapOfYaw) {
  OdometryDrive d{ros2::DriveConfig{}};
  Base b;
  b.pose.yaw = kPi - 0.2;  // a left spin crosses +pi
  ASSERT_EQ(drive(d, b, Action::SpinLeft).end, DrivePhase::Done);
  EXPECT_NEAR(d.measured_turn_rad(), kPi / 4, kPi / 4 * 0.05);
  const double after_left = b.pose.yaw;
  ASSERT_EQ(drive(d, b, Action::SpinRight, 50, 10000).end, DrivePhase::Done);
  EXPECT_NEAR(d.measured_turn_rad(), -kPi / 4, kPi / 4 * 0.05);
  EXPECT_NEAR(b.pose.yaw, after_left - kPi / 4, kPi / 4 * 0.05);
  EXPECT_NEAR(std::hypot(b.pose.x, b.pose.y), 0.0, 1e-9);  // a spin goes nowhere
}

TEST(OdometryDrive, BackDrivesBackwards) {
  OdometryDrive d{ros2::DriveConfig{}};
  Base b;
  ASSERT_EQ(drive(d, b, Action::Back).end, DrivePhase::Done);
  EXPECT_NEAR(b.pose.x, -0.5, 0.025);
  EXPECT_NEAR(d.measured_forward_m(), b.pose.x, 0.02);
}

TEST(OdometryDrive, AgainstAWallTheActionEndsStalledWithTheMotionItMade) {
  OdometryDrive d{ros2::DriveConfig{}};
  Base b;
  b.blocked_after_m = 0.2;
  const Outcome r = drive(d, b, Action::Forward);
  ASSERT_EQ(r.end, DrivePhase::Done);
  EXPECT_TRUE(d.stalled());
  EXPECT_NEAR(d.measured_forward_m(), 0.2, 0.01);
  EXPECT_TRUE(d.twist().zero());
}

TEST(OdometryDrive, SilentOdometryWhileMovingIsAFaultAndStops) {
  OdometryDrive d{ros2::DriveConfig{}};
  d.odometry(BasePose{}, 0);
  ASSERT_TRUE(d.start(Action::Forward, 0));
  EXPECT_EQ(d.step(100 * kMs), DrivePhase::Moving);
  EXPECT_GT(d.twist().linear_x, 0.0);
  EXPECT_EQ(d.step(600 * kMs), DrivePhase::Fault);  // nothing since 0: past odom_timeout_s
  EXPECT_TRUE(d.twist().zero());
  EXPECT_STRNE(d.fault(), "");
  EXPECT_EQ(d.step(700 * kMs), DrivePhase::Idle);
}

TEST(OdometryDrive, NoOdometryYetRefusesToStartAndAStopIsDoneAtOnce) {
  OdometryDrive d{ros2::DriveConfig{}};
  EXPECT_FALSE(d.start(Action::Forward, 0));
  EXPECT_NE(std::string(d.fault()).find("no odometry"), std::string::npos);
  EXPECT_TRUE(d.start(Action::Stop, 0));
  EXPECT_EQ(d.step(0), DrivePhase::Done);
  EXPECT_EQ(d.step(1), DrivePhase::Idle);
  // A stop in the middle of an action: zero at once.
  d.odometry(BasePose{}, 0);
  ASSERT_TRUE(d.start(Action::SpinLeft, 0));
  EXPECT_EQ(d.step(10 * kMs), DrivePhase::Moving);
  d.stop();
  EXPECT_TRUE(d.twist().zero());
  EXPECT_EQ(d.step(20 * kMs), DrivePhase::Idle);
}

TEST(OdometryDrive, ImpossibleOdometryIsIgnoredAndYawComesFromTheQuaternion) {
  OdometryDrive d{ros2::DriveConfig{}};
  d.odometry(BasePose{std::nan(""), 0, 0}, 0);
  EXPECT_FALSE(d.has_odometry());
  EXPECT_NEAR(ros2::yaw_of(0, 0, std::sin(0.4), std::cos(0.4)), 0.8, 1e-12);
  EXPECT_NEAR(ros2::yaw_of(0, 0, 0, 1), 0.0, 1e-12);
}

TEST(OdometryDrive, AStepAllocatesNothing) {
  OdometryDrive d{ros2::DriveConfig{}};
  d.odometry(BasePose{}, 0);
  d.start(Action::Forward, 0);
  const long before = test::allocations();
  for (std::int64_t t = 1; t < 200; ++t) {
    d.odometry(BasePose{0.001 * static_cast<double>(t), 0, 0}, t * kMs);
    (void)d.step(t * kMs);
  }
  EXPECT_EQ(test::allocations() - before, 0);
}
