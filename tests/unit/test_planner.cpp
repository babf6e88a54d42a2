#include "engram/planner/planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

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

// 0 and 1 each reach the goal 3 four times in ten and otherwise each other:
// V = 1 + 0.6 V, so 2.5 expected steps, while the likeliest outcomes loop
// 0 -> 1 -> 0 for ever. The plan's path stops where it would come back
// (before, it ran to the node count, and the step budget taken from its
// length was then hundreds of steps, so the robot never asked for help).
TEST(ValuePlanner, APathOfLikeliestOutcomesStopsWhereItWouldLoop) {
  MarkovChain c({8, 1, 4});
  const std::uint32_t goal = 3;
  many(c, 0, 0, 1, 6);
  many(c, 0, 0, goal, 4);
  many(c, 1, 0, 0, 6);
  many(c, 1, 0, goal, 4);
  ValuePlanner v(c.config());
  v.set_goals(std::span<const std::uint32_t>(&goal, 1));
  EXPECT_TRUE(v.update(c, 1000));
  EXPECT_NEAR(v.value(0), 2.5f, 0.02f);
  const Plan& p = v.plan(c, 0);
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.length, 1u);
  EXPECT_EQ(p.nodes[1], 1u);
  EXPECT_EQ(p.first_action(), Action::Forward);
  EXPECT_NEAR(p.probability, 0.6, 1e-9);
  // Called again (a new stamp), the same path.
  EXPECT_EQ(v.plan(c, 1).length, 1u);
  EXPECT_EQ(v.plan(c, 1).nodes[1], 0u);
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

// The sweeps sum a node's rows side by side; each sweep's values must be,
// bit for bit, those of the formula worked one row at a time, in the same
// order (Gauss-Seidel, alternating direction), on a random chain with
// self-loops, rows of different lengths, unvisited nodes and tries.
TEST(ValuePlanner, SweepsGiveTheOneRowAtATimeFormulasValuesBitForBit) {
  const std::uint32_t N = 60, A = 3;
  MarkovChain c({N, A, 16});
  std::mt19937 gen(5);
  auto rng = [&gen] { return static_cast<std::uint32_t>(gen()); };
  for (int k = 0; k < 4000; ++k) {
    const std::uint32_t from = rng() % (N - 5), a = rng() % A;  // nodes 55..59 never left
    // Long rows (up to 16 outcomes) of varied counts, so that summing a
    // row's terms in any other order would round differently.
    const std::uint32_t to = rng() % 4 == 0 ? from : (rng() % 3 == 0 ? rng() % N : (from + 1 + rng() % 5) % N);
    c.record(from, a, to);
  }
  std::vector<std::uint16_t> tries(N * A);
  for (auto& t : tries) t = static_cast<std::uint16_t>(rng() % 3);
  ValuePlanner v(c.config());
  v.set_tries(tries.data(), A, 1.0f);
  const std::uint32_t goals[] = {0, 17};
  v.set_goals(goals);
  const float cap = static_cast<float>(N);
  std::vector<float> ref(N, cap);
  ref[0] = ref[17] = 0.0f;
  auto q = [&](std::uint32_t i, std::uint32_t a) {
    const std::uint64_t total = c.total(i, a);
    if (total == 0) return cap;
    float self = 0, rest = 0;
    for (const Successor& s : c.successors(i, a)) {
      if (s.node == i) self += static_cast<float>(s.count);
      else rest += static_cast<float>(s.count) * ref[s.node];
    }
    const auto t = static_cast<float>(total);
    if (self >= t) return cap;
    return std::min(cap, (t + rest) / (t - self) + 1.0f * static_cast<float>(tries[i * A + a]));
  };
  bool forward = true, converged = false;
  int sweeps = 0;
  for (; sweeps < 40 && !converged; ++sweeps, forward = !forward) {
    converged = v.update(c, 1);
    for (std::uint32_t k = 0; k < N; ++k) {
      const std::uint32_t i = forward ? k : N - 1 - k;
      if (i == 0 || i == 17) continue;
      float best = cap;
      for (std::uint32_t a = 0; a < A; ++a) best = std::min(best, q(i, a));
      ref[i] = best;
    }
    for (std::uint32_t i = 0; i < N; ++i) ASSERT_EQ(v.value(i), ref[i]) << "sweep " << sweeps << " node " << i;
  }
  EXPECT_TRUE(converged);
  EXPECT_GT(sweeps, 2);
  int known = 0;
  for (std::uint32_t i = 0; i < N; ++i) known += ref[i] < cap;
  EXPECT_GT(known, 20);        // many nodes know a way ...
  EXPECT_EQ(v.value(57), cap);  // ... a node never left knows none
}

// A bound on the work of a call (rows plus outcomes read): each call stays
// within it (plus at most one node's rows), a sweep cut short goes on at the
// next call, and the values settle to the same expected steps as unbounded.
TEST(ValuePlanner, BoundedWorkPerCallResumesAndSettlesToTheSameValues) {
  // A corridor 0 -> 1 -> ... -> 39 -> goal 40 whose rows hold several
  // outcomes: forward reaches the next node 3 times in 4, stays put once.
  const std::uint32_t n = 64, goal = 40;  // values are capped at n steps
  MarkovChain c({n, 2, 4});
  for (std::uint32_t k = 0; k < goal; ++k) {
    many(c, k, 0, k + 1, 3);
    many(c, k, 0, k, 1);
    many(c, k, 1, k, 2);  // the spin stays
  }
  ValuePlanner free(c.config()), bounded(c.config());
  free.set_goals(std::span<const std::uint32_t>(&goal, 1));
  bounded.set_goals(std::span<const std::uint32_t>(&goal, 1));
  while (!free.update(c, 1000)) {
  }
  const std::uint64_t bound = 50;  // a fifth of one sweep (64 nodes x 2 rows, and 120 outcomes)
  const std::uint64_t one_node = 2 * (1 + 4);
  int calls = 0;
  bool settled = false;
  while (!settled && calls < 100000) {
    const std::uint64_t before = bounded.work();
    settled = bounded.update(c, 8, bound);
    EXPECT_LE(bounded.work() - before, bound + one_node);
    ++calls;
  }
  ASSERT_TRUE(settled);
  EXPECT_GT(calls, 10);  // it took many calls: the bound held
  for (std::uint32_t k = 0; k < n; ++k) EXPECT_NEAR(bounded.value(k), free.value(k), 0.05f) << "node " << k;
  EXPECT_NEAR(bounded.value(0), goal * 4.0f / 3.0f, 0.05f);  // 40 steps of 4/3 expected tries each
  // A new goal restarts the sweep from the first node.
  const std::uint32_t other = 20;
  bounded.set_goals(std::span<const std::uint32_t>(&other, 1));
  while (!bounded.update(c, 8, bound)) {
  }
  EXPECT_NEAR(bounded.value(0), 20 * 4.0f / 3.0f, 0.05f);
  EXPECT_FLOAT_EQ(bounded.value(30), bounded.cap());  // past the new goal: the corridor goes only on, to no goal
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

namespace {
// Plain O(n^2) Dijkstra to any of the goals, for comparison with the
// bidirectional search.
double reference_cost(const MarkovChain& c, std::uint32_t from, const std::vector<std::uint32_t>& goals, float hop) {
  const std::uint32_t n = c.nodes();
  std::vector<double> d(n, INFINITY);
  std::vector<char> done(n, 0);
  d[from] = 0;
  for (;;) {
    std::uint32_t u = n;
    for (std::uint32_t v = 0; v < n; ++v)
      if (!done[v] && d[v] < INFINITY && (u == n || d[v] < d[u])) u = v;
    if (u == n) return INFINITY;
    if (std::find(goals.begin(), goals.end(), u) != goals.end()) return d[u];
    done[u] = 1;
    for (std::uint32_t a = 0; a < c.actions(); ++a)
      for (const Successor& s : c.successors(u, a)) d[s.node] = std::min(d[s.node], d[u] + s.cost + hop);
  }
}
}  // namespace

// The bidirectional search finds paths exactly as cheap as a plain
// Dijkstra's, on random chains that keep learning and merging between
// plans, and each path it returns is made of edges the chain has.
TEST(Planner, BidirectionalSearchMatchesPlainDijkstraWhileTheChainChanges) {
  MarkovChain c({60, 4, 4});
  Planner p(c.config());
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::uint32_t> node(0, 59), act(0, 3), few(1, 3);
  for (int i = 0; i < 150; ++i) c.record(node(rng), act(rng), node(rng));
  int found = 0, missing = 0;
  for (int trial = 0; trial < 400; ++trial) {
    if (trial % 3 == 0) c.record(node(rng), act(rng), node(rng));
    if (trial % 50 == 49) c.merge(node(rng) % 30, 30 + node(rng) % 30, 59);
    const std::uint32_t from = node(rng);
    std::vector<std::uint32_t> goals(few(rng));
    for (auto& g : goals) g = node(rng);
    const double want = reference_cost(c, from, goals, 0.01f);
    const Plan& pl = p.plan(c, from, std::span<const std::uint32_t>(goals));
    ASSERT_EQ(pl.found, want < INFINITY) << "trial " << trial;
    if (!pl.found) {
      ++missing;
      continue;
    }
    ++found;
    EXPECT_NEAR(pl.cost, want, 1e-3) << "trial " << trial;
    EXPECT_EQ(pl.nodes[0], from);
    EXPECT_NE(std::find(goals.begin(), goals.end(), pl.nodes[pl.length]), goals.end());
    double sum = 0;
    for (std::uint32_t k = 0; k < pl.length; ++k) {
      const auto a = static_cast<std::uint32_t>(index_of(pl.actions[k]));
      ASSERT_GT(c.count(pl.nodes[k], a, pl.nodes[k + 1]), 0u) << "trial " << trial << " step " << k;
      sum += -std::log(c.probability(pl.nodes[k], a, pl.nodes[k + 1])) + 0.01;
    }
    EXPECT_NEAR(sum, want, 1e-3) << "trial " << trial;
  }
  EXPECT_GT(found, 100);  // both outcomes were exercised
  EXPECT_GT(missing, 0);
  EXPECT_GT(p.index_patches(), 50u);  // and both ways of keeping the index
  EXPECT_GT(p.index_builds(), 4u);
}

// The in-edge index follows the chain: a known transition counted again
// leaves it alone, a learned edge (new or replacing a forgotten one) patches
// it, and a merge rebuilds it; each time, plans see the chain as it is.
TEST(Planner, InEdgeIndexIsPatchedByLearningAndRebuiltByMerges) {
  MarkovChain c({5, 2, 2});
  many(c, 0, 0, 1, 2);
  many(c, 1, 0, 2, 2);
  Planner p(c.config());
  ASSERT_TRUE(p.plan(c, 0, 2).found);
  EXPECT_EQ(p.index_builds(), 1u);
  c.record(0, 0, 1);  // counted again: same edges
  ASSERT_TRUE(p.plan(c, 0, 2).found);
  EXPECT_EQ(p.index_builds(), 1u);
  EXPECT_EQ(p.index_patches(), 0u);
  EXPECT_FALSE(p.plan(c, 0, 3).found);
  c.record(2, 1, 3);  // a new edge
  ASSERT_TRUE(p.plan(c, 0, 3).found);
  EXPECT_EQ(p.plan(c, 0, 3).length, 3u);
  EXPECT_EQ(p.index_builds(), 1u);
  EXPECT_EQ(p.index_patches(), 1u);
  // Row (2, L) holds 2 successors: a third forgets the least counted, 3.
  many(c, 2, 1, 4, 3);
  c.record(2, 1, 0);
  EXPECT_EQ(c.count(2, 1, 3), 0u);
  EXPECT_FALSE(p.plan(c, 0, 3).found);
  ASSERT_TRUE(p.plan(c, 1, 4).found);
  EXPECT_EQ(p.index_builds(), 1u);
  EXPECT_EQ(p.index_patches(), 2u);
  c.merge(4, 3, 3);  // 3 becomes part of 4
  const Plan& pl = p.plan(c, 0, 4);
  ASSERT_TRUE(pl.found);
  EXPECT_EQ(pl.length, 3u);
  EXPECT_EQ(p.index_builds(), 2u);
}
