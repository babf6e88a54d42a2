#pragma once
// Kinematics of the simulated body on the grid. forward moves to the
// neighbouring cell the robot faces if it is free (diagonals may not cut a
// wall corner); otherwise the robot stays, bumped. spin_left / spin_right
// turn one heading step. back (optional) moves to the cell behind. With
// slip, an action does nothing or overshoots (repeats) with probability p,
// from a seeded generator. After every action the body comes to rest a
// little off the cell centre and heading (position_jitter, a std-dev as a
// fraction of a cell, clamped to +-0.4; heading_jitter_deg, clamped to
// +-3 std-devs), so the camera never sees exactly the same view twice.
// step() is real-time safe.
#include <cstdint>
#include <random>

#include "engram/map/experience_map.hpp"
#include "engram/planner/action.hpp"
#include "engram/sim/world.hpp"

namespace engram::sim {

struct KinematicsConfig {
  int headings = 8;  // 8 or 4
  bool allow_back = false;
  double slip = 0.0;  // probability an action does not go as commanded
  double position_jitter = 0.0;    // std-dev of the rest position, fraction of a cell
  double heading_jitter_deg = 0.0; // std-dev of the rest heading, degrees
  std::uint64_t seed = 1;
  /// Wheel odometry (what the body reports it moved): the commanded motion
  /// with noise, a std-dev of distance_noise x the distance and
  /// turn_noise_deg per turn. On a slip the wheels report the commanded
  /// motion the body did not make; on a bump they stall (no distance).
  double cell_m = 0.5;             // metres per cell (the world's cell_size)
  double distance_noise = 0.02;
  double turn_noise_deg = 1.0;
};

struct StepResult {
  Pose pose;
  bool bumped = false;
  bool slipped = false;
};

class Kinematics {
 public:
  Kinematics(const World& world, const KinematicsConfig& cfg);
  const KinematicsConfig& config() const { return cfg_; }
  /// Deterministic effect of an action (no slip). Real-time safe.
  StepResult apply(const Pose& p, planner::Action a) const noexcept;
  /// The effect with slip and jitter drawn from the seeded generator. Real-time safe.
  StepResult step(const Pose& p, planner::Action a) noexcept;
  /// What the wheels measured for an action step() carried out (see
  /// KinematicsConfig). From its own seeded generator. Real-time safe.
  map::Odometry odometry(const Pose& from, planner::Action a, const StepResult& r) noexcept;
  /// The same cell and heading with a freshly drawn rest offset (a teleport
  /// to a pose also lands a little off). Real-time safe.
  Pose jitter(Pose p) noexcept;
  /// Cell offset of a heading.
  void direction(int heading, int& dx, int& dy) const noexcept;
  /// Learnable actions the body accepts (3, or 4 with back).
  int actions() const noexcept { return cfg_.allow_back ? 4 : 3; }
  bool valid(const Pose& p) const noexcept {
    return world_->free(p.x, p.y) && p.heading >= 0 && p.heading < cfg_.headings;
  }

 private:
  bool can_move(const Pose& p, int dx, int dy) const noexcept;
  const World* world_;
  KinematicsConfig cfg_;
  std::mt19937_64 rng_;
  std::mt19937_64 wheel_rng_;
};

}  // namespace engram::sim
