#include "engram/planner/planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace engram::planner;

namespace {
void many(MarkovChain& c, std::uint32_t i, std::uint32_t a, std::uint32_t j, int n) {
  for (int k = 0; k < n; ++k) c.record(i, a, j);
}
}  // namespace

// 0 -F-> 3 directly works 1 time in 10 (else the robot stays at 0 or slips to 4);
// 0 -L-> 1 -F-> 2 -R-> 3 always works. Most probable: the long way. Shortest: the direct one.
TEST(Planner, MostProbableDiffersFromShortest) {
  MarkovChain c({5, 3, 8});
  many(c, 0, 0, 3, 1);
  many(c, 0, 0, 4, 9);
  many(c, 0, 1, 1, 10);
  many(c, 1, 0, 2, 10);
  many(c, 2, 2, 3, 10);
  Planner p(c.config());
  const Plan& best = p.plan(c, 0, 3);
  ASSERT_TRUE(best.found);
  EXPECT_EQ(best.length, 3u);
  EXPECT_EQ(best.nodes[0], 0u);
  EXPECT_EQ(best.nodes[1], 1u);
  EXPECT_EQ(best.nodes[2], 2u);
  EXPECT_EQ(best.nodes[3], 3u);
  EXPECT_EQ(best.actions[0], Action::SpinLeft);
  EXPECT_EQ(best.actions[1], Action::Forward);
  EXPECT_EQ(best.actions[2], Action::SpinRight);
  EXPECT_DOUBLE_EQ(best.probability, 1.0);
  const Plan& hops = p.plan(c, 0, 3, EdgeCost::Hops);
  ASSERT_TRUE(hops.found);
  EXPECT_EQ(hops.length, 1u);
  EXPECT_EQ(hops.first_action(), Action::Forward);
  EXPECT_NEAR(hops.probability, 0.1, 1e-12);
}

TEST(Planner, NoPathWhenUnreachable) {
  MarkovChain c({4, 2, 4});
  many(c, 0, 0, 1, 3);
  many(c, 2, 0, 3, 3);
  Planner p(c.config());
  EXPECT_FALSE(p.plan(c, 0, 3).found);
  EXPECT_FALSE(p.plan(c, 3, 0).found);  // edges are directed
  EXPECT_FALSE(p.plan(c, 0, 99).found); // out of range
}

TEST(Planner, SelfLoopsAreNeverTaken) {
  MarkovChain c({3, 2, 4});
  many(c, 0, 0, 0, 50);  // forward mostly bumps (stays)
  many(c, 0, 0, 1, 1);
  many(c, 1, 1, 2, 5);
  Planner p(c.config());
  const Plan& pl = p.plan(c, 0, 2);
  ASSERT_TRUE(pl.found);
  EXPECT_EQ(pl.length, 2u);
  EXPECT_NEAR(pl.probability, 1.0 / 51.0, 1e-12);
}

TEST(Planner, ActionNeverTriedIsNoEdge) {
  MarkovChain c({3, 3, 4});
  many(c, 0, 2, 1, 1);
  Planner p(c.config());
  const Plan& pl = p.plan(c, 0, 1);
  ASSERT_TRUE(pl.found);
  EXPECT_EQ(pl.first_action(), Action::SpinRight);  // the only action ever tried from 0
  EXPECT_FALSE(p.plan(c, 1, 0).found);
}

TEST(Planner, AlreadyAtGoal) {
  MarkovChain c({3, 1, 4});
  Planner p(c.config());
  const Plan& pl = p.plan(c, 2, 2);
  EXPECT_TRUE(pl.found);
  EXPECT_EQ(pl.length, 0u);
  EXPECT_EQ(pl.first_action(), Action::Stop);
}

// All edges certain (P = 1, cost 0): the hop penalty picks the shortest of
// the equally probable paths; with none, any of them may come back.
TEST(Planner, HopPenaltyBreaksTiesTowardShortest) {
  MarkovChain c({6, 2, 4});
  c.record(0, 0, 1);
  c.record(1, 0, 2);
  c.record(2, 0, 3);
  c.record(3, 0, 4);
  c.record(0, 1, 5);
  c.record(5, 1, 4);
  Planner p(c.config());
  const Plan& pl = p.plan(c, 0, 4);
  ASSERT_TRUE(pl.found);
  EXPECT_EQ(pl.length, 2u);
  EXPECT_EQ(pl.first_action(), Action::SpinLeft);
  EXPECT_DOUBLE_EQ(pl.probability, 1.0);
}
