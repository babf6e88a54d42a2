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

// Expected steps by hand: 0 -F-> 1 -F-> 2 always; from 3, F stays half the
// time and reaches 2 otherwise, so V(3) = 1 / (1 - 0.5) = 2.
TEST(ValuePlanner, ValuesAreExpectedStepsWorkedByHand) {
  MarkovChain c({4, 2, 4});
  many(c, 0, 0, 1, 5);
  many(c, 1, 0, 2, 5);
  many(c, 3, 0, 3, 4);
  many(c, 3, 0, 2, 4);
  ValuePlanner v(c.config());
  const std::uint32_t goal = 2;
  v.set_goals(std::span<const std::uint32_t>(&goal, 1));
  EXPECT_TRUE(v.update(c, 100));
  EXPECT_NEAR(v.value(0), 2.0f, 0.02f);
  EXPECT_NEAR(v.value(1), 1.0f, 0.02f);
  EXPECT_NEAR(v.value(3), 2.0f, 0.02f);
  EXPECT_FLOAT_EQ(v.value(2), 0.0f);
  EXPECT_FLOAT_EQ(v.q(c, 0, 1), v.cap());  // never tried: no way by it
  const Plan& p = v.plan(c, 0);
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.length, 2u);
  EXPECT_EQ(p.nodes[2], 2u);
}

// From 0, F reaches the goal 9 one time in 10 and otherwise lands in 10,
// from which the way back to 0 is 10 steps; the sure way is a corridor of 30.
// Dijkstra on -log P with a hop penalty of 0.1 takes the gamble
// (2.3 + 0.1 < 30 x 0.1); in expected steps the gamble costs
// 1 + 0.9 (10 + V(0)) = 37 with V(0) = 30, so value planning takes the corridor.
TEST(ValuePlanner, ExpectedStepsRefuseTheOneInTenShortcutDijkstraTakes) {
  const std::uint32_t goal = 9;
  MarkovChain c({60, 3, 8});
  many(c, 0, 0, goal, 1);
  many(c, 0, 0, 10, 9);
  for (std::uint32_t k = 10; k < 20; ++k) many(c, k, 0, k + 1 < 20 ? k + 1 : 0, 3);  // 10 -> ... -> 19 -> 0
  // The corridor: 0 -L-> 30 -F-> 31 ... -F-> 58 -F-> goal (30 steps).
  many(c, 0, 1, 30, 3);
  for (std::uint32_t k = 30; k < 59; ++k) many(c, k, 0, k + 1 < 59 ? k + 1 : goal, 3);
  Planner d(c.config());
  EXPECT_EQ(d.plan(c, 0, goal, EdgeCost::LogProbability, 0.1f).first_action(), Action::Forward);
  ValuePlanner v(c.config());
  v.set_goals(std::span<const std::uint32_t>(&goal, 1));
  EXPECT_TRUE(v.update(c, 1000));
  EXPECT_NEAR(v.value(0), 30.0f, 0.05f);
  EXPECT_NEAR(v.q(c, 0, 0), 37.0f, 0.1f);
  EXPECT_EQ(v.plan(c, 0).first_action(), Action::SpinLeft);
}

TEST(ValuePlanner, FewSweepsPerCallConvergeAcrossCallsAndMergesFollowTheGoal) {
  MarkovChain c({8, 1, 2});
  for (std::uint32_t k = 0; k < 6; ++k) many(c, k, 0, k + 1, 2);  // 0 -> 1 -> ... -> 6
  ValuePlanner v(c.config());
  const std::uint32_t goal = 6;
  v.set_goals(std::span<const std::uint32_t>(&goal, 1));
  // One sweep against the chain's order carries the value one node per
  // sweep at worst; alternating directions settles it within a few calls.
  int calls = 0;
  while (!v.update(c, 1) && calls < 20) ++calls;
  EXPECT_LT(calls, 20);
  EXPECT_NEAR(v.value(0), 6.0f, 0.02f);
  // Settled and nothing learned since: no sweep. A new transition: sweeps again.
  const std::uint64_t sweeps = v.sweeps();
  EXPECT_TRUE(v.update(c, 4));
  EXPECT_EQ(v.sweeps(), sweeps);
  c.record(0, 0, 1);
  (void)v.update(c, 4);
  EXPECT_GT(v.sweeps(), sweeps);
  // The memory merges node 6 (the goal) into node 5; node 7 takes id 6.
  c.merge(5, 6, 7);
  v.merge(5, 6, 7);
  EXPECT_FLOAT_EQ(v.value(5), 0.0f);  // the goal is now node 5
  while (!v.update(c, 4)) {
  }
  EXPECT_NEAR(v.value(0), 5.0f, 0.02f);
}

TEST(Planner, SeveralGoalsTheNearestWins) {
  MarkovChain c({6, 2, 4});
  for (std::uint32_t k = 0; k < 4; ++k) many(c, k, 0, k + 1, 2);  // 0 -F-> ... -F-> 4
  many(c, 0, 1, 5, 2);                                           // 0 -L-> 5
  Planner p(c.config());
  const std::uint32_t goals[] = {4, 2};
  const Plan& pl = p.plan(c, 0, std::span<const std::uint32_t>(goals, 2));
  ASSERT_TRUE(pl.found);
  EXPECT_EQ(pl.length, 2u);
  EXPECT_EQ(pl.nodes[2], 2u);
}
