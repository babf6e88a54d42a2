#include "engram/planner/policy.hpp"

#include <gtest/gtest.h>

using namespace engram::planner;

namespace {
// A line 0 -F-> 1 -F-> 2 -F-> 3 learned perfectly.
MarkovChain line() {
  MarkovChain c({5, 3, 4});
  for (std::uint32_t i = 0; i < 3; ++i) c.record(i, 0, i + 1);
  return c;
}
PolicyInput at(std::uint32_t node) {
  PolicyInput in;
  in.node = node;
  return in;
}
PolicyConfig cfg() {
  PolicyConfig p;
  p.slack = 1.0;
  p.min_budget = 1;
  p.goal_hold_cycles = 1;  // arrival on the first view (GoalHoldCycles tests more)
  return p;
}
}  // namespace

TEST(Policy, SeekFollowsPlanAndReachesGoal) {
  auto chain = line();
  Policy pol(cfg(), chain.config());
  pol.set_mode(Mode::Seek);
  pol.set_goal(3);
  for (std::uint32_t n = 0; n < 3; ++n) {
    const Decision d = pol.decide(chain, at(n));
    EXPECT_EQ(d.action, Action::Forward);
    EXPECT_EQ(d.source, Source::Autonomous);
    EXPECT_EQ(d.help, HelpReason::None);
  }
  const Decision d = pol.decide(chain, at(3));
  EXPECT_TRUE(d.goal_reached);
  EXPECT_EQ(d.action, Action::Stop);
  EXPECT_TRUE(pol.goal_reached());
  EXPECT_EQ(pol.decide(chain, at(3)).goal_reached, false);  // reported once
}

TEST(Policy, GoalHoldCycles) {
  auto chain = line();
  PolicyConfig c = cfg();
  c.goal_hold_cycles = 3;
  Policy pol(c, chain.config());
  pol.set_mode(Mode::Seek);
  pol.set_goal(0);
  EXPECT_FALSE(pol.decide(chain, at(0)).goal_reached);
  EXPECT_FALSE(pol.decide(chain, at(0)).goal_reached);
  // The same frame again confirms nothing.
  PolicyInput same = at(0);
  same.new_view = false;
  EXPECT_FALSE(pol.decide(chain, same).goal_reached);
  EXPECT_TRUE(pol.decide(chain, at(0)).goal_reached);
}

TEST(Policy, HelpWhenNoPath) {
  auto chain = line();
  PolicyConfig c = cfg();
  c.lookaround = 2;
  Policy pol(c, chain.config());
  pol.set_mode(Mode::Seek);
  pol.set_goal(4);  // never reached by any transition
  // First it looks around: two exploring steps for a view that knows a way.
  for (int k = 0; k < 2; ++k) {
    const Decision e = pol.decide(chain, at(0));
    EXPECT_EQ(e.help, HelpReason::None) << k;
    EXPECT_EQ(e.source, Source::Explore) << k;
    EXPECT_NE(e.action, Action::Stop) << k;
  }
  const Decision d = pol.decide(chain, at(0));
  EXPECT_EQ(d.help, HelpReason::NoPath);
  EXPECT_EQ(d.action, Action::Stop);
  EXPECT_EQ(d.source, Source::Stop);
  // It waits: no new help request, still stopped.
  const Decision d2 = pol.decide(chain, at(0));
  EXPECT_EQ(d2.help, HelpReason::None);
  EXPECT_EQ(d2.action, Action::Stop);
  EXPECT_TRUE(pol.waiting_for_help());
}

TEST(Policy, HelpAfterExceedingTheEstimate) {
  auto chain = line();
  Policy pol(cfg(), chain.config());  // slack 1: budget = plan length
  pol.set_mode(Mode::Seek);
  pol.set_goal(3);
  // The world does not cooperate: the robot stays at node 0.
  for (int k = 0; k < 3; ++k) {
    const Decision d = pol.decide(chain, at(0));
    EXPECT_EQ(d.action, Action::Forward) << k;
    EXPECT_EQ(d.estimate, 3u);
  }
  const Decision d = pol.decide(chain, at(0));
  EXPECT_EQ(d.help, HelpReason::OverEstimate);
  EXPECT_EQ(d.steps_taken, 3u);
  EXPECT_EQ(d.estimate, 3u);
  EXPECT_EQ(d.action, Action::Stop);
  EXPECT_EQ(pol.decide(chain, at(1)).action, Action::Stop);  // waits for a person
  // A new goal starts afresh.
  pol.set_goal(2);
  EXPECT_EQ(pol.decide(chain, at(1)).action, Action::Forward);
}

TEST(Policy, TheBudgetFollowsTheTripsBestEstimate) {
  auto chain = line();
  Policy pol(cfg(), chain.config());  // slack 1: budget = the best estimate
  pol.set_mode(Mode::Seek);
  pol.set_goal(3);
  Decision d = pol.decide(chain, at(0));
  EXPECT_EQ(d.estimate, 3u);  // 0 steps taken + 3 to go
  EXPECT_EQ(d.action, Action::Forward);
  // That step went two nodes on (a slip): 1 taken + 1 to go.
  d = pol.decide(chain, at(2));
  EXPECT_EQ(d.estimate, 2u);
  EXPECT_EQ(d.action, Action::Forward);
  // Stuck there: 2 steps taken, the budget of 2 is spent (it was set at 3
  // from the first decision alone before).
  d = pol.decide(chain, at(2));
  EXPECT_EQ(d.help, HelpReason::OverEstimate);
  EXPECT_EQ(d.steps_taken, 2u);
  // A worse estimate later never loosens it.
  EXPECT_EQ(d.estimate, 2u);
}

TEST(Policy, OverrideAffectsExactlyOneCycle) {
  auto chain = line();
  Policy pol(cfg(), chain.config());
  pol.set_mode(Mode::Seek);
  pol.set_goal(3);
  EXPECT_EQ(pol.decide(chain, at(0)).source, Source::Autonomous);
  PolicyInput in = at(0);
  in.has_override = true;
  in.override_action = Action::SpinLeft;
  const Decision o = pol.decide(chain, in);
  EXPECT_EQ(o.action, Action::SpinLeft);
  EXPECT_EQ(o.source, Source::Operator);
  const Decision next = pol.decide(chain, at(0));
  EXPECT_EQ(next.source, Source::Autonomous);
  EXPECT_EQ(next.action, Action::Forward);
}

TEST(Policy, OverrideAnswersHelpThenAutonomyResumes) {
  auto chain = line();
  Policy pol(cfg(), chain.config());
  pol.set_mode(Mode::Seek);
  pol.set_goal(3);
  for (int k = 0; k < 4; ++k) (void)pol.decide(chain, at(0));
  ASSERT_TRUE(pol.waiting_for_help());
  PolicyInput in = at(0);
  in.has_override = true;
  in.override_action = Action::Forward;
  EXPECT_EQ(pol.decide(chain, in).source, Source::Operator);
  EXPECT_FALSE(pol.waiting_for_help());
  const Decision d = pol.decide(chain, at(1));
  EXPECT_EQ(d.source, Source::Autonomous);
  EXPECT_EQ(d.estimate, 2u);  // a fresh budget from the new plan
}

TEST(Policy, ExploreAndIdleAndTeleop) {
  auto chain = line();
  PolicyConfig c = cfg();
  c.explore = ExploreRule::Random;
  Policy a(c, chain.config()), b(c, chain.config());
  a.set_mode(Mode::Explore);
  b.set_mode(Mode::Explore);
  int seen[5] = {};
  for (int k = 0; k < 300; ++k) {
    const Decision da = a.decide(chain, at(0));
    EXPECT_EQ(da.source, Source::Explore);
    EXPECT_EQ(da.action, b.decide(chain, at(0)).action);  // seeded: reproducible
    ++seen[static_cast<int>(da.action)];
  }
  EXPECT_GT(seen[1], 0);
  EXPECT_GT(seen[2], 0);
  EXPECT_GT(seen[3], 0);
  EXPECT_EQ(seen[4], 0);  // only the configured 3 actions
  a.set_mode(Mode::Idle);
  EXPECT_EQ(a.decide(chain, at(0)).action, Action::Stop);
  a.set_mode(Mode::Teleop);
  EXPECT_EQ(a.decide(chain, at(0)).action, Action::Stop);
}

TEST(Policy, NoveltyPrefersUntriedActions) {
  MarkovChain chain({2, 3, 4});
  for (int k = 0; k < 200; ++k) chain.record(0, 0, 1);  // forward tried a lot
  PolicyConfig c = cfg();
  c.explore = ExploreRule::Novelty;
  c.novelty_c = 1.0;
  Policy pol(c, chain.config());
  pol.set_mode(Mode::Explore);
  int forward = 0;
  for (int k = 0; k < 1000; ++k) forward += pol.decide(chain, at(0)).action == Action::Forward;
  EXPECT_LT(forward, 30);  // weight 1/201 against 1 and 1
}

TEST(Policy, PatienceRule) {
  MarkovChain chain({2, 1, 4});
  PolicyConfig c = cfg();
  c.estimate = EstimateRule::Patience;
  c.p_min = 0.95;
  Policy pol(c, chain.config());
  // p = 0.5: (0.5)^(k+1) < 0.05 -> k + 1 = 5 tries of length 2.
  EXPECT_EQ(pol.budget_for(2, 0.5), 10u);
  EXPECT_EQ(pol.budget_for(3, 1.0), 3u);
}

TEST(Policy, PerceptionLostStopsAndAsksOnce) {
  auto chain = line();
  Policy pol(cfg(), chain.config());
  pol.set_mode(Mode::Explore);
  PolicyInput in;
  in.perception_lost = true;
  const Decision d = pol.decide(chain, in);
  EXPECT_EQ(d.action, Action::Stop);
  EXPECT_EQ(d.help, HelpReason::PerceptionLost);
  EXPECT_EQ(pol.decide(chain, in).help, HelpReason::None);
}

// Node 0 is two places that look alike. From one of them F reaches the
// goal 9; from the other it leads to 1, and L brings the robot back to 0.
// The chain, which cannot tell them apart, learned F from 0 as half and
// half: Q(0, F) = 1 + 0.5 V(1) = 3 with V(1) = 1 + V(0) = 4, better than the
// sure way R (5 steps). The robot is in fact at the other place, so F keeps
// failing. Each earlier try adds repeat_penalty (1.5) steps to Q(0, F) in
// the value sweeps, so the loop's values rise together (LRTA*): after one
// try of each, V(1) = 1 + V(0) + 1.5 and V(0) = min(1 + 0.5 V(1) + 1.5, 5) =
// 5 (the loop alone would settle at 7.5), so V(1) = 7.5, and R wins on the
// second visit.
TEST(Policy, RepeatPenaltyBreaksALoopBetweenLookAlikePlaces) {
  auto make = [] {
    MarkovChain c({12, 3, 4});
    auto many = [&c](std::uint32_t i, std::uint32_t a, std::uint32_t j, int n) {
      for (int k = 0; k < n; ++k) c.record(i, a, j);
    };
    many(0, 0, 9, 5);
    many(0, 0, 1, 5);
    many(1, 1, 0, 5);
    many(0, 2, 3, 5);
    many(3, 0, 4, 5);
    many(4, 0, 5, 5);
    many(5, 0, 6, 5);
    many(6, 0, 9, 5);
    return c;
  };
  for (const double penalty : {0.0, 1.5}) {
    auto chain = make();
    PolicyConfig c = cfg();
    c.slack = 100;
    c.repeat_penalty = penalty;
    Policy pol(c, chain.config());
    pol.set_mode(Mode::Seek);
    pol.set_goal(9);
    std::vector<Action> at0;
    std::uint32_t node = 0;
    for (int k = 0; k < 7; ++k) {
      const Decision d = pol.decide(chain, at(node));
      ASSERT_EQ(d.help, HelpReason::None) << k;
      if (node == 0) at0.push_back(d.action);
      // The world: from 0, F always goes to 1; from 1, L goes back to 0.
      node = node == 0 ? (d.action == Action::Forward ? 1u : 3u) : node == 1 ? 0u : node;
      if (node == 3) break;
    }
    if (penalty == 0.0) {
      for (Action a : at0) EXPECT_EQ(a, Action::Forward);  // round and round
    } else {
      ASSERT_EQ(at0.size(), 2u);
      EXPECT_EQ(at0[0], Action::Forward);
      EXPECT_EQ(at0[1], Action::SpinRight);
      // The way into the loop grew costlier too, not only the action tried.
      EXPECT_NEAR(pol.values().value(0), 5.0, 0.05);
      EXPECT_NEAR(pol.values().value(1), 7.5, 0.05);
    }
  }
}

// The belief is split between node 0 (0.6) and node 1 (0.4). From 0, F is
// one step to the goal; from 1, F leads to a node with no way on. L is two
// steps from either. The most probable node alone says F; weighed over both
// (QMDP), L: 0.6 x 2 + 0.4 x 2 = 2 against 0.6 x 1 + 0.4 x 10 = 4.6.
// Ten nodes, goal 5: from 0, F is one step to the goal and L two (via 2);
// from 1, L is two steps (via 3), and F, with forward_from_1, leads to 4,
// which knows no way on. Each transition seen three times.
namespace {
constexpr std::uint32_t kTwoWaysGoal = 5;
MarkovChain two_ways_to_the_goal(bool forward_from_1) {
  MarkovChain chain({10, 3, 4});
  auto many = [&chain](std::uint32_t i, std::uint32_t a, std::uint32_t j) {
    for (int k = 0; k < 3; ++k) chain.record(i, a, j);
  };
  many(0, 0, kTwoWaysGoal);
  if (forward_from_1) many(1, 0, 4);
  many(0, 1, 2);
  many(2, 0, kTwoWaysGoal);
  many(1, 1, 3);
  many(3, 0, kTwoWaysGoal);
  return chain;
}
}  // namespace

TEST(Policy, ValuePlanningWeighsTheActionOverTheBeliefsHypotheses) {
  const MarkovChain chain = two_ways_to_the_goal(true);
  const std::uint32_t goal = kTwoWaysGoal;
  PolicyConfig c = cfg();
  c.slack = 10;
  Policy pol(c, chain.config());
  pol.set_mode(Mode::Seek);
  pol.set_goal(goal);
  PolicyInput in = at(0);
  EXPECT_EQ(pol.decide(chain, in).action, Action::Forward);
  Policy pol2(c, chain.config());
  pol2.set_mode(Mode::Seek);
  pol2.set_goal(goal);
  const Hypothesis h[] = {{0, 0.6f}, {1, 0.4f}};
  in.hypotheses = h;
  EXPECT_EQ(pol2.decide(chain, in).action, Action::SpinLeft);
}

// The belief holds node 0 (0.8) and node 1 (0.2). From 0, F is one step to
// the goal and L two; from 1, F was never tried and L is two steps. An
// untried action says nothing about the action: at 1 it costs 1's best way
// (2) plus policy.untried (1), so F: 0.8 x 1 + 0.2 x 3 = 1.4 against L: 2.
// Counted as the cap (10 nodes; untried < 0), F would be 0.8 + 0.2 x 10 =
// 2.8 and the robot would step away from a goal one step off.
TEST(Policy, AnActionUntriedAtAnUnlikelyHypothesisDoesNotVetoIt) {
  const MarkovChain chain = two_ways_to_the_goal(false);
  const std::uint32_t goal = kTwoWaysGoal;
  const Hypothesis h[] = {{0, 0.8f}, {1, 0.2f}};
  PolicyInput in = at(0);
  in.hypotheses = h;
  for (const double untried : {1.0, -1.0}) {
    PolicyConfig c = cfg();
    c.slack = 10;
    c.untried = untried;
    Policy pol(c, chain.config());
    pol.set_mode(Mode::Seek);
    pol.set_goal(goal);
    EXPECT_EQ(pol.decide(chain, in).action, untried >= 0 ? Action::Forward : Action::SpinLeft) << "untried " << untried;
  }
}

// Explore by frontier: every action has been tried at 0, 1 and 2; node 3
// has none tried. From 0 the way there starts with F, every time.
TEST(Policy, FrontierExplorationHeadsForTheNearestUntriedAction) {
  MarkovChain chain({6, 3, 4});
  for (std::uint32_t i = 0; i < 3; ++i) {
    chain.record(i, 0, i + 1);
    chain.record(i, 1, i);
    chain.record(i, 2, i);
  }
  PolicyConfig c = cfg();
  c.explore = ExploreRule::Frontier;
  Policy pol(c, chain.config());
  pol.set_mode(Mode::Explore);
  for (int k = 0; k < 10; ++k) {
    const Decision d = pol.decide(chain, at(0));
    EXPECT_EQ(d.source, Source::Explore);
    EXPECT_EQ(d.action, Action::Forward) << k;
  }
  // At the frontier itself: one of its untried actions.
  const Decision d = pol.decide(chain, at(3));
  EXPECT_NE(d.action, Action::Stop);
}
