// MotionGrid: the dead-reckoned grid exploring covers. It learns the turn and
// the step from the odometry, keeps a stall as a wall, goes to the nearest
// state it has not visited, covers a walled room from the measured motion
// alone, keeps its pose when the view says the body did not move, and
// allocates nothing once made.
#include "engram/map/motion_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <tuple>

#include "alloc_counter.hpp"

namespace {

using engram::map::Motion;
using engram::map::MotionGrid;
using engram::map::MotionGridConfig;
using engram::map::Odometry;

constexpr float kEighth = std::numbers::pi_v<float> / 4;

// A room of w x h cells, 8 headings, 0.5 m cells; forward moves to the
// neighbour along the heading (diagonals too) unless a wall is there.
struct Room {
  int w, h;
  int x = 0, y = 0, heading = 0;  // heading k: k x 45 degrees counter-clockwise from +x
  bool free(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < w && cy < h; }
  static void dir(int k, int& dx, int& dy) {
    static constexpr int d[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    dx = d[k & 7][0];
    dy = d[k & 7][1];
  }
  // Applies the motion; returns what the wheels measured.
  Odometry apply(Motion m) {
    Odometry o;
    if (m == Motion::TurnLeft) {
      heading = (heading + 1) % 8;
      o.turn_rad = kEighth;
    } else if (m == Motion::TurnRight) {
      heading = (heading + 7) % 8;
      o.turn_rad = -kEighth;
    } else if (m == Motion::Forward) {
      int dx, dy;
      dir(heading, dx, dy);
      if (free(x + dx, y + dy) && free(x + dx, y) && free(x, y + dy)) {
        x += dx;
        y += dy;
        o.forward_m = (dx != 0 && dy != 0) ? 0.5f * std::numbers::sqrt2_v<float> : 0.5f;
      }
    }
    return o;
  }
};

TEST(MotionGrid, LearnsTheTurnAndTheStepFromTheOdometry) {
  MotionGrid g;
  g.visit();
  g.moved(false, Odometry{0.0f, std::numbers::pi_v<float> / 2});  // a quarter turn: 4 headings
  EXPECT_EQ(g.headings(), 4u);
  EXPECT_EQ(g.heading(), 1);
  g.moved(true, Odometry{0.8f, 0.0f});
  EXPECT_FLOAT_EQ(g.cell_m(), 0.4f);  // half the first step
  EXPECT_NEAR(g.pose().y, 0.8f, 1e-5f);
  EXPECT_NEAR(g.pose().x, 0.0f, 1e-5f);
  // A small turn noise never adds up: each turn snaps to a heading.
  for (int i = 0; i < 40; ++i) g.moved(false, Odometry{0.0f, std::numbers::pi_v<float> / 2 + 0.03f});
  EXPECT_EQ(g.heading(), 1);  // 40 quarter turns: ten full turns
  EXPECT_EQ(g.visited(), 6u);  // the first place's two headings, the second's four
}

TEST(MotionGrid, GoesToTheNearestStateNotVisited) {
  MotionGrid g;
  g.visit();
  // Before any step is measured, a forward shows the first new place.
  EXPECT_EQ(g.next(), Motion::Forward);
  g.moved(true, Odometry{0.5f, 0.0f});
  // Ahead is unknown (open): forward again, one step away.
  std::uint32_t steps = 0;
  EXPECT_EQ(g.next(&steps), Motion::Forward);
  EXPECT_EQ(steps, 1u);
  // A stall is a wall: the nearest new state is now a turn away.
  g.moved(true, Odometry{0.0f, 0.0f});
  const Motion m = g.next(&steps);
  EXPECT_TRUE(m == Motion::TurnLeft || m == Motion::TurnRight);
  EXPECT_EQ(steps, 1u);
}

TEST(MotionGrid, CoversAWalledRoomFromTheMeasuredMotionAlone) {
  Room room{6, 4};
  MotionGrid g;
  g.visit();
  std::set<std::tuple<int, int, int>> seen{{0, 0, 0}};
  int steps = 0;
  for (; steps < 2000 && seen.size() < 6u * 4u * 8u; ++steps) {
    const Motion m = g.next();
    ASSERT_NE(m, Motion::None) << "the grid found nothing left to see after " << seen.size() << " states";
    g.moved(m == Motion::Forward, room.apply(m));
    seen.insert({room.x, room.y, room.heading});
  }
  EXPECT_EQ(seen.size(), 6u * 4u * 8u) << "states covered";
  // A walk that goes where it has not been covers the 192 states in a few
  // times their number of steps (random exploring needs many more).
  EXPECT_LT(steps, 600) << "steps to cover the room";
}

TEST(MotionGrid, AViewThatDidNotChangeKeepsThePose) {
  MotionGrid g;
  g.visit();
  g.moved(true, Odometry{0.5f, 0.0f});
  const engram::map::Pose2 at = g.pose();
  // The wheels say a step; the view is the one before it: a slip.
  g.moved(true, Odometry{0.5f, 0.0f}, true);
  EXPECT_FLOAT_EQ(g.pose().x, at.x);
  EXPECT_EQ(g.slips_seen(), 1u);
}

TEST(MotionGrid, ImpossibleOdometryIsIgnored) {
  MotionGrid g;
  g.visit();
  g.moved(true, Odometry{std::nanf(""), 0.0f});
  g.moved(false, Odometry{0.0f, std::numeric_limits<float>::infinity()});
  EXPECT_FLOAT_EQ(g.pose().x, 0.0f);
  EXPECT_EQ(g.heading(), 0);
}

TEST(MotionGrid, AStepAndASearchAllocateNothing) {
  Room room{20, 20};
  MotionGrid g(MotionGridConfig{64, 0.0f, 5000, 0});
  g.visit();
  for (int i = 0; i < 50; ++i) {  // past the first steps
    const Motion m = g.next();
    g.moved(m == Motion::Forward, room.apply(m));
  }
  const long before = engram::test::allocations_on_this_thread();
  for (int i = 0; i < 200; ++i) {
    const Motion m = g.next();
    g.moved(m == Motion::Forward, room.apply(m));
  }
  EXPECT_EQ(engram::test::allocations_on_this_thread() - before, 0);
}

TEST(MotionGrid, ForgottenVisitsAreNewGroundAgain) {
  // One step, a full turn on the spot, then a wall ahead: every heading
  // here is visited, so the nearest new state is two motions away (a turn,
  // then a diagonal step). With visits forgotten after 2 more visits, the
  // headings turned through first are new again, one turn away.
  for (const std::uint32_t forget : {0u, 2u}) {
    MotionGridConfig cfg;
    cfg.forget = forget;
    MotionGrid g(cfg);
    g.visit();
    g.moved(true, Odometry{0.5f, 0.0f});
    for (int i = 0; i < 8; ++i) g.moved(false, Odometry{0.0f, kEighth});
    g.moved(true, Odometry{0.0f, 0.0f});  // stalled
    std::uint32_t steps = 0;
    EXPECT_EQ(g.next(&steps), Motion::TurnLeft) << "forget " << forget;
    EXPECT_EQ(steps, forget == 0 ? 2u : 1u) << "forget " << forget;
  }
}

}  // namespace

// map.grid_lattice: the pose a filter corrected replaces the dead-reckoned
// one; the motion marks no visit of its own, the placed state is visited.
TEST(MotionGrid, APlacedPoseReplacesTheDeadReckonedOne) {
  MotionGrid g;
  g.visit();
  g.moved(false, Odometry{0.0f, kEighth});          // 8 headings
  g.moved(false, Odometry{0.0f, -kEighth});
  g.moved(true, Odometry{0.5f, 0.0f});              // one step east: (0.5, 0)
  const std::uint32_t before = g.visited();
  // The wheels measured a step that the body did not make; the filter says
  // the robot is still at cell (1, 0) facing east, not at (2, 0).
  g.moved(true, Odometry{0.5f, 0.0f}, false, false);
  EXPECT_EQ(g.visited(), before) << "an unmarked motion visits nothing";
  g.place(1, 0, 0);
  EXPECT_EQ(g.visited(), before) << "(1, 0) facing east was visited already";
  EXPECT_NEAR(g.pose().x, 0.5f, 1e-5f);
  EXPECT_NEAR(g.pose().y, 0.0f, 1e-5f);
  // A diagonal cell is one axis step along each axis.
  g.place(2, 1, 1);
  EXPECT_NEAR(g.pose().x, 1.0f, 1e-5f);
  EXPECT_NEAR(g.pose().y, 0.5f, 1e-5f);
  EXPECT_EQ(g.heading(), 1);
  EXPECT_EQ(g.visited(), before + 1);
}
