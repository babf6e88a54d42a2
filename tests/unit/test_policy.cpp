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
