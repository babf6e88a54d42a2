#include "engram/ros2/odometry_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace engram::ros2 {

namespace {
double wrap(double a) noexcept {
  if (!std::isfinite(a)) return 0.0;
  a = std::fmod(a, 2.0 * std::numbers::pi);
  if (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}
constexpr double kProgressEps = 0.002;  // metres or radians: less is no progress (odometry jitter)
}  // namespace

double yaw_of(double qx, double qy, double qz, double qw) noexcept {
  return std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
}

void OdometryDrive::odometry(const BasePose& p, std::int64_t now_ns) noexcept {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw)) return;  // an impossible sample says nothing
  if (have_pose_) turned_ += wrap(p.yaw - last_yaw_);
  last_yaw_ = p.yaw;
  pose_ = p;
  pose_ns_ = now_ns;
  have_pose_ = true;
}

bool OdometryDrive::start(planner::Action a, std::int64_t now_ns) noexcept {
  twist_ = {};
  stalled_ = false;
  if (a == planner::Action::Stop) {
    phase_ = DrivePhase::Idle;
    report_ = DrivePhase::Done;
    measured_forward_ = measured_turn_ = 0;
    return true;
  }
  if (!have_pose_) {
    phase_ = DrivePhase::Idle;
    fault_ = "no odometry from the base yet (is ros2.odom_topic right?)";
    return false;
  }
  action_ = a;
  start_ = pose_;
  turned_ = 0;
  best_progress_ = 0;
  progress_ns_ = now_ns;
  switch (a) {
    case planner::Action::Forward: target_ = cfg_.forward_m, speed_ = cfg_.forward_mps; break;
    case planner::Action::Back: target_ = cfg_.forward_m, speed_ = cfg_.back_mps; break;
    default: target_ = cfg_.spin_rad, speed_ = cfg_.spin_radps; break;
  }
  phase_ = DrivePhase::Moving;
  report_ = DrivePhase::Idle;
  return true;
}

double OdometryDrive::progress() const noexcept {
  const double along = (pose_.x - start_.x) * std::cos(start_.yaw) + (pose_.y - start_.y) * std::sin(start_.yaw);
  switch (action_) {
    case planner::Action::Forward: return along;
    case planner::Action::Back: return -along;
    case planner::Action::SpinLeft: return turned_;
    case planner::Action::SpinRight: return -turned_;
    case planner::Action::Stop: return 0;
  }
  return 0;
}

void OdometryDrive::finish(bool stalled) noexcept {
  measured_forward_ = (pose_.x - start_.x) * std::cos(start_.yaw) + (pose_.y - start_.y) * std::sin(start_.yaw);
  measured_turn_ = turned_;
  stalled_ = stalled;
  phase_ = DrivePhase::Idle;
  twist_ = {};
}

void OdometryDrive::stop() noexcept {
  phase_ = DrivePhase::Idle;
  report_ = DrivePhase::Idle;
  twist_ = {};
}

DrivePhase OdometryDrive::step(std::int64_t now_ns) noexcept {
  if (report_ != DrivePhase::Idle) {
    const DrivePhase r = report_;
    report_ = DrivePhase::Idle;
    return r;
  }
  if (phase_ != DrivePhase::Moving) return DrivePhase::Idle;
  if (now_ns - pose_ns_ > static_cast<std::int64_t>(cfg_.odom_timeout_s * 1e9)) {
    stop();
    fault_ = "no odometry from the base while moving (ros2.odom_timeout_s)";
    return DrivePhase::Fault;
  }
  const double p = progress();
  const double remaining = target_ - p;
  if (remaining <= 0) {
    finish(false);
    return DrivePhase::Done;
  }
  if (p > best_progress_ + kProgressEps) {
    best_progress_ = p;
    progress_ns_ = now_ns;
  } else if (now_ns - progress_ns_ > static_cast<std::int64_t>(cfg_.stall_s * 1e9)) {
    finish(true);  // against a wall: done, with the motion it made
    return DrivePhase::Done;
  }
  const double ramp = speed_ > 0 && cfg_.slow_s > 0 ? remaining / (speed_ * cfg_.slow_s) : 1.0;
  const double v = speed_ * std::clamp(ramp, std::clamp(cfg_.min_speed_share, 0.0, 1.0), 1.0);
  twist_ = {};
  switch (action_) {
    case planner::Action::Forward: twist_.linear_x = v; break;
    case planner::Action::Back: twist_.linear_x = -v; break;
    case planner::Action::SpinLeft: twist_.angular_z = v; break;  // REP 103: +z turns left
    case planner::Action::SpinRight: twist_.angular_z = -v; break;
    case planner::Action::Stop: break;
  }
  return DrivePhase::Moving;
}

}  // namespace engram::ros2
